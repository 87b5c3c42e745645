//! The token round-trips through JSON and is validated on the way in (feature `serde`).
#![cfg(feature = "serde")]

use frta_token::{MissionToken, RobotId, TaskId};
use proptest::prelude::*;

mod common;
use common::history;

proptest! {
    #[test]
    fn token_round_trips(robots in 1u32..20, tasks in 0u32..40, steps in proptest::collection::vec((any::<u8>(), any::<u32>()), 0..80), seed in any::<u64>()) {
        let k = history(robots, tasks, &steps, seed);
        let json = serde_json::to_string(&k).expect("serialises");
        let back: MissionToken = serde_json::from_str(&json).expect("deserialises");
        prop_assert_eq!(&back, &k);
        back.check_invariants().expect("valid");
    }
}

#[test]
fn inconsistent_tokens_are_refused() {
    let k = history(3, 4, &[(0, 1), (1, 0)], 5);
    let mut v: serde_json::Value = serde_json::to_value(&k).expect("serialises");
    // Put a robot in two lists.
    let first = v["robots"][0]["id"].clone();
    v["failed"].as_array_mut().expect("array").push(first);
    assert!(serde_json::from_value::<MissionToken>(v).is_err());
    let mut v: serde_json::Value = serde_json::to_value(&k).expect("serialises");
    v["tasks"][0]["completed"] = serde_json::Value::Bool(true);
    v["tasks"][0]["claimed_by"] = serde_json::Value::Null;
    assert!(serde_json::from_value::<MissionToken>(v).is_err());
}

/// The size the crate docs state: a token for 100 robots and 500 tasks, mid-mission.
#[test]
fn serialised_size_for_100_robots_and_500_tasks() {
    let fresh = MissionToken::new((0..100).map(RobotId), (0..500).map(TaskId)).expect("distinct");
    let steps: Vec<(u8, u32)> = (0..400u32).map(|k| ((k % 4) as u8, k * 7)).collect();
    let mid = history(100, 500, &steps, 1);
    let fresh_len = serde_json::to_vec(&fresh).expect("serialises").len();
    let mid_len = serde_json::to_vec(&mid).expect("serialises").len();
    println!("fresh {fresh_len} bytes, mid-mission {mid_len} bytes");
    assert!(fresh_len <= 9_500, "fresh token: {fresh_len} bytes");
    assert!(mid_len <= 12_000, "mid-mission token: {mid_len} bytes");
}
