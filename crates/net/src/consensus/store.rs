//! The stations' Raft storage, in memory: the log, the vote, and a state machine that hands
//! every applied proposal (a batch of the base station's inputs) to the station's loop, in
//! log order. The inputs are the state, so the log is kept whole: no snapshot is built
//! (`SnapshotPolicy::Never`), and a station that is behind is sent the entries it lacks.

use std::collections::BTreeMap;
use std::fmt::Debug;
use std::io::Cursor;
use std::ops::RangeBounds;
use std::sync::{Arc, Mutex, PoisonError};

use openraft::storage::{LogState, RaftLogReader, RaftSnapshotBuilder, Snapshot};
use openraft::{
    Entry, EntryPayload, LogId, OptionalSend, RaftStorage, SnapshotMeta, StorageError,
    StorageIOError, StoredMembership, Vote,
};
use serde::{Deserialize, Serialize};

use super::{CommittedIndex, NodeId, Proposal, TypeConfig};

/// What has been applied: where it stands in the log, and the proposals not yet taken.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(super) struct Machine {
    pub(super) last_applied: Option<LogId<NodeId>>,
    pub(super) membership: StoredMembership<NodeId, openraft::EmptyNode>,
    /// The proposals applied and not yet taken by the station's loop.
    #[serde(skip)]
    pub(super) fresh: std::collections::VecDeque<(u64, Proposal)>,
}

#[derive(Debug, Default)]
struct Inner {
    log: BTreeMap<u64, Entry<TypeConfig>>,
    last_purged: Option<LogId<NodeId>>,
    vote: Option<Vote<NodeId>>,
    committed: Option<LogId<NodeId>>,
    machine: Machine,
    snapshot: Option<(SnapshotMeta<NodeId, openraft::EmptyNode>, Vec<u8>)>,
    snapshots: u64,
}

/// The in-memory store, shared by the Raft core and the station's reader.
#[derive(Debug, Clone, Default)]
pub(super) struct Store {
    inner: Arc<Mutex<Inner>>,
}

impl Store {
    fn with<T>(&self, f: impl FnOnce(&mut Inner) -> T) -> T {
        // A panic elsewhere cannot leave the store half-written: every update is one
        // assignment under the lock.
        let mut g = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        f(&mut g)
    }

    /// The proposals applied since the last call.
    pub(super) fn take_applied(&self) -> Vec<(u64, Proposal)> {
        self.with(|i| i.machine.fresh.drain(..).collect())
    }
}

fn encode_err(e: &serde_json::Error) -> StorageError<NodeId> {
    StorageIOError::read_state_machine(e).into()
}

impl RaftLogReader<TypeConfig> for Store {
    async fn try_get_log_entries<RB: RangeBounds<u64> + Clone + Debug + OptionalSend>(
        &mut self,
        range: RB,
    ) -> Result<Vec<Entry<TypeConfig>>, StorageError<NodeId>> {
        Ok(self.with(|i| i.log.range(range).map(|(_, e)| e.clone()).collect()))
    }
}

impl RaftSnapshotBuilder<TypeConfig> for Store {
    async fn build_snapshot(&mut self) -> Result<Snapshot<TypeConfig>, StorageError<NodeId>> {
        let (machine, n) = self.with(|i| {
            i.snapshots += 1;
            (i.machine.clone(), i.snapshots)
        });
        let data = serde_json::to_vec(&machine).map_err(|e| encode_err(&e))?;
        let meta = SnapshotMeta {
            last_log_id: machine.last_applied,
            last_membership: machine.membership.clone(),
            snapshot_id: format!("{:?}-{n}", machine.last_applied.map(|l| l.index)),
        };
        self.with(|i| i.snapshot = Some((meta.clone(), data.clone())));
        Ok(Snapshot {
            meta,
            snapshot: Box::new(Cursor::new(data)),
        })
    }
}

impl RaftStorage<TypeConfig> for Store {
    type LogReader = Self;
    type SnapshotBuilder = Self;

    async fn get_log_state(&mut self) -> Result<LogState<TypeConfig>, StorageError<NodeId>> {
        Ok(self.with(|i| {
            let last = i
                .log
                .values()
                .next_back()
                .map(|e| e.log_id)
                .or(i.last_purged);
            LogState {
                last_purged_log_id: i.last_purged,
                last_log_id: last,
            }
        }))
    }

    async fn save_vote(&mut self, vote: &Vote<NodeId>) -> Result<(), StorageError<NodeId>> {
        self.with(|i| i.vote = Some(*vote));
        Ok(())
    }

    async fn read_vote(&mut self) -> Result<Option<Vote<NodeId>>, StorageError<NodeId>> {
        Ok(self.with(|i| i.vote))
    }

    async fn save_committed(
        &mut self,
        committed: Option<LogId<NodeId>>,
    ) -> Result<(), StorageError<NodeId>> {
        self.with(|i| i.committed = committed);
        Ok(())
    }

    async fn read_committed(&mut self) -> Result<Option<LogId<NodeId>>, StorageError<NodeId>> {
        Ok(self.with(|i| i.committed))
    }

    async fn get_log_reader(&mut self) -> Self::LogReader {
        self.clone()
    }

    async fn append_to_log<I>(&mut self, entries: I) -> Result<(), StorageError<NodeId>>
    where
        I: IntoIterator<Item = Entry<TypeConfig>> + OptionalSend,
    {
        self.with(|i| {
            for e in entries {
                i.log.insert(e.log_id.index, e);
            }
        });
        Ok(())
    }

    async fn delete_conflict_logs_since(
        &mut self,
        log_id: LogId<NodeId>,
    ) -> Result<(), StorageError<NodeId>> {
        self.with(|i| {
            i.log.split_off(&log_id.index);
        });
        Ok(())
    }

    async fn purge_logs_upto(&mut self, log_id: LogId<NodeId>) -> Result<(), StorageError<NodeId>> {
        self.with(|i| {
            i.last_purged = i.last_purged.max(Some(log_id));
            i.log = i.log.split_off(&(log_id.index + 1));
        });
        Ok(())
    }

    async fn last_applied_state(
        &mut self,
    ) -> Result<
        (
            Option<LogId<NodeId>>,
            StoredMembership<NodeId, openraft::EmptyNode>,
        ),
        StorageError<NodeId>,
    > {
        Ok(self.with(|i| (i.machine.last_applied, i.machine.membership.clone())))
    }

    async fn apply_to_state_machine(
        &mut self,
        entries: &[Entry<TypeConfig>],
    ) -> Result<Vec<CommittedIndex>, StorageError<NodeId>> {
        Ok(self.with(|i| {
            entries
                .iter()
                .map(|e| {
                    i.machine.last_applied = Some(e.log_id);
                    match &e.payload {
                        EntryPayload::Blank => {}
                        EntryPayload::Normal(p) => {
                            i.machine.fresh.push_back((e.log_id.index, p.clone()));
                        }
                        EntryPayload::Membership(m) => {
                            i.machine.membership = StoredMembership::new(Some(e.log_id), m.clone());
                        }
                    }
                    CommittedIndex(e.log_id.index)
                })
                .collect()
        }))
    }

    async fn get_snapshot_builder(&mut self) -> Self::SnapshotBuilder {
        self.clone()
    }

    async fn begin_receiving_snapshot(
        &mut self,
    ) -> Result<Box<Cursor<Vec<u8>>>, StorageError<NodeId>> {
        Ok(Box::new(Cursor::new(Vec::new())))
    }

    async fn install_snapshot(
        &mut self,
        meta: &SnapshotMeta<NodeId, openraft::EmptyNode>,
        snapshot: Box<Cursor<Vec<u8>>>,
    ) -> Result<(), StorageError<NodeId>> {
        let data = snapshot.into_inner();
        let machine: Machine = serde_json::from_slice(&data).map_err(|e| {
            StorageError::from(StorageIOError::read_snapshot(Some(meta.signature()), &e))
        })?;
        self.with(|i| {
            i.machine = machine;
            i.snapshot = Some((meta.clone(), data));
        });
        Ok(())
    }

    async fn get_current_snapshot(
        &mut self,
    ) -> Result<Option<Snapshot<TypeConfig>>, StorageError<NodeId>> {
        Ok(self.with(|i| {
            i.snapshot.as_ref().map(|(meta, data)| Snapshot {
                meta: meta.clone(),
                snapshot: Box::new(Cursor::new(data.clone())),
            })
        }))
    }
}
