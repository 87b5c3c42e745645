//! What the property tests share: random robots and tasks turned into a scenario.
#![allow(dead_code, unreachable_pub)]

use frta_sim::{RobotSpec, Scenario, TaskSpec, WorldSize};

/// A robot drawn by a strategy: its AS combinations, its position as fractions of the world,
/// and a failure tick.
pub type RawRobot = (Vec<usize>, f64, f64, Option<u32>);

/// A coordinate drawn as a fraction of the world, in whole pixels inside it.
pub fn pixel(fraction: f64, w: f64) -> f64 {
    (fraction * w).round().min(w)
}

/// Robots with ids from `first_id`, failing only at ticks that are multiples of `fail_every`
/// (so that some runs have failures and some not).
pub fn robots(raw: Vec<RawRobot>, w: f64, first_id: u32, fail_every: u32) -> Vec<RobotSpec> {
    raw.into_iter()
        .enumerate()
        .map(|(k, (combos, x, y, fail))| RobotSpec {
            id: first_id + k as u32,
            as_combinations: combos,
            x: pixel(x, w),
            y: pixel(y, w),
            speed: None,
            fail_at: fail.filter(|t| t % fail_every == 0),
        })
        .collect()
}

/// A task with id `100 + k` of type `ty` at fractions `(x, y)`, known at the start.
pub fn task(k: usize, ty: usize, x: f64, y: f64, e: u32, w: f64) -> TaskSpec {
    TaskSpec {
        id: 100 + k as u32,
        target_type: ty,
        x: pixel(x, w),
        y: pixel(y, w),
        execution_ticks: e,
        stimulus: 0.6,
        arrival_tick: None,
        deadline_tick: None,
    }
}

/// A square world of side `w` with the paper's affinities.
pub fn scenario(robots: Vec<RobotSpec>, tasks: Vec<TaskSpec>, mission: u32, w: f64) -> Scenario {
    Scenario {
        name: "random".into(),
        description: None,
        source: None,
        world: WorldSize {
            width: w,
            height: w,
        },
        mission_ticks: mission,
        affinity: frta_alloc::AffinityTable::paper(),
        robots,
        tasks,
    }
}
