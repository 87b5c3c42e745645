//! The one error type of this crate.

use frta_alloc::AllocError;
use frta_token::TokenError;
use thiserror::Error;

/// What can go wrong reading a scenario or running a simulation.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The scenario file is not valid JSON of the expected layout.
    #[error("scenario {name}: line {line}, column {column}: {reason}")]
    Json {
        /// The scenario (file) name.
        name: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What serde reported.
        reason: String,
    },
    /// The scenario's content breaks the model.
    #[error("scenario {name}: {what}: {reason}")]
    Invalid {
        /// The scenario name.
        name: String,
        /// Which part: "robot 3", "task 17", "world", "affinity_table", ...
        what: String,
        /// Why.
        reason: String,
    },
    /// Reading a file failed.
    #[error("cannot read {path}: {reason}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        reason: String,
    },
    /// A configuration parameter outside its domain.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// An allocator refused its input or failed.
    #[error("allocation: {0}")]
    Alloc(#[from] AllocError),
    /// [`crate::World::step`] was called on a run that has ended.
    #[error("the run ended at tick {tick}; it cannot be stepped further")]
    Finished {
        /// The run's last tick.
        tick: u32,
    },
    /// The token refused an operation: a bug in an allocator (picking outside the
    /// candidates) or in the simulator.
    #[error("token: {0}")]
    Token(#[from] TokenError),
}
