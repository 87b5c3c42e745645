//! Value types round-trip through JSON and are validated on the way in (feature `serde`).
#![cfg(feature = "serde")]

use frta_threshold::{Adaptive, ResponseThreshold, Stimulus, Threshold};
use proptest::prelude::*;

proptest! {
    #[test]
    fn values_round_trip(s in 0.0f64..1e6, t in 0.0f64..1e6, n in 0.01f64..50.0) {
        let s = Stimulus::new(s).expect("valid");
        let t = Threshold::new(t).expect("valid");
        let n = ResponseThreshold::new(n).expect("valid");
        let json = serde_json::to_string(&(s, t, n)).expect("serialises");
        let back: (Stimulus, Threshold, ResponseThreshold) = serde_json::from_str(&json).expect("deserialises");
        prop_assert_eq!(back, (s, t, n));
    }
}

#[test]
fn invalid_values_are_refused() {
    assert!(serde_json::from_str::<Stimulus>("-1.0").is_err());
    assert!(serde_json::from_str::<Threshold>("-0.5").is_err());
    assert!(serde_json::from_str::<ResponseThreshold>("0.0").is_err());
    let a = Adaptive::new(0.1, 0.2, 0.0, 1.0).expect("valid");
    let json = serde_json::to_string(&a).expect("serialises");
    assert_eq!(
        serde_json::from_str::<Adaptive>(&json).expect("deserialises"),
        a
    );
    assert!(
        serde_json::from_str::<Adaptive>(r#"{"xi":0.1,"phi":0.1,"min":0.9,"max":0.1}"#).is_err()
    );
}
