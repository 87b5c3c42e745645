//! The reference surfaces of the specification (§3, §6.5, §6.6).

use frta_fuzzy::{Defuzzifier, SampleGrid, presets};

const Q: [f64; 4] = [0.2, 0.3, 0.5, 1.0];
const D: [f64; 9] = [0.0, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0];

#[rustfmt::skip]
const CALIBRATED: [[f64; 4]; 9] = [
    [0.8459, 0.8626, 0.9444, 0.9444],
    [0.7764, 0.7820, 0.7742, 0.8626],
    [0.6667, 0.6667, 0.6667, 0.8333],
    [0.5699, 0.5699, 0.5699, 0.6441],
    [0.5000, 0.5000, 0.5000, 0.5000],
    [0.3537, 0.3537, 0.4301, 0.4301],
    [0.2366, 0.2634, 0.3333, 0.3333],
    [0.2180, 0.2180, 0.2258, 0.2366],
    [0.0619, 0.0619, 0.0556, 0.1667],
];

#[rustfmt::skip]
const TABLE_D: [[f64; 4]; 9] = [
    [0.769, 0.794, 0.917, 0.917],
    [0.665, 0.673, 0.794, 0.794],
    [0.605, 0.645, 0.750, 0.750],
    [0.470, 0.500, 0.605, 0.605],
    [0.355, 0.395, 0.500, 0.500],
    [0.355, 0.395, 0.395, 0.500],
    [0.250, 0.250, 0.250, 0.500],
    [0.206, 0.206, 0.206, 0.355],
    [0.093, 0.093, 0.083, 0.250],
];

#[test]
fn calibrated_frta_surface_matches_the_spec() {
    let e = presets::frta();
    for (i, d) in D.iter().enumerate() {
        for (j, q) in Q.iter().enumerate() {
            let c = e.eval_one(&[*d, *q]).expect("covered");
            assert!(
                (c - CALIBRATED[i][j]).abs() < 6e-5,
                "C({d}, {q}) = {c}, spec {}",
                CALIBRATED[i][j]
            );
        }
    }
}

#[test]
fn table_d_surface_matches_the_spec_exact_and_sampled() {
    let exact = presets::frta_table_d();
    let sampled = exact
        .with_defuzzifier(Defuzzifier::SampledCentroid {
            resolution: 10_001,
            grid: SampleGrid::Inclusive,
        })
        .expect("valid");
    for (i, d) in D.iter().enumerate() {
        for (j, q) in Q.iter().enumerate() {
            let want = TABLE_D[i][j];
            let a = exact.eval_one(&[*d, *q]).expect("covered");
            let b = sampled.eval_one(&[*d, *q]).expect("covered");
            assert!(
                (a - want).abs() < 1e-3,
                "exact C({d}, {q}) = {a}, spec {want}"
            );
            assert!(
                (b - want).abs() < 1e-3,
                "sampled C({d}, {q}) = {b}, spec {want}"
            );
            assert!((a - b).abs() < 1e-4, "exact {a} vs 10 001-point {b}");
        }
    }
}

#[test]
fn fia_reference_values() {
    let e = presets::fia();
    for (d, q, want) in [
        (0.0, 1.0, 0.917),
        (0.25, 0.5, 0.634),
        (0.5, 0.5, 0.500),
        (1.0, 1.0, 0.250),
    ] {
        let c = e.eval_one(&[d, q]).expect("covered");
        assert!(
            (c - want).abs() < 1e-3,
            "FIA C({d}, {q}) = {c}, spec {want}"
        );
    }
}

#[test]
fn ifis_reference_values() {
    let e = presets::ifis();
    for (d, q, want) in [
        (0.0, 1.0, 0.917),
        (0.25, 0.5, 0.625),
        (0.5, 1.0, 0.750),
        (1.0, 1.0, 0.500),
    ] {
        let c = e.eval_one(&[d, q]).expect("covered");
        assert!(
            (c - want).abs() < 1e-3,
            "IFIS C({d}, {q}) = {c}, spec {want}"
        );
    }
}

#[test]
fn presets_cover_the_unit_square() {
    for e in [
        presets::frta(),
        presets::frta_table_d(),
        presets::fia(),
        presets::ifis().engine().clone(),
    ] {
        assert!(
            e.no_fire_regions(41).expect("small grid").is_empty(),
            "{}",
            e.name()
        );
    }
}

#[test]
fn calibrated_rule_table_matches_the_spec() {
    let want = [
        ["c5", "c6", "c6"],
        ["c4", "c4", "c5"],
        ["c3", "c3", "c3"],
        ["c1", "c2", "c2"],
        ["c0", "c0", "c1"],
    ];
    let def = presets::frta_builder();
    let rules = &def.rule_blocks[0].rules;
    assert_eq!(rules.len(), 15);
    for (k, r) in rules.iter().enumerate() {
        assert_eq!(r.consequents[0].term, want[k / 3][k % 3], "rule {k}");
    }
}

/// The intuitionistic engine refuses a Sugeno λ that is negative or not a number (a test of
/// the public API here, so that `intuitionistic` does not import `presets`, which imports it).
#[test]
fn the_intuitionistic_engine_rejects_a_bad_lambda() {
    use frta_fuzzy::intuitionistic::IntuitionisticEngine;
    let e = presets::fia();
    assert!(IntuitionisticEngine::new(e.clone(), -0.5).is_err());
    assert!(IntuitionisticEngine::new(e.clone(), f64::NAN).is_err());
    assert!(IntuitionisticEngine::new(e, 1.0).is_ok());
}
