//! The token's invariants, checked.

use super::{MissionToken, NONE};
use crate::{RobotStatus, TokenError};

impl MissionToken {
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
            if self.expired[k] {
                if claimed || self.completed[k] || self.unallocated.contains(&(k as u32)) {
                    return bad(format!(
                        "{} is expired but claimed, completed or unallocated",
                        self.tasks[k]
                    ));
                }
                continue;
            }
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
}
