//! The scale-out mode (one token per region): over random scenarios with failures, holders of
//! several regions' tokens failing at once, the tokens still partition the mission, no task is
//! lost, claimed twice or completed twice, a failed robot's tasks go back to its own region's
//! token; results do not depend on the thread count; one region is the paper's run.

use std::collections::BTreeSet;

use frta_alloc::paper_algorithms;
use frta_sim::{
    FailureModel, NoObserver, Observer, Partition, PassEvent, Regions, Scenario, SimConfig,
    TaskStatus, Tokens, simulate,
};
use frta_token::{RobotId, TaskId};
use proptest::prelude::*;

mod common;

fn scenario() -> impl Strategy<Value = Scenario> {
    (4usize..24, 0usize..48, 40u32..200, 60.0f64..240.0).prop_flat_map(|(p, m, mission, w)| {
        (
            proptest::collection::vec(
                (
                    proptest::collection::vec(0usize..4, 1..3),
                    0.0..=1.0f64,
                    0.0..=1.0f64,
                    proptest::option::of(1u32..80),
                ),
                p,
            ),
            proptest::collection::vec((0usize..4, 0.0..=1.0f64, 0.0..=1.0f64, 0u32..12), m),
            Just(mission),
            Just(w),
        )
            .prop_map(|(robots, tasks, mission, w)| {
                let tasks = tasks
                    .into_iter()
                    .enumerate()
                    .map(|(k, (ty, x, y, e))| common::task(k, ty, x, y, e, w))
                    .collect();
                common::scenario(common::robots(robots, w, 0, 5), tasks, mission, w)
            })
    })
}

/// Follows claims and releases across every region: a task is claimed again only after a
/// failure released it, and a release gives back only what the failed robot held.
#[derive(Default)]
struct Claims {
    held: BTreeSet<TaskId>,
    holder_of: std::collections::BTreeMap<TaskId, RobotId>,
    error: Option<String>,
}

impl Observer for Claims {
    fn on_pass(&mut self, tick: u32, pass: &PassEvent<'_>) {
        for t in pass.selection.tasks() {
            if !self.held.insert(t) {
                self.error
                    .get_or_insert(format!("tick {tick}: {t} claimed twice"));
            }
            self.holder_of.insert(t, pass.holder);
        }
    }

    fn on_failure(&mut self, tick: u32, robot: RobotId, released: &[TaskId], _: Option<RobotId>) {
        for t in released {
            if self.holder_of.get(t) != Some(&robot) || !self.held.remove(t) {
                self.error
                    .get_or_insert(format!("tick {tick}: {robot} released {t}, not its own"));
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn holders_fail_in_several_regions_and_nothing_is_lost(
        s in scenario(),
        tokens in 2u32..7,
        fail_holders_at in proptest::collection::btree_set(1u32..60, 1..4),
        seed in any::<u64>(),
    ) {
        let part = Partition::new(&s, Tokens::Count(tokens)).expect("valid");
        let cfg = SimConfig {
            tokens: Tokens::Count(tokens),
            failures: FailureModel::PerRobot { h: 4_000.0 },
            measure_runtime: false,
            ..SimConfig::default()
        };
        for a in paper_algorithms() {
            let mut run = Regions::new(&s, &part, a.as_ref(), &cfg, seed, 0).expect("valid");
            let mut claims = Claims::default();
            while !run.is_done() {
                if fail_holders_at.contains(&(run.tick() + 1)) {
                    // Every region's holder fails at the start of the next tick.
                    for w in run.worlds_mut() {
                        if let Some(h) = w.token().holder() {
                            w.fail_next_tick(h).expect("known robot");
                        }
                    }
                }
                run.step_observed(&mut claims).expect("steps");
                run.token_set().expect("disjoint").check_invariants()
                    .map_err(|e| TestCaseError::fail(format!("{}: {e}", a.name())))?;
                prop_assert!(claims.error.is_none(), "{}: {:?}", a.name(), claims.error);
            }
            for (k, w) in run.worlds().iter().enumerate() {
                let region = &part.regions()[k];
                for (j, st) in w.task_status().iter().enumerate() {
                    let id = TaskId(region.scenario.tasks[j].id);
                    match st {
                        TaskStatus::Completed { .. } => prop_assert!(w.token().is_completed(id).expect("known")),
                        TaskStatus::Claimed { robot, .. } => {
                            prop_assert!(w.robots()[*robot].alive, "{}: {} claimed by a failed robot", a.name(), id);
                            prop_assert_eq!(w.token().claimant(id).expect("known"), Some(w.robots()[*robot].id));
                        }
                        TaskStatus::Open => prop_assert!(w.token().unallocated().any(|t| t == id), "{}: {} lost", a.name(), id),
                        other => prop_assert!(false, "{}: {} ended {:?}", a.name(), id, other),
                    }
                }
            }
            let report = run.report();
            let by_status: u32 = run.worlds().iter().map(|w| w.report().completed).sum();
            prop_assert_eq!(report.completed, by_status);
            prop_assert_eq!(report.tasks as usize, s.tasks.len());
        }
    }

    #[test]
    fn results_do_not_depend_on_the_thread_count(s in scenario(), tokens in 2u32..7, seed in any::<u64>()) {
        let cfg = SimConfig {
            tokens: Tokens::Count(tokens),
            failures: FailureModel::PerRobot { h: 4_000.0 },
            measure_runtime: false,
            ..SimConfig::default()
        };
        for a in paper_algorithms() {
            let on = |threads: usize| {
                rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool")
                    .install(|| simulate(&s, a.as_ref(), &cfg, seed, 0, &mut NoObserver))
                    .expect("runs")
            };
            let one = on(1);
            prop_assert_eq!(&one, &on(2));
            // Observed (regions one after the other) equals silent (regions in parallel).
            let observed = simulate(&s, a.as_ref(), &cfg, seed, 0, &mut Claims::default()).expect("runs");
            prop_assert_eq!(&one, &observed);
        }
    }
}

/// Holders of several regions fail at the same tick on instance 4: each region re-issues its
/// own token and the mission goes on.
#[test]
fn holders_of_several_regions_fail_at_once_on_instance_4() {
    let s = Scenario::paper_instance(4).expect("shipped");
    let part = Partition::new(&s, Tokens::Count(4)).expect("valid");
    assert!(part.len() >= 3, "{} regions", part.len());
    let cfg = SimConfig {
        tokens: Tokens::Count(4),
        ..SimConfig::dynamic_scenario()
    };
    let frta = frta_alloc::Frta::new();
    let mut run = Regions::new(&s, &part, &frta, &cfg, 3, 0).expect("valid");
    for _ in 0..5 {
        run.step().expect("steps");
    }
    let mut failed = Vec::new();
    for (k, w) in run.worlds_mut().iter_mut().enumerate() {
        let h = w.token().holder().expect("every region's token is out");
        w.fail_next_tick(h).expect("known");
        failed.push((k, h));
    }
    run.step().expect("steps");
    for &(k, h) in &failed {
        let w = &run.worlds()[k];
        assert!(!w.robots().iter().find(|r| r.id == h).expect("robot").alive);
        let now = w.token().holder().expect("re-issued in its region");
        assert_ne!(now, h);
        assert!(w.robots().iter().any(|r| r.id == now && r.alive));
    }
    run.token_set()
        .expect("disjoint")
        .check_invariants()
        .expect("holds");
    run.run().expect("runs");
    let report = run.report();
    assert!(report.failures as usize >= failed.len());
    assert!(report.completed_pct > 50.0, "{}", report.completed_pct);
}

/// One region is the paper's run, bit for bit; the default is one token.
#[test]
fn one_region_is_the_paper_run() {
    let s = Scenario::paper_instance(2).expect("shipped");
    assert_eq!(SimConfig::default().tokens, Tokens::One);
    for a in paper_algorithms() {
        let paper = simulate(
            &s,
            a.as_ref(),
            &SimConfig::dynamic_scenario(),
            9,
            0,
            &mut NoObserver,
        )
        .expect("runs");
        let one = SimConfig {
            tokens: Tokens::Count(1),
            ..SimConfig::dynamic_scenario()
        };
        let r = simulate(&s, a.as_ref(), &one, 9, 0, &mut NoObserver).expect("runs");
        assert_eq!(paper.without_runtime(), r.without_runtime(), "{}", a.name());
    }
}

/// The partition covers every robot and task once; bad counts are refused naming the field.
#[test]
fn partitions_cover_the_mission_and_bad_counts_are_refused() {
    let s = Scenario::paper_instance(4).expect("shipped");
    for tokens in [
        Tokens::Count(2),
        Tokens::Count(9),
        Tokens::Count(500),
        Tokens::Auto,
    ] {
        let part = Partition::new(&s, tokens).expect("valid");
        let mut robots: Vec<usize> = part
            .regions()
            .iter()
            .flat_map(|r| r.robots.clone())
            .collect();
        let mut tasks: Vec<usize> = part
            .regions()
            .iter()
            .flat_map(|r| r.tasks.clone())
            .collect();
        robots.sort_unstable();
        tasks.sort_unstable();
        assert_eq!(robots, (0..s.robots.len()).collect::<Vec<_>>());
        assert_eq!(tasks, (0..s.tasks.len()).collect::<Vec<_>>());
        assert!(part.regions().iter().all(|r| !r.robots.is_empty()));
    }
    for bad in ["0", "-3", "many", "70000"] {
        let e = bad.parse::<Tokens>().expect_err(bad).to_string();
        assert!(e.contains("tokens"), "{e}");
    }
    let mut json = serde_json::to_value(SimConfig::default()).expect("json");
    json["tokens"] = serde_json::json!({ "count": 0 });
    let cfg: SimConfig = serde_json::from_value(json).expect("reads");
    let e = cfg.validate().expect_err("count 0").to_string();
    assert!(e.contains("tokens"), "{e}");
    let e = simulate(&s, &frta_alloc::Frta::new(), &cfg, 1, 0, &mut NoObserver)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("tokens"), "{e}");
    let auto: SimConfig = serde_json::from_str(
        &serde_json::to_string(&SimConfig {
            tokens: Tokens::Auto,
            ..SimConfig::default()
        })
        .expect("json"),
    )
    .expect("round trip");
    assert_eq!(auto.tokens, Tokens::Auto);
}
