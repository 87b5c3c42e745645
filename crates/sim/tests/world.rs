//! Stepping a run with `World`: the same computation as `simulate`, tick by tick.

use frta_alloc::paper_algorithms;
use frta_sim::{
    NoObserver, Scenario, SimConfig, SimError, TaskStatus, World, rng::run_seed, simulate,
};

#[test]
fn stepping_a_paper_instance_gives_the_report_of_simulate() {
    let scenario = Scenario::paper_instance(2).expect("shipped");
    for config in [SimConfig::static_scenario(), SimConfig::dynamic_scenario()] {
        for a in paper_algorithms() {
            for run in 0..3 {
                let seed = run_seed(20230196, run);
                let mut world =
                    World::new(&scenario, a.as_ref(), &config, seed, run).expect("valid");
                let mut ticks = 0;
                let mut completions = 0;
                while !world.is_done() {
                    let step = world.step().expect("steps");
                    ticks += 1;
                    completions += step.completed;
                    assert_eq!(step.tick, ticks);
                    assert_eq!(step.done, world.is_done());
                    let done = world
                        .task_status()
                        .iter()
                        .filter(|s| matches!(s, TaskStatus::Completed { .. }))
                        .count();
                    assert_eq!(done, completions, "completions counted once each");
                }
                assert!(matches!(world.step(), Err(SimError::Finished { tick }) if tick == ticks));
                let stepped = world.into_report();
                let whole = simulate(&scenario, a.as_ref(), &config, seed, run, &mut NoObserver)
                    .expect("runs");
                assert_eq!(
                    stepped.without_runtime(),
                    whole.without_runtime(),
                    "{}",
                    a.name()
                );
                assert_eq!(stepped.ticks, ticks);
                assert_eq!(stepped.completed as usize, completions);
            }
        }
    }
}

#[test]
fn the_state_is_readable_between_ticks() {
    let scenario = Scenario::paper_instance(1).expect("shipped");
    let frta = frta_alloc::Frta::new();
    let config = SimConfig::static_scenario();
    let mut world = World::new(&scenario, &frta, &config, 5, 0).expect("valid");
    assert_eq!(world.tick(), 0);
    assert_eq!(world.robots().len(), 6);
    assert_eq!(world.tasks().len(), 64);
    assert!(world.token().holder().is_none());
    let first = world.step().expect("steps");
    assert!(first.visit, "the token is issued at the first tick");
    assert!(world.token().holder().is_some());
    let claimed = world
        .task_status()
        .iter()
        .filter(|s| matches!(s, TaskStatus::Claimed { .. }))
        .count();
    assert_eq!(claimed, first.claimed);
    assert_eq!(world.report().messages, 1);
}

/// Regression: a task with `execution_ticks: 0` was counted twice as completed, so a run with
/// such a task ended before the others were done.
#[test]
fn a_zero_time_task_is_counted_once_and_every_task_completes() {
    let json = r#"{"name": "zero", "world": {"width": 100, "height": 100}, "mission_ticks": 200,
        "affinity_table": {"values": [[1.0]]},
        "robots": [{"id": 0, "as_combinations": [0], "x": 0, "y": 0}],
        "tasks": [{"id": 0, "target_type": 0, "x": 3, "y": 0, "execution_ticks": 0},
                  {"id": 1, "target_type": 0, "x": 6, "y": 0, "execution_ticks": 1}]}"#;
    let scenario = Scenario::from_json(json, "zero").expect("valid");
    for a in paper_algorithms() {
        for seed in 0..20 {
            let r = simulate(
                &scenario,
                a.as_ref(),
                &SimConfig::static_scenario(),
                seed,
                0,
                &mut NoObserver,
            )
            .expect("runs");
            assert_eq!(r.completed, 2, "{} seed {seed}: {r:?}", a.name());
            assert_eq!(r.completed_pct, 100.0);
        }
    }
}
