//! Several mission tokens over one mission: the scale-out mode's token per region.

use rand_core::Rng;

use crate::{FailureReport, MissionToken, RobotId, TaskId, TokenError};

/// The most tokens a [`TokenSet`] may hold.
pub const MAX_TOKENS: usize = 1 << 20;

/// A set of mission tokens that partition one mission's robots and tasks: every robot and
/// every task belongs to exactly one token (say, one per region of the world).
///
/// Each token keeps the guarantees of [`MissionToken`]; the set extends them across tokens:
///
/// - a task is in exactly one token, so it is claimed at most once in the whole mission;
/// - a robot acts only on its own token: it claims only that token's tasks, and when it
///   fails, Algorithm 2 runs on that token, so the tasks it held return to the token that owns
///   them (and only that token is re-issued);
/// - a task added later ([`add_task`](Self::add_task)) must be new to every token.
///
/// Operations are routed by robot or task id; a refused one returns a [`TokenError`] and
/// leaves every token unchanged.
///
/// ```
/// use frta_token::{RobotId, TaskId, TokenSet};
/// use rand_chacha::{ChaCha8Rng, rand_core::SeedableRng};
///
/// let mut rng = ChaCha8Rng::seed_from_u64(1);
/// let mut set = TokenSet::new([
///     (vec![RobotId(0), RobotId(1)], vec![TaskId(0), TaskId(1)]),
///     (vec![RobotId(2)], vec![TaskId(2)]),
/// ])?;
/// let r = set.issue_random(0, &mut rng)?;
/// set.claim(r, TaskId(1))?;
/// assert!(set.claim(r, TaskId(2)).is_err()); // task 2 belongs to the other token
/// let report = set.handle_failure(r, &mut rng)?;
/// assert_eq!(report.released, vec![TaskId(1)]);
/// assert_eq!(set.token_of_task(TaskId(1))?, 0); // back in the token that owns it
/// set.check_invariants()?;
/// # Ok::<(), frta_token::TokenError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TokenSet {
    tokens: Vec<MissionToken>,
    /// `(robot, token)` sorted by robot.
    robot_owner: Vec<(RobotId, u32)>,
    /// `(task, token)` sorted by task.
    task_owner: Vec<(TaskId, u32)>,
}

impl TokenSet {
    /// One fresh token per `(robots, tasks)` part.
    ///
    /// # Errors
    /// [`TokenError::DuplicateRobot`] or [`TokenError::DuplicateTask`] if a robot or a task
    /// is in two parts (or twice in one); [`TokenError::TooManyTokens`] past [`MAX_TOKENS`].
    pub fn new(
        parts: impl IntoIterator<Item = (Vec<RobotId>, Vec<TaskId>)>,
    ) -> Result<Self, TokenError> {
        let mut tokens = Vec::new();
        for (robots, tasks) in parts {
            if tokens.len() == MAX_TOKENS {
                return Err(TokenError::TooManyTokens(MAX_TOKENS));
            }
            tokens.push(MissionToken::new(robots, tasks)?);
        }
        Self::from_tokens(tokens)
    }

    /// The set of existing tokens, in any state; checks that they share no robot and no task.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn from_tokens(tokens: Vec<MissionToken>) -> Result<Self, TokenError> {
        if tokens.len() > MAX_TOKENS {
            return Err(TokenError::TooManyTokens(MAX_TOKENS));
        }
        let mut robot_owner: Vec<(RobotId, u32)> = Vec::new();
        let mut task_owner: Vec<(TaskId, u32)> = Vec::new();
        for (k, t) in tokens.iter().enumerate() {
            robot_owner.extend(t.robots().iter().map(|&r| (r, k as u32)));
            task_owner.extend(t.tasks().iter().map(|&x| (x, k as u32)));
        }
        robot_owner.sort_unstable();
        task_owner.sort_unstable();
        if let Some(w) = robot_owner.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(TokenError::DuplicateRobot(w[0].0));
        }
        if let Some(w) = task_owner.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(TokenError::DuplicateTask(w[0].0));
        }
        Ok(TokenSet {
            tokens,
            robot_owner,
            task_owner,
        })
    }

    /// The tokens, by index.
    #[must_use]
    pub fn tokens(&self) -> &[MissionToken] {
        &self.tokens
    }

    /// The tokens, given back.
    #[must_use]
    pub fn into_tokens(self) -> Vec<MissionToken> {
        self.tokens
    }

    /// The number of tokens.
    #[must_use]
    pub fn len(&self) -> usize {
        self.tokens.len()
    }

    /// Whether the set has no token.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.tokens.is_empty()
    }

    /// The index of the token robot `r` belongs to.
    ///
    /// # Errors
    /// [`TokenError::UnknownRobot`].
    pub fn token_of_robot(&self, r: RobotId) -> Result<usize, TokenError> {
        self.robot_owner
            .binary_search_by_key(&r, |e| e.0)
            .map(|k| self.robot_owner[k].1 as usize)
            .map_err(|_| TokenError::UnknownRobot(r))
    }

    /// The index of the token that owns task `t`.
    ///
    /// # Errors
    /// [`TokenError::UnknownTask`].
    pub fn token_of_task(&self, t: TaskId) -> Result<usize, TokenError> {
        self.task_owner
            .binary_search_by_key(&t, |e| e.0)
            .map(|k| self.task_owner[k].1 as usize)
            .map_err(|_| TokenError::UnknownTask(t))
    }

    fn token_mut(&mut self, k: usize) -> Result<&mut MissionToken, TokenError> {
        let n = self.tokens.len();
        self.tokens.get_mut(k).ok_or(TokenError::NoSuchToken {
            index: k,
            tokens: n,
        })
    }

    /// Token `k`'s base station issues it to a uniformly random unvisited robot.
    ///
    /// # Errors
    /// [`TokenError::NoSuchToken`], and as [`MissionToken::issue_random`].
    pub fn issue_random(&mut self, k: usize, rng: &mut dyn Rng) -> Result<RobotId, TokenError> {
        self.token_mut(k)?.issue_random(rng)
    }

    /// Token `k`'s holder hands it to a uniformly random unvisited robot of the same token.
    ///
    /// # Errors
    /// [`TokenError::NoSuchToken`], and as [`MissionToken::hand_over_random`].
    pub fn hand_over_random(&mut self, k: usize, rng: &mut dyn Rng) -> Result<RobotId, TokenError> {
        self.token_mut(k)?.hand_over_random(rng)
    }

    /// Robot `r`, holding its token, claims task `t` of the same token.
    ///
    /// # Errors
    /// [`TokenError::ForeignTask`] if `t` belongs to another token; as
    /// [`MissionToken::claim`].
    pub fn claim(&mut self, r: RobotId, t: TaskId) -> Result<(), TokenError> {
        let k = self.token_of_robot(r)?;
        if self.token_of_task(t)? != k {
            return Err(TokenError::ForeignTask { task: t, robot: r });
        }
        self.tokens[k].claim(r, t)
    }

    /// Ends robot `r`'s visit of its token (Algorithm 1 lines 14-19).
    ///
    /// # Errors
    /// As [`MissionToken::finish_visit`].
    pub fn finish_visit(&mut self, r: RobotId, available: bool) -> Result<bool, TokenError> {
        let k = self.token_of_robot(r)?;
        self.tokens[k].finish_visit(r, available)
    }

    /// Marks task `t` completed in the token that owns it.
    ///
    /// # Errors
    /// As [`MissionToken::mark_completed`].
    pub fn mark_completed(&mut self, t: TaskId) -> Result<(), TokenError> {
        let k = self.token_of_task(t)?;
        self.tokens[k].mark_completed(t)
    }

    /// Algorithm 2 on robot `r`'s token: `r` failed, its uncompleted tasks return to that
    /// token, whose base station re-issues it if `r` held it.
    ///
    /// # Errors
    /// As [`MissionToken::handle_failure`].
    pub fn handle_failure(
        &mut self,
        r: RobotId,
        rng: &mut dyn Rng,
    ) -> Result<FailureReport, TokenError> {
        let k = self.token_of_robot(r)?;
        self.tokens[k].handle_failure(r, rng)
    }

    /// Token `k`'s base station adds a task that has just become known.
    ///
    /// # Errors
    /// [`TokenError::DuplicateTask`] if any token already has `t`; [`TokenError::NoSuchToken`].
    pub fn add_task(&mut self, k: usize, t: TaskId) -> Result<(), TokenError> {
        let at = match self.task_owner.binary_search_by_key(&t, |e| e.0) {
            Ok(_) => return Err(TokenError::DuplicateTask(t)),
            Err(at) => at,
        };
        self.token_mut(k)?.add_task(t)?;
        self.task_owner.insert(at, (t, k as u32));
        Ok(())
    }

    /// Expires task `t` (its deadline passed) in the token that owns it; returns the robot
    /// that had claimed it, if any.
    ///
    /// # Errors
    /// As [`MissionToken::expire_task`].
    pub fn expire_task(&mut self, t: TaskId) -> Result<Option<RobotId>, TokenError> {
        let k = self.token_of_task(t)?;
        self.tokens[k].expire_task(t)
    }

    /// Unallocated tasks over every token.
    #[must_use]
    pub fn num_unallocated(&self) -> usize {
        self.tokens.iter().map(MissionToken::num_unallocated).sum()
    }

    /// Messages over every token.
    #[must_use]
    pub fn messages(&self) -> u64 {
        self.tokens.iter().map(MissionToken::messages).sum()
    }

    /// Checks every token's invariants and the set's own: robots and tasks partitioned, the
    /// owner indices agreeing with the tokens, every claimant a robot of the claiming token.
    ///
    /// # Errors
    /// [`TokenError::Inconsistent`] naming what disagrees, or the first token's error.
    pub fn check_invariants(&self) -> Result<(), TokenError> {
        for t in &self.tokens {
            t.check_invariants()?;
        }
        let rebuilt = Self::from_tokens(self.tokens.clone())
            .map_err(|e| TokenError::Inconsistent(format!("tokens overlap: {e}")))?;
        if rebuilt.robot_owner != self.robot_owner || rebuilt.task_owner != self.task_owner {
            return Err(TokenError::Inconsistent(
                "the owner index disagrees with the tokens".into(),
            ));
        }
        for (k, token) in self.tokens.iter().enumerate() {
            for &t in token.tasks() {
                if let Some(r) = token.claimant(t)?
                    && self.token_of_robot(r)? != k
                {
                    return Err(TokenError::Inconsistent(format!(
                        "{t} of token {k} is claimed by {r} of another token"
                    )));
                }
            }
        }
        Ok(())
    }
}
