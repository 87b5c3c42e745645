//! What an allocator returns.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use frta_token::TaskId;

/// One task taken on a visit.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Pick {
    /// The task.
    pub task: TaskId,
    /// The capability with which it was taken (the fuzzy `C` for FRTA, FIA and IFIS; the
    /// linear `k` for SAL, LAL and FCFS): its reward under the simulator's own-capability
    /// reading (`frta_sim::Reward::Own`); by default the simulator rewards every algorithm on
    /// one yardstick instead (spec §7).
    pub capability: f64,
    /// Its resource cost `r` (Eq. 4) in ticks, from where the robot will be when it starts it.
    pub cost: u32,
}

/// The ordered picks of one visit: the robot does them in this order.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Selection {
    /// The picks, in execution order.
    pub picks: Vec<Pick>,
}

impl Selection {
    /// An empty selection.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Empties it, keeping its buffer.
    pub fn clear(&mut self) {
        self.picks.clear();
    }

    /// Whether nothing was picked.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.picks.is_empty()
    }

    /// Number of picks.
    #[must_use]
    pub fn len(&self) -> usize {
        self.picks.len()
    }

    /// Total resource committed.
    #[must_use]
    pub fn total_cost(&self) -> u64 {
        self.picks.iter().map(|p| u64::from(p.cost)).sum()
    }

    /// Whether `task` was picked.
    #[must_use]
    pub fn contains(&self, task: TaskId) -> bool {
        self.picks.iter().any(|p| p.task == task)
    }

    /// The picked task ids, in order.
    pub fn tasks(&self) -> impl Iterator<Item = TaskId> + '_ {
        self.picks.iter().map(|p| p.task)
    }
}
