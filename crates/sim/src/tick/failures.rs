//! Failures, before the token visit: the failure model's draws (Eq. 8), the scenario's
//! scheduled failures and the injected ones, then Algorithm 2 for each failed robot.

use crate::observer::Observer;
use crate::{PartialWork, Phase, Release, SimError, World};

impl World<'_> {
    /// The failing robots drawn and each failed (its tasks released, the token re-issued if
    /// it held it). Returns the number of robots that failed.
    pub(super) fn failure_phase(&mut self, observer: &mut dyn Observer) -> Result<usize, SimError> {
        let mut failing = std::mem::take(&mut self.failing);
        self.config.failures.draw(
            self.tick,
            &self.robots,
            self.config.failure_scope,
            self.team_size,
            &mut self.streams.failure,
            &mut failing,
        );
        for i in self.injected.drain(..) {
            if self.robots[i].alive && !failing.contains(&i) {
                failing.push(i);
            }
        }
        for &i in &failing {
            self.fail(i, observer)?;
        }
        let n = failing.len();
        self.failing = failing;
        Ok(n)
    }

    /// Algorithm 2 for robot `i`.
    fn fail(&mut self, i: usize, observer: &mut dyn Observer) -> Result<(), SimError> {
        let r = &mut self.robots[i];
        if self.config.partial_work == PartialWork::Resumed
            && let Some((job, Phase::Executing(left))) = r.current
        {
            // The next robot executes only what is left.
            self.tasks[job.task].execution_ticks = left;
        }
        r.fail();
        let id = r.id;
        let sends = self.token_sends();
        let report = self.board.handle_failure(id, &mut self.streams.token)?;
        self.count_token_bytes(sends)?;
        if report.was_holder {
            self.radio.holder_failed();
        }
        self.release_in_ledger(&report.released);
        self.market_failure(i, &report.released);
        observer.on_failure(self.tick, id, &report.released, report.reissued_to);
        if self.config.release == Release::FullReshuffle {
            self.reshuffle()?;
        }
        Ok(())
    }

    /// The tasks Algorithm 2 released, open again in the ledger.
    pub(super) fn release_in_ledger(&mut self, released: &[frta_token::TaskId]) {
        for &tid in released {
            if let Some(k) = self.ids.get(tid) {
                self.ledger.release(k);
            }
        }
    }

    /// A full reshuffle (spec Q9): every task claimed by an alive robot and not yet started is
    /// released too, and its resource given back.
    fn reshuffle(&mut self) -> Result<(), SimError> {
        for ri in 0..self.robots.len() {
            if !self.robots[ri].alive {
                continue;
            }
            let dropped: Vec<usize> = self.robots[ri].drop_schedule().map(|j| j.task).collect();
            for k in dropped {
                self.market_dropped(ri, k);
                self.board.release_task(self.tasks[k].id)?;
                self.ledger.release(k);
            }
        }
        Ok(())
    }
}
