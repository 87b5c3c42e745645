//! The one error type of this crate.

use thiserror::Error;

/// Invalid parameters of the response threshold model.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ThresholdError {
    /// A stimulus that is negative or not finite.
    #[error("stimulus must be finite and >= 0, got {0}")]
    InvalidStimulus(f64),
    /// A threshold that is negative or not finite.
    #[error("threshold must be finite and >= 0, got {0}")]
    InvalidThreshold(f64),
    /// An exponent that is not a finite positive number.
    #[error("exponent n must be finite and > 0, got {0}")]
    InvalidExponent(f64),
    /// A capability outside `[0, 1]` or not finite.
    #[error("capability must be in [0, 1], got {0}")]
    InvalidCapability(f64),
    /// A parameter of an adaptive threshold or mapping outside its domain.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
}
