//! Robot and task identifiers.

use std::fmt;

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A robot's identifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize), serde(transparent))]
pub struct RobotId(pub u32);

/// A task's identifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize), serde(transparent))]
pub struct TaskId(pub u32);

impl fmt::Display for RobotId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "robot {}", self.0)
    }
}

impl fmt::Display for TaskId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "task {}", self.0)
    }
}

/// Where a robot stands in the token's lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum RobotStatus {
    /// Not yet visited in this round (the holder stays here until its visit ends).
    Unvisited,
    /// Visited in this round.
    Visited,
    /// Cannot afford any remaining task; skipped until Algorithm 2 clears the list.
    Unavailable,
    /// Defunct for good: never receives the token again.
    Failed,
}

impl fmt::Display for RobotStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RobotStatus::Unvisited => "unvisited",
            RobotStatus::Visited => "visited",
            RobotStatus::Unavailable => "unavailable",
            RobotStatus::Failed => "failed",
        })
    }
}

/// The word positions of the two seeded streams that travel with the token (ChaCha's
/// `get_word_pos`), so that whoever holds it draws what one simulator would: the token stream
/// (the next holder, re-issues) and the allocation stream (the allocators' shuffles and
/// accept draws).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Draws {
    /// The token stream's position.
    pub token: u128,
    /// The allocation stream's position.
    pub allocation: u128,
}
