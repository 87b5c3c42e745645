//! The failure and token-visit phases of a tick (Algorithms 2 and 1).

use std::time::Instant;

use frta_token::RobotId;

use crate::observer::{Observer, PassEvent};
use crate::{Job, PartialWork, Phase, Release, SimError, World};

impl World<'_> {
    /// Failures, before the token visit: the model's draws and the scheduled ones, then
    /// Algorithm 2 for each failed robot (its tasks released, the token re-issued if it held
    /// it). Returns the number of robots that failed.
    pub(crate) fn failure_phase(&mut self, observer: &mut dyn Observer) -> Result<usize, SimError> {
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
            let r = &mut self.robots[i];
            if self.config.partial_work == PartialWork::Resumed
                && let Some((job, Phase::Executing(left))) = r.current
            {
                // The next robot executes only what is left.
                self.tasks[job.task].execution_ticks = left;
            }
            r.fail();
            let id = r.id;
            let report = self.token.handle_failure(id, &mut self.streams.token)?;
            if report.was_holder {
                self.radio.holder_failed();
            }
            self.visit.stale |= !report.released.is_empty();
            for &tid in &report.released {
                if let Some(k) = self.index_of(tid) {
                    self.ledger.release(k);
                }
            }
            observer.on_failure(self.tick, id, &report.released, report.reissued_to);
            if self.config.release == Release::FullReshuffle {
                self.reshuffle()?;
            }
        }
        let n = failing.len();
        self.failing = failing;
        Ok(n)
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
                self.token.release_task(self.tasks[k].id)?;
                self.ledger.release(k);
                self.visit.stale = true;
            }
        }
        Ok(())
    }

    /// At most one token visit, before movement, while tasks are unallocated: the holder (or
    /// the robot the token is issued or handed to) decides with the allocator, the token
    /// records the claims and whether the robot can still afford anything (Algorithm 1 line
    /// 15). Returns the number of tasks claimed, or `None` when no visit took place.
    pub(crate) fn visit_phase(
        &mut self,
        observer: &mut dyn Observer,
    ) -> Result<Option<usize>, SimError> {
        let mut claimed: Option<usize> = None;
        for _ in 0..self.config.comm.hops_per_tick {
            let Some(n) = self.one_visit(observer)? else {
                break;
            };
            *claimed.get_or_insert(0) += n;
        }
        Ok(claimed)
    }

    /// One hand-over (or issue) and the visit it brings, if the token can move.
    fn one_visit(&mut self, observer: &mut dyn Observer) -> Result<Option<usize>, SimError> {
        if self.token.num_unallocated() == 0 {
            return Ok(None);
        }
        let Some((holder, received)) = self.next_holder()? else {
            return Ok(None);
        };
        let ri = self
            .robots
            .iter()
            .position(|r| r.id == holder)
            .ok_or_else(|| SimError::InvalidParameter {
                name: "holder",
                reason: format!("{holder} is not in the scenario"),
            })?;
        self.decide(ri)?;
        let claimed = self.visit.selection.len();
        self.record_claims(ri)?;
        let available = self.still_affordable(ri);
        self.token.finish_visit(holder, available)?;
        observer.on_pass(
            self.tick,
            &PassEvent {
                holder,
                selection: &self.visit.selection,
                unavailable: !available,
                received,
            },
        );
        Ok(Some(claimed))
    }

    /// Who visits this tick, and whether the token was passed to it for the visit: the
    /// holder if its visit is pending, else an issue (no holder) or a hand-over to a random
    /// unvisited robot.
    fn next_holder(&mut self) -> Result<Option<(RobotId, bool)>, SimError> {
        if !self.perfect_radio() {
            return self.next_holder_by_radio();
        }
        let rng = &mut self.streams.token;
        Ok(match self.token.holder() {
            Some(h) if !self.token.visit_done() => Some((h, false)),
            _ if (self.token.unvisited().len() == 0) => None,
            None => Some((self.token.issue_random(rng)?, true)),
            Some(_) => Some((self.token.hand_over_random(rng)?, true)),
        })
    }

    /// The allocator's decision for robot `ri` over the unallocated tasks, into the scratch
    /// selection.
    fn decide(&mut self, ri: usize) -> Result<(), SimError> {
        let v = &mut self.visit;
        if v.stale {
            // Token positions map to scenario indices (tasks join the token as they arrive).
            // Rebuilt only after releases, arrivals and expiries; visits keep it current in
            // `record_claims`.
            v.candidates.clear();
            v.positions.clear();
            for p in self.token.unallocated_positions() {
                v.candidates.push(self.tasks[self.arrivals.token_task[p]]);
                v.positions.push(p as u32);
            }
            if let Some(index) = &mut v.index {
                index.clear();
                for (&p, t) in v.positions.iter().zip(&v.candidates) {
                    index.insert(p, *t)?;
                }
            }
            v.stale = false;
        }
        let view = self.robots[ri].view(&self.tasks);
        let started = self.config.measure_runtime.then(Instant::now);
        let rng = &mut self.streams.allocation;
        match &v.index {
            Some(index) => self.allocator.select_with_index(
                &view,
                &v.candidates,
                index,
                rng,
                &mut v.ws,
                &mut v.selection,
            )?,
            None => {
                self.allocator.select_into(
                    &view,
                    &v.candidates,
                    rng,
                    &mut v.ws,
                    &mut v.selection,
                )?;
            }
        }
        if let Some(s) = started {
            v.runtime_ns += s.elapsed().as_nanos();
        }
        Ok(())
    }

    /// The token claims the selection for robot `ri`, which schedules it and commits its
    /// resource; the candidate list drops the claimed tasks.
    fn record_claims(&mut self, ri: usize) -> Result<(), SimError> {
        self.visit.ids.clear();
        self.visit.ids.extend(self.visit.selection.tasks());
        self.token.claim_all(self.robots[ri].id, &self.visit.ids)?;
        let v = &mut self.visit;
        self.reward.rewards(
            &self.config.cost,
            &self.robots[ri].view(&self.tasks),
            &v.candidates,
            &v.selection,
            &mut v.rewards,
        )?;
        for p in 0..self.visit.selection.len() {
            let (pick, reward) = (self.visit.selection.picks[p], self.visit.rewards[p]);
            let Some(k) = self.index_of(pick.task) else {
                continue;
            };
            self.robots[ri].take(Job {
                task: k,
                capability: reward,
                cost: pick.cost,
            });
            self.ledger.claim(k, ri, reward, self.tick);
        }
        let v = &mut self.visit;
        if !v.selection.is_empty() {
            let sel = &v.selection;
            let mut kept = 0;
            for i in 0..v.candidates.len() {
                if sel.contains(v.candidates[i].id) {
                    if let Some(index) = &mut v.index {
                        index.remove(v.positions[i]);
                    }
                } else {
                    v.candidates[kept] = v.candidates[i];
                    v.positions[kept] = v.positions[i];
                    kept += 1;
                }
            }
            v.candidates.truncate(kept);
            v.positions.truncate(kept);
        }
        debug_assert!(
            v.candidates
                .iter()
                .map(|c| c.id)
                .eq(self.token.unallocated())
        );
        Ok(())
    }

    /// Algorithm 1 line 15: whether robot `ri`, with its new schedule, can still afford any
    /// unallocated task.
    fn still_affordable(&self, ri: usize) -> bool {
        let view = self.robots[ri].view(&self.tasks);
        match &self.visit.index {
            Some(index) => index.any_affordable(&self.config.cost, &view),
            None => self
                .config
                .cost
                .any_affordable(&view, &self.visit.candidates),
        }
    }
}
