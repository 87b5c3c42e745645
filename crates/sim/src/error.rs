//! The one error type of this crate.

use frta_alloc::AllocError;
use frta_token::TokenError;
use thiserror::Error;

/// The longest value an error message quotes whole; longer ones are cut with an ellipsis.
pub const MAX_QUOTED_CHARS: usize = 80;

/// `s` cut to [`MAX_QUOTED_CHARS`] characters with an ellipsis.
pub fn short(s: &str) -> String {
    match s.char_indices().nth(MAX_QUOTED_CHARS) {
        None => s.to_owned(),
        Some((at, _)) => format!("{}…", &s[..at]),
    }
}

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
    /// A scenario file names a field the format does not have (often a typo).
    #[error("scenario {name}: unknown field `{field}` in {path}{}", suggestion.as_ref().map_or_else(String::new, |s| format!("; did you mean `{s}`?")))]
    UnknownField {
        /// The scenario (file) name.
        name: String,
        /// Where: `robots[3]`, `world`, the top level.
        path: String,
        /// The unknown field.
        field: String,
        /// The known field it resembles, if any.
        suggestion: Option<String>,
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
    /// The run was stopped from outside ([`crate::Experiment::run_cancellable`]'s flag) before
    /// it finished; nothing of it is reported.
    #[error("cancelled after {done} of {total} runs")]
    Cancelled {
        /// The runs finished before the stop.
        done: usize,
        /// The runs asked for.
        total: usize,
    },
}
