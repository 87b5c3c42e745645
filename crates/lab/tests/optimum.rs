//! The exact optimum of small missions: brute force agrees with the solver, and no contender
//! (the paper's six on the token, the auction, CBBA, the planner) does better on a small
//! world than the optimum, on either objective (one that did would be a defect in it or in
//! the solver).

use std::sync::Arc;

use frta_lab::study::optimum::{self, Optimum};
use frta_sim::{Coordination, SimConfig, World};

#[test]
fn brute_force_agrees_with_the_solver() {
    let mut checked = 0;
    for seed in 0..40u64 {
        let (robots, tasks) = (1 + (seed % 3) as u32, 3 + (seed % 4) as u32);
        let world = optimum::small_world(robots, tasks, seed).expect("generated");
        let solved = optimum::solve(&world).expect("solves");
        let brute = optimum::brute_force(&world).expect("small");
        assert_eq!(solved.completed, brute.completed, "world {}", world.name);
        assert!(
            (solved.reward - brute.reward).abs() < 1e-9,
            "world {}: {} against {}",
            world.name,
            solved.reward,
            brute.reward
        );
        checked += usize::from(solved.completed < tasks);
    }
    // The horizon binds on some of them: the choice matters there.
    assert!(
        checked > 5,
        "only {checked} worlds where not every task fits"
    );
}

#[test]
fn the_small_worlds_are_not_trivial() {
    // FCFS's completions are a lower bound the optimum reaches or passes, and passes strictly
    // on some world: there the horizon binds and the allocation matters.
    let mut strictly = 0;
    for seed in 0..20u64 {
        let world = optimum::small_world(3, 8, seed).expect("generated");
        let best = optimum::solve(&world).expect("solves");
        let status = run(&world, Coordination::Token, "FCFS");
        let fcfs = optimum::achieved(&world, &status).expect("same world");
        assert!(fcfs.completed <= best.completed);
        strictly += usize::from(fcfs.completed < best.completed);
    }
    assert!(
        strictly > 0,
        "FCFS was optimal everywhere: the worlds are too easy"
    );
}

fn run(
    world: &frta_sim::Scenario,
    protocol: Coordination,
    algorithm: &str,
) -> Vec<frta_sim::TaskStatus> {
    let allocator: Arc<dyn frta_alloc::Allocator> =
        Arc::from(frta_alloc::by_name(algorithm).expect("known"));
    let config = SimConfig {
        coordination: protocol,
        claims_per_tick: Some(2),
        measure_runtime: false,
        ..SimConfig::static_scenario()
    };
    let mut w = World::new(world, allocator.as_ref(), &config, 11, 0).expect("valid");
    while !w.is_done() {
        w.step().expect("steps");
    }
    w.task_status().to_vec()
}

#[test]
fn no_contender_beats_the_optimum() {
    let worlds = optimum::small_worlds(12, 5).expect("generated");
    let contenders: Vec<(Coordination, &str)> = ["FRTA", "FCFS", "SAL", "LAL", "FIA", "IFIS"]
        .into_iter()
        .map(|a| (Coordination::Token, a))
        .chain([
            (Coordination::auction(), "FRTA"),
            (Coordination::cbba(), "FRTA"),
            (Coordination::Assignment, "FRTA"),
        ])
        .collect();
    for world in &worlds {
        let best: Optimum = optimum::solve(world).expect("solves");
        for &(protocol, algorithm) in &contenders {
            let got = optimum::achieved(world, &run(world, protocol, algorithm)).expect("same");
            assert!(
                got.completed <= best.completed && got.reward <= best.reward + 1e-9,
                "{} {algorithm}/{}: {got:?} above the optimum {best:?}",
                world.name,
                protocol.name()
            );
        }
    }
}
