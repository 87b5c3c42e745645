//! The grid of unallocated tasks (`SimConfig::task_index`) is exact: with it and without it a
//! run is the same, report for report, for every algorithm, with failures, arrivals,
//! deadlines, a lossy short-range radio and several hops per tick.

use frta_alloc::paper_algorithms;
use frta_sim::{
    Arrivals, Comm, FailureModel, NoObserver, RobotSpec, Scenario, SimConfig, TaskIndexing,
    TaskSpec, WorldSize, simulate,
};
use proptest::prelude::*;

mod common;

fn scenario() -> impl Strategy<Value = Scenario> {
    common::with_arrivals(9, 60, 300.0)
}

fn both(s: &Scenario, cfg: &SimConfig, seed: u64) -> Result<(), TestCaseError> {
    for a in paper_algorithms() {
        let on = SimConfig {
            task_index: TaskIndexing::On,
            ..cfg.clone()
        };
        let off = SimConfig {
            task_index: TaskIndexing::Off,
            ..cfg.clone()
        };
        let x = simulate(s, a.as_ref(), &on, seed, 0, &mut NoObserver).expect("runs");
        let y = simulate(s, a.as_ref(), &off, seed, 0, &mut NoObserver).expect("runs");
        prop_assert_eq!(x.without_runtime(), y.without_runtime(), "{}", a.name());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn the_grid_changes_nothing(
        s in scenario(),
        lossy in any::<bool>(),
        hops in 1u32..4,
        poisson in proptest::option::of(0.1f64..2.0),
        dynamic in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let cfg = SimConfig {
            comm: Comm {
                loss: if lossy { 0.2 } else { 0.0 },
                range: lossy.then_some(80.0),
                hops_per_tick: hops,
                ..Comm::default()
            },
            arrivals: poisson.map_or(Arrivals::Scenario, |rate| Arrivals::Poisson { rate }),
            failures: if dynamic { FailureModel::PerRobot { h: 3_000.0 } } else { FailureModel::None },
            measure_runtime: false,
            ..SimConfig::default()
        };
        both(&s, &cfg, seed)?;
    }
}

/// A crowded world like instance 4 (300 robots, 3 000 tasks), static and dynamic.
#[test]
fn the_grid_changes_nothing_on_a_crowded_world() {
    let base = Scenario::paper_instance(4).expect("shipped");
    let side = (3_000.0_f64 * 750.0 * 750.0 / 500.0).sqrt().round();
    let mut z = 1u64;
    let mut next = |n: u64| {
        z = frta_rng::splitmix64(z);
        z % n
    };
    let robots = (0..300u32)
        .map(|k| RobotSpec {
            id: k,
            x: next(side as u64 + 1) as f64,
            y: next(side as u64 + 1) as f64,
            ..base.robots[k as usize % base.robots.len()].clone()
        })
        .collect();
    let tasks = (0..3_000u32)
        .map(|k| TaskSpec {
            id: k,
            x: next(side as u64 + 1) as f64,
            y: next(side as u64 + 1) as f64,
            ..base.tasks[k as usize % base.tasks.len()].clone()
        })
        .collect();
    let s = Scenario {
        world: WorldSize {
            width: side,
            height: side,
        },
        robots,
        tasks,
        ..base
    };
    for cfg in [SimConfig::static_scenario(), SimConfig::dynamic_scenario()] {
        both(
            &s,
            &SimConfig {
                measure_runtime: false,
                ..cfg
            },
            4,
        )
        .expect("identical");
    }
}
