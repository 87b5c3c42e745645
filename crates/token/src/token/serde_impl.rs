//! Serialisation of the token as plain parts (feature `serde`), validated on the way in.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::NONE;
use crate::{MissionToken, RobotId, RobotStatus, TaskId, TokenError};

#[derive(Serialize, Deserialize)]
pub(crate) struct RobotPart {
    pub(crate) id: RobotId,
    pub(crate) status: RobotStatus,
}

/// A task in human-readable formats (JSON): the default fields left out.
#[derive(Serialize, Deserialize)]
pub(crate) struct TaskPart {
    pub(crate) id: TaskId,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) claimed_by: Option<RobotId>,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) completed: bool,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) expired: bool,
}

/// A task in binary formats (postcard, bincode): every field, always, because a format that
/// does not describe itself cannot tell a left-out field from the next one.
#[derive(Serialize, Deserialize)]
pub(crate) struct TaskPartBinary {
    id: TaskId,
    claimed_by: Option<RobotId>,
    completed: bool,
    expired: bool,
}

impl From<TaskPart> for TaskPartBinary {
    fn from(t: TaskPart) -> Self {
        TaskPartBinary {
            id: t.id,
            claimed_by: t.claimed_by,
            completed: t.completed,
            expired: t.expired,
        }
    }
}

impl From<TaskPartBinary> for TaskPart {
    fn from(t: TaskPartBinary) -> Self {
        TaskPart {
            id: t.id,
            claimed_by: t.claimed_by,
            completed: t.completed,
            expired: t.expired,
        }
    }
}

#[derive(Serialize, Deserialize)]
pub(crate) struct Parts<T = TaskPart> {
    pub(crate) robots: Vec<RobotPart>,
    pub(crate) tasks: Vec<T>,
    pub(crate) unvisited: Vec<RobotId>,
    pub(crate) visited: Vec<RobotId>,
    pub(crate) unavailable: Vec<RobotId>,
    pub(crate) failed: Vec<RobotId>,
    pub(crate) holder: Option<RobotId>,
    pub(crate) visit_done: bool,
    pub(crate) messages: u64,
    pub(crate) rounds: u64,
}

impl Serialize for MissionToken {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let parts = Parts {
            robots: self
                .robots
                .iter()
                .zip(&self.status)
                .map(|(&id, &status)| RobotPart { id, status })
                .collect(),
            tasks: self
                .tasks
                .iter()
                .enumerate()
                .map(|(k, &id)| TaskPart {
                    id,
                    claimed_by: self.claimant(id).ok().flatten(),
                    completed: self.completed[k],
                    expired: self.expired[k],
                })
                .collect(),
            unvisited: self.unvisited().collect(),
            visited: self.visited().collect(),
            unavailable: self.unavailable().collect(),
            failed: self.failed().collect(),
            holder: self.holder(),
            visit_done: self.holder_done,
            messages: self.messages,
            rounds: self.rounds,
        };
        if s.is_human_readable() {
            parts.serialize(s)
        } else {
            parts.map_tasks(TaskPartBinary::from).serialize(s)
        }
    }
}

impl<T> Parts<T> {
    fn map_tasks<U>(self, f: impl FnMut(T) -> U) -> Parts<U> {
        Parts {
            robots: self.robots,
            tasks: self.tasks.into_iter().map(f).collect(),
            unvisited: self.unvisited,
            visited: self.visited,
            unavailable: self.unavailable,
            failed: self.failed,
            holder: self.holder,
            visit_done: self.visit_done,
            messages: self.messages,
            rounds: self.rounds,
        }
    }
}

impl<'de> Deserialize<'de> for MissionToken {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let parts = if d.is_human_readable() {
            Parts::<TaskPart>::deserialize(d)?
        } else {
            Parts::<TaskPartBinary>::deserialize(d)?.map_tasks(TaskPart::from)
        };
        MissionToken::from_parts(parts).map_err(serde::de::Error::custom)
    }
}

impl MissionToken {
    /// Rebuilds a token from its parts (used by deserialisation), validating everything.
    pub(crate) fn from_parts(parts: Parts) -> Result<Self, TokenError> {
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
            if t.expired {
                k.expired[j] = true;
                k.unallocated.remove(&(j as u32));
            }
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
