//! The mission token: its state and queries (this file), Algorithm 1's visit operations
//! (`visit`), Algorithm 2's failure handling (`failure`), next-holder policies (`policy`) and
//! the invariant check (`invariants`).

use std::collections::BTreeSet;

use crate::{RobotId, RobotStatus, TaskId, TokenError};

mod failure;
mod invariants;
mod policy;
#[cfg(feature = "serde")]
mod serde_impl;
mod visit;

pub use failure::FailureReport;
pub(crate) use frta_rng::uniform_index;
pub use policy::{NextHolderPolicy, SmallestId, UniformRandom};

const NONE: u32 = u32::MAX;

/// The mission token passed among robots (spec §4, Algorithm 1 lines 14-22, and §5,
/// Algorithm 2).
///
/// It holds the visited (V), unvisited (U) and unavailable (X) lists, which always partition
/// the alive robots, the failed robots, the unallocated tasks in token order, which robot
/// claimed which task, which claimed tasks are completed, the current holder and the count of
/// exchanged messages.
///
/// Every operation checks its preconditions first and refuses with a [`TokenError`], leaving
/// the token unchanged, if it would break an invariant.
///
/// ```
/// use frta_token::{MissionToken, RobotId, TaskId};
/// let mut k = MissionToken::new([RobotId(1), RobotId(2)], [TaskId(10), TaskId(11)])?;
/// k.issue(RobotId(1))?;                       // the base station hands out the token
/// k.claim(RobotId(1), TaskId(11))?;           // robot 1 takes task 11
/// k.finish_visit(RobotId(1), true)?;          // visited, still available
/// k.hand_over(RobotId(2))?;                   // one more message
/// assert!(k.claim(RobotId(2), TaskId(11)).is_err()); // never two robots on one task
/// assert_eq!(k.messages(), 2);
/// assert_eq!(k.unallocated().collect::<Vec<_>>(), vec![TaskId(10)]);
/// # Ok::<(), frta_token::TokenError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MissionToken {
    pub(crate) robots: Vec<RobotId>,
    /// `(id, index)` sorted by id.
    robot_index: Vec<(RobotId, u32)>,
    pub(crate) status: Vec<RobotStatus>,
    unvisited: Vec<u32>,
    /// The ids of `unvisited`, in the same order (what next-holder policies see).
    unvisited_ids: Vec<RobotId>,
    /// Position of each robot in `unvisited`, or `NONE`.
    pos_u: Vec<u32>,
    visited: Vec<u32>,
    unavailable: Vec<u32>,
    failed: Vec<u32>,
    pub(crate) tasks: Vec<TaskId>,
    task_index: Vec<(TaskId, u32)>,
    /// Claimant of each task (robot index) or `NONE`.
    pub(crate) claims: Vec<u32>,
    pub(crate) completed: Vec<bool>,
    /// Tasks whose deadline passed before completion: neither unallocated nor claimable.
    pub(crate) expired: Vec<bool>,
    unallocated: BTreeSet<u32>,
    pub(crate) holder: Option<u32>,
    /// Whether the holder's visit has ended (it may then hand over).
    pub(crate) holder_done: bool,
    pub(crate) messages: u64,
    pub(crate) rounds: u64,
}

impl MissionToken {
    /// A token with every robot unvisited, every task unallocated and no holder.
    ///
    /// # Errors
    /// [`TokenError::DuplicateRobot`] or [`TokenError::DuplicateTask`].
    ///
    /// # Complexity
    /// O(p log p + m log m) for `p` robots and `m` tasks.
    pub fn new(
        robots: impl IntoIterator<Item = RobotId>,
        tasks: impl IntoIterator<Item = TaskId>,
    ) -> Result<Self, TokenError> {
        let robots: Vec<RobotId> = robots.into_iter().collect();
        let tasks: Vec<TaskId> = tasks.into_iter().collect();
        let mut robot_index: Vec<(RobotId, u32)> = robots
            .iter()
            .enumerate()
            .map(|(i, r)| (*r, i as u32))
            .collect();
        robot_index.sort_unstable();
        if let Some(w) = robot_index.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(TokenError::DuplicateRobot(w[0].0));
        }
        let mut task_index: Vec<(TaskId, u32)> = tasks
            .iter()
            .enumerate()
            .map(|(i, t)| (*t, i as u32))
            .collect();
        task_index.sort_unstable();
        if let Some(w) = task_index.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(TokenError::DuplicateTask(w[0].0));
        }
        let p = robots.len();
        let m = tasks.len();
        Ok(Self {
            robots: robots.clone(),
            robot_index,
            status: vec![RobotStatus::Unvisited; p],
            unvisited: (0..p as u32).collect(),
            unvisited_ids: robots.clone(),
            pos_u: (0..p as u32).collect(),
            // Full capacity up front: moving robots between lists never allocates.
            visited: Vec::with_capacity(p),
            unavailable: Vec::with_capacity(p),
            failed: Vec::with_capacity(p),
            tasks,
            task_index,
            claims: vec![NONE; m],
            completed: vec![false; m],
            expired: vec![false; m],
            unallocated: (0..m as u32).collect(),
            holder: None,
            holder_done: false,
            messages: 0,
            rounds: 0,
        })
    }

    fn ri(&self, r: RobotId) -> Result<u32, TokenError> {
        self.robot_index
            .binary_search_by_key(&r, |e| e.0)
            .map(|k| self.robot_index[k].1)
            .map_err(|_| TokenError::UnknownRobot(r))
    }

    fn ti(&self, t: TaskId) -> Result<u32, TokenError> {
        self.task_index
            .binary_search_by_key(&t, |e| e.0)
            .map(|k| self.task_index[k].1)
            .map_err(|_| TokenError::UnknownTask(t))
    }

    fn ids<'a>(&'a self, v: &'a [u32]) -> impl ExactSizeIterator<Item = RobotId> + 'a {
        v.iter().map(|&i| self.robots[i as usize])
    }

    // --- list upkeep ------------------------------------------------------------------

    pub(super) fn remove_from_lists(&mut self, i: u32) {
        match self.status[i as usize] {
            RobotStatus::Unvisited => {
                let p = self.pos_u[i as usize] as usize;
                self.unvisited.swap_remove(p);
                self.unvisited_ids.swap_remove(p);
                if let Some(&moved) = self.unvisited.get(p) {
                    self.pos_u[moved as usize] = p as u32;
                }
                self.pos_u[i as usize] = NONE;
            }
            RobotStatus::Visited => self.visited.retain(|&x| x != i),
            RobotStatus::Unavailable => self.unavailable.retain(|&x| x != i),
            RobotStatus::Failed => self.failed.retain(|&x| x != i),
        }
    }

    pub(super) fn push_unvisited(&mut self, i: u32) {
        self.pos_u[i as usize] = self.unvisited.len() as u32;
        self.unvisited.push(i);
        self.unvisited_ids.push(self.robots[i as usize]);
        self.status[i as usize] = RobotStatus::Unvisited;
    }

    // --- queries -------------------------------------------------------------------------

    /// Every robot, in construction order.
    #[must_use]
    pub fn robots(&self) -> &[RobotId] {
        &self.robots
    }

    /// Every task, in token order (construction order).
    #[must_use]
    pub fn tasks(&self) -> &[TaskId] {
        &self.tasks
    }

    /// The robot holding the token (during its visit and until it hands over), if any.
    #[must_use]
    pub fn holder(&self) -> Option<RobotId> {
        self.holder.map(|i| self.robots[i as usize])
    }

    /// Whether the holder's visit has ended, so that it may hand over.
    #[must_use]
    pub fn visit_done(&self) -> bool {
        self.holder.is_some() && self.holder_done
    }

    /// A robot's status.
    ///
    /// # Errors
    /// [`TokenError::UnknownRobot`].
    pub fn status(&self, r: RobotId) -> Result<RobotStatus, TokenError> {
        Ok(self.status[self.ri(r)? as usize])
    }

    /// The unvisited robots (U), in no particular but deterministic order.
    pub fn unvisited(&self) -> impl ExactSizeIterator<Item = RobotId> + '_ {
        self.ids(&self.unvisited)
    }

    /// The robots visited in this round (V), in visit order.
    pub fn visited(&self) -> impl ExactSizeIterator<Item = RobotId> + '_ {
        self.ids(&self.visited)
    }

    /// The unavailable robots (X), in the order they became unavailable.
    pub fn unavailable(&self) -> impl ExactSizeIterator<Item = RobotId> + '_ {
        self.ids(&self.unavailable)
    }

    /// The failed robots, in failure order.
    pub fn failed(&self) -> impl ExactSizeIterator<Item = RobotId> + '_ {
        self.ids(&self.failed)
    }

    /// Number of robots that have not failed.
    #[must_use]
    pub fn num_alive(&self) -> usize {
        self.robots.len() - self.failed.len()
    }

    /// The unallocated tasks, in token order.
    pub fn unallocated(&self) -> impl ExactSizeIterator<Item = TaskId> + '_ {
        self.unallocated.iter().map(|&i| self.tasks[i as usize])
    }

    /// The unallocated tasks as positions in [`tasks`](Self::tasks), in token order (no id
    /// look-up needed by callers that keep their tasks in the same order).
    pub fn unallocated_positions(&self) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.unallocated.iter().map(|&i| i as usize)
    }

    /// Number of unallocated tasks.
    #[must_use]
    pub fn num_unallocated(&self) -> usize {
        self.unallocated.len()
    }

    /// Which robot claimed `t`, if any.
    ///
    /// # Errors
    /// [`TokenError::UnknownTask`].
    pub fn claimant(&self, t: TaskId) -> Result<Option<RobotId>, TokenError> {
        let c = self.claims[self.ti(t)? as usize];
        Ok((c != NONE).then(|| self.robots[c as usize]))
    }

    /// Whether `t` is completed.
    ///
    /// # Errors
    /// [`TokenError::UnknownTask`].
    pub fn is_completed(&self, t: TaskId) -> Result<bool, TokenError> {
        Ok(self.completed[self.ti(t)? as usize])
    }

    /// The tasks `r` claimed (completed or not), in token order.
    ///
    /// # Errors
    /// [`TokenError::UnknownRobot`].
    ///
    /// # Complexity
    /// O(m).
    pub fn claims_of(&self, r: RobotId) -> Result<Vec<TaskId>, TokenError> {
        let i = self.ri(r)?;
        Ok(self
            .claims
            .iter()
            .enumerate()
            .filter(|(_, c)| **c == i)
            .map(|(k, _)| self.tasks[k])
            .collect())
    }

    /// Exchanged messages: every time a robot received the token (the base station's issue
    /// and re-issues included). Equals the number of visits.
    #[must_use]
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Completed passing rounds (times the unvisited list was refilled).
    #[must_use]
    pub fn rounds(&self) -> u64 {
        self.rounds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Fixed(u64);
    impl rand_core::TryRng for Fixed {
        type Error = core::convert::Infallible;
        fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
            Ok(self.0 as u32)
        }
        fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
            Ok(self.0)
        }
        fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
            dst.fill(0);
            Ok(())
        }
    }

    #[test]
    fn uniform_index_covers_the_range() {
        assert_eq!(uniform_index(10, &mut Fixed(0)), 0);
        assert_eq!(uniform_index(10, &mut Fixed(u64::MAX)), 9);
        assert_eq!(uniform_index(10, &mut Fixed(u64::MAX / 2)), 4);
        assert_eq!(uniform_index(1, &mut Fixed(12345)), 0);
    }

    #[test]
    fn removal_keeps_positions_consistent() {
        let mut k = MissionToken::new((0..5).map(RobotId), []).expect("distinct");
        k.mark_failed(RobotId(1)).expect("alive");
        k.mark_unavailable(RobotId(4)).expect("alive");
        k.check_invariants().expect("consistent");
        assert_eq!(k.unvisited().len(), 3);
        k.reset_round();
        assert_eq!(k.unvisited().len(), 4);
        k.check_invariants().expect("consistent");
    }
}
