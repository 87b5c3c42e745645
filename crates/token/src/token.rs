//! The mission token.

use std::collections::BTreeSet;

use rand_core::Rng;

use crate::{RobotId, RobotStatus, TaskId, TokenError};

const NONE: u32 = u32::MAX;

/// Chooses the next holder among the unvisited robots.
pub trait NextHolderPolicy {
    /// Picks one of `unvisited` (never empty when called). Randomness, if any, comes from
    /// `rng`.
    fn choose(&self, unvisited: &[RobotId], rng: &mut dyn Rng) -> RobotId;
}

/// The paper's policy (and `one-of` in the NetLogo model of Schwarzrock et al.): uniformly at random.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UniformRandom;

impl NextHolderPolicy for UniformRandom {
    fn choose(&self, unvisited: &[RobotId], rng: &mut dyn Rng) -> RobotId {
        unvisited[uniform_index(unvisited.len(), rng)]
    }
}

/// The unvisited robot with the smallest id: a deterministic policy for tests and studies.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SmallestId;

impl NextHolderPolicy for SmallestId {
    fn choose(&self, unvisited: &[RobotId], _rng: &mut dyn Rng) -> RobotId {
        unvisited.iter().copied().min().unwrap_or(RobotId(0))
    }
}

pub(crate) use frta_rng::uniform_index;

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

    // --- Algorithm 1 -----------------------------------------------------------------------

    fn active_holder(&self, r: RobotId) -> Result<u32, TokenError> {
        let i = self.ri(r)?;
        if self.holder == Some(i) && !self.holder_done {
            Ok(i)
        } else {
            Err(TokenError::NotHolder {
                robot: r,
                holder: self.holder(),
            })
        }
    }

    /// The holder `r` claims task `t` (Algorithm 1 line 13).
    ///
    /// # Errors
    /// [`TokenError::NotHolder`] unless `r` holds the token and its visit is open;
    /// [`TokenError::UnknownTask`]; [`TokenError::AlreadyClaimed`].
    pub fn claim(&mut self, r: RobotId, t: TaskId) -> Result<(), TokenError> {
        self.claim_all(r, &[t])
    }

    /// The holder `r` claims every task of `ts`, all or nothing.
    ///
    /// # Errors
    /// As [`claim`](Self::claim), plus [`TokenError::DuplicateTask`] if `ts` repeats a task.
    pub fn claim_all(&mut self, r: RobotId, ts: &[TaskId]) -> Result<(), TokenError> {
        let i = self.active_holder(r)?;
        // Check everything first (no allocation: a visit claims a handful of tasks), then
        // apply, so a refused claim leaves the token unchanged.
        for (n, &t) in ts.iter().enumerate() {
            let k = self.ti(t)?;
            let c = self.claims[k as usize];
            if c != NONE {
                return Err(TokenError::AlreadyClaimed {
                    task: t,
                    by: self.robots[c as usize],
                });
            }
            if ts[..n].contains(&t) {
                return Err(TokenError::DuplicateTask(t));
            }
        }
        for &t in ts {
            let k = self.ti(t)?;
            self.claims[k as usize] = i;
            self.unallocated.remove(&k);
        }
        Ok(())
    }

    /// Marks claimed task `t` completed (the simulator's call when execution ends).
    ///
    /// # Errors
    /// [`TokenError::UnknownTask`], [`TokenError::NotClaimed`],
    /// [`TokenError::AlreadyCompleted`].
    pub fn mark_completed(&mut self, t: TaskId) -> Result<(), TokenError> {
        let k = self.ti(t)? as usize;
        if self.claims[k] == NONE {
            return Err(TokenError::NotClaimed(t));
        }
        if self.completed[k] {
            return Err(TokenError::AlreadyCompleted(t));
        }
        self.completed[k] = true;
        Ok(())
    }

    fn remove_from_lists(&mut self, i: u32) {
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

    fn push_unvisited(&mut self, i: u32) {
        self.pos_u[i as usize] = self.unvisited.len() as u32;
        self.unvisited.push(i);
        self.unvisited_ids.push(self.robots[i as usize]);
        self.status[i as usize] = RobotStatus::Unvisited;
    }

    /// Ends the holder's visit: U → V (line 14), and V → X if it cannot afford any remaining
    /// task (`available == false`, lines 15-16); then starts a new round if U is empty (lines
    /// 17-19). Returns whether a new round started.
    ///
    /// # Errors
    /// [`TokenError::NotHolder`] unless `r` holds the token with its visit open.
    pub fn finish_visit(&mut self, r: RobotId, available: bool) -> Result<bool, TokenError> {
        let i = self.active_holder(r)?;
        self.remove_from_lists(i);
        if available {
            self.status[i as usize] = RobotStatus::Visited;
            self.visited.push(i);
        } else {
            self.status[i as usize] = RobotStatus::Unavailable;
            self.unavailable.push(i);
        }
        self.holder_done = true;
        Ok(self.start_round_if_done())
    }

    /// Marks an alive robot unavailable (X). For the holder with an open visit this also ends
    /// the visit.
    ///
    /// # Errors
    /// [`TokenError::UnknownRobot`], [`TokenError::RobotFailed`].
    pub fn mark_unavailable(&mut self, r: RobotId) -> Result<(), TokenError> {
        let i = self.ri(r)?;
        match self.status[i as usize] {
            RobotStatus::Failed => Err(TokenError::RobotFailed(r)),
            RobotStatus::Unavailable => Ok(()),
            _ => {
                self.remove_from_lists(i);
                self.status[i as usize] = RobotStatus::Unavailable;
                self.unavailable.push(i);
                if self.holder == Some(i) {
                    self.holder_done = true;
                }
                Ok(())
            }
        }
    }

    /// If U is empty, starts a new round: V = ∅, U = alive robots not in X (lines 17-19).
    /// Returns whether it did.
    pub fn start_round_if_done(&mut self) -> bool {
        if !self.unvisited.is_empty() {
            return false;
        }
        // Move V back to U, keeping V's buffer so that rounds do not allocate.
        let mut v = std::mem::take(&mut self.visited);
        for &i in &v {
            self.push_unvisited(i);
        }
        v.clear();
        self.visited = v;
        self.rounds += 1;
        true
    }

    fn receive(&mut self, i: u32) {
        self.holder = Some(i);
        self.holder_done = false;
        self.messages += 1;
    }

    fn check_receiver(&self, r: RobotId) -> Result<u32, TokenError> {
        let i = self.ri(r)?;
        match self.status[i as usize] {
            RobotStatus::Unvisited => Ok(i),
            status => Err(TokenError::NotUnvisited { robot: r, status }),
        }
    }

    /// Hands the token from the holder, whose visit has ended, to unvisited robot `next`
    /// (lines 20-22): one exchanged message.
    ///
    /// # Errors
    /// [`TokenError::HolderState`] if nobody holds the token (use [`issue`](Self::issue));
    /// [`TokenError::VisitOpen`] if the holder's visit has not ended;
    /// [`TokenError::NotUnvisited`] if `next` is visited, unavailable or failed.
    pub fn hand_over(&mut self, next: RobotId) -> Result<(), TokenError> {
        let Some(h) = self.holder else {
            return Err(TokenError::HolderState(
                "nobody holds the token: the base station must issue it",
            ));
        };
        if !self.holder_done {
            return Err(TokenError::VisitOpen(self.robots[h as usize]));
        }
        let i = self.check_receiver(next)?;
        self.receive(i);
        Ok(())
    }

    /// [`hand_over`](Self::hand_over) to a robot chosen by `policy`; returns it.
    ///
    /// # Errors
    /// As [`hand_over`](Self::hand_over), [`TokenError::NoUnvisited`] if U is empty,
    /// [`TokenError::BadPolicyChoice`] if the policy chose outside U.
    pub fn hand_over_with(
        &mut self,
        policy: &dyn NextHolderPolicy,
        rng: &mut dyn Rng,
    ) -> Result<RobotId, TokenError> {
        let next = self.choose(policy, rng)?;
        self.hand_over(next)?;
        Ok(next)
    }

    /// [`hand_over`](Self::hand_over) to a uniformly random unvisited robot; returns it.
    ///
    /// # Errors
    /// As [`hand_over_with`](Self::hand_over_with).
    pub fn hand_over_random(&mut self, rng: &mut dyn Rng) -> Result<RobotId, TokenError> {
        self.hand_over_with(&UniformRandom, rng)
    }

    fn choose(
        &self,
        policy: &dyn NextHolderPolicy,
        rng: &mut dyn Rng,
    ) -> Result<RobotId, TokenError> {
        if self.unvisited.is_empty() {
            return Err(TokenError::NoUnvisited);
        }
        // Check the holder state before drawing, so a refused call consumes no randomness.
        match self.holder {
            Some(h) if !self.holder_done => {
                return Err(TokenError::VisitOpen(self.robots[h as usize]));
            }
            None => {
                return Err(TokenError::HolderState(
                    "nobody holds the token: the base station must issue it",
                ));
            }
            Some(_) => {}
        }
        let next = policy.choose(&self.unvisited_ids, rng);
        if self.status(next) != Ok(RobotStatus::Unvisited) {
            return Err(TokenError::BadPolicyChoice(next));
        }
        Ok(next)
    }

    /// The base station gives the token to unvisited robot `r` when nobody holds it: at the
    /// start of the mission, or after the holder failed. One exchanged message.
    ///
    /// # Errors
    /// [`TokenError::HolderState`] if someone holds the token;
    /// [`TokenError::NotUnvisited`] if `r` is not unvisited.
    pub fn issue(&mut self, r: RobotId) -> Result<(), TokenError> {
        if self.holder.is_some() {
            return Err(TokenError::HolderState("the token is already held"));
        }
        let i = self.check_receiver(r)?;
        self.receive(i);
        Ok(())
    }

    /// [`issue`](Self::issue) to a uniformly random unvisited robot; returns it.
    ///
    /// # Errors
    /// As [`issue`](Self::issue), [`TokenError::NoUnvisited`] if U is empty.
    pub fn issue_random(&mut self, rng: &mut dyn Rng) -> Result<RobotId, TokenError> {
        self.issue_with(&UniformRandom, rng)
    }

    /// [`issue`](Self::issue) to the unvisited robot `policy` chooses; returns it.
    ///
    /// # Errors
    /// As [`issue`](Self::issue), [`TokenError::NoUnvisited`] if U is empty,
    /// [`TokenError::BadPolicyChoice`] if the policy chose outside U.
    pub fn issue_with(
        &mut self,
        policy: &dyn NextHolderPolicy,
        rng: &mut dyn Rng,
    ) -> Result<RobotId, TokenError> {
        if self.holder.is_some() {
            return Err(TokenError::HolderState("the token is already held"));
        }
        if self.unvisited.is_empty() {
            return Err(TokenError::NoUnvisited);
        }
        let next = policy.choose(&self.unvisited_ids, rng);
        let i = self
            .check_receiver(next)
            .map_err(|_| TokenError::BadPolicyChoice(next))?;
        self.receive(i);
        Ok(next)
    }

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

    /// Checks every invariant; `Err` names the first one broken. O(p + m).
    ///
    /// V, U, X and the failed robots partition the robots and agree with the statuses; the
    /// unallocated set is exactly the unclaimed tasks; completed tasks are claimed; the holder,
    /// if any, is alive and (while its visit is open) unvisited.
    ///
    /// # Errors
    /// [`TokenError::Inconsistent`] describing the broken invariant.
    pub fn check_invariants(&self) -> Result<(), TokenError> {
        let bad = |s: String| Err(TokenError::Inconsistent(s));
        let p = self.robots.len();
        let mut seen = vec![false; p];
        for (list, st) in [
            (&self.unvisited, RobotStatus::Unvisited),
            (&self.visited, RobotStatus::Visited),
            (&self.unavailable, RobotStatus::Unavailable),
            (&self.failed, RobotStatus::Failed),
        ] {
            for &i in list {
                let i = i as usize;
                if i >= p || seen[i] {
                    return bad(format!("robot index {i} listed twice or out of range"));
                }
                seen[i] = true;
                if self.status[i] != st {
                    return bad(format!(
                        "{} is in the {st} list with status {}",
                        self.robots[i], self.status[i]
                    ));
                }
            }
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return bad(format!("{} is in no list", self.robots[i]));
        }
        for (k, &i) in self.unvisited.iter().enumerate() {
            if self.pos_u[i as usize] as usize != k
                || self.unvisited_ids[k] != self.robots[i as usize]
            {
                return bad(format!("stale position of {}", self.robots[i as usize]));
            }
        }
        for k in 0..self.tasks.len() {
            let claimed = self.claims[k] != NONE;
            if claimed == self.unallocated.contains(&(k as u32)) {
                return bad(format!(
                    "{} is both or neither claimed and unallocated",
                    self.tasks[k]
                ));
            }
            if self.completed[k] && !claimed {
                return bad(format!("{} is completed but unclaimed", self.tasks[k]));
            }
            if claimed && self.claims[k] as usize >= p {
                return bad(format!("{} claimed by an unknown robot", self.tasks[k]));
            }
        }
        if let Some(h) = self.holder {
            let st = self.status[h as usize];
            if st == RobotStatus::Failed {
                return bad(format!(
                    "failed {} holds the token",
                    self.robots[h as usize]
                ));
            }
            if !self.holder_done && st != RobotStatus::Unvisited {
                return bad(format!(
                    "{} has an open visit but is {st}",
                    self.robots[h as usize]
                ));
            }
        }
        Ok(())
    }

    /// Rebuilds a token from its parts (used by deserialisation), validating everything.
    #[cfg(feature = "serde")]
    pub(crate) fn from_parts(parts: crate::serde_impl::Parts) -> Result<Self, TokenError> {
        let mut k = Self::new(
            parts.robots.iter().map(|r| r.id),
            parts.tasks.iter().map(|t| t.id),
        )?;
        // Lists in their recorded order.
        k.unvisited.clear();
        k.unvisited_ids.clear();
        k.pos_u.fill(NONE);
        for (i, r) in parts.robots.iter().enumerate() {
            k.status[i] = r.status;
        }
        for id in &parts.unvisited {
            let i = k.ri(*id)?;
            k.pos_u[i as usize] = k.unvisited.len() as u32;
            k.unvisited.push(i);
            k.unvisited_ids.push(*id);
        }
        for (list, ids) in [
            (&mut k.visited, &parts.visited),
            (&mut k.unavailable, &parts.unavailable),
            (&mut k.failed, &parts.failed),
        ] {
            for id in ids {
                let i = k
                    .robot_index
                    .binary_search_by_key(id, |e| e.0)
                    .map(|p| k.robot_index[p].1)
                    .map_err(|_| TokenError::UnknownRobot(*id))?;
                list.push(i);
            }
        }
        for (j, t) in parts.tasks.iter().enumerate() {
            if let Some(c) = t.claimed_by {
                k.claims[j] = k.ri(c)?;
                k.unallocated.remove(&(j as u32));
            }
            k.completed[j] = t.completed;
        }
        k.holder = match parts.holder {
            Some(h) => Some(k.ri(h)?),
            None => None,
        };
        k.holder_done = parts.visit_done;
        k.messages = parts.messages;
        k.rounds = parts.rounds;
        k.check_invariants()?;
        Ok(k)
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
