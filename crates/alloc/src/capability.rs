//! Capability models: how normalised distance and affinity become a capability in `[0, 1]`.

use frta_fuzzy::intuitionistic::IntuitionisticEngine;
use frta_fuzzy::{Engine, FuzzyError};

use crate::AllocError;

/// The weight on distance of the baselines' linear capability (spec Eq. 3, FOUND in \[48\]).
pub const LINEAR_ALPHA: f64 = 0.6;

/// A capability model `C(d̂, q̂) ∈ [0, 1]` over the normalised inputs of Eq. (9).
///
/// Models are values, not code paths: FRTA's, FIA's and IFIS's fuzzy systems, the baselines'
/// linear form, or any engine with two inputs (distance, affinity) and one output.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum Capability {
    /// A Mamdani engine with inputs `(d̂, q̂)` (e.g. `frta_fuzzy::presets::frta()`).
    Fuzzy(Engine),
    /// An intuitionistic engine with inputs `(d̂, q̂)` (e.g. `frta_fuzzy::presets::ifis()`).
    Intuitionistic(IntuitionisticEngine),
    /// `α (1 - d̂) + (1 - α) q̂`, the \[48\] linear capability (`α = 0.6` there).
    Linear {
        /// Weight on distance, in `[0, 1]`.
        alpha: f64,
    },
}

impl Capability {
    /// The baselines' linear capability with `α = 0.6`.
    #[must_use]
    pub fn linear() -> Self {
        Capability::Linear {
            alpha: LINEAR_ALPHA,
        }
    }

    /// Checks the model's shape (two inputs, one output; `α` in `[0, 1]`).
    ///
    /// # Errors
    /// [`AllocError::InvalidParameter`].
    pub fn validate(&self) -> Result<(), AllocError> {
        let shape = |e: &Engine| {
            if e.num_inputs() == 2 && e.num_outputs() == 1 {
                Ok(())
            } else {
                Err(AllocError::InvalidParameter {
                    name: "capability",
                    reason: format!(
                        "a capability engine needs 2 inputs (distance, affinity) and 1 output; '{}' has {} and {}",
                        e.name(),
                        e.num_inputs(),
                        e.num_outputs()
                    ),
                })
            }
        };
        match self {
            Capability::Fuzzy(e) => shape(e),
            Capability::Intuitionistic(e) => shape(e.engine()),
            Capability::Linear { alpha } => {
                if alpha.is_finite() && (0.0..=1.0).contains(alpha) {
                    Ok(())
                } else {
                    Err(AllocError::InvalidParameter {
                        name: "alpha",
                        reason: format!("must be in [0, 1], got {alpha}"),
                    })
                }
            }
        }
    }

    /// `C(d̂, q̂)`, clamped to `[0, 1]`.
    ///
    /// # Errors
    /// [`AllocError::Fuzzy`] if the engine fails (e.g. no rule fires and its policy is an
    /// error).
    #[inline]
    pub fn eval(&self, d_hat: f64, q_hat: f64) -> Result<f64, AllocError> {
        let c = match self {
            Capability::Fuzzy(e) => {
                let mut out = [0.0];
                e.eval(&[d_hat, q_hat], &mut out)?;
                out[0]
            }
            Capability::Intuitionistic(e) => {
                let mut out = [0.0];
                e.eval(&[d_hat, q_hat], &mut out)?;
                out[0]
            }
            Capability::Linear { alpha } => alpha * (1.0 - d_hat) + (1.0 - alpha) * q_hat,
        };
        if c.is_nan() {
            return Err(AllocError::Fuzzy(FuzzyError::InvalidParameter {
                name: "capability".into(),
                reason: "the engine returned NaN (its no-fire default?)".into(),
            }));
        }
        Ok(c.clamp(0.0, 1.0))
    }
}
