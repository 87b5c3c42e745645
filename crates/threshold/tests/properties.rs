//! Properties of the tendency and the accept draw.

use frta_threshold::{
    Adaptive, OneMinusCapability, PowerMapping, ResponseThreshold, Stimulus, Threshold,
    ThresholdDynamics, ThresholdError, ThresholdMapping, accept, uniform01,
};
use proptest::prelude::*;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn t(n: f64, s: f64, theta: f64) -> f64 {
    ResponseThreshold::new(n)
        .expect("valid n")
        .tendency_of(s, theta)
        .expect("valid inputs")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn tendency_is_a_probability(n in 0.01f64..20.0, s in 0.0f64..1e6, theta in 0.0f64..1e6) {
        let v = t(n, s, theta);
        prop_assert!((0.0..=1.0).contains(&v), "T = {v}");
    }

    #[test]
    fn one_half_on_the_diagonal(n in 0.01f64..20.0, s in 1e-6f64..1e6) {
        prop_assert!((t(n, s, s) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn non_decreasing_in_s(n in 0.1f64..10.0, s in 0.0f64..10.0, ds in 0.0f64..10.0, theta in 0.0f64..10.0) {
        prop_assert!(t(n, s + ds, theta) >= t(n, s, theta) - 1e-15);
    }

    #[test]
    fn non_increasing_in_theta(n in 0.1f64..10.0, s in 0.0f64..10.0, theta in 0.0f64..10.0, dt in 0.0f64..10.0) {
        prop_assert!(t(n, s, theta + dt) <= t(n, s, theta) + 1e-15);
    }

    #[test]
    fn steeper_in_n(n in 0.1f64..10.0, dn in 0.0f64..10.0, s in 0.01f64..10.0, theta in 0.01f64..10.0) {
        let (lo, hi) = (t(n, s, theta), t(n + dn, s, theta));
        // A larger exponent pushes T away from 1/2: up where s > θ, down where s < θ.
        if s > theta {
            prop_assert!(hi >= lo - 1e-15);
        } else if s < theta {
            prop_assert!(hi <= lo + 1e-15);
        }
    }

    #[test]
    fn accept_frequency_matches_tendency(p in 0.0f64..=1.0, seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = 20_000;
        let hits = (0..n).filter(|_| accept(p, &mut rng)).count() as f64;
        let sd = (p * (1.0 - p) / f64::from(n)).sqrt();
        // Five standard deviations (plus one draw of slack at the edges).
        prop_assert!((hits / f64::from(n) - p).abs() <= 5.0 * sd + 1.0 / f64::from(n), "p {p}: {hits}");
    }

    #[test]
    fn adaptive_stays_in_bounds(theta in 0.0f64..1.0, steps in proptest::collection::vec((any::<bool>(), 0.0f64..5.0), 0..50)) {
        let a = Adaptive::new(0.1, 0.05, 0.1, 0.9).expect("valid");
        let mut th = Threshold::new(theta).expect("valid");
        for (performed, dt) in steps {
            th = a.update(th, performed, dt);
            prop_assert!((0.1..=0.9).contains(&th.get()));
        }
    }
}

#[test]
fn edges_are_defined() {
    let rt = ResponseThreshold::default();
    assert_eq!(rt.tendency_of(0.0, 0.0), Ok(0.5));
    assert_eq!(rt.tendency_of(0.0, 0.3), Ok(0.0));
    assert_eq!(rt.tendency_of(0.6, 0.0), Ok(1.0));
    assert_eq!(rt.tendency_of(1e-300, 1e300), Ok(0.0));
    assert_eq!(rt.tendency_of(1e300, 1e-300), Ok(1.0));
    let huge_n = ResponseThreshold::new(1e6).expect("finite");
    assert_eq!(huge_n.tendency_of(0.5, 0.6), Ok(0.0));
    assert_eq!(huge_n.tendency_of(0.6, 0.5), Ok(1.0));
}

#[test]
fn spec_values_with_s_0_6() {
    // Spec §2 Eq. (1): T(C = 0) = 0.265, T(0.25) = 0.39, T(0.5) = 0.59, T(0.75) = 0.852,
    // T(0.92) = 0.98, T(1) = 1.
    let rt = ResponseThreshold::default();
    let s = Stimulus::new(0.6).expect("valid");
    for (c, want, tol) in [
        (0.0, 0.265, 5e-4),
        (0.25, 0.39, 5e-3),
        (0.5, 0.59, 5e-3),
        (0.75, 0.852, 5e-4),
        (0.92, 0.98, 5e-3),
        (1.0, 1.0, 0.0),
    ] {
        let got = rt.tendency(s, OneMinusCapability.threshold(c).expect("valid"));
        assert!((got - want).abs() <= tol, "T(C = {c}) = {got}, spec {want}");
    }
}

#[test]
fn validation() {
    assert_eq!(
        ResponseThreshold::new(0.0),
        Err(ThresholdError::InvalidExponent(0.0))
    );
    assert!(ResponseThreshold::new(-1.0).is_err());
    assert!(ResponseThreshold::new(f64::NAN).is_err());
    assert!(ResponseThreshold::new(f64::INFINITY).is_err());
    assert!(Stimulus::new(-0.1).is_err());
    assert!(Stimulus::new(f64::NAN).is_err());
    assert!(Threshold::new(f64::INFINITY).is_err());
    assert!(Threshold::new(-1e-9).is_err());
    assert!(OneMinusCapability.threshold(-0.01).is_err());
    assert!(OneMinusCapability.threshold(f64::NAN).is_err());
    assert!(PowerMapping::new(0.0, 1.0).is_err());
    assert!(Adaptive::new(0.1, 0.1, 0.5, 0.4).is_err());
    assert!(Adaptive::new(-0.1, 0.1, 0.0, 1.0).is_err());
    assert!(ResponseThreshold::default().tendency_of(-1.0, 0.5).is_err());
}

#[test]
fn accept_consumes_one_draw_and_is_reproducible() {
    let mut a = ChaCha8Rng::seed_from_u64(99);
    let mut b = ChaCha8Rng::seed_from_u64(99);
    let xs: Vec<bool> = (0..100)
        .map(|k| accept(f64::from(k) / 100.0, &mut a))
        .collect();
    let us: Vec<f64> = (0..100).map(|_| uniform01(&mut b)).collect();
    for (k, (x, u)) in xs.iter().zip(&us).enumerate() {
        assert_eq!(*x, *u < f64::from(k as u32) / 100.0);
    }
    // A golden value: any change in how the draw consumes randomness shows up here.
    let mut g = ChaCha8Rng::seed_from_u64(2023);
    let u = uniform01(&mut g);
    assert_eq!(
        u.to_bits(),
        GOLDEN_U.to_bits(),
        "first uniform draw of seed 2023 is {u:?}"
    );
}

/// `uniform01` of the first `u64` of `ChaCha8Rng::seed_from_u64(2023)`.
const GOLDEN_U: f64 = 0.9415868884528238;

#[test]
fn power_mapping_generalises_one_minus() {
    let p = PowerMapping::new(1.0, 1.0).expect("valid");
    for k in 0..=10 {
        let c = f64::from(k) / 10.0;
        assert_eq!(p.threshold(c), OneMinusCapability.threshold(c));
    }
}
