//! Motion, arrival and execution: every active robot spends one tick; completions are
//! recorded in the token and the ledger. A robot that moves elsewhere (a robot process)
//! reports its [`Motion`], applied here the same way.

use crate::{SimError, World};

/// What a robot's body did in one tick, as it reports it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Motion {
    /// Where it is.
    pub x: f64,
    /// Where it is.
    pub y: f64,
    /// Resource left.
    pub resource: u32,
    /// Pixels travelled since the start.
    pub travelled: f64,
    /// Ticks spent idle since the start.
    pub idle_ticks: u64,
    /// The task it completed this tick.
    pub completed: Option<frta_token::TaskId>,
    /// Whether it turned at the world's edge and needs a heading from the wander stream.
    pub wants_heading: bool,
}

impl World<'_> {
    /// Every active robot works one tick. Returns the number of completions.
    pub(super) fn motion_phase(&mut self) -> Result<usize, SimError> {
        let mut completed = 0;
        let market = self.market.is_some();
        for i in 0..self.robots.len() {
            let r = &mut self.robots[i];
            if !r.active() {
                continue;
            }
            let world = self.scenario.world;
            let arrival = self.config.arrival;
            let before = r.current.map(|(j, p)| (j.task, p));
            let job = r.work(&self.tasks, world, arrival, &mut self.streams.wander);
            // Under a market protocol two robots may go for one task: the world settles it.
            if market && !self.market_motion(i, before, job)? {
                continue;
            }
            let Some(job) = job else {
                continue;
            };
            self.complete(job.task)?;
            completed += 1;
        }
        Ok(completed)
    }

    /// Task `k` completed this tick.
    fn complete(&mut self, k: usize) -> Result<(), SimError> {
        let token = self.board.token_keeping_tasks();
        token.mark_completed(self.tasks[k].id)?;
        self.ledger.complete(k, self.tick);
        Ok(())
    }

    /// Robot `index`'s motion this tick, as it reports it (an active robot: alive with
    /// resource left). The world's copy of the robot plans nothing: its schedule is the
    /// robot's own, only the claims' costs are kept, for Algorithm 2's release.
    pub(crate) fn apply_motion(&mut self, index: usize, motion: &Motion) -> Result<(), SimError> {
        let k = match motion.completed {
            Some(t) => Some(self.ids.index(t)?),
            None => None,
        };
        let r = &mut self.robots[index];
        r.position = nalgebra::Point2::new(motion.x, motion.y);
        r.resource = motion.resource;
        r.travelled = motion.travelled;
        r.idle_ticks = motion.idle_ticks;
        if let Some(k) = k {
            if let Some(at) = r.schedule.iter().position(|j| j.task == k) {
                r.schedule.remove(at);
            }
            self.complete(k)?;
        }
        Ok(())
    }

    /// A new heading for robot `index` from the wander stream (for a robot that moves
    /// elsewhere and turned at the world's edge).
    pub(crate) fn draw_heading(&mut self, index: usize) -> f64 {
        let h = crate::robot::random_heading(&mut self.streams.wander);
        self.robots[index].heading = h;
        h
    }
}
