//! The protocol's errors.

use thiserror::Error;

/// What the protocol refuses or finds wrong: a setting, a peer's message, a run that
/// differs from the simulator's, a bound passed. `frta_net::NetError::Proto` wraps it.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ProtoError {
    /// The simulator's model refused something (scenario, configuration, a report).
    #[error(transparent)]
    Sim(#[from] frta_sim::SimError),
    /// The token refused an operation.
    #[error(transparent)]
    Token(#[from] frta_token::TokenError),
    /// The allocator failed.
    #[error(transparent)]
    Alloc(#[from] frta_alloc::AllocError),
    /// A frame could not be written or read.
    #[error(transparent)]
    Wire(#[from] frta_token::wire::WireError),
    /// A setting is out of its range or contradicts another.
    #[error("invalid {name}: {reason}")]
    InvalidParameter {
        /// The setting.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// Something did not happen within its bound (on the time the machine was given).
    #[error("timed out after {ms} ms waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// The bound.
        ms: u64,
    },
    /// The networked run and the simulator's run differ (`compare_sim`).
    #[error("the network and the simulator differ: {0}")]
    Differs(String),
    /// A peer broke the protocol (an unexpected message from an authenticated member).
    #[error("protocol: {0}")]
    Protocol(String),
}

impl ProtoError {
    /// A copy (a model checker's copy of a machine keeps its failure): exact for every
    /// variant the machines keep; the others keep their message as a protocol error.
    #[must_use]
    pub(crate) fn copy(&self) -> Self {
        match self {
            ProtoError::Timeout { what, ms } => ProtoError::Timeout {
                what: what.clone(),
                ms: *ms,
            },
            ProtoError::Differs(d) => ProtoError::Differs(d.clone()),
            ProtoError::Protocol(p) => ProtoError::Protocol(p.clone()),
            ProtoError::InvalidParameter { name, reason } => ProtoError::InvalidParameter {
                name,
                reason: reason.clone(),
            },
            other => ProtoError::Protocol(other.to_string()),
        }
    }
}
