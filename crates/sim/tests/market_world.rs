//! The market protocols in the world: no task held by two robots under the base station's
//! protocols (CBBA's robots, each on its own table, may both go for one: the world counts the
//! clash), no robot committed beyond its resource, a failed robot's tasks back on offer, the
//! same results on any thread count, and every message counted.

use std::sync::Arc;

use frta_sim::{Cell, Comm, Coordination, Experiment, Scenario, SimConfig, TaskStatus, World};

fn protocols() -> [Coordination; 3] {
    [
        Coordination::auction(),
        Coordination::cbba(),
        Coordination::Assignment,
    ]
}

fn radios() -> [Comm; 3] {
    [
        Comm::default(),
        Comm {
            loss: 0.2,
            ..Comm::default()
        },
        Comm {
            range: Some(50.0),
            ..Comm::default()
        },
    ]
}

/// The robot holding each task now (its current task or its schedule), checked one at most
/// unless `shared` (the last holder then).
fn holders(w: &World<'_>, shared: bool) -> Vec<Option<usize>> {
    let mut held = vec![None; w.tasks().len()];
    for (i, r) in w.robots().iter().enumerate() {
        let jobs = r.current.iter().map(|(j, _)| j).chain(r.schedule.iter());
        for j in jobs {
            assert!(
                shared || held[j.task].is_none(),
                "task {} held by robots {:?} and {i} at tick {}",
                j.task,
                held[j.task],
                w.tick()
            );
            held[j.task] = Some(i);
        }
    }
    held
}

#[test]
fn the_invariants_hold_at_every_tick() {
    let scenario = Scenario::paper_instance(2).expect("shipped");
    let frta = frta_alloc::Frta::new();
    for coordination in protocols() {
        for comm in radios() {
            for seed in [1, 2] {
                let config = SimConfig {
                    coordination,
                    comm,
                    count_bytes: true,
                    ..SimConfig::dynamic_scenario()
                };
                let mut w = World::new(&scenario, &frta, &config, seed, 0).expect("valid");
                let shared = coordination.name() == "cbba";
                let mut before = holders(&w, shared);
                while !w.is_done() {
                    w.step().expect("steps");
                    let now = holders(&w, shared);
                    for (i, r) in w.robots().iter().enumerate() {
                        assert!(
                            r.committed <= r.resource,
                            "{coordination:?}: robot {i} committed {} of {}",
                            r.committed,
                            r.resource
                        );
                        if r.alive || shared {
                            continue;
                        }
                        // A failed robot holds nothing; what it held and had not done is on
                        // offer again (or already taken by a robot alive).
                        for (k, h) in before.iter().enumerate() {
                            if *h == Some(i) {
                                let status = w.task_status()[k];
                                let back = match status {
                                    TaskStatus::Open | TaskStatus::Completed { .. } => true,
                                    TaskStatus::Claimed { robot, .. } => w.robots()[robot].alive,
                                    _ => false,
                                };
                                assert!(
                                    back,
                                    "{coordination:?}: task {k} of failed robot {i}: {status:?}"
                                );
                            }
                        }
                    }
                    before = now;
                }
                let r = w.report();
                assert!(
                    r.completed > 0,
                    "{coordination:?} {comm:?} completes something"
                );
                assert!(
                    r.messages > 0 && r.bytes > 0,
                    "{coordination:?}: messages counted"
                );
                assert_eq!(r.protocol, coordination.name());
            }
        }
    }
}

#[test]
fn the_same_results_on_any_thread_count() {
    let scenario = Arc::new(Scenario::paper_instance(1).expect("shipped"));
    let cells: Vec<Cell> = protocols()
        .into_iter()
        .map(|coordination| Cell {
            scenario: scenario.clone(),
            condition: "dynamic".into(),
            config: SimConfig {
                coordination,
                comm: Comm {
                    loss: 0.2,
                    ..Comm::default()
                },
                measure_runtime: false,
                ..SimConfig::dynamic_scenario()
            },
            algorithm: Arc::new(frta_alloc::Frta::new()),
        })
        .collect();
    let run = |threads| {
        Experiment {
            cells: cells.clone(),
            runs: 4,
            seed: 9,
            threads: Some(threads),
        }
        .run(&|_, _| {})
        .expect("runs")
        .to_json()
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn the_token_counts_its_bytes_too_and_the_default_counts_none() {
    let scenario = Scenario::paper_instance(1).expect("shipped");
    let frta = frta_alloc::Frta::new();
    let counted = SimConfig {
        count_bytes: true,
        ..SimConfig::default()
    };
    let a = frta_sim::simulate(
        &scenario,
        &frta,
        &SimConfig::default(),
        3,
        0,
        &mut frta_sim::NoObserver,
    )
    .expect("runs");
    let b = frta_sim::simulate(&scenario, &frta, &counted, 3, 0, &mut frta_sim::NoObserver)
        .expect("runs");
    assert_eq!(a.bytes, 0);
    assert!(
        b.bytes > b.messages * 64,
        "a token frame is larger than 64 bytes"
    );
    // Counting changes nothing else.
    assert_eq!(
        frta_sim::RunReport {
            bytes: 0,
            ..b.without_runtime()
        },
        a.without_runtime()
    );
}

#[test]
fn a_market_protocol_refuses_more_than_one_token() {
    let config = SimConfig {
        coordination: Coordination::cbba(),
        tokens: frta_sim::Tokens::Auto,
        ..SimConfig::default()
    };
    let e = config.validate().expect_err("refused");
    assert!(e.to_string().contains("tokens"), "{e}");
    let bad = SimConfig {
        coordination: Coordination::Cbba {
            rounds_per_tick: 0,
            bundle: 2,
            agree_rounds: 3,
            stale_after: 10,
        },
        ..SimConfig::default()
    };
    assert!(bad.validate().is_err());
}

/// The base station is a radio node like the robots: under a short radio (its reach too),
/// a robot out of its reach neither bids nor hears awards, and the planner hears no report
/// from it, so the auction's and the planner's runs change; CBBA's robots hear fewer peers.
#[test]
fn a_short_radio_reaches_the_base_station_too() {
    let scenario = Scenario::paper_instance(2).expect("shipped");
    let frta = frta_alloc::Frta::new();
    let short = Comm {
        range: Some(50.0),
        base_range: Some(50.0),
        ..Comm::default()
    };
    for coordination in protocols() {
        let run = |comm: Comm| {
            let config = SimConfig {
                coordination,
                comm,
                claims_per_tick: Some(2),
                measure_runtime: false,
                ..SimConfig::static_scenario()
            };
            frta_sim::simulate(&scenario, &frta, &config, 5, 0, &mut frta_sim::NoObserver)
                .expect("runs")
        };
        let (perfect, near) = (run(Comm::default()), run(short));
        assert_ne!(
            (perfect.completed, perfect.messages),
            (near.completed, near.messages),
            "{coordination:?}: the short radio changed nothing"
        );
    }
}

/// The base station stands where the scenario puts it: at the world's centre it is the
/// default, run for run; in a corner, under a short radio, the auction's robots far from it
/// hear no call, so the run changes. A place outside the world, or a misspelt field in it, is
/// refused by name.
#[test]
fn the_base_station_stands_where_the_scenario_says() {
    let scenario = Scenario::paper_instance(2).expect("shipped");
    let frta = frta_alloc::Frta::new();
    let config = SimConfig {
        coordination: Coordination::auction(),
        comm: Comm {
            range: Some(50.0),
            base_range: Some(50.0),
            ..Comm::default()
        },
        claims_per_tick: Some(2),
        measure_runtime: false,
        ..SimConfig::static_scenario()
    };
    let run = |base: Option<(f64, f64)>| {
        let mut s = scenario.clone();
        s.base_station = base.map(|(x, y)| frta_sim::BaseStation { x, y });
        frta_sim::simulate(&s, &frta, &config, 5, 0, &mut frta_sim::NoObserver).expect("runs")
    };
    let w = scenario.world;
    let (default, centre) = (run(None), run(Some((w.width / 2.0, w.height / 2.0))));
    assert_eq!(
        (default.completed, default.messages, default.reward_sum),
        (centre.completed, centre.messages, centre.reward_sum)
    );
    let corner = run(Some((0.0, 0.0)));
    assert_ne!(
        (default.completed, default.messages),
        (corner.completed, corner.messages),
        "the base station's place changed nothing"
    );

    let mut json: serde_json::Value = serde_json::from_str(&scenario.to_json()).expect("json");
    json["base_station"] = serde_json::json!({ "x": 10.0, "y": 20.0 });
    let back = Scenario::from_json(&json.to_string(), "t").expect("reads");
    assert_eq!(
        back.base_station,
        Some(frta_sim::BaseStation { x: 10.0, y: 20.0 })
    );
    assert_eq!(
        Scenario::from_json(&back.to_json(), "t").expect("round trip"),
        back
    );
    json["base_station"] = serde_json::json!({ "x": -1.0, "y": 20.0 });
    let err = Scenario::from_json(&json.to_string(), "t").expect_err("outside");
    assert!(err.to_string().contains("base_station"), "{err}");
    json["base_station"] = serde_json::json!({ "x": 1.0, "why": 20.0 });
    let err = Scenario::from_json(&json.to_string(), "t").expect_err("misspelt");
    assert!(err.to_string().contains("why"), "{err}");
}

/// CBBA's robots, each on its own table, may both go for a task out of each other's
/// hearing: the clash is counted, with the travel it wasted, and a task is still completed
/// once at most.
#[test]
fn cbba_out_of_hearing_clashes_and_counts_them() {
    let scenario = Scenario::paper_instance(4).expect("shipped");
    let frta = frta_alloc::Frta::new();
    let config = SimConfig {
        coordination: Coordination::cbba(),
        comm: Comm {
            range: Some(50.0),
            base_range: Some(50.0),
            ..Comm::default()
        },
        claims_per_tick: Some(2),
        measure_runtime: false,
        ..SimConfig::static_scenario()
    };
    let mut w = World::new(&scenario, &frta, &config, 3, 0).expect("valid");
    while !w.is_done() {
        w.step().expect("steps");
    }
    let r = w.report();
    assert!(
        r.conflicts > 0 && r.wasted_travel > 0.0,
        "{} clashes",
        r.conflicts
    );
    let done = w
        .task_status()
        .iter()
        .filter(|s| matches!(s, TaskStatus::Completed { .. }))
        .count();
    assert_eq!(done as u32, r.completed);
}

/// A budget bounds every protocol's claims in a tick.
#[test]
fn the_claims_budget_holds_for_every_protocol() {
    let scenario = Scenario::paper_instance(1).expect("shipped");
    let frta = frta_alloc::Frta::new();
    for coordination in [
        Coordination::Token,
        Coordination::Auction {
            rounds_per_tick: 1_000,
        },
        Coordination::cbba(),
        Coordination::Assignment,
    ] {
        for budget in [1, 2] {
            let config = SimConfig {
                coordination,
                claims_per_tick: Some(budget),
                measure_runtime: false,
                ..SimConfig::static_scenario()
            };
            let mut w = World::new(&scenario, &frta, &config, 4, 0).expect("valid");
            while !w.is_done() {
                let step = w.step().expect("steps");
                assert!(
                    step.claimed <= budget as usize,
                    "{coordination:?}: {} claims at tick {} with a budget of {budget}",
                    step.claimed,
                    step.tick
                );
            }
            // A budget smaller than a bundle or a visit's picks takes their head, so every
            // protocol still works under it (CBBA's bundles of two once never committed).
            let done = w.report().completed;
            assert!(
                done >= 20,
                "{coordination:?}: {done} of 64 tasks with a budget of {budget}"
            );
        }
    }
}
