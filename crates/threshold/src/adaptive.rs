//! Fixed and adaptive (learning and forgetting) thresholds.
//!
//! In the fixed-threshold model (Bonabeau, Theraulaz and Deneubourg 1996) an individual's
//! thresholds never change. In the adaptive model (Theraulaz, Bonabeau and Deneubourg 1998)
//! performing a task lowers the threshold for it ("learning", rate `ξ`) and not performing it
//! raises the threshold ("forgetting", rate `φ`), both per unit time and bounded to
//! `[θ_min, θ_max]`:
//!
//! ```text
//! θ ← max(θ_min, θ − ξ Δt)   while performing the task
//! θ ← min(θ_max, θ + φ Δt)   otherwise
//! ```
//!
//! The FRTA paper uses fixed thresholds derived from capabilities; the adaptive variant is
//! offered for studies of specialisation.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::{Threshold, ThresholdError};

/// How a threshold evolves over time.
pub trait ThresholdDynamics: Send + Sync {
    /// The threshold after `dt >= 0` time units during which the task was (`performed`) or
    /// was not performed.
    fn update(&self, theta: Threshold, performed: bool, dt: f64) -> Threshold;
}

/// Thresholds that never change (the paper's model).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Fixed;

impl ThresholdDynamics for Fixed {
    fn update(&self, theta: Threshold, _performed: bool, _dt: f64) -> Threshold {
        theta
    }
}

/// Learning and forgetting with rates `ξ` (learning) and `φ` (forgetting), bounded to
/// `[θ_min, θ_max]`.
///
/// ```
/// use frta_threshold::{Adaptive, Threshold, ThresholdDynamics};
/// let a = Adaptive::new(0.1, 0.01, 0.0, 1.0)?;
/// let t = a.update(Threshold::new(0.5)?, true, 2.0);
/// assert!((t.get() - 0.3).abs() < 1e-12);
/// let t = a.update(t, false, 10.0);
/// assert!((t.get() - 0.4).abs() < 1e-12);
/// # Ok::<(), frta_threshold::ThresholdError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "AdaptiveRepr"))]
pub struct Adaptive {
    xi: f64,
    phi: f64,
    min: f64,
    max: f64,
}

/// The unvalidated form `Adaptive` deserialises through.
#[cfg(feature = "serde")]
#[derive(Deserialize)]
struct AdaptiveRepr {
    xi: f64,
    phi: f64,
    min: f64,
    max: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<AdaptiveRepr> for Adaptive {
    type Error = ThresholdError;
    fn try_from(r: AdaptiveRepr) -> Result<Self, ThresholdError> {
        Adaptive::new(r.xi, r.phi, r.min, r.max)
    }
}

impl Adaptive {
    /// Learning rate `xi`, forgetting rate `phi`, bounds `[min, max]`.
    ///
    /// # Errors
    /// [`ThresholdError::InvalidParameter`] unless all are finite, the rates non-negative and
    /// `0 <= min <= max`.
    pub fn new(xi: f64, phi: f64, min: f64, max: f64) -> Result<Self, ThresholdError> {
        let bad = |name, value, reason| {
            Err(ThresholdError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        for (name, value) in [("xi", xi), ("phi", phi)] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(name, value, "a rate must be finite and >= 0");
            }
        }
        if !(min.is_finite() && min >= 0.0) {
            return bad("min", min, "must be finite and >= 0");
        }
        if !(max.is_finite() && max >= min) {
            return bad("max", max, "must be finite and >= min");
        }
        Ok(Self { xi, phi, min, max })
    }

    /// The learning rate ξ.
    #[must_use]
    pub fn learning_rate(&self) -> f64 {
        self.xi
    }

    /// The forgetting rate φ.
    #[must_use]
    pub fn forgetting_rate(&self) -> f64 {
        self.phi
    }

    /// The bounds `(θ_min, θ_max)`.
    #[must_use]
    pub fn bounds(&self) -> (f64, f64) {
        (self.min, self.max)
    }
}

impl ThresholdDynamics for Adaptive {
    fn update(&self, theta: Threshold, performed: bool, dt: f64) -> Threshold {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        let t = if performed {
            theta.get() - self.xi * dt
        } else {
            theta.get() + self.phi * dt
        };
        Threshold::new(t.clamp(self.min, self.max)).unwrap_or(Threshold::ZERO)
    }
}
