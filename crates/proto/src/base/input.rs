//! The base station's inputs as values. A replicated base station commits them, in order,
//! through its stations' consensus (`frta_net::consensus`); every station applies the same
//! inputs to its own copy of the machine, so every copy is the same machine (state machine
//! replication: the machine is a function of its inputs and the times they carry). Only the
//! station that proposed an input sends the frames and signals it produces.

use std::collections::BTreeSet;
use std::time::Duration;

use frta_token::RobotId;
use serde::{Deserialize, Serialize};

use super::{BaseMachine, Membership};
use crate::ProtoError;
use crate::report::Leader;

/// One input of the base station's machine, with the time it is handled at (nanoseconds
/// on the mission's clock, which a new leader continues).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Input {
    /// [`BaseMachine::handle_frame`].
    Frame {
        /// When, ns.
        at_ns: u64,
        /// The key it came on.
        key: String,
        /// Its bytes.
        frame: Vec<u8>,
    },
    /// [`BaseMachine::handle_alive`].
    Alive {
        /// When, ns.
        at_ns: u64,
        /// The robot.
        robot: RobotId,
        /// Whether its liveliness appeared.
        present: bool,
    },
    /// [`BaseMachine::handle_timeout`].
    Timeout {
        /// When, ns.
        at_ns: u64,
    },
    /// A station took the lead (its first input in its term): the machine notes it and, in
    /// a running mission, announces the epoch at once (the new leader's first heartbeat).
    Leader {
        /// When, ns.
        at_ns: u64,
        /// The station.
        station: u32,
        /// Its Raft term.
        term: u64,
    },
}

impl Input {
    /// The time it carries.
    #[must_use]
    pub fn at(&self) -> Duration {
        let ns = match *self {
            Input::Frame { at_ns, .. }
            | Input::Alive { at_ns, .. }
            | Input::Timeout { at_ns }
            | Input::Leader { at_ns, .. } => at_ns,
        };
        Duration::from_nanos(ns)
    }
}

/// A time as an input carries it.
#[must_use]
pub fn nanos(t: Duration) -> u64 {
    u64::try_from(t.as_nanos()).unwrap_or(u64::MAX)
}

impl BaseMachine<'_> {
    /// Applies `input` (what [`Input`]'s variants name).
    ///
    /// # Errors
    /// As the `handle_*` method it names.
    pub fn apply(&mut self, input: &Input) -> Result<(), ProtoError> {
        let at = input.at();
        let handled = match input {
            Input::Frame { key, frame, .. } => self.handle_frame(at, key, frame),
            Input::Alive { robot, present, .. } => self.handle_alive(at, *robot, *present),
            Input::Timeout { .. } => self.handle_timeout(at),
            Input::Leader { station, term, .. } => return self.take_over(at, *station, *term),
        };
        self.last_input = Some(at);
        handled
    }

    /// The inputs a station that takes the lead commits after its [`Input::Leader`], at
    /// `at`, so that the machine's view of who is there is `present` (the robots whose
    /// liveliness tokens are there now): a change between the last leader's last input and
    /// now was heard by no one who could commit it. A robot the machine has as present and
    /// that is not there is lost; one it still expects and that is there has appeared.
    #[must_use]
    pub fn reconcile(&self, at: Duration, present: &BTreeSet<RobotId>) -> Vec<Input> {
        if self.broken.skip_reconcile {
            return Vec::new();
        }
        let at_ns = nanos(at);
        self.team()
            .into_iter()
            .filter_map(|robot| {
                let there = present.contains(&robot);
                match self.membership(robot)? {
                    Membership::Present if !there => Some(false),
                    Membership::Expected if there => Some(true),
                    _ => None,
                }
                .map(|present| Input::Alive {
                    at_ns,
                    robot,
                    present,
                })
            })
            .collect()
    }

    /// Station `station` leads from `at` in `term`: noted, with the time since the last
    /// input of the leader before (the fail-over), and the epoch announced at once when the
    /// mission runs.
    fn take_over(&mut self, at: Duration, station: u32, term: u64) -> Result<(), ProtoError> {
        let since = self.last_input.filter(|_| !self.tally.leaders.is_empty());
        self.now = self.now.max(at);
        if let Some(last) = since {
            self.tally
                .failovers
                .push(at.saturating_sub(last).as_secs_f64() * 1e3);
        }
        self.tally.leaders.push(Leader {
            tick: self.model.world().tick(),
            station,
            term,
        });
        if self.started.is_some() && !self.is_over() {
            self.announce_epoch()?;
        }
        Ok(())
    }
}
