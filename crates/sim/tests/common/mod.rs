//! What the property tests share: random robots and tasks turned into a scenario.
#![allow(dead_code, unreachable_pub)]

use frta_sim::{RobotSpec, Scenario, TaskSpec, WorldSize};
use proptest::prelude::*;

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
        base_station: None,
    }
}

/// Random scenarios of up to `robots - 1` robots and `tasks - 1` tasks in a square world of
/// 30 to `side` pixels, with failures, arrival ticks and deadlines (the radio's and the task
/// grid's property tests).
pub fn with_arrivals(
    max_robots: usize,
    max_tasks: usize,
    side: f64,
) -> impl Strategy<Value = Scenario> {
    (
        1usize..max_robots,
        0usize..max_tasks,
        40u32..160,
        30.0f64..side,
    )
        .prop_flat_map(|(p, m, mission, w)| {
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
                proptest::collection::vec(
                    (
                        0usize..4,
                        0.0..=1.0f64,
                        0.0..=1.0f64,
                        0u32..12,
                        proptest::option::of(0u32..60),
                        proptest::option::of(0u32..90),
                    ),
                    m,
                ),
                Just(mission),
                Just(w),
            )
                .prop_map(|(robots, tasks, mission, w)| {
                    let tasks =
                        tasks
                            .into_iter()
                            .enumerate()
                            .map(|(k, (ty, x, y, e, arrive, due))| {
                                let arrival_tick = arrive.map(|a| a.min(mission));
                                TaskSpec {
                                    arrival_tick,
                                    deadline_tick: due
                                        .map(|d| d.max(arrival_tick.unwrap_or(0)).max(1)),
                                    ..task(k, ty, x, y, e, w)
                                }
                            });
                    scenario(self::robots(robots, w, 0, 4), tasks.collect(), mission, w)
                })
        })
}

/// Scores that do not depend on the path: robot `r` values task `t` at `v[r][t]` (the CBBA
/// checks' valuations).
pub struct Fixed(pub Vec<Vec<f64>>);

impl frta_sim::market::cbba::PathScore for Fixed {
    fn score(&mut self, r: usize, path: &[u32]) -> Option<f64> {
        Some(path.iter().map(|&t| self.0[r][t as usize]).sum())
    }
}
