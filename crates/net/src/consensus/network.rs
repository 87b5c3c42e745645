//! Raft's RPCs over zenoh: each station answers queries on `frta/<mission>/raft/<station>`;
//! a request and its answer are JSON inside a control frame ([`frta_token::wire::seal`]),
//! authenticated with the mission's key when there is one. A station that does not answer
//! within the RPC's time is unreachable (Raft backs off and retries).

use std::time::Duration;

use frta_token::wire::{Key, open, seal};
use openraft::error::{
    InstallSnapshotError, NetworkError, RPCError, RaftError, RemoteError, Unreachable,
};
use openraft::network::{RPCOption, RaftNetwork, RaftNetworkFactory};
use openraft::raft::{
    AppendEntriesRequest, AppendEntriesResponse, InstallSnapshotRequest, InstallSnapshotResponse,
    VoteRequest, VoteResponse,
};
use openraft::{AnyError, EmptyNode, Raft};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use zenoh::Wait;

use super::{NodeId, TypeConfig};

/// One RPC.
#[derive(Debug, Serialize, Deserialize)]
#[serde(bound = "")]
enum Rpc {
    Append(AppendEntriesRequest<TypeConfig>),
    Vote(VoteRequest<NodeId>),
    Snapshot(InstallSnapshotRequest<TypeConfig>),
}

/// The key station `k` answers on.
pub(super) fn rpc_key(prefix: &str, k: NodeId) -> String {
    format!("{prefix}/raft/{k}")
}

fn frame<T: Serialize>(value: &T, key: Option<&Key>) -> Result<Vec<u8>, String> {
    let json = serde_json::to_vec(value).map_err(|e| e.to_string())?;
    seal(&json, key).map_err(|e| e.to_string())
}

fn unframe<T: DeserializeOwned>(bytes: &[u8], key: Option<&Key>) -> Result<T, String> {
    let json: Vec<u8> = open(bytes, key).map_err(|e| e.to_string())?;
    serde_json::from_slice(&json).map_err(|e| e.to_string())
}

/// Answers the RPCs addressed to this station, on the runtime of `handle`.
///
/// # Errors
/// zenoh's, as text, when the queryable cannot be declared.
pub(super) fn serve(
    session: &zenoh::Session,
    rpc_key: &str,
    raft: Raft<TypeConfig>,
    key: Option<Key>,
    handle: tokio::runtime::Handle,
) -> Result<(), String> {
    session
        .declare_queryable(rpc_key)
        .callback(move |query| {
            let (raft, key) = (raft.clone(), key.clone());
            handle.spawn(async move {
                let Some(payload) = query.payload().map(|p| p.to_bytes().into_owned()) else {
                    return;
                };
                // A frame that does not open (another mission's key, garbage) gets no answer.
                let Ok(rpc) = unframe::<Rpc>(&payload, key.as_ref()) else {
                    return;
                };
                let answer = match rpc {
                    Rpc::Append(r) => frame(&raft.append_entries(r).await, key.as_ref()),
                    Rpc::Vote(r) => frame(&raft.vote(r).await, key.as_ref()),
                    Rpc::Snapshot(r) => frame(&raft.install_snapshot(r).await, key.as_ref()),
                };
                if let Ok(bytes) = answer {
                    let _ = query.reply(query.key_expr().clone(), bytes).await;
                }
            });
        })
        .background()
        .wait()
        .map_err(|e| e.to_string())
}

/// Makes a client per target station.
#[derive(Clone)]
pub(super) struct Network {
    pub(super) session: zenoh::Session,
    pub(super) prefix: String,
    pub(super) key: Option<Key>,
}

impl RaftNetworkFactory<TypeConfig> for Network {
    type Network = Client;

    async fn new_client(&mut self, target: NodeId, _node: &EmptyNode) -> Client {
        Client {
            net: self.clone(),
            target,
        }
    }
}

/// The RPCs to one station.
pub(super) struct Client {
    net: Network,
    target: NodeId,
}

type Rpcs<E> = RPCError<NodeId, EmptyNode, RaftError<NodeId, E>>;

impl Client {
    /// Sends `rpc` and reads the answer: the remote's result, or why there is none.
    async fn call<T: DeserializeOwned, E: std::error::Error + DeserializeOwned>(
        &self,
        rpc: Rpc,
        ttl: Duration,
    ) -> Result<T, Rpcs<E>> {
        let unreachable = |e: String| RPCError::Unreachable(Unreachable::new(&AnyError::error(e)));
        let bytes = frame(&rpc, self.net.key.as_ref())
            .map_err(|e| RPCError::Network(NetworkError::new(&AnyError::error(e))))?;
        let key = rpc_key(&self.net.prefix, self.target);
        let replies = self
            .net
            .session
            .get(&key)
            .payload(bytes)
            .timeout(ttl)
            .await
            .map_err(|e| unreachable(e.to_string()))?;
        let reply = replies
            .recv_async()
            .await
            .map_err(|_| unreachable(format!("station {} did not answer", self.target)))?;
        let sample = reply
            .into_result()
            .map_err(|e| unreachable(format!("{e:?}")))?;
        let answer: Result<T, RaftError<NodeId, E>> =
            unframe(&sample.payload().to_bytes(), self.net.key.as_ref()).map_err(unreachable)?;
        answer.map_err(|e| RPCError::RemoteError(RemoteError::new(self.target, e)))
    }
}

impl RaftNetwork<TypeConfig> for Client {
    async fn append_entries(
        &mut self,
        rpc: AppendEntriesRequest<TypeConfig>,
        option: RPCOption,
    ) -> Result<AppendEntriesResponse<NodeId>, Rpcs<openraft::error::Infallible>> {
        self.call(Rpc::Append(rpc), option.hard_ttl()).await
    }

    async fn install_snapshot(
        &mut self,
        rpc: InstallSnapshotRequest<TypeConfig>,
        option: RPCOption,
    ) -> Result<InstallSnapshotResponse<NodeId>, Rpcs<InstallSnapshotError>> {
        self.call(Rpc::Snapshot(rpc), option.hard_ttl()).await
    }

    async fn vote(
        &mut self,
        rpc: VoteRequest<NodeId>,
        option: RPCOption,
    ) -> Result<VoteResponse<NodeId>, Rpcs<openraft::error::Infallible>> {
        self.call(Rpc::Vote(rpc), option.hard_ttl()).await
    }
}
