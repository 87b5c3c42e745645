//! From a robot's capability for a task to its threshold.

use crate::{Threshold, ThresholdError};

/// Maps a capability `C ∈ [0, 1]` to a response threshold.
///
/// Implementations must return a valid threshold for every capability in `[0, 1]`; the
/// capability is validated before the mapping is called.
pub trait ThresholdMapping: Send + Sync {
    /// The threshold for capability `c ∈ [0, 1]`.
    fn threshold_for(&self, c: f64) -> Threshold;

    /// The threshold for capability `c`, validating it.
    ///
    /// # Errors
    /// [`ThresholdError::InvalidCapability`] unless `c ∈ [0, 1]`.
    fn threshold(&self, c: f64) -> Result<Threshold, ThresholdError> {
        if (0.0..=1.0).contains(&c) {
            Ok(self.threshold_for(c))
        } else {
            Err(ThresholdError::InvalidCapability(c))
        }
    }
}

/// `θ = 1 - C`: the paper's choice and Swarm-GAP's (spec §2, Eq. 1).
///
/// ```
/// use frta_threshold::{OneMinusCapability, ThresholdMapping};
/// assert_eq!(OneMinusCapability.threshold(0.25)?.get(), 0.75);
/// assert!(OneMinusCapability.threshold(1.5).is_err());
/// # Ok::<(), frta_threshold::ThresholdError>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OneMinusCapability;

impl ThresholdMapping for OneMinusCapability {
    #[inline]
    fn threshold_for(&self, c: f64) -> Threshold {
        Threshold::new((1.0 - c).max(0.0)).unwrap_or(ZERO)
    }
}

const ZERO: Threshold = Threshold::ZERO;

/// `θ = scale · (1 - C)^power`: a family around the paper's mapping (scale 1, power 1).
/// A power above 1 makes capable robots keener; a scale above 1 makes everyone pickier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerMapping {
    scale: f64,
    power: f64,
}

impl PowerMapping {
    /// The mapping `scale · (1 - C)^power`.
    ///
    /// # Errors
    /// [`ThresholdError::InvalidParameter`] unless both are finite and positive.
    pub fn new(scale: f64, power: f64) -> Result<Self, ThresholdError> {
        for (name, value) in [("scale", scale), ("power", power)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ThresholdError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and > 0",
                });
            }
        }
        Ok(Self { scale, power })
    }
}

impl ThresholdMapping for PowerMapping {
    fn threshold_for(&self, c: f64) -> Threshold {
        Threshold::new(self.scale * (1.0 - c).max(0.0).powf(self.power)).unwrap_or(ZERO)
    }
}

/// Any function, for mappings this crate does not name. Outputs that are not valid thresholds
/// (negative, NaN) are replaced by 0.
///
/// ```
/// use frta_threshold::{FnMapping, ThresholdMapping};
/// let m = FnMapping(|c: f64| 0.5 * (1.0 - c));
/// assert_eq!(m.threshold(0.0)?.get(), 0.5);
/// # Ok::<(), frta_threshold::ThresholdError>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct FnMapping<F>(pub F);

impl<F: Fn(f64) -> f64 + Send + Sync> ThresholdMapping for FnMapping<F> {
    fn threshold_for(&self, c: f64) -> Threshold {
        Threshold::new((self.0)(c)).unwrap_or(ZERO)
    }
}
