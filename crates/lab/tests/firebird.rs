//! The FireBird V mission is a valid scenario that round-trips through its file layout.

use frta_sim::Scenario;

#[test]
fn firebird_loads_and_round_trips() {
    for (f, fails) in [
        (
            frta_lab::firebird::scenario().expect("built-in data is valid"),
            None,
        ),
        (
            frta_lab::firebird::dynamic_scenario().expect("built-in data is valid"),
            Some(frta_lab::firebird::MR3_FAILS_AT),
        ),
    ] {
        assert_eq!(
            (f.robots.len(), f.tasks.len(), f.mission_ticks),
            (3, 12, 1500)
        );
        assert_eq!(f.robots[2].fail_at, fails);
        let back = Scenario::from_json(&f.to_json(), "x").expect("round trip");
        assert_eq!(back, f);
    }
}
