//! Serialisation of the token as plain parts (feature `serde`), validated on the way in.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::{MissionToken, RobotId, RobotStatus, TaskId};

#[derive(Serialize, Deserialize)]
pub(crate) struct RobotPart {
    pub(crate) id: RobotId,
    pub(crate) status: RobotStatus,
}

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

#[derive(Serialize, Deserialize)]
pub(crate) struct Parts {
    pub(crate) robots: Vec<RobotPart>,
    pub(crate) tasks: Vec<TaskPart>,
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
        parts.serialize(s)
    }
}

impl<'de> Deserialize<'de> for MissionToken {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        MissionToken::from_parts(Parts::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}
