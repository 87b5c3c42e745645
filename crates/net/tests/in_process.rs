//! The lockstep protocol's computation without a network: a base station and one brain per
//! robot passing the token by value compute the simulator's run.

use std::sync::Arc;

use frta_alloc::TaskView;
use frta_net::body::{Body, SimBody};
use frta_net::brain::{Brain, Held};
use frta_sim::station::{Action, Motion, Station};
use frta_sim::{NoObserver, RunReport, Scenario, SimConfig, simulate};

fn lockstep(scenario: &Scenario, alg: &str, config: &SimConfig, seed: u64) -> RunReport {
    let allocator = frta_alloc::by_name(alg).expect("named");
    let mut station = Station::new(scenario, allocator.as_ref(), config, seed, 0).expect("station");
    let tasks: Arc<[TaskView]> = scenario.tasks.iter().map(|t| t.view()).collect();
    let headings = station.initial_headings();
    let mut brains: Vec<Brain<SimBody>> = scenario
        .robots
        .iter()
        .zip(&headings)
        .map(|(spec, &h)| {
            let affinity = scenario
                .affinity
                .robot_affinity(&spec.as_combinations)
                .expect("affinity");
            let state = frta_sim::RobotState::starting(spec, affinity, scenario.mission_ticks, h);
            let body = SimBody::new(state, tasks.clone(), scenario.world, config.arrival);
            Brain::new(
                frta_token::RobotId(spec.id),
                body,
                frta_alloc::by_name(alg).expect("named"),
                config,
                scenario.world,
                tasks.clone(),
                seed,
            )
            .expect("brain")
        })
        .collect();
    let index = |id: frta_token::RobotId| brains_index(scenario, id);
    let mut held: Option<Held> = None;
    let mut completed_before = Vec::new();
    loop {
        let start = station.begin_tick().expect("tick");
        let failed: Vec<_> = start.failures.iter().map(|f| f.robot).collect();
        for f in &failed {
            brains[index(*f)].body().stop();
        }
        let d = station.draws();
        let reissued = start.issued || start.failures.iter().any(|f| f.reissued_to.is_some());
        if reissued
            || held
                .as_ref()
                .is_some_and(|h| failed.contains(&h.token.holder().expect("held")))
        {
            held = None;
        }
        if let Some(h) = held.as_mut() {
            let holder = h.token.holder().expect("held");
            brains[index(holder)]
                .record(h, &completed_before, &failed)
                .expect("record");
        }
        if reissued {
            held = Some(Held {
                token: station.world().token().clone(),
                epoch: 0,
                seq: 0,
                draws: d,
            });
        }
        let visitor = match start.action {
            Action::None => None,
            Action::Visit(r) => Some(r),
            Action::HandOver(from) => {
                let h = held.as_mut().expect("a holder");
                Some(brains[index(from)].hand_over(h).expect("hand over"))
            }
        };
        if let Some(v) = visitor {
            let h = held.as_mut().expect("a holder");
            assert_eq!(h.token.holder(), Some(v));
            let visit = brains[index(v)].visit(h).expect("visit");
            station
                .apply_visit(
                    v,
                    h.token.clone(),
                    h.draws,
                    &visit.claims,
                    visit.evaluations,
                    0,
                )
                .expect("apply visit");
        }
        completed_before.clear();
        let mut wants = Vec::new();
        for b in brains.iter_mut() {
            let step = b.body().step(&mut || None);
            if !step.worked {
                continue;
            }
            let motion = Motion {
                completed: step.completed,
                wants_heading: step.wants_heading,
                ..b.body().motion()
            };
            station.apply_motion(b.id(), &motion).expect("motion");
            completed_before.extend(step.completed);
            if step.wants_heading {
                wants.push(b.id());
            }
        }
        let (done, headings) = station.end_tick(&wants).expect("end");
        for (r, h) in headings {
            brains[index(r)].body().set_heading(h);
        }
        if done {
            break;
        }
    }
    station.report()
}

fn brains_index(s: &Scenario, id: frta_token::RobotId) -> usize {
    s.robots.iter().position(|r| r.id == id.0).expect("a robot")
}

fn same(scenario: &Scenario, config: &SimConfig) {
    for alg in ["FRTA", "SAL", "LAL", "FCFS", "FIA", "IFIS"] {
        for seed in 0..4 {
            let allocator = frta_alloc::by_name(alg).expect("named");
            let sim = simulate(
                scenario,
                allocator.as_ref(),
                config,
                seed,
                0,
                &mut NoObserver,
            )
            .expect("sim");
            let net = lockstep(scenario, alg, config, seed);
            assert_eq!(
                net.without_runtime(),
                sim.without_runtime(),
                "{alg} seed {seed}"
            );
        }
    }
}

#[test]
fn the_split_tick_is_the_simulators_static() {
    same(
        &Scenario::paper_instance(1).expect("instance"),
        &SimConfig::static_scenario(),
    );
}

#[test]
fn the_split_tick_is_the_simulators_dynamic() {
    let config = SimConfig {
        failures: frta_sim::FailureModel::PerRobot { h: 3_000.0 },
        ..SimConfig::default()
    };
    same(&Scenario::paper_instance(1).expect("instance"), &config);
    same(
        &Scenario::paper_instance(3).expect("instance"),
        &SimConfig::dynamic_scenario(),
    );
}

#[test]
fn the_split_tick_is_the_simulators_firebird() {
    same(
        &frta_sim::firebird::dynamic_scenario().expect("firebird"),
        &SimConfig::static_scenario(),
    );
}

#[test]
fn a_brain_refuses_to_visit_a_token_it_does_not_hold() {
    let scenario = Scenario::paper_instance(1).expect("instance");
    let config = SimConfig::static_scenario();
    let tasks: Arc<[TaskView]> = scenario.tasks.iter().map(|t| t.view()).collect();
    let spec = &scenario.robots[0];
    let affinity = scenario
        .affinity
        .robot_affinity(&spec.as_combinations)
        .expect("affinity");
    let state = frta_sim::RobotState::starting(spec, affinity, scenario.mission_ticks, 0.0);
    let body = SimBody::new(state, tasks.clone(), scenario.world, config.arrival);
    let alloc = frta_alloc::by_name("FRTA").expect("named");
    let mut brain = Brain::new(
        frta_token::RobotId(spec.id),
        body,
        alloc,
        &config,
        scenario.world,
        tasks,
        7,
    )
    .expect("brain");
    let frta = frta_alloc::Frta::new();
    let station = Station::new(&scenario, &frta, &config, 7, 0).expect("station");
    let mut token = station.world().token().clone();
    token
        .issue(frta_token::RobotId(scenario.robots[1].id))
        .expect("issued to another robot");
    let mut held = Held {
        token: token.clone(),
        epoch: 0,
        seq: 0,
        draws: station.draws(),
    };
    let refused = brain.visit(&mut held);
    assert!(
        matches!(refused, Err(frta_net::NetError::Protocol(_))),
        "{refused:?}"
    );
    assert_eq!(held.token, token, "a refused visit changes nothing");
}
