//! A robot during a run: its state, and how it spends one tick (start, move, execute, wander).

use std::collections::VecDeque;

use frta_alloc::{Point, RobotView, TaskView};
use frta_token::RobotId;
use nalgebra::{Point2, Vector2};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::Rng;

use serde::{Deserialize, Serialize};

use crate::{RobotSpec, WorldSize};

/// How a moving robot arrives at its task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Arrival {
    /// Land on the task when the remaining distance is at most one step (the default).
    #[default]
    Land,
    /// NetLogo compatibility: step a full step and arrive when `round(x) == task.x` and
    /// `round(y) == task.y` (round half up). Reproduces a defect of Schwarzrock et al.'s model:
    /// a robot that starts within about one step of its task can step past it for ever.
    NetLogo,
}

/// What a robot is doing with its current task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Travelling to the task.
    Moving,
    /// Executing; ticks left.
    Executing(u32),
}

/// A task a robot has taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    /// Index of the task in the scenario.
    pub task: usize,
    /// The capability it was allocated with (its reward).
    pub capability: f64,
    /// The resource it was committed with (its cost when taken).
    pub cost: u32,
}

/// A robot during a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    /// Its id.
    pub id: RobotId,
    /// Where it is, in pixels.
    pub position: Point2<f64>,
    /// Heading in degrees, NetLogo convention (0 = +y, clockwise). An angle rather than a
    /// vector: NetLogo draws integer headings, and a robot turns to face its task by `atan2`;
    /// [`direction`](Self::direction) is the unit step it stands for.
    pub heading: f64,
    /// Pixels per tick.
    pub speed: f64,
    /// Resource left, in ticks.
    pub resource: u32,
    /// Resource committed to its schedule.
    pub committed: u32,
    /// Affinity per target type.
    pub affinity: Vec<f64>,
    /// The task under way and its phase.
    pub current: Option<(Job, Phase)>,
    /// Tasks taken but not started, in order.
    pub schedule: VecDeque<Job>,
    /// False once failed.
    pub alive: bool,
    /// Pixels travelled.
    pub travelled: f64,
    /// Ticks spent idle.
    pub idle_ticks: u64,
    pub(crate) fail_at: Option<u32>,
}

/// A random integer heading in `[0, 360)` degrees (NetLogo's `random 360`): the draw an idle
/// robot makes from the wander stream when it turns at the world's edge.
#[must_use]
pub fn random_heading(rng: &mut ChaCha8Rng) -> f64 {
    frta_rng::index_from_bits(rng.next_u64(), 360) as f64
}

fn round_half_up(v: f64) -> f64 {
    (v + 0.5).floor()
}

impl RobotState {
    /// The robot of `spec` at the start of a run: full resource, a random heading.
    pub(crate) fn new(
        spec: &RobotSpec,
        affinity: Vec<f64>,
        resource: u32,
        wander: &mut ChaCha8Rng,
    ) -> Self {
        Self::starting(spec, affinity, resource, random_heading(wander))
    }

    /// The robot of `spec` at the start of a run with `heading` (a robot process outside
    /// the simulator gets its first heading from whoever owns the wander stream).
    #[must_use]
    pub fn starting(spec: &RobotSpec, affinity: Vec<f64>, resource: u32, heading: f64) -> Self {
        RobotState {
            id: RobotId(spec.id),
            position: Point2::new(spec.x, spec.y),
            heading,
            speed: spec.speed.unwrap_or(1.0),
            resource,
            committed: 0,
            affinity,
            current: None,
            // Room for a few visits' picks, so that scheduling does not allocate per pass.
            schedule: VecDeque::with_capacity(8),
            alive: true,
            travelled: 0.0,
            idle_ticks: 0,
            fail_at: spec.fail_at,
        }
    }

    /// Whether it has a current or scheduled task.
    #[must_use]
    pub fn busy(&self) -> bool {
        self.current.is_some() || !self.schedule.is_empty()
    }

    /// Resource it can still commit.
    #[must_use]
    pub fn available(&self) -> u32 {
        self.resource.saturating_sub(self.committed)
    }

    /// Where it will be after its last scheduled task (its position if it has none).
    #[must_use]
    pub fn planned_position(&self, tasks: &[TaskView]) -> Point {
        if let Some(j) = self.schedule.back() {
            tasks[j.task].position
        } else if let Some((j, _)) = self.current {
            tasks[j.task].position
        } else {
            self.position.into()
        }
    }

    /// The unit vector of its heading (NetLogo: 0° is +y, 90° is +x).
    #[must_use]
    pub fn direction(&self) -> Vector2<f64> {
        let rad = self.heading.to_radians();
        Vector2::new(rad.sin(), rad.cos())
    }

    /// The robot as allocators see it: position, plan, available resource, affinities.
    #[must_use]
    pub fn view<'a>(&'a self, tasks: &[TaskView]) -> RobotView<'a> {
        RobotView {
            id: self.id,
            position: self.position.into(),
            planned: self.planned_position(tasks),
            available: self.available(),
            busy: self.busy(),
            speed: self.speed,
            affinity: &self.affinity,
        }
    }

    /// Drops the tasks it has scheduled but not started (a full reshuffle), giving back the
    /// resource committed to them; returns them.
    pub(crate) fn drop_schedule(&mut self) -> impl Iterator<Item = Job> + '_ {
        let freed: u32 = self.schedule.iter().map(|j| j.cost).sum();
        self.committed = self.committed.saturating_sub(freed);
        self.schedule.drain(..)
    }

    /// Drops task `k` (it expired) from its plan, giving back the resource committed to it.
    pub(crate) fn drop_task(&mut self, k: usize) {
        if self.current.is_some_and(|(j, _)| j.task == k) {
            self.current = None;
            // What stays committed is the schedule's (never more than was: a job's commitment
            // is counted down a tick at a time, so the schedule's costs may be above it).
            let scheduled: u32 = self.schedule.iter().map(|j| j.cost).sum();
            self.committed = self.committed.min(scheduled);
        }
        if let Some(j) = self
            .schedule
            .iter()
            .position(|j| j.task == k)
            .and_then(|at| self.schedule.remove(at))
        {
            self.committed = self.committed.saturating_sub(j.cost);
        }
    }

    /// Whether it can act this tick: alive with resource left.
    pub(crate) fn active(&self) -> bool {
        self.alive && self.resource > 0
    }

    /// Takes `job` on after the tasks it already has: it goes there and executes it, and the
    /// job's cost is committed (what a visit's claim does to the claimant).
    pub fn take(&mut self, job: Job) {
        self.schedule.push_back(job);
        self.committed = self.committed.saturating_add(job.cost);
    }

    /// Whether it can act this tick: alive with resource left.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.active()
    }

    /// Stops it: it holds and plans nothing any more (Algorithm 2's failed robot).
    pub fn fail(&mut self) {
        self.alive = false;
        self.current = None;
        self.schedule.clear();
        self.committed = 0;
    }

    /// One tick of an active robot: spends one unit of resource and starts, moves towards,
    /// executes or wanders. Returns the job it completed this tick, if any.
    pub(crate) fn work(
        &mut self,
        tasks: &[TaskView],
        world: WorldSize,
        arrival: Arrival,
        wander: &mut ChaCha8Rng,
    ) -> Option<Job> {
        self.work_with(tasks, world, arrival, || random_heading(wander))
    }

    /// One tick of an active robot, as the simulator steps it (it spends one unit of
    /// resource and starts, moves towards, executes or wanders), with the new heading of an
    /// idle robot at the world's edge taken from `heading` (called at most once, as the
    /// tick's last act), so that a robot process can leave the draw to the owner of the
    /// wander stream and set [`heading`](Self::heading) when the draw comes back. For an active robot (see
    /// [`is_active`](Self::is_active)); `tasks` are the scenario's, by index. Returns the job
    /// it completed this tick, if any.
    pub fn work_with(
        &mut self,
        tasks: &[TaskView],
        world: WorldSize,
        arrival: Arrival,
        heading: impl FnOnce() -> f64,
    ) -> Option<Job> {
        self.resource = self.resource.saturating_sub(1);
        let Some((job, phase)) = self.current else {
            self.start_or_wander(tasks, world, heading);
            return None;
        };
        self.committed = self.committed.saturating_sub(1);
        let task = &tasks[job.task];
        let next = match phase {
            Phase::Moving if !self.advance(task.position, arrival) => Some(Phase::Moving),
            Phase::Moving if task.execution_ticks > 0 => {
                Some(Phase::Executing(task.execution_ticks))
            }
            Phase::Moving => None,
            Phase::Executing(left) if left > 1 => Some(Phase::Executing(left - 1)),
            Phase::Executing(_) => None,
        };
        match next {
            Some(phase) => {
                self.current = Some((job, phase));
                None
            }
            None => {
                self.current = None;
                if self.schedule.is_empty() {
                    self.committed = 0;
                }
                Some(job)
            }
        }
    }

    /// With no task under way: start the next scheduled one (the tick a robot starts a task it
    /// only turns to face it), or wander one step along its heading, turning at the edge.
    fn start_or_wander(
        &mut self,
        tasks: &[TaskView],
        world: WorldSize,
        heading: impl FnOnce() -> f64,
    ) {
        if let Some(job) = self.schedule.pop_front() {
            let to = Point2::from(tasks[job.task].position);
            if to != self.position {
                self.heading = (to.x - self.position.x)
                    .atan2(to.y - self.position.y)
                    .to_degrees();
            }
            self.current = Some((job, Phase::Moving));
            self.committed = self.committed.saturating_sub(1);
            return;
        }
        self.idle_ticks += 1;
        self.committed = 0;
        let next = self.step_along_heading();
        if world.contains(next.into()) {
            self.position = next;
            self.travelled += self.speed;
        } else {
            self.heading = heading();
        }
    }

    /// One step of its speed along its heading.
    fn step_along_heading(&self) -> Point2<f64> {
        self.position + self.direction() * self.speed
    }

    /// One step towards `to`; whether it has arrived.
    fn advance(&mut self, to: Point, arrival: Arrival) -> bool {
        let to = Point2::from(to);
        let towards: Vector2<f64> = to - self.position;
        let dist = towards.norm();
        match arrival {
            Arrival::Land if dist <= self.speed => {
                self.position = to;
                self.travelled += dist;
                true
            }
            Arrival::Land => {
                self.position += towards * (self.speed / dist);
                self.travelled += self.speed;
                false
            }
            Arrival::NetLogo => {
                if dist > 0.0 {
                    self.position = self.step_along_heading();
                    self.travelled += self.speed;
                }
                round_half_up(self.position.x) == to.x && round_half_up(self.position.y) == to.y
            }
        }
    }
}
