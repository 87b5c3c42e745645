//! The paper's real-robot experiment with three FireBird V robots, in simulator units.
//!
//! The paper (spec §8, Real robots): a 12 x 12 grid of 20 cm cells, three robots (MR1 can do
//! red, pink and green tasks; MR2 blue and pink; MR3 red and green), twelve tasks in four
//! colours (R1-R3, B1-B3, G1-G3, P1-P3), 10 s execution, one cell per 2 s, a 300 s mission; in
//! the dynamic run MR3 fails at 15 s, after completing R3. Its first picks were MR1 → R1,
//! MR2 → B3, MR3 → R3.
//!
//! Units (spec, conventions): 1 px = 2 cm, so a cell is 10 px and the grid 120 x 120 px;
//! 1 tick = 0.2 s, so one cell per 2 s is 1 px per tick; execution 10 s = 50 ticks; mission
//! 300 s = 1 500 ticks; MR3's failure at 15 s = tick 75. Colours map to target types: pink
//! y0, green y1, blue y2, red y3. Each robot has its own AS combination with affinity 1 for
//! the colours it can do and 0 otherwise.
//!
//! **RECONSTRUCTED**: the positions are lost. The robots start at three corners and the tasks
//! sit at cell centres, placed so that each robot's nearest task of its colours is the one the
//! paper reports as its first pick (R1 next to MR1, B3 next to MR2, R3 next to MR3).

use frta_alloc::AffinityTable;

use frta_sim::{RobotSpec, Scenario, SimError, TaskSpec, WorldSize};

/// Ticks per second of the FireBird experiment (1 tick = 0.2 s).
pub const TICKS_PER_SECOND: u32 = 5;
/// The tick at which MR3 fails in the dynamic run (15 s).
pub const MR3_FAILS_AT: u32 = 15 * TICKS_PER_SECOND;
/// Robot names by id.
pub const ROBOT_NAMES: [&str; 3] = ["MR1", "MR2", "MR3"];
/// Task names by id.
pub const TASK_NAMES: [&str; 12] = [
    "R1", "R2", "R3", "B1", "B2", "B3", "G1", "G2", "G3", "P1", "P2", "P3",
];
/// Grid cell size in pixels.
pub const CELL: f64 = 10.0;

const PINK: usize = 0;
const GREEN: usize = 1;
const BLUE: usize = 2;
const RED: usize = 3;

/// The static FireBird scenario.
///
/// # Errors
/// [`SimError::Invalid`] if the built-in data broke the model (a build defect, tested).
pub fn scenario() -> Result<Scenario, SimError> {
    // Cell (col, row) centre in pixels.
    let c = |col: u32, row: u32| {
        (
            CELL * f64::from(col) + CELL / 2.0,
            CELL * f64::from(row) + CELL / 2.0,
        )
    };
    let robot = |id, combo, (x, y): (f64, f64)| RobotSpec {
        id,
        as_combinations: vec![combo],
        x,
        y,
        speed: None,
        fail_at: None,
    };
    let layout: [(usize, (u32, u32)); 12] = [
        (RED, (1, 1)),   // R1: next to MR1
        (RED, (6, 6)),   // R2
        (RED, (1, 10)),  // R3: next to MR3
        (BLUE, (3, 8)),  // B1
        (BLUE, (8, 5)),  // B2
        (BLUE, (10, 1)), // B3: next to MR2
        (GREEN, (4, 2)), // G1
        (GREEN, (9, 9)), // G2
        (GREEN, (2, 6)), // G3
        (PINK, (6, 3)),  // P1
        (PINK, (5, 10)), // P2
        (PINK, (10, 7)), // P3
    ];
    let tasks = layout
        .iter()
        .enumerate()
        .map(|(k, &(ty, (col, row)))| {
            let (x, y) = c(col, row);
            TaskSpec {
                id: k as u32,
                target_type: ty,
                x,
                y,
                execution_ticks: 10 * TICKS_PER_SECOND,
                stimulus: 0.6,
                arrival_tick: None,
                deadline_tick: None,
            }
        })
        .collect();
    let affinity = AffinityTable::new(vec![
        vec![1.0, 1.0, 0.0, 1.0], // MR1: pink, green, red
        vec![1.0, 0.0, 1.0, 0.0], // MR2: pink, blue
        vec![0.0, 1.0, 0.0, 1.0], // MR3: green, red
    ])
    .map_err(|e| SimError::Invalid {
        name: "firebird".into(),
        what: "affinity_table".into(),
        reason: e.to_string(),
    })?;
    let scenario = Scenario {
        name: "firebird".into(),
        description: Some(
            "The FireBird V experiment: 3 robots, 12 tasks in 4 colours on a 12 x 12 grid of 20 cm cells (positions reconstructed)."
                .into(),
        ),
        source: Some("Joseph & Ramapackiyam 2023, real-robot experiment; positions reconstructed (see crate::firebird).".into()),
        world: WorldSize { width: 12.0 * CELL, height: 12.0 * CELL },
        mission_ticks: 300 * TICKS_PER_SECOND,
        affinity,
        robots: vec![robot(0, 0, c(0, 0)), robot(1, 1, c(11, 0)), robot(2, 2, c(0, 11))],
        tasks,
        base_station: None,
    };
    scenario.validate()?;
    Ok(scenario)
}

/// The dynamic variant: MR3 fails at 15 s (tick 75).
///
/// # Errors
/// As [`scenario`].
pub fn dynamic_scenario() -> Result<Scenario, SimError> {
    let mut s = scenario()?;
    s.name = "firebird-dynamic".into();
    if let Some(mr3) = s.robots.get_mut(2) {
        mr3.fail_at = Some(MR3_FAILS_AT);
    }
    Ok(s)
}
