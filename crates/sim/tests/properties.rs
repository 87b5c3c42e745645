//! Properties over random scenarios and seeds, checked at every tick by an observer.

use std::collections::BTreeMap;

use frta_alloc::paper_algorithms;
use frta_sim::{FailureModel, Observer, PassEvent, Scenario, SimConfig, WorldView, simulate};
use frta_token::{RobotId, RobotStatus, TaskId};
use proptest::prelude::*;

mod common;

fn scenario() -> impl Strategy<Value = Scenario> {
    (1usize..6, 0usize..16, 30u32..200, 20.0f64..120.0).prop_flat_map(|(p, m, mission, w)| {
        (
            proptest::collection::vec(
                (
                    proptest::collection::vec(0usize..4, 1..3),
                    0.0..=1.0f64,
                    0.0..=1.0f64,
                    proptest::option::of(1u32..60),
                ),
                p,
            ),
            proptest::collection::vec((0usize..4, 0.0..=1.0f64, 0.0..=1.0f64, 0u32..15), m),
            Just(mission),
            Just(w),
        )
            .prop_map(|(robots, tasks, mission, w)| {
                let tasks = tasks.into_iter().enumerate();
                common::scenario(
                    common::robots(robots, w, 10, 3),
                    tasks
                        .map(|(k, (ty, x, y, e))| common::task(k, ty, x, y, e, w))
                        .collect(),
                    mission,
                    w,
                )
            })
    })
}

/// Checks the invariants after every tick and counts what it sees.
#[derive(Default)]
struct Checker {
    mission: u32,
    completions: BTreeMap<u32, RobotId>,
    failed_at: BTreeMap<RobotId, (f64, f64)>,
    passes: u64,
    problems: Vec<String>,
}

impl Observer for Checker {
    fn on_pass(&mut self, _t: u32, pass: &PassEvent<'_>) {
        if pass.received {
            self.passes += 1;
        }
        if self.failed_at.contains_key(&pass.holder) {
            self.problems
                .push(format!("failed {} received the token", pass.holder));
        }
    }

    fn on_failure(
        &mut self,
        _t: u32,
        _r: RobotId,
        _released: &[TaskId],
        reissued: Option<RobotId>,
    ) {
        self.passes += u64::from(reissued.is_some());
    }

    fn on_tick(&mut self, t: u32, w: &WorldView<'_>) {
        let k = w.token;
        if let Err(e) = k.check_invariants() {
            self.problems.push(format!("tick {t}: {e}"));
        }
        let (mut done, mut claimed, mut free) = (0, 0, 0);
        for task in w.tasks {
            let id = TaskId(task.id);
            let c = k.claimant(id).expect("known");
            let completed = k.is_completed(id).expect("known");
            match (c, completed) {
                (Some(r), true) => {
                    done += 1;
                    // Completed at most once, only by its claimant.
                    if let Some(prev) = self.completions.insert(task.id, r)
                        && prev != r
                    {
                        self.problems
                            .push(format!("tick {t}: {id} completed by {prev} then {r}"));
                    }
                }
                (Some(_), false) => claimed += 1,
                (None, false) => free += 1,
                (None, true) => self
                    .problems
                    .push(format!("tick {t}: {id} completed but unclaimed")),
            }
        }
        if done + claimed + free != w.tasks.len() {
            self.problems.push(format!("tick {t}: tasks lost"));
        }
        for r in w.robots {
            if r.resource > self.mission || r.committed > r.resource {
                self.problems.push(format!(
                    "tick {t}: {} resource {} committed {}",
                    r.id, r.resource, r.committed
                ));
            }
            if let Some((job, _)) = r.current
                && k.claimant(TaskId(w.tasks[job.task].id)).expect("known") != Some(r.id)
            {
                self.problems.push(format!(
                    "tick {t}: {} works on a task it did not claim",
                    r.id
                ));
            }
            if r.alive {
                continue;
            }
            let p = (r.position.x, r.position.y);
            match self.failed_at.get(&r.id) {
                Some(q) if *q != p => self
                    .problems
                    .push(format!("tick {t}: failed {} moved", r.id)),
                Some(_) => {}
                None => {
                    self.failed_at.insert(r.id, p);
                }
            }
            if k.status(r.id) != Ok(RobotStatus::Failed) {
                self.problems.push(format!(
                    "tick {t}: dead {} is not failed in the token",
                    r.id
                ));
            }
            if r.busy() {
                self.problems
                    .push(format!("tick {t}: failed {} still has work", r.id));
            }
            for task in k.claims_of(r.id).expect("known") {
                if !k.is_completed(task).expect("known") {
                    self.problems
                        .push(format!("tick {t}: failed {} still claims {task}", r.id));
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn invariants_hold_at_every_tick(s in scenario(), seed in any::<u64>(), dynamic in any::<bool>()) {
        let cfg = SimConfig {
            failures: if dynamic { FailureModel::PerRobot { h: 2_000.0 } } else { FailureModel::None },
            ..SimConfig::default()
        };
        for a in paper_algorithms() {
            let mut c = Checker { mission: s.mission_ticks, ..Checker::default() };
            let r = simulate(&s, a.as_ref(), &cfg, seed, 0, &mut c).expect("runs");
            prop_assert!(c.problems.is_empty(), "{}: {:?}", a.name(), c.problems);
            prop_assert_eq!(r.messages, c.passes, "{}: messages = passes", a.name());
            prop_assert_eq!(r.completed as usize, c.completions.len());
            prop_assert!(r.completed_pct >= 0.0 && r.completed_pct <= 100.0);
            let again = simulate(&s, a.as_ref(), &cfg, seed, 0, &mut frta_sim::NoObserver).expect("runs");
            prop_assert_eq!(again.without_runtime(), r.without_runtime(), "{}: same seed, same report", a.name());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Pruning (skipping tasks a robot cannot afford) never changes a result.
    #[test]
    fn pruned_and_unpruned_runs_are_identical(s in scenario(), seed in any::<u64>(), dynamic in any::<bool>()) {
        use frta_alloc::{Allocator, Fcfs, Fia, Frta, Ifis, Lal, Sal};
        let cfg = SimConfig {
            failures: if dynamic { FailureModel::PerRobot { h: 2_000.0 } } else { FailureModel::None },
            ..SimConfig::default()
        };
        let pairs: Vec<(Box<dyn Allocator>, Box<dyn Allocator>)> = vec![
            (Box::new(Frta::new()), Box::new(Frta::builder().prune(false).build().expect("valid"))),
            (Box::new(Sal::new()), Box::new(Sal::builder().prune(false).build().expect("valid"))),
            (Box::new(Lal::new()), Box::new(Lal::builder().prune(false).build().expect("valid"))),
            (Box::new(Fcfs::new()), Box::new(Fcfs::builder().prune(false).build().expect("valid"))),
            (Box::new(Fia::new()), Box::new(Fia::builder().prune(false).build().expect("valid"))),
            (Box::new(Ifis::new()), Box::new(Ifis::builder().prune(false).build().expect("valid"))),
        ];
        for (pruned, full) in &pairs {
            let a = simulate(&s, pruned.as_ref(), &cfg, seed, 0, &mut frta_sim::NoObserver).expect("runs");
            let b = simulate(&s, full.as_ref(), &cfg, seed, 0, &mut frta_sim::NoObserver).expect("runs");
            prop_assert!(a.evaluations <= b.evaluations);
            let strip = |r: &frta_sim::RunReport| frta_sim::RunReport { evaluations: 0, ..r.without_runtime() };
            prop_assert_eq!(strip(&a), strip(&b), "{}", pruned.name());
        }
    }
}

#[test]
fn pruning_on_a_paper_instance() {
    let s = Scenario::paper_instance(3).expect("shipped");
    let pruned = frta_alloc::Frta::new();
    let full = frta_alloc::Frta::builder()
        .prune(false)
        .build()
        .expect("valid");
    for seed in 0..2 {
        let a = simulate(
            &s,
            &pruned,
            &SimConfig::dynamic_scenario(),
            seed,
            0,
            &mut frta_sim::NoObserver,
        )
        .expect("runs");
        let b = simulate(
            &s,
            &full,
            &SimConfig::dynamic_scenario(),
            seed,
            0,
            &mut frta_sim::NoObserver,
        )
        .expect("runs");
        assert!(
            a.evaluations < b.evaluations,
            "{} vs {}",
            a.evaluations,
            b.evaluations
        );
        assert_eq!(
            frta_sim::RunReport {
                evaluations: 0,
                ..a.without_runtime()
            },
            frta_sim::RunReport {
                evaluations: 0,
                ..b.without_runtime()
            }
        );
    }
}

#[test]
fn different_seeds_are_not_all_identical() {
    let s = Scenario::paper_instance(1).expect("shipped");
    let a = frta_alloc::Frta::new();
    let reports: Vec<_> = (0..5u64)
        .map(|seed| {
            simulate(
                &s,
                &a,
                &SimConfig::default(),
                seed,
                0,
                &mut frta_sim::NoObserver,
            )
            .expect("runs")
            .without_runtime()
        })
        .map(|r| (r.completed, r.messages, r.reward_sum.to_bits()))
        .collect();
    assert!(reports.iter().any(|r| *r != reports[0]), "{reports:?}");
}
