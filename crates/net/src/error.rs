//! The errors of a networked team.

use thiserror::Error;

/// What can go wrong in a robot node, the base station or the launcher.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum NetError {
    /// The protocol refused something or found it wrong (a setting of the mission, a peer's
    /// message, a run that differs from the simulator's, a bound passed). Boxed: it is
    /// large, and a `Result` with this error is returned everywhere.
    #[error(transparent)]
    Proto(Box<frta_proto::ProtoError>),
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

impl From<frta_proto::ProtoError> for NetError {
    fn from(e: frta_proto::ProtoError) -> Self {
        NetError::Proto(Box::new(e))
    }
}

impl NetError {
    /// The difference from the simulator this error reports (`compare_sim`), whether the
    /// launcher found it ([`NetError::Differs`]) or the base station's machine did
    /// ([`frta_proto::ProtoError::Differs`] inside [`NetError::Proto`]).
    #[must_use]
    pub fn difference(&self) -> Option<&str> {
        match self {
            NetError::Differs(d) => Some(d),
            NetError::Proto(p) => match p.as_ref() {
                frta_proto::ProtoError::Differs(d) => Some(d),
                _ => None,
            },
            _ => None,
        }
    }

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
