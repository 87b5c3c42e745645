//! Hooks into a running simulation.

use frta_alloc::Selection;
use frta_token::{MissionToken, RobotId};

use crate::{RobotState, TaskSpec};

/// What an observer sees of the world after each tick.
#[derive(Debug, Clone, Copy)]
pub struct WorldView<'a> {
    /// Every robot.
    pub robots: &'a [RobotState],
    /// The scenario's tasks, by index.
    pub tasks: &'a [TaskSpec],
    /// The mission token.
    pub token: &'a MissionToken,
    /// Each task's state, by index (as `tasks`).
    pub status: &'a [crate::TaskStatus],
    /// Messages so far: the token's and the radio's extra transmissions (the report's
    /// `messages`).
    pub messages: u64,
}

/// One token visit.
#[derive(Debug, Clone, Copy)]
pub struct PassEvent<'a> {
    /// The robot that held the token.
    pub holder: RobotId,
    /// What it took.
    pub selection: &'a Selection,
    /// Whether it was marked unavailable afterwards.
    pub unavailable: bool,
    /// Whether the token was passed (issued or handed over) for this visit; false when the
    /// visit follows a base-station re-issue in the same tick, which was a message of its own.
    pub received: bool,
}

/// Called during a run; every method has a no-op default.
pub trait Observer {
    /// After every tick (failures, token visit, movement).
    fn on_tick(&mut self, tick: u32, world: &WorldView<'_>) {
        let _ = (tick, world);
    }

    /// After every token visit.
    fn on_pass(&mut self, tick: u32, pass: &PassEvent<'_>) {
        let _ = (tick, pass);
    }

    /// When a robot fails: the tasks it released and, if it held the token, where the base
    /// station re-issued it (one message).
    fn on_failure(
        &mut self,
        tick: u32,
        robot: RobotId,
        released: &[frta_token::TaskId],
        reissued_to: Option<RobotId>,
    ) {
        let _ = (tick, robot, released, reissued_to);
    }

    /// Whether this observer ignores every event, so that a run may skip telling it (the
    /// scale-out mode then runs its regions on all cores). `false` unless overridden.
    fn is_silent(&self) -> bool {
        false
    }
}

/// The observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn is_silent(&self) -> bool {
        true
    }
}
