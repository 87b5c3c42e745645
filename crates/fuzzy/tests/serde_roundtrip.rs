//! Every definition type round-trips through JSON (feature `serde`).
#![cfg(feature = "serde")]

mod common;

use common::{engine, same};

use frta_fuzzy::{Engine, EngineBuilder, Membership, presets};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn definitions_round_trip(def in engine(false), x in 0.0f64..1.0, z in 0.0f64..1.0) {
        let json = serde_json::to_string(&def).expect("serialises");
        let back: EngineBuilder = serde_json::from_str(&json).expect("deserialises");
        // NaN != NaN, so compare the re-serialised text as well as evaluation.
        prop_assert_eq!(serde_json::to_string(&back).expect("serialises"), json.clone());
        let e1 = def.build().expect("valid");
        let e2: Engine = serde_json::from_str(&json).expect("engine deserialises through build");
        let (a, b) = (e1.eval_one(&[x, z]), e2.eval_one(&[x, z]));
        match (a, b) {
            (Ok(a), Ok(b)) => prop_assert!(same(a, b), "{} vs {}", a, b),
            (a, b) => prop_assert_eq!(a, b),
        }
    }
}

#[test]
fn presets_round_trip() {
    for e in [presets::frta(), presets::frta_table_d(), presets::fia()] {
        let json = serde_json::to_string_pretty(&e).expect("serialises");
        let back: Engine = serde_json::from_str(&json).expect("deserialises");
        assert_eq!(back.definition(), e.definition());
    }
}

#[test]
fn invalid_json_engine_is_refused_with_the_reason() {
    let mut def = presets::frta_builder();
    def.inputs[0].terms[0].membership = Membership::Triangle {
        a: 0.5,
        b: 0.1,
        c: 1.0,
    };
    let json = serde_json::to_string(&def).expect("serialises");
    let err = serde_json::from_str::<Engine>(&json).expect_err("validated");
    assert!(err.to_string().contains("out of order"), "{err}");
}
