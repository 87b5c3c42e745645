//! The one error type of this crate.

use frta_fuzzy::FuzzyError;
use frta_threshold::ThresholdError;
use frta_token::TaskId;
use thiserror::Error;

/// Invalid configuration, or views that break the problem model.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AllocError {
    /// The affinity table has no row or no column, or rows of different lengths.
    #[error("invalid affinity table: {0}")]
    InvalidAffinityTable(String),
    /// An affinity outside `[0, 1]` or not finite.
    #[error(
        "affinity of AS combination {row} for target type {col} is {value}: it must be in [0, 1]"
    )]
    AffinityOutOfRange {
        /// AS combination (row).
        row: usize,
        /// Target type (column).
        col: usize,
        /// The value.
        value: f64,
    },
    /// A robot's affinity for a target type (in a [`crate::RobotView`]) outside `[0, 1]`.
    #[error("the robot's affinity for target type {target_type} is {value}: it must be in [0, 1]")]
    RobotAffinityOutOfRange {
        /// Target type.
        target_type: usize,
        /// The value.
        value: f64,
    },
    /// A robot names an AS combination the table does not have.
    #[error("AS combination {0} is not in the affinity table")]
    UnknownCombination(usize),
    /// A robot without any AS combination.
    #[error("a robot needs at least one AS combination")]
    NoCombination,
    /// A task's target type has no affinity entry for the robot.
    #[error(
        "{task} has target type {target_type}, but the robot's affinities cover only {known} types"
    )]
    UnknownTargetType {
        /// The task.
        task: TaskId,
        /// Its target type.
        target_type: usize,
        /// How many target types the robot's affinity vector covers.
        known: usize,
    },
    /// A position that is NaN or infinite.
    #[error("the {what} position ({x}, {y}) is not finite")]
    NonFinitePosition {
        /// Which position ("robot", "robot's planned", "task 3", ...).
        what: String,
        /// x.
        x: f64,
        /// y.
        y: f64,
    },
    /// A task with a negative or non-finite stimulus.
    #[error("{task} has stimulus {value}: it must be finite and >= 0")]
    InvalidStimulus {
        /// The task.
        task: TaskId,
        /// The value.
        value: f64,
    },
    /// The same task twice among the candidates.
    #[error("{0} appears twice among the candidates")]
    DuplicateCandidate(TaskId),
    /// A configuration parameter outside its domain.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is required.
        reason: String,
    },
    /// The capability system failed (for example no rule fired).
    #[error("capability system: {0}")]
    Fuzzy(#[from] FuzzyError),
    /// A response-threshold parameter is invalid.
    #[error("response threshold: {0}")]
    Threshold(#[from] ThresholdError),
}
