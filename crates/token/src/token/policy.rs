//! Who receives the token next.

use rand_core::Rng;

use super::uniform_index;
use crate::RobotId;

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
