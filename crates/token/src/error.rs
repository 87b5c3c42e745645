//! The one error type of this crate.

use thiserror::Error;

use crate::{RobotId, RobotStatus, TaskId};

/// An operation the token refused; the token is left unchanged.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum TokenError {
    /// The same robot twice at construction.
    #[error("duplicate {0}")]
    DuplicateRobot(RobotId),
    /// The same task twice at construction (or twice in one claim).
    #[error("duplicate {0}")]
    DuplicateTask(TaskId),
    /// A robot the token does not know.
    #[error("unknown {0}")]
    UnknownRobot(RobotId),
    /// A task the token does not know.
    #[error("unknown {0}")]
    UnknownTask(TaskId),
    /// Acting for a robot that does not hold the token (or whose visit is over).
    #[error("{robot} is not the active holder (holder: {})", holder.map_or_else(|| "none".to_owned(), |h| h.to_string()))]
    NotHolder {
        /// The robot that tried to act.
        robot: RobotId,
        /// The current holder, if any.
        holder: Option<RobotId>,
    },
    /// Claiming a task another robot (or the same one) already claimed.
    #[error("{task} is already claimed by {by}")]
    AlreadyClaimed {
        /// The task.
        task: TaskId,
        /// Its claimant.
        by: RobotId,
    },
    /// Completing a task no robot claimed.
    #[error("{0} is not claimed")]
    NotClaimed(TaskId),
    /// Completing a task twice.
    #[error("{0} is already completed")]
    AlreadyCompleted(TaskId),
    /// Acting on a task that has expired (its deadline passed).
    #[error("{0} has expired")]
    TaskExpired(TaskId),
    /// Handing the token to (or issuing it to) a robot that is not in the unvisited list.
    #[error("cannot hand the token to {robot}: it is {status}")]
    NotUnvisited {
        /// The intended receiver.
        robot: RobotId,
        /// Its status.
        status: RobotStatus,
    },
    /// Handing over while the holder's visit is still open.
    #[error("{0} holds the token and has not finished its visit")]
    VisitOpen(RobotId),
    /// Handing over when nobody holds the token (use `issue`), or issuing while someone does.
    #[error("{0}")]
    HolderState(&'static str),
    /// No robot is in the unvisited list.
    #[error("the unvisited list is empty")]
    NoUnvisited,
    /// Acting on a failed robot (other than releasing its tasks).
    #[error("{0} has failed")]
    RobotFailed(RobotId),
    /// Releasing the tasks of a robot that has not failed.
    #[error("{0} has not failed: only a failed robot's tasks are released")]
    NotFailed(RobotId),
    /// A policy chose a robot outside the unvisited list.
    #[error("the next-holder policy chose {0}, which is not unvisited")]
    BadPolicyChoice(RobotId),
    /// A robot of one token claiming a task of another ([`crate::TokenSet`]).
    #[error("{task} belongs to another token than {robot}'s")]
    ForeignTask {
        /// The task.
        task: TaskId,
        /// The robot.
        robot: RobotId,
    },
    /// A token index past the set's end ([`crate::TokenSet`]).
    #[error("no token {index}: the set has {tokens}")]
    NoSuchToken {
        /// The index asked for.
        index: usize,
        /// The number of tokens.
        tokens: usize,
    },
    /// More tokens than a [`crate::TokenSet`] may hold.
    #[error("more than {0} tokens")]
    TooManyTokens(usize),
    /// A deserialised token whose parts disagree.
    #[error("inconsistent token: {0}")]
    Inconsistent(String),
}
