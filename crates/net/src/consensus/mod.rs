//! The replicated base station's consensus: N stations (3 or 5 for fault tolerance) keep one
//! Raft log ([`openraft`] 0.9), its RPCs carried over zenoh as queries on
//! `frta/<mission>/raft/<k>` and authenticated with the mission's key. A [`Replica`] is one
//! station's share: whether it leads and in which term ([`Replica::leadership`]), a
//! proposal committed ([`Replica::propose`]), and every committed proposal in log order
//! ([`Replica::take_applied`]). [`crate::replica`] commits the base station's inputs through
//! it and applies them to every station's copy of the machine.
//!
//! Why not elect by liveliness alone: under a partition each side sees the other's liveliness
//! go, exactly as if it had crashed, so both sides would elect a leader and both would declare
//! the other side's robots failed and re-issue the token. Raft's majority quorum lets at most
//! one side (the one with a majority of stations) commit anything; the other side's leader,
//! unable to commit, never acts.
//!
//! The replica's own I/O is zenoh queries; its clock is openraft's (tokio's), on a runtime
//! of its own, so the process's loop stays synchronous: [`Replica::propose`] blocks until the
//! proposal is committed or the bound passes.

mod network;
mod store;

use std::collections::BTreeSet;
use std::io::Cursor;
use std::sync::Arc;
use std::time::Duration;

use frta_token::wire::Key;
use openraft::{Config, Raft, ServerState};
use serde::{Deserialize, Serialize};

use crate::NetError;
use store::Store;

/// A station's id in the Raft group: its index, 0 to N - 1.
pub type NodeId = u64;

/// The most stations a team may have.
pub const MAX_STATIONS: u32 = 7;

/// Raft's heartbeat, ms: how often the leader tells the followers it is there.
pub const RAFT_HEARTBEAT_MS: u64 = 50;

/// The shortest election timeout, ms (a follower that hears no leader this long, and up to
/// [`RAFT_ELECTION_MAX_MS`], stands for election).
pub const RAFT_ELECTION_MIN_MS: u64 = 150;

/// The longest election timeout, ms.
pub const RAFT_ELECTION_MAX_MS: u64 = 300;

/// The most log entries one replication RPC carries (each a batch of the base station's inputs).
pub const MAX_ENTRIES_PER_RPC: u64 = 16;

/// A proposal: bytes of the base station's (a batch of its machine's inputs), and the
/// station that proposed them (the one that acts on them).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Proposal {
    /// The proposing station.
    pub from: NodeId,
    /// What it proposed.
    pub bytes: Vec<u8>,
}

impl std::fmt::Display for Proposal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} bytes from station {}", self.bytes.len(), self.from)
    }
}

/// What applying a proposal gives: its index in the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommittedIndex(pub u64);

openraft::declare_raft_types!(
    /// The stations' Raft types: node ids are station indices, nodes need no address (the
    /// keys name them), entries carry a [`Proposal`].
    pub TypeConfig:
        D = Proposal,
        R = CommittedIndex,
        NodeId = NodeId,
        Node = openraft::EmptyNode,
        SnapshotData = Cursor<Vec<u8>>,
);

/// Who leads, as one station sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Leadership {
    /// The leader, if one is known.
    pub leader: Option<NodeId>,
    /// The term this station is in.
    pub term: u64,
    /// Whether this station leads.
    pub leading: bool,
}

/// One station's share of the replicated state.
pub struct Replica {
    runtime: tokio::runtime::Runtime,
    raft: Raft<TypeConfig>,
    store: Store,
    station: NodeId,
}

impl std::fmt::Debug for Replica {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Replica")
            .field("station", &self.station)
            .field("leadership", &self.leadership())
            .finish_non_exhaustive()
    }
}

fn raft_error(e: impl std::fmt::Display) -> NetError {
    NetError::Protocol(format!("raft: {e}"))
}

impl Replica {
    /// Station `station` of `stations`, over `session`, its RPCs under `prefix` (the
    /// mission's key prefix) and sealed with `key`. Every station starts the group with the
    /// same members (the first to win an election leads; the others' starts are refused by
    /// Raft as already done).
    ///
    /// # Errors
    /// [`NetError::InvalidParameter`] for a station outside 0..stations or more than
    /// [`MAX_STATIONS`]; [`NetError::Protocol`] when Raft or zenoh refuse to start.
    pub fn start(
        session: &zenoh::Session,
        prefix: &str,
        key: Option<Key>,
        station: NodeId,
        stations: u32,
    ) -> Result<Self, NetError> {
        if stations == 0 || stations > MAX_STATIONS || station >= u64::from(stations) {
            return Err(NetError::InvalidParameter {
                name: "stations",
                reason: format!("station {station} of {stations} (1..={MAX_STATIONS} stations)"),
            });
        }
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("frta-raft")
            .enable_time()
            .build()
            .map_err(|e| NetError::io("starting the stations' runtime", e))?;
        let config = Config {
            cluster_name: prefix.to_owned(),
            heartbeat_interval: RAFT_HEARTBEAT_MS,
            election_timeout_min: RAFT_ELECTION_MIN_MS,
            election_timeout_max: RAFT_ELECTION_MAX_MS,
            max_payload_entries: MAX_ENTRIES_PER_RPC,
            // Every station applies every entry to its own copy of the machine: the log is
            // kept whole (a mission's inputs), never compacted into a snapshot.
            snapshot_policy: openraft::SnapshotPolicy::Never,
            ..Config::default()
        }
        .validate()
        .map_err(raft_error)?;
        let store = Store::default();
        let (log, machine) = openraft::storage::Adaptor::new(store.clone());
        let net = network::Network {
            session: session.clone(),
            prefix: prefix.to_owned(),
            key: key.clone(),
        };
        let raft = runtime
            .block_on(Raft::new(station, Arc::new(config), net, log, machine))
            .map_err(raft_error)?;
        let rpc = network::rpc_key(prefix, station);
        network::serve(session, &rpc, raft.clone(), key, runtime.handle().clone())
            .map_err(NetError::Zenoh)?;
        let members: BTreeSet<NodeId> = (0..u64::from(stations)).collect();
        // Refused (already started, by this station or through another's log) is fine.
        let _ = runtime.block_on(raft.initialize(members));
        Ok(Replica {
            runtime,
            raft,
            store,
            station,
        })
    }

    /// This station's index.
    #[must_use]
    pub fn station(&self) -> NodeId {
        self.station
    }

    /// Who leads, as this station sees it now.
    #[must_use]
    pub fn leadership(&self) -> Leadership {
        let m = self.raft.metrics().borrow().clone();
        Leadership {
            leader: m.current_leader,
            term: m.current_term,
            leading: m.state == ServerState::Leader,
        }
    }

    /// Commits `bytes` as this station's proposal and returns its index in the log, waiting
    /// at most `bound`.
    ///
    /// # Errors
    /// [`NetError::Protocol`] when this station does not lead (any more) or the proposal could
    /// not be committed (no majority reachable); [`NetError::Timeout`] past `bound`.
    pub fn propose(&self, bytes: Vec<u8>, bound: Duration) -> Result<u64, NetError> {
        let write = self.raft.client_write(Proposal {
            from: self.station,
            bytes,
        });
        let done = self
            .runtime
            .block_on(async { tokio::time::timeout(bound, write).await });
        match done {
            Err(_) => Err(NetError::Timeout {
                what: "a majority of stations to commit".into(),
                ms: bound.as_millis() as u64,
            }),
            Ok(Err(e)) => Err(raft_error(e)),
            Ok(Ok(r)) => Ok(r.log_id.index),
        }
    }

    /// Every proposal applied since the last call, in log order, with its index.
    #[must_use]
    pub fn take_applied(&self) -> Vec<(u64, Proposal)> {
        self.store.take_applied()
    }

    /// Waits at most `bound` for this station to apply the log up to `index`.
    ///
    /// # Errors
    /// [`NetError::Timeout`] past `bound`.
    pub fn wait_applied(&self, index: u64, bound: Duration) -> Result<(), NetError> {
        let wait = self.raft.wait(Some(bound));
        self.runtime
            .block_on(wait.applied_index_at_least(Some(index), "applied"))
            .map(|_| ())
            .map_err(|_| NetError::Timeout {
                what: format!("station {} to apply index {index}", self.station),
                ms: bound.as_millis() as u64,
            })
    }

    /// Stops this station's share (its queryable goes with the session).
    pub fn shutdown(self) {
        let _ = self.runtime.block_on(self.raft.shutdown());
    }
}
