//! The errors of a networked team.

use thiserror::Error;

/// What can go wrong in a robot node, the base station or the launcher.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum NetError {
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
    /// zenoh failed (opening a session, declaring, publishing).
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// A file or a process could not be handled.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// Why it failed.
        source: std::io::Error,
    },
    /// A setting is out of its range or contradicts another.
    #[error("invalid {name}: {reason}")]
    InvalidParameter {
        /// The setting.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// Something did not happen within its bound.
    #[error("timed out after {ms} ms waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// The bound.
        ms: u64,
    },
    /// The networked run and the simulator's run differ (`--compare-sim`).
    #[error("the network and the simulator differ: {0}")]
    Differs(String),
    /// Something the run needs is not there (network namespaces without root or iproute2).
    #[error("unavailable: {0}")]
    Unavailable(String),
    /// SIGINT or SIGTERM ended the run (every process reaped, every namespace removed).
    #[error("interrupted")]
    Interrupted,
    /// A peer broke the protocol (an unexpected message from an authenticated member).
    #[error("protocol: {0}")]
    Protocol(String),
}

impl NetError {
    /// A zenoh error, as text (zenoh's errors are boxed trait objects).
    pub(crate) fn zenoh(e: impl std::fmt::Display) -> Self {
        NetError::Zenoh(e.to_string())
    }

    /// An I/O error while doing `what`.
    pub(crate) fn io(what: impl Into<String>, source: std::io::Error) -> Self {
        NetError::Io {
            what: what.into(),
            source,
        }
    }
}
