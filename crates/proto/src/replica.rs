//! A station of a replicated base station, as a machine: the rules that keep every copy of
//! the base station's machine the same machine, with no consensus engine in them. A driver
//! (`frta-net`'s Raft glue) tells it whether it leads and in which term, hands it what it
//! hears, proposes the batches it makes and hands back every batch the stations committed,
//! in log order; the machine says what to send.
//!
//! - **Who acts**: only a leader turns what it hears into [`Input`]s; a follower's ears are
//!   the leader's (what it hears is dropped: the leader's batches bring it).
//! - **Propose**: a leader's batch is the inputs heard since its last one, then the time
//!   ([`Input::Timeout`]), encoded once ([`encode_batch`]).
//! - **Apply**: every committed batch is applied, input by input, to this station's copy of
//!   the machine, whoever proposed it.
//! - **Who sends**: the frames and signals applying a batch produced go out only from the
//!   station that proposed it, while it still leads; a proposal that is not committed
//!   (deposed, or cut off from the majority) stops the station acting until it leads again.
//! - **Reconcile**: a station that takes the lead commits [`Input::Leader`] first, then the
//!   machine's view of who is there made true ([`BaseMachine::reconcile`], from the
//!   liveliness the driver finds).
//!
//! ```
//! use std::time::Duration;
//! use frta_proto::base::{BaseMachine, Input};
//! use frta_proto::mission::Mission;
//! use frta_proto::replica::StationMachine;
//! use frta_sim::{Scenario, SimConfig};
//! use frta_token::wire::MissionId;
//!
//! let scenario = Scenario::paper_instance(1)?;
//! let mission = Mission::new(&scenario, SimConfig::static_scenario(), "FRTA", 7, 0, MissionId([2; 16]));
//! let checked = mission.check(None)?;
//! let zero = Duration::ZERO;
//! let base = |k| BaseMachine::new(&mission, checked.scenario(), checked.allocator(), None, zero);
//! let (mut leader, mut follower) = (StationMachine::new(base(0)?, 0), StationMachine::new(base(1)?, 1));
//! assert!(leader.handle_leadership(zero, true, 1)); // it has just taken the lead
//! leader.handle_present(zero, &Default::default());
//! let batch = leader.poll_batch(Duration::from_millis(5))?.expect("a leader proposes");
//! assert_eq!(follower.poll_batch(Duration::from_millis(5))?, None); // a follower does not
//! // The batch committed: both apply it; only its proposer sends what it produced.
//! leader.handle_committed(0, &batch)?;
//! follower.handle_committed(0, &batch)?;
//! assert_eq!(leader.base().state_digest(), follower.base().state_digest());
//! assert!(follower.poll_transmit().is_none());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::{BTreeSet, VecDeque};
use std::time::Duration;

use frta_token::RobotId;

use crate::base::{BaseMachine, Input, Signal, nanos};
use crate::{ProtoError, Transmit};

/// The most inputs one committed batch may hold: a longer one is refused, not applied (a
/// leader's batch holds what it heard in a few milliseconds).
pub const MAX_BATCH_INPUTS: usize = 100_000;

/// A batch of inputs as the stations commit it (postcard).
///
/// # Errors
/// [`ProtoError::Protocol`] if it cannot be written.
pub fn encode_batch(inputs: &[Input]) -> Result<Vec<u8>, ProtoError> {
    postcard::to_allocvec(inputs)
        .map_err(|e| ProtoError::Protocol(format!("a batch of inputs: {e}")))
}

/// The inputs of a committed batch.
///
/// # Errors
/// [`ProtoError::Protocol`] for bytes that are no batch, or one of more than
/// [`MAX_BATCH_INPUTS`] inputs.
pub fn decode_batch(bytes: &[u8]) -> Result<Vec<Input>, ProtoError> {
    let inputs: Vec<Input> = postcard::from_bytes(bytes)
        .map_err(|e| ProtoError::Protocol(format!("a committed batch: {e}")))?;
    if inputs.len() > MAX_BATCH_INPUTS {
        let n = inputs.len();
        return Err(ProtoError::Protocol(format!(
            "a committed batch of {n} inputs: at most {MAX_BATCH_INPUTS}"
        )));
    }
    Ok(inputs)
}

/// One station's copy of the base station's machine and the rules of who acts.
#[derive(Debug, Clone)]
pub struct StationMachine<'a> {
    base: BaseMachine<'a>,
    station: u32,
    /// The term it leads in, while it acts as the leader.
    term: Option<u64>,
    /// What it heard as the leader, not yet proposed.
    pending: Vec<Input>,
    /// The time of the newest input applied.
    applied_at: Option<Duration>,
    outbox: VecDeque<Transmit>,
    signals: VecDeque<Signal>,
}

impl<'a> StationMachine<'a> {
    /// Station `station`'s copy of `base`, following.
    #[must_use]
    pub fn new(base: BaseMachine<'a>, station: u32) -> Self {
        StationMachine {
            base,
            station,
            term: None,
            pending: Vec::new(),
            applied_at: None,
            outbox: VecDeque::new(),
            signals: VecDeque::new(),
        }
    }

    /// Its copy of the machine.
    #[must_use]
    pub fn base(&self) -> &BaseMachine<'a> {
        &self.base
    }

    /// Its copy of the machine, to take its result when it is done.
    pub fn base_mut(&mut self) -> &mut BaseMachine<'a> {
        &mut self.base
    }

    /// Its index among the stations.
    #[must_use]
    pub fn station(&self) -> u32 {
        self.station
    }

    /// The term it acts as the leader in (`None`: it follows, or stopped acting).
    #[must_use]
    pub fn leading(&self) -> Option<u64> {
        self.term
    }

    /// The time of the newest input it applied (a driver's clock never runs behind it).
    #[must_use]
    pub fn applied_at(&self) -> Option<Duration> {
        self.applied_at
    }

    /// What the consensus says at `now`: whether this station leads, in `term`. True when
    /// it has just taken the lead: its [`Input::Leader`] is its next batch's first input, and
    /// the driver hands it who is there ([`Self::handle_present`]) before anything else.
    pub fn handle_leadership(&mut self, now: Duration, leading: bool, term: u64) -> bool {
        if !leading {
            self.term = None;
            self.pending.clear();
            return false;
        }
        if self.term == Some(term) {
            return false;
        }
        self.term = Some(term);
        self.pending.clear();
        self.pending.push(Input::Leader {
            at_ns: nanos(now),
            station: self.station,
            term,
        });
        true
    }

    /// The robots whose liveliness is there at `now`, found by a new leader: the machine's
    /// view made true by the inputs [`BaseMachine::reconcile`] gives.
    pub fn handle_present(&mut self, now: Duration, present: &BTreeSet<RobotId>) {
        if self.term.is_some() {
            let inputs = self.base.reconcile(now, present);
            self.pending.extend(inputs);
        }
    }

    /// A frame heard at `now`: an input when it leads, dropped otherwise.
    pub fn handle_frame(&mut self, now: Duration, key: String, frame: Vec<u8>) {
        if self.term.is_some() {
            let at_ns = nanos(now);
            self.pending.push(Input::Frame { at_ns, key, frame });
        }
    }

    /// A robot's liveliness change seen at `now`: an input when it leads, dropped otherwise.
    pub fn handle_alive(&mut self, now: Duration, robot: RobotId, present: bool) {
        if self.term.is_some() {
            let at_ns = nanos(now);
            self.pending.push(Input::Alive {
                at_ns,
                robot,
                present,
            });
        }
    }

    /// The batch to propose at `now` (what it heard, then the time), when it leads.
    ///
    /// # Errors
    /// [`ProtoError::Protocol`] if the batch cannot be written.
    pub fn poll_batch(&mut self, now: Duration) -> Result<Option<Vec<u8>>, ProtoError> {
        if self.term.is_none() {
            return Ok(None);
        }
        let at_ns = nanos(now);
        self.pending.push(Input::Timeout { at_ns });
        let batch = encode_batch(&self.pending)?;
        self.pending.clear();
        Ok(Some(batch))
    }

    /// Its proposal was not committed (deposed, or cut off from the majority): it stops
    /// acting, and sends nothing, until it leads again.
    pub fn handle_not_committed(&mut self) {
        self.term = None;
        self.pending.clear();
    }

    /// A batch the stations committed, proposed by station `from`: applied to its copy of
    /// the machine; what that produced is kept to send when this station proposed it and
    /// still leads, dropped otherwise.
    ///
    /// # Errors
    /// [`ProtoError::Protocol`] for a batch that cannot be read; the machine's error from an
    /// input.
    pub fn handle_committed(&mut self, from: u64, batch: &[u8]) -> Result<(), ProtoError> {
        let inputs = decode_batch(batch)?;
        let mine = self.term.is_some() && from == u64::from(self.station);
        for input in &inputs {
            self.applied_at = Some(self.applied_at.map_or(input.at(), |t| t.max(input.at())));
            self.base.apply(input)?;
            while let Some(t) = self.base.poll_transmit() {
                if mine {
                    self.outbox.push_back(t);
                }
            }
            while let Some(s) = self.base.poll_signal() {
                if mine {
                    self.signals.push_back(s);
                }
            }
        }
        Ok(())
    }

    /// The next frame to publish.
    pub fn poll_transmit(&mut self) -> Option<Transmit> {
        self.outbox.pop_front()
    }

    /// The next process to signal.
    pub fn poll_signal(&mut self) -> Option<Signal> {
        self.signals.pop_front()
    }

    /// When its copy of the machine next needs the time.
    #[must_use]
    pub fn poll_timeout(&self) -> Option<Duration> {
        self.base.poll_timeout()
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;
    use std::time::Duration;

    use frta_sim::{Scenario, SimConfig};
    use frta_token::RobotId;
    use frta_token::wire::MissionId;

    use super::*;
    use crate::mission::Mission;

    fn mission() -> Mission {
        let mut s = Scenario::paper_instance(1).expect("instance 1");
        s.robots.truncate(2);
        s.tasks.truncate(3);
        Mission::new(
            &s,
            SimConfig::static_scenario(),
            "FRTA",
            7,
            0,
            MissionId([5; 16]),
        )
    }

    const MS: Duration = Duration::from_millis(1);

    /// Who acts, who sends: a follower turns nothing it hears into inputs and proposes
    /// nothing; both copies apply the leader's batch and stay the same machine; only the
    /// proposer, while it leads, sends what applying it produced; a proposal that was not
    /// committed stops the station acting.
    #[test]
    fn only_the_leader_acts_and_only_the_proposer_sends() {
        let m = mission();
        let checked = m.check(None).expect("checked");
        let base = || {
            BaseMachine::new(
                &m,
                checked.scenario(),
                checked.allocator(),
                None,
                Duration::ZERO,
            )
            .expect("machine")
        };
        let (mut a, mut b) = (
            StationMachine::new(base(), 0),
            StationMachine::new(base(), 1),
        );
        assert!(a.handle_leadership(MS, true, 1));
        assert!(
            !a.handle_leadership(MS, true, 1),
            "the same term is no new lead"
        );
        assert!(!b.handle_leadership(MS, false, 1));
        let team: BTreeSet<RobotId> = checked
            .scenario()
            .robots
            .iter()
            .map(|r| RobotId(r.id))
            .collect();
        a.handle_present(2 * MS, &team);
        for r in &team {
            b.handle_alive(2 * MS, *r, true);
        }
        assert_eq!(
            b.poll_batch(3 * MS).expect("encodes"),
            None,
            "a follower proposes nothing"
        );
        let batch = a
            .poll_batch(3 * MS)
            .expect("encodes")
            .expect("the leader proposes");
        let inputs = decode_batch(&batch).expect("decodes");
        assert!(matches!(
            inputs[0],
            Input::Leader {
                station: 0,
                term: 1,
                ..
            }
        ));
        assert_eq!(
            inputs.len(),
            2 + team.len(),
            "its lead, who is there, the time"
        );
        for s in [&mut a, &mut b] {
            s.handle_committed(0, &batch).expect("applied");
        }
        assert_eq!(a.base().state_digest(), b.base().state_digest());
        assert_eq!(a.applied_at(), Some(3 * MS));
        // Time passes to the team's settling: the leader announces, the follower is silent.
        let mut sent = 0;
        for t in 4..400 {
            let now = Duration::from_millis(t);
            if let Some(batch) = a.poll_batch(now).expect("encodes") {
                a.handle_committed(0, &batch).expect("applied");
                b.handle_committed(0, &batch).expect("applied");
            }
            sent += std::iter::from_fn(|| a.poll_transmit()).count();
            assert!(b.poll_transmit().is_none() && b.poll_signal().is_none());
        }
        assert!(sent > 0, "the leader sent the mission's frames");
        assert_eq!(a.base().state_digest(), b.base().state_digest());
        // Deposed: nothing more is proposed or sent until it leads again.
        a.handle_not_committed();
        assert_eq!(a.leading(), None);
        assert_eq!(
            a.poll_batch(Duration::from_millis(401)).expect("encodes"),
            None
        );
        let late = encode_batch(&[Input::Timeout {
            at_ns: 1_400_000_000,
        }])
        .expect("encodes");
        a.handle_committed(0, &late).expect("applied");
        assert!(
            a.poll_transmit().is_none(),
            "a station that lost the lead sends nothing"
        );
    }

    #[test]
    fn a_batch_that_is_no_batch_is_refused() {
        assert!(matches!(
            decode_batch(&[0xff; 7]),
            Err(ProtoError::Protocol(_))
        ));
        let long = vec![Input::Timeout { at_ns: 1 }; MAX_BATCH_INPUTS + 1];
        let bytes = encode_batch(&long).expect("encodes");
        assert!(matches!(decode_batch(&bytes), Err(ProtoError::Protocol(_))));
    }
}
