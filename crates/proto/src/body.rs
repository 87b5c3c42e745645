//! What a robot node drives: its body. A real robot implements [`Body`] over its navigation
//! stack and its actuators; [`SimBody`] is the simulator's robot.

use std::sync::Arc;

use frta_alloc::{RobotView, TaskView};
use frta_sim::{Arrival, Job, RobotState, WorldSize};
use frta_token::TaskId;

use crate::ProtoError;
use crate::mission::CheckedMission;
use crate::msg::Motion;

/// What one tick (one control period) of a body did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Step {
    /// Whether it worked (it was alive with resource left).
    pub worked: bool,
    /// The task it completed.
    pub completed: Option<TaskId>,
    /// Whether it turned at the world's edge and needs a heading it could not draw itself.
    pub wants_heading: bool,
}

/// A robot's body as its node drives it: where it is and what it can still afford (its
/// allocator's view), the tasks it takes (go to each, then execute it, in order), one
/// control period at a time.
///
/// A real robot implements `take` by queueing a navigation goal to the task's position and
/// the task's work after it, `step` by polling its controllers for one period (returning the
/// task it finished, if any), and `view` from its localisation and its battery. The node
/// calls `step` once per tick, at the base station's clock in lockstep mode and at its own in
/// free-running mode.
pub trait Body {
    /// The robot as its allocator sees it: position, where its plan ends, the resource it
    /// can still commit, whether it has work, speed, affinities.
    fn view(&self) -> RobotView<'_>;

    /// Takes `job` on after the tasks taken before: go to the task, then execute it.
    fn take(&mut self, job: Job);

    /// One control period. When the body needs a new wander heading it asks `heading`; `None`
    /// means the draw is not the body's to make (lockstep: the base station owns the wander
    /// stream) and the step reports [`Step::wants_heading`].
    fn step(&mut self, heading: &mut dyn FnMut() -> Option<f64>) -> Step;

    /// Sets the wander heading (degrees, 0 = +y, clockwise) the base station drew.
    fn set_heading(&mut self, heading: f64);

    /// Position, resource and odometry, for reports (no completion, no heading wanted).
    fn motion(&self) -> Motion;

    /// Stops: the robot has been declared failed (or the mission ended); it plans nothing
    /// more.
    fn stop(&mut self);
}

/// The simulator's robot as a body: [`RobotState`] stepped as `frta_sim::simulate` steps
/// it, so that a team of `SimBody`s in lockstep computes the simulator's run.
#[derive(Debug, Clone)]
pub struct SimBody {
    state: RobotState,
    tasks: Arc<[TaskView]>,
    world: WorldSize,
    arrival: Arrival,
}

impl SimBody {
    /// The body of `state` in a world of `world` with the scenario's `tasks` (by index).
    #[must_use]
    pub fn new(
        state: RobotState,
        tasks: Arc<[TaskView]>,
        world: WorldSize,
        arrival: Arrival,
    ) -> Self {
        SimBody {
            state,
            tasks,
            world,
            arrival,
        }
    }

    /// The robot's state.
    #[must_use]
    pub fn state(&self) -> &RobotState {
        &self.state
    }
}

impl Body for SimBody {
    fn view(&self) -> RobotView<'_> {
        self.state.view(&self.tasks)
    }

    fn take(&mut self, job: Job) {
        self.state.take(job);
    }

    fn step(&mut self, heading: &mut dyn FnMut() -> Option<f64>) -> Step {
        if !self.state.is_active() {
            return Step::default();
        }
        let mut wants = false;
        let keep = self.state.heading;
        let job = self
            .state
            .work_with(&self.tasks, self.world, self.arrival, || {
                heading().unwrap_or_else(|| {
                    wants = true;
                    keep
                })
            });
        Step {
            worked: true,
            completed: job.map(|j| self.tasks[j.task].id),
            wants_heading: wants,
        }
    }

    fn set_heading(&mut self, heading: f64) {
        self.state.heading = heading;
    }

    fn motion(&self) -> Motion {
        Motion {
            x: self.state.position.x,
            y: self.state.position.y,
            resource: self.state.resource,
            travelled: self.state.travelled,
            idle_ticks: self.state.idle_ticks,
            completed: None,
            wants_heading: false,
        }
    }

    fn stop(&mut self) {
        self.state.fail();
    }
}

/// The simulator's body of the robot at `index` of a checked mission's scenario. Its first
/// heading comes from the base station with tick 1 (lockstep) or from the robot's own
/// stream (free-running).
///
/// # Errors
/// [`ProtoError::InvalidParameter`] for an index outside the team; [`ProtoError::Sim`] for
/// affinities the scenario cannot give.
pub fn sim_body(checked: &CheckedMission<'_>, index: usize) -> Result<SimBody, ProtoError> {
    let scenario = checked.scenario();
    let spec = scenario
        .robots
        .get(index)
        .ok_or_else(|| ProtoError::InvalidParameter {
            name: "robot",
            reason: format!("no robot at index {index}"),
        })?;
    let affinity = scenario.affinity.robot_affinity(&spec.as_combinations)?;
    let tasks: Arc<[TaskView]> = scenario.tasks.iter().map(|t| t.view()).collect();
    let state = frta_sim::RobotState::starting(spec, affinity, scenario.mission_ticks, 0.0);
    Ok(SimBody::new(
        state,
        tasks,
        scenario.world,
        checked.mission().config.arrival,
    ))
}
