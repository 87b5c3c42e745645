//! Algorithm 2: a robot fails, its tasks are released, the token is re-issued.

use rand_core::Rng;

use super::{MissionToken, NONE, NextHolderPolicy, UniformRandom};
use crate::{RobotId, RobotStatus, TaskId, TokenError};

/// What [`MissionToken::handle_failure`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FailureReport {
    /// The failed robot's uncompleted tasks, now unallocated again, in token order.
    pub released: Vec<TaskId>,
    /// Whether the failed robot held the token.
    pub was_holder: bool,
    /// Where the base station re-issued the token, if it had to and could.
    pub reissued_to: Option<RobotId>,
}

impl MissionToken {
    // --- Algorithm 2 -----------------------------------------------------------------------

    /// Marks `r` failed for good: it leaves every list and never receives the token again.
    /// If it held the token, nobody holds it now (the base station must re-issue it). Its
    /// claims stay until [`release_tasks_of`](Self::release_tasks_of). Returns whether it held
    /// the token.
    ///
    /// # Errors
    /// [`TokenError::UnknownRobot`], [`TokenError::RobotFailed`] if it already failed.
    pub fn mark_failed(&mut self, r: RobotId) -> Result<bool, TokenError> {
        let i = self.ri(r)?;
        if self.status[i as usize] == RobotStatus::Failed {
            return Err(TokenError::RobotFailed(r));
        }
        self.remove_from_lists(i);
        self.status[i as usize] = RobotStatus::Failed;
        self.failed.push(i);
        let was_holder = self.holder == Some(i);
        if was_holder {
            self.holder = None;
            self.holder_done = false;
        }
        Ok(was_holder)
    }

    /// The base station adds a task that has just become known (it arrived): unallocated, at
    /// the end of the token's order. Robots see it at their next visit.
    ///
    /// # Errors
    /// [`TokenError::DuplicateTask`] if the token already has a task with this id.
    ///
    /// # Complexity
    /// O(m) for `m` tasks (the id index stays sorted).
    pub fn add_task(&mut self, t: TaskId) -> Result<(), TokenError> {
        let at = match self.task_index.binary_search_by_key(&t, |e| e.0) {
            Ok(_) => return Err(TokenError::DuplicateTask(t)),
            Err(at) => at,
        };
        let k = self.tasks.len() as u32;
        self.task_index.insert(at, (t, k));
        self.tasks.push(t);
        self.claims.push(NONE);
        self.completed.push(false);
        self.expired.push(false);
        self.unallocated.insert(k);
        Ok(())
    }

    /// Task `t` passed its deadline uncompleted: it leaves the token (neither unallocated nor
    /// claimed any more, never claimable); its claimant, if any, drops it. Returns the
    /// claimant it had.
    ///
    /// # Errors
    /// [`TokenError::UnknownTask`], [`TokenError::AlreadyCompleted`],
    /// [`TokenError::TaskExpired`].
    pub fn expire_task(&mut self, t: TaskId) -> Result<Option<RobotId>, TokenError> {
        let k = self.ti(t)? as usize;
        if self.completed[k] {
            return Err(TokenError::AlreadyCompleted(t));
        }
        if self.expired[k] {
            return Err(TokenError::TaskExpired(t));
        }
        let by = (self.claims[k] != NONE).then(|| self.robots[self.claims[k] as usize]);
        self.claims[k] = NONE;
        self.unallocated.remove(&(k as u32));
        self.expired[k] = true;
        Ok(by)
    }

    /// Whether task `t` has expired.
    ///
    /// # Errors
    /// [`TokenError::UnknownTask`].
    pub fn is_expired(&self, t: TaskId) -> Result<bool, TokenError> {
        Ok(self.expired[self.ti(t)? as usize])
    }

    /// Releases one claimed, uncompleted task of an alive robot (a full reshuffle after a
    /// failure, spec Q9): it is unallocated again.
    ///
    /// # Errors
    /// [`TokenError::UnknownTask`], [`TokenError::NotClaimed`],
    /// [`TokenError::AlreadyCompleted`].
    pub fn release_task(&mut self, t: TaskId) -> Result<(), TokenError> {
        let k = self.ti(t)? as usize;
        if self.claims[k] == NONE || self.completed[k] {
            return Err(if self.completed[k] {
                TokenError::AlreadyCompleted(t)
            } else {
                TokenError::NotClaimed(t)
            });
        }
        self.claims[k] = NONE;
        self.unallocated.insert(k as u32);
        Ok(())
    }

    /// Returns the failed robot's uncompleted claimed tasks to the unallocated set (Algorithm 2
    /// lines 2-3); completed tasks stay completed. Returns them in token order.
    ///
    /// # Errors
    /// [`TokenError::UnknownRobot`], [`TokenError::NotFailed`].
    pub fn release_tasks_of(&mut self, r: RobotId) -> Result<Vec<TaskId>, TokenError> {
        let i = self.ri(r)?;
        if self.status[i as usize] != RobotStatus::Failed {
            return Err(TokenError::NotFailed(r));
        }
        let mut out = Vec::new();
        for k in 0..self.tasks.len() {
            if self.claims[k] == i && !self.completed[k] {
                self.claims[k] = NONE;
                self.unallocated.insert(k as u32);
                out.push(self.tasks[k]);
            }
        }
        Ok(out)
    }

    /// Resets the passing round (Algorithm 2 lines 4-5): X = ∅, V = ∅, U = every alive robot.
    pub fn reset_round(&mut self) {
        let mut v = std::mem::take(&mut self.visited);
        let mut x = std::mem::take(&mut self.unavailable);
        for &i in v.iter().chain(&x) {
            self.push_unvisited(i);
        }
        v.clear();
        x.clear();
        self.visited = v;
        self.unavailable = x;
    }

    /// Algorithm 2 in one call: mark `r` failed, release its uncompleted tasks, reset the
    /// round, and if it held the token let the base station re-issue it to a uniformly random
    /// alive robot (one message).
    ///
    /// # Errors
    /// As [`mark_failed`](Self::mark_failed); nothing changes on error.
    pub fn handle_failure(
        &mut self,
        r: RobotId,
        rng: &mut dyn Rng,
    ) -> Result<FailureReport, TokenError> {
        self.handle_failure_with(r, &UniformRandom, rng)
    }

    /// [`handle_failure`](Self::handle_failure) with the re-issue target chosen by `policy`.
    ///
    /// # Errors
    /// As [`mark_failed`](Self::mark_failed); nothing changes on error. A policy choosing
    /// outside U leaves the token un-issued (no holder) rather than failing half-way.
    pub fn handle_failure_with(
        &mut self,
        r: RobotId,
        policy: &dyn NextHolderPolicy,
        rng: &mut dyn Rng,
    ) -> Result<FailureReport, TokenError> {
        let was_holder = self.mark_failed(r)?;
        let released = self.release_tasks_of(r)?;
        self.reset_round();
        let reissued_to = if was_holder && !self.unvisited.is_empty() {
            self.issue_with(policy, rng).ok()
        } else {
            None
        };
        Ok(FailureReport {
            released,
            was_holder,
            reissued_to,
        })
    }
}
