//! Every definition type round-trips through JSON (feature `serde`).
#![cfg(feature = "serde")]

use frta_fuzzy::{
    Aggregation, Defuzzifier, Engine, EngineBuilder, Expr, Implication, InputVariable, Membership,
    NoFirePolicy, OutputVariable, RangePolicy, Rule, RuleBlock, SNorm, SampleGrid, TNorm, presets,
};
use proptest::prelude::*;

fn membership() -> impl Strategy<Value = Membership> {
    (0.0f64..0.3, 0.0f64..0.3, 0.05f64..0.4, 0usize..7).prop_map(|(a, w1, w2, k)| {
        let (b, c) = (a + w1, a + w1 + w2);
        match k {
            0 => Membership::Triangle { a, b, c },
            1 => Membership::Trapezoid { a, b, c, d: c + w2 },
            2 => Membership::Rectangle { start: a, end: c },
            3 => Membership::Ramp { start: c, end: a },
            4 => Membership::Gaussian { mean: b, sigma: w2 },
            5 => Membership::Bell {
                center: b,
                width: w2,
                slope: 1.0 + w1,
            },
            _ => Membership::Sigmoid {
                inflection: b,
                slope: -10.0 * w2,
            },
        }
    })
}

fn definition() -> impl Strategy<Value = EngineBuilder> {
    (
        proptest::collection::vec(membership(), 1..4),
        proptest::collection::vec(membership(), 1..4),
        proptest::collection::vec((0usize..4, 0usize..4, any::<bool>(), 0.0f64..=1.0), 1..6),
        0usize..6,
        any::<bool>(),
        prop_oneof![Just(f64::NAN), -1.0f64..1.0],
    )
        .prop_map(|(ins, outs, rules, d, flags, default)| {
            let mut input = InputVariable::new("x", 0.0, 1.0).range_policy(if flags {
                RangePolicy::AsGiven
            } else {
                RangePolicy::Clamp
            });
            for (k, m) in ins.iter().enumerate() {
                input = input.term(format!("i{k}"), *m);
            }
            let defuzz = [
                Defuzzifier::Centroid,
                Defuzzifier::Bisector,
                Defuzzifier::MeanOfMaximum,
                Defuzzifier::SmallestOfMaximum,
                Defuzzifier::LargestOfMaximum,
                Defuzzifier::SampledCentroid {
                    resolution: 101,
                    grid: SampleGrid::Inclusive,
                },
            ][d];
            let mut output = OutputVariable::new("y", 0.0, 1.0)
                .defuzzifier(defuzz)
                .aggregation(if flags {
                    Aggregation::BoundedSum
                } else {
                    Aggregation::Maximum
                })
                .no_fire(NoFirePolicy::Value(default));
            for (k, m) in outs.iter().enumerate() {
                output = output.term(format!("o{k}"), *m);
            }
            let mut block = RuleBlock::new("b")
                .conjunction(if flags {
                    TNorm::AlgebraicProduct
                } else {
                    TNorm::Minimum
                })
                .disjunction(if flags {
                    SNorm::AlgebraicSum
                } else {
                    SNorm::Maximum
                })
                .implication(if flags {
                    Implication::AlgebraicProduct
                } else {
                    Implication::Minimum
                });
            for (i, o, neg, w) in rules {
                let lit = if neg {
                    Expr::is_not("x", format!("i{}", i % ins.len()))
                } else {
                    Expr::is("x", format!("i{}", i % ins.len()))
                };
                let ante = if neg {
                    lit.clone().or(Expr::is("x", "i0"))
                } else {
                    lit
                };
                block = block.rule(
                    Rule::when(ante)
                        .then("y", format!("o{}", o % outs.len()))
                        .weight(w),
                );
            }
            Engine::builder("random")
                .input(input)
                .output(output)
                .rule_block(block)
        })
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn definitions_round_trip(def in definition(), x in 0.0f64..1.0) {
        let json = serde_json::to_string(&def).expect("serialises");
        let back: EngineBuilder = serde_json::from_str(&json).expect("deserialises");
        // NaN != NaN, so compare the re-serialised text as well as evaluation.
        prop_assert_eq!(serde_json::to_string(&back).expect("serialises"), json.clone());
        let e1 = def.build().expect("valid");
        let e2: Engine = serde_json::from_str(&json).expect("engine deserialises through build");
        let (a, b) = (e1.eval_one(&[x]), e2.eval_one(&[x]));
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
