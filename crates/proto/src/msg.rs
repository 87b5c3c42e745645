//! The control messages between the base station and the robots (everything but the token's
//! envelope), sealed in frames of their own kind ([`frta_token::wire::seal`]).

use std::collections::BTreeMap;

pub use frta_sim::remote::{Claim, Motion};
use frta_token::wire::{Key, MissionId, WireError, open, seal};
use frta_token::{RobotId, TaskId};
use serde::{Deserialize, Serialize};

/// A control message: its mission, the sender's epoch, what it says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Control {
    /// The mission it belongs to.
    pub mission: MissionId,
    /// The epoch its sender is in.
    pub epoch: u32,
    /// The sender's count of its control messages: a receiver refuses one not above the
    /// last it took on the same key (a replay).
    pub seq: u64,
    /// What it says.
    pub message: Message,
}

impl Control {
    /// The sealed frame, authenticated under `key` when given.
    ///
    /// # Errors
    /// [`WireError`] when it cannot be written.
    pub fn to_frame(&self, key: Option<&Key>) -> Result<Vec<u8>, WireError> {
        seal(self, key)
    }

    /// Reads a sealed frame.
    ///
    /// # Errors
    /// [`WireError`] for anything that is not a well-formed, authentic control frame.
    pub fn from_frame(frame: &[u8], key: Option<&Key>) -> Result<Self, WireError> {
        open(frame, key)
    }
}

/// What the token does in a lockstep tick's visit phase (the simulator's own).
pub use frta_sim::remote::Action;

/// A robot's body after a tick, and whether it worked in it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionReport {
    /// Whether it worked this tick (alive with resource left).
    pub worked: bool,
    /// Position, resource, odometry, the completion, the need of a heading.
    pub motion: Motion,
}

/// A node's counts, cumulative since it started.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NodeStats {
    /// Token envelopes published (first sends and resends).
    pub transmissions: u64,
    /// Of which resends after a missing acknowledgement.
    pub retransmissions: u64,
    /// Transmissions dropped on purpose at the sender (`--drop`).
    pub dropped: u64,
    /// Frames refused, by reason ([`frta_token::wire::Refusal::reason`]).
    pub refused: BTreeMap<String, u64>,
    /// Hand-over times (publish to acknowledgement), ms, not reported before.
    pub hops_ms: Vec<f64>,
}

impl NodeStats {
    /// A frame refused for `reason`, counted.
    pub fn refuse(&mut self, reason: &str) {
        *self.refused.entry(reason.to_owned()).or_default() += 1;
    }
}

/// The visit a robot made: its token after it, and what it claimed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VisitReport {
    /// The token's envelope after the visit (the robot's frame: `seq` of the envelope it
    /// received).
    pub frame: Vec<u8>,
    /// The claims.
    pub claims: Vec<Claim>,
    /// Allocator evaluations of the visit.
    pub evaluations: u64,
    /// Wall time inside the allocator, ns.
    pub runtime_ns: u64,
}

/// The messages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Message {
    /// Base station, lockstep: tick `tick` begins. `completed`: the completions of the tick
    /// before (the holder records them in its token); `failed`: the robots failed at this
    /// tick's start (the holder applies Algorithm 2); `headings`: wander headings drawn.
    Tick {
        /// The tick.
        tick: u32,
        /// Completions of the tick before.
        completed: Vec<TaskId>,
        /// Robots failed now.
        failed: Vec<RobotId>,
        /// `(robot, heading)`.
        headings: Vec<(RobotId, f64)>,
        /// The token's action.
        action: Action,
    },
    /// Base station, lockstep: every robot steps its body.
    Move {
        /// The tick.
        tick: u32,
    },
    /// Base station: the mission has ended; robots stop.
    End,
    /// Base station: the current epoch (in the header) and every failed robot.
    Epoch {
        /// The failed robots.
        failed: Vec<RobotId>,
        /// The tasks they completed, as the base station counted them: a holder marks them
        /// in its token before Algorithm 2 releases the rest (its token has not seen them).
        completed: Vec<TaskId>,
        /// Whom the token was re-issued to when this epoch began (`None`: it was not), for
        /// the record: robots go by `last_reissue` and `seen_seq`.
        reissued_to: Option<RobotId>,
        /// The latest epoch that began with a re-issue (0: none): a token of an older epoch
        /// is superseded, whoever holds it (the base station may have re-issued from a copy
        /// older than a hand-over it missed), and is dropped, never carried into this epoch.
        last_reissue: u32,
        /// The highest token sequence number the base station has seen on the wire: a
        /// sender whose receiver failed stops resending once the base station has seen its
        /// hand-over (it then re-issues the token, or the token went on).
        seen_seq: u64,
    },
    /// A receiver: it holds the token's envelope `seq`.
    Ack {
        /// The receiver.
        robot: RobotId,
        /// The envelope's sequence number.
        seq: u64,
    },
    /// A robot, lockstep: its visit of tick `tick`.
    Visited {
        /// The robot.
        robot: RobotId,
        /// The tick.
        tick: u32,
        /// The visit.
        visit: VisitReport,
    },
    /// A robot, lockstep: its motion of tick `tick`.
    Moved {
        /// The robot.
        robot: RobotId,
        /// The tick.
        tick: u32,
        /// Its body.
        motion: MotionReport,
        /// Its counts.
        stats: NodeStats,
    },
    /// A robot, free-running: what happened since its last report.
    Report {
        /// The robot.
        robot: RobotId,
        /// Its own tick count.
        tick: u32,
        /// Every task it has completed, in order (a report lost or reordered loses none;
        /// the base station counts each once).
        completed: Vec<TaskId>,
        /// Its body now.
        motion: MotionReport,
        /// A visit since the last report.
        visit: Option<VisitReport>,
        /// Every claim it has made, in order (the base station records those its visit
        /// reports, lost on the way, did not bring).
        claims: Vec<Claim>,
        /// Its counts.
        stats: NodeStats,
    },
}
