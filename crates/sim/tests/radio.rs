//! Over random scenarios, radios (loss, range, latency, hops per tick), arrivals and
//! deadlines: the token's invariants hold at every tick, no task is lost, claimed twice or
//! completed twice, every task ends completed, claimed by a live robot, unallocated, missed or
//! never arrived; and results are the same whatever the thread count.

use std::sync::Arc;

use frta_alloc::paper_algorithms;
use frta_sim::{
    Arrivals, Cell, Comm, Experiment, FailureModel, Scenario, SimConfig, TaskStatus, World,
};
use frta_token::TaskId;
use proptest::prelude::*;

mod common;

fn scenario() -> impl Strategy<Value = Scenario> {
    common::with_arrivals(7, 16, 150.0)
}

fn comm() -> impl Strategy<Value = Comm> {
    (
        prop_oneof![Just(0.0), Just(0.2), Just(0.5)],
        proptest::option::of(10.0f64..120.0),
        proptest::option::of(10.0f64..120.0),
        0u32..4,
        1u32..4,
        1u32..4,
        1u32..4,
    )
        .prop_map(
            |(loss, range, base_range, latency, hops, ack, attempts)| Comm {
                range,
                base_range,
                loss,
                ack_timeout: ack,
                max_attempts: attempts,
                latency,
                hops_per_tick: hops,
                relay_hops: 0,
            },
        )
}

fn config(comm: Comm, poisson: Option<f64>, dynamic: bool) -> SimConfig {
    SimConfig {
        comm,
        arrivals: poisson.map_or(Arrivals::Scenario, |rate| Arrivals::Poisson { rate }),
        failures: if dynamic {
            FailureModel::PerRobot { h: 3_000.0 }
        } else {
            FailureModel::None
        },
        measure_runtime: false,
        ..SimConfig::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn nothing_is_lost_or_duplicated(s in scenario(), c in comm(), poisson in proptest::option::of(0.05f64..2.0), dynamic in any::<bool>(), seed in any::<u64>()) {
        let cfg = config(c, poisson, dynamic);
        for a in paper_algorithms() {
            let mut w = World::new(&s, a.as_ref(), &cfg, seed, 0).expect("valid");
            let mut completed_at = vec![None; s.tasks.len()];
            while !w.is_done() {
                w.step().expect("steps");
                w.token().check_invariants().map_err(|e| TestCaseError::fail(format!("{}: {e}", a.name())))?;
                for (k, st) in w.task_status().iter().enumerate() {
                    if let TaskStatus::Completed { tick, .. } = st {
                        let first = *completed_at[k].get_or_insert(*tick);
                        prop_assert_eq!(first, *tick, "{}: task {} completed twice", a.name(), k);
                    }
                }
            }
            for (k, st) in w.task_status().iter().enumerate() {
                let id = TaskId(s.tasks[k].id);
                match st {
                    TaskStatus::Completed { .. } => prop_assert!(w.token().is_completed(id).expect("known")),
                    TaskStatus::Claimed { robot, .. } => {
                        prop_assert!(w.robots()[*robot].alive, "{}: task {} claimed by a failed robot", a.name(), k);
                        prop_assert_eq!(w.token().claimant(id).expect("known"), Some(w.robots()[*robot].id));
                    }
                    TaskStatus::Open => prop_assert!(w.token().unallocated().any(|t| t == id), "{}: task {} lost", a.name(), k),
                    // Expired in the token, or never in it (due before it arrived).
                    TaskStatus::Missed { .. } => prop_assert!(w.token().is_expired(id).unwrap_or(true)),
                    TaskStatus::Pending => prop_assert!(w.token().unallocated().all(|t| t != id)),
                }
            }
            let r = w.into_report();
            prop_assert!(r.messages >= r.retransmissions);
            prop_assert!(r.completed + r.tasks_missed <= r.tasks);
        }
    }

    #[test]
    fn results_do_not_depend_on_the_thread_count(s in scenario(), c in comm(), poisson in proptest::option::of(0.05f64..2.0), seed in any::<u64>()) {
        let s = Arc::new(s);
        let cfg = config(c, poisson, true);
        let cells: Vec<Cell> = paper_algorithms()
            .into_iter()
            .map(|a| Cell { scenario: s.clone(), condition: "radio".into(), config: cfg.clone(), algorithm: a.into() })
            .collect();
        let run = |threads| Experiment { cells: cells.clone(), runs: 3, seed, threads: Some(threads) }
            .run(&|_, _| {})
            .expect("runs")
            .to_json();
        prop_assert_eq!(run(1), run(2));
    }
}

/// A lossy radio costs messages and completion on instance 4.
#[test]
fn loss_costs_messages_and_completion_on_instance_4() {
    let s = Scenario::paper_instance(4).expect("shipped");
    let lossy = SimConfig {
        comm: Comm {
            loss: 0.2,
            ..Comm::default()
        },
        ..SimConfig::default()
    };
    let (mut c0, mut c1, mut m0, mut m1) = (0u32, 0u32, 0u64, 0u64);
    for seed in 0..4 {
        let a = frta_sim::simulate(
            &s,
            &frta_alloc::Frta::new(),
            &SimConfig::default(),
            seed,
            0,
            &mut frta_sim::NoObserver,
        )
        .expect("runs");
        let b = frta_sim::simulate(
            &s,
            &frta_alloc::Frta::new(),
            &lossy,
            seed,
            0,
            &mut frta_sim::NoObserver,
        )
        .expect("runs");
        c0 += a.completed;
        c1 += b.completed;
        m0 += a.messages;
        m1 += b.messages;
        assert_eq!(a.retransmissions, 0);
        assert!(b.retransmissions > 0);
    }
    assert!(c1 < c0, "completion with loss {c1} vs {c0}");
    assert!(m1 > m0, "messages with loss {m1} vs {m0}");
}

/// The radio's bad settings are refused naming the field, from code and from JSON.
#[test]
fn bad_radio_and_arrival_settings_are_refused() {
    let s = Scenario::paper_instance(1).expect("shipped");
    let frta = frta_alloc::Frta::new();
    for (cfg, field) in [
        (
            SimConfig {
                comm: Comm {
                    loss: 1.0,
                    ..Comm::default()
                },
                ..SimConfig::default()
            },
            "comm.loss",
        ),
        (
            SimConfig {
                comm: Comm {
                    range: Some(f64::NAN),
                    ..Comm::default()
                },
                ..SimConfig::default()
            },
            "comm.range",
        ),
        (
            SimConfig {
                comm: Comm {
                    hops_per_tick: 0,
                    ..Comm::default()
                },
                ..SimConfig::default()
            },
            "comm.hops_per_tick",
        ),
        (
            SimConfig {
                comm: Comm {
                    loss: 0.1,
                    ack_timeout: 0,
                    ..Comm::default()
                },
                ..SimConfig::default()
            },
            "comm.ack_timeout",
        ),
        (
            SimConfig {
                arrivals: Arrivals::Poisson { rate: -1.0 },
                ..SimConfig::default()
            },
            "arrivals.rate",
        ),
    ] {
        let e = World::new(&s, &frta, &cfg, 1, 0)
            .expect_err("refused")
            .to_string();
        assert!(e.contains(field), "{e}");
    }
    let json = |task: &str| {
        format!(
            r#"{{"world": {{"width": 10, "height": 10}}, "mission_ticks": 20, "affinity_table": {{"values": [[1.0]]}},
            "robots": [{{"id": 0, "as_combinations": [0], "x": 0, "y": 0}}], "tasks": [{task}]}}"#
        )
    };
    let late = Scenario::from_json(
        &json(
            r#"{"id": 0, "target_type": 0, "x": 1, "y": 1, "execution_ticks": 1, "arrival_tick": 21}"#,
        ),
        "t",
    );
    assert!(
        late.expect_err("after the mission")
            .to_string()
            .contains("arrival_tick")
    );
    let early = Scenario::from_json(
        &json(
            r#"{"id": 0, "target_type": 0, "x": 1, "y": 1, "execution_ticks": 1, "arrival_tick": 9, "deadline_tick": 5}"#,
        ),
        "t",
    );
    assert!(
        early
            .expect_err("before arrival")
            .to_string()
            .contains("deadline_tick")
    );
    let cfg: Result<SimConfig, _> = serde_json::from_str(
        r#"{"failures": {"model": "none"}, "arrival": "land", "cost": {"turn_ticks": 1, "busy_ticks": 1}, "measure_runtime": true, "comm": {"los": 0.1}}"#,
    );
    assert!(cfg.expect_err("unknown field").to_string().contains("los"));
}
