//! The end of a tick: deadlines (none in the paper) and the termination test (spec §1.1).

use crate::{RobotState, SimError, TaskStatus, World};

impl World<'_> {
    /// A task due by now and not completed expires (it leaves the token; its claimant drops
    /// it and gets its resource back). Returns the number.
    pub(super) fn deadline_phase(&mut self) -> Result<usize, SimError> {
        let mut n = 0;
        while let Some(&(d, k)) = self.schedule.deadlines.get(self.schedule.next_deadline) {
            if d > self.tick {
                break;
            }
            self.schedule.next_deadline += 1;
            match self.ledger.status()[k] {
                TaskStatus::Completed { .. } | TaskStatus::Missed { .. } => continue,
                TaskStatus::Pending => {}
                TaskStatus::Open | TaskStatus::Claimed { .. } => {
                    self.board.expire_task(self.tasks[k].id)?;
                }
            }
            for r in &mut self.robots {
                r.drop_task(k);
            }
            self.ledger.miss(k, d);
            n += 1;
        }
        Ok(n)
    }

    /// No active robot, every task completed, nothing left to visit and nothing under way,
    /// or one tick past the mission.
    pub(super) fn termination(&self) -> bool {
        debug_assert_eq!(
            self.ledger.in_progress(),
            (0..self.tasks.len())
                .filter(|&k| matches!(self.ledger.status()[k], TaskStatus::Claimed { .. }))
                .count()
        );
        let token = self.board.token();
        let any_active = self.robots.iter().any(RobotState::active);
        let all_done = self.ledger.completed() + self.ledger.missed() == self.tasks.len();
        let stuck = (token.unvisited().len() == 0)
            && self.ledger.in_progress() == 0
            && !self.schedule.pending();
        !any_active
            || all_done
            || stuck
            || self.tick >= self.scenario.mission_ticks.saturating_add(1)
    }
}
