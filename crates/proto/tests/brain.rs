//! A robot's brain without a network. (That a lockstep team computes the simulator's run,
//! every allocator, static, dynamic and FireBird, is the `dst` test's: the real state
//! machines over its simulated network.)

use std::sync::Arc;

use frta_alloc::TaskView;
use frta_proto::body::SimBody;
use frta_proto::brain::{Brain, HeldToken};
use frta_sim::remote::RemoteWorld;
use frta_sim::{Scenario, SimConfig};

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
    let station = RemoteWorld::new(&scenario, &frta, &config, 7, 0).expect("station");
    let mut token = station.world().token().clone();
    token
        .issue(frta_token::RobotId(scenario.robots[1].id))
        .expect("issued to another robot");
    let mut held = HeldToken {
        token: token.clone(),
        epoch: 0,
        seq: 0,
        draws: station.draws(),
    };
    let refused = brain.visit(&mut held);
    assert!(
        matches!(refused, Err(frta_proto::ProtoError::Protocol(_))),
        "{refused:?}"
    );
    assert_eq!(held.token, token, "a refused visit changes nothing");
}
