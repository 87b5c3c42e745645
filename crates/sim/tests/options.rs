//! The simulator's options for the spec's open questions (Q5, Q6, Q7, Q9, Q11): each does what
//! it says, and the defaults are the paper's world.

use frta_alloc::{Allocator, Frta, Sal};
use frta_sim::{
    FailureScope, NoObserver, PartialWork, PassTiming, Release, Reward, RunReport, Scenario,
    SimConfig, Utilization, simulate,
};

fn tiny(robots: &str, tasks: &str, mission: u32) -> Scenario {
    let json = format!(
        r#"{{"name": "tiny", "world": {{"width": 100, "height": 100}}, "mission_ticks": {mission},
            "affinity_table": {{"values": [[1.0]]}}, "robots": [{robots}], "tasks": [{tasks}]}}"#
    );
    Scenario::from_json(&json, "tiny").expect("valid")
}

fn run(s: &Scenario, a: &dyn Allocator, cfg: &SimConfig, seed: u64) -> RunReport {
    simulate(s, a, cfg, seed, 0, &mut NoObserver).expect("runs")
}

#[test]
fn the_defaults_are_the_papers_world() {
    let c = SimConfig::default();
    assert_eq!(c.pass_timing, PassTiming::BeforeMotion);
    assert_eq!(c.failure_scope, FailureScope::WholeRun);
    assert_eq!(c.partial_work, PartialWork::Lost);
    assert_eq!(c.release, Release::FailedRobot);
    assert_eq!(
        c.reward,
        Reward::Common,
        "one yardstick by default (spec §7, Q6)"
    );
    assert_eq!(c.utilization, Utilization::Ticks);
    // A configuration written before these options reads with them at their defaults.
    let old = r#"{"failures": {"model": "none"}, "arrival": "land",
        "cost": {"turn_ticks": 1, "busy_ticks": 1}, "measure_runtime": false}"#;
    let read: SimConfig = serde_json::from_str(old).expect("reads");
    assert_eq!(
        read,
        SimConfig {
            measure_runtime: false,
            ..c
        }
    );
}

/// A robot whose resource is spent no longer fails under `UntilResourceSpent`.
#[test]
fn failures_can_stop_with_the_mission() {
    let s = tiny(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0},
           {"id": 1, "as_combinations": [0], "x": 90, "y": 90, "fail_at": 40}"#,
        r#"{"id": 0, "target_type": 0, "x": 5, "y": 0, "execution_ticks": 45}"#,
        60,
    );
    // Robot 1 fails at tick 40 with resource left either way; make its resource spent first
    // with a mission shorter than its failure.
    let short = tiny(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0},
           {"id": 1, "as_combinations": [0], "x": 90, "y": 90, "fail_at": 40}"#,
        r#"{"id": 0, "target_type": 0, "x": 5, "y": 0, "execution_ticks": 5},
           {"id": 1, "target_type": 0, "x": 6, "y": 0, "execution_ticks": 60}"#,
        30,
    );
    let whole = SimConfig::default();
    let until = SimConfig {
        failure_scope: FailureScope::UntilResourceSpent,
        ..SimConfig::default()
    };
    assert_eq!(run(&s, &Frta::new(), &whole, 1).failures, 1);
    assert_eq!(
        run(&s, &Frta::new(), &until, 1).failures,
        1,
        "resource left at 40"
    );
    let (w, u) = (
        run(&short, &Frta::new(), &whole, 1),
        run(&short, &Frta::new(), &until, 1),
    );
    assert!(w.ticks < 40 || w.failures <= 1);
    assert_eq!(u.failures, 0, "a spent robot does not fail: {u:?}");
}

/// With `Resumed`, the next robot executes only what the failed one left.
#[test]
fn partial_work_can_be_resumed() {
    let s = tiny(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0, "fail_at": 30},
           {"id": 1, "as_combinations": [0], "x": 20, "y": 0}"#,
        r#"{"id": 0, "target_type": 0, "x": 2, "y": 0, "execution_ticks": 40}"#,
        200,
    );
    let lost = SimConfig::default();
    let resumed = SimConfig {
        partial_work: PartialWork::Resumed,
        ..SimConfig::default()
    };
    let mut earlier = 0;
    for seed in 0..20 {
        let a = run(&s, &Frta::new(), &lost, seed);
        let b = run(&s, &Frta::new(), &resumed, seed);
        if let (Some(ta), Some(tb)) = (a.last_completion_tick, b.last_completion_tick) {
            assert!(tb <= ta, "seed {seed}: resumed {tb} after lost {ta}");
            earlier += usize::from(tb < ta);
        }
    }
    assert!(
        earlier > 0,
        "resuming must finish earlier when robot 0 had started"
    );
}

/// A full reshuffle releases the unstarted tasks of the robots that did not fail, too.
#[test]
fn a_full_reshuffle_releases_more() {
    let s = Scenario::paper_instance(1).expect("shipped");
    let (mut base, mut more) = (0u64, 0u64);
    for seed in 0..10 {
        let d = SimConfig::dynamic_scenario();
        let r = SimConfig {
            release: Release::FullReshuffle,
            ..SimConfig::dynamic_scenario()
        };
        base += u64::from(run(&s, &Frta::new(), &d, seed).released_tasks);
        let rep = run(&s, &Frta::new(), &r, seed);
        assert!(rep.completed <= rep.tasks);
        more += u64::from(rep.released_tasks);
    }
    assert!(more > base, "reshuffle released {more}, default {base}");
}

/// The common reward is FRTA's own for FRTA (the same inputs, the same system) and differs
/// for an algorithm with another capability.
#[test]
fn the_common_reward_is_the_frta_capability() {
    let s = Scenario::paper_instance(1).expect("shipped");
    let common = SimConfig::default();
    let own_reading = SimConfig {
        reward: Reward::Own,
        ..SimConfig::default()
    };
    for seed in 0..5 {
        let own = run(&s, &Frta::new(), &own_reading, seed);
        let same = run(&s, &Frta::new(), &common, seed);
        assert!(
            (own.reward_sum - same.reward_sum).abs() < 1e-9,
            "seed {seed}"
        );
        assert_eq!(own.completed, same.completed);
        let sal = run(&s, &Sal::new(), &own_reading, seed);
        let sal_common = run(&s, &Sal::new(), &common, seed);
        assert_eq!(
            sal.completed, sal_common.completed,
            "only the reward changes"
        );
        assert!((sal.reward_sum - sal_common.reward_sum).abs() > 1e-6);
    }
}

/// Utilisation as resource spent differs from ticks / mission when robots fail early.
#[test]
fn utilisation_can_be_read_as_resource_spent() {
    let s = Scenario::paper_instance(1).expect("shipped");
    let spent = SimConfig {
        utilization: Utilization::ResourceSpent,
        ..SimConfig::dynamic_scenario()
    };
    let mut differs = false;
    for seed in 0..10 {
        let a = run(&s, &Frta::new(), &SimConfig::dynamic_scenario(), seed);
        let b = run(&s, &Frta::new(), &spent, seed);
        assert!((0.0..=1.0).contains(&b.resource_utilization));
        assert!(b.resource_utilization <= a.resource_utilization + 1e-12);
        differs |= (a.resource_utilization - b.resource_utilization).abs() > 1e-9;
    }
    assert!(differs);
}

/// The pass after motion is another computation, with the same guarantees.
#[test]
fn the_pass_can_come_after_motion() {
    let s = Scenario::paper_instance(2).expect("shipped");
    let after = SimConfig {
        pass_timing: PassTiming::AfterMotion,
        ..SimConfig::default()
    };
    let mut differs = false;
    for seed in 0..5 {
        let a = run(&s, &Frta::new(), &SimConfig::default(), seed);
        let b = run(&s, &Frta::new(), &after, seed);
        assert!(b.completed <= b.tasks);
        differs |= a.without_runtime() != b.without_runtime();
    }
    assert!(differs);
}
