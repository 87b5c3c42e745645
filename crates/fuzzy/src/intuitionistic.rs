//! Intuitionistic (vague) fuzzy inference, as IFIS uses it.
//!
//! Each input term gives a membership `mu` and, through the Sugeno complement, a
//! non-membership `nu = (1 - mu) / (1 + lambda mu)`; the hesitation `pi = 1 - mu - nu` is never
//! negative for `lambda >= 0`. A rule's truth degree is the `min` of its propositions' `mu`
//! (the `max` for OR), its falsity degree the `max` of their `nu` (the `min` for OR), and `not`
//! swaps the two. The rule fires with the midpoint of its vague interval `[mu_r, 1 - nu_r]`,
//! `w = (1 + mu_r - nu_r) / 2`, times its weight; the consequents are then shaped, aggregated
//! and defuzzified exactly as in the wrapped [`Engine`]. The block's t-norm and s-norm are not
//! used: intuitionistic AND/OR are min/max on `mu` and max/min on `nu`.

use crate::engine::{Firing, first_output, with_thread_scratch};
use crate::{Engine, Explanation, FuzzyError, Scratch};

/// The Sugeno complement `(1 - mu) / (1 + lambda mu)`: the non-membership that goes with
/// membership `mu`.
///
/// ```
/// use frta_fuzzy::intuitionistic::sugeno_complement;
/// assert_eq!(sugeno_complement(0.0, 1.0), 1.0);
/// assert_eq!(sugeno_complement(1.0, 1.0), 0.0);
/// assert!((sugeno_complement(0.5, 1.0) - 1.0 / 3.0).abs() < 1e-15);
/// ```
#[must_use]
pub fn sugeno_complement(mu: f64, lambda: f64) -> f64 {
    (1.0 - mu) / (1.0 + lambda * mu)
}

/// An engine whose rules fire intuitionistically (see the [module docs](self)).
///
/// ```
/// use frta_fuzzy::presets;
/// let ifis = presets::ifis();
/// let c = ifis.eval_one(&[0.0, 1.0])?;
/// assert!((c - 0.9167).abs() < 1e-3);
/// # Ok::<(), frta_fuzzy::FuzzyError>(())
/// ```
#[derive(Debug, Clone)]
pub struct IntuitionisticEngine {
    engine: Engine,
    lambda: f64,
}

impl IntuitionisticEngine {
    /// Wraps `engine` with Sugeno parameter `lambda` (`lambda >= 0` keeps the hesitation
    /// non-negative; 1 is IFIS's choice).
    ///
    /// # Errors
    /// [`FuzzyError::InvalidParameter`] if `lambda` is not finite or is negative.
    pub fn new(engine: Engine, lambda: f64) -> Result<Self, FuzzyError> {
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(FuzzyError::InvalidParameter {
                name: "lambda".into(),
                reason: format!("the Sugeno parameter must be finite and >= 0, got {lambda}"),
            });
        }
        Ok(Self { engine, lambda })
    }

    /// The wrapped engine.
    #[must_use]
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The Sugeno parameter.
    #[must_use]
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Evaluates with caller-owned buffers.
    ///
    /// # Errors
    /// As [`Engine::eval`].
    pub fn eval_with(
        &self,
        scratch: &mut Scratch,
        inputs: &[f64],
        outputs: &mut [f64],
    ) -> Result<(), FuzzyError> {
        self.engine.eval_impl(
            scratch,
            inputs,
            outputs,
            Firing::Intuitionistic {
                lambda: self.lambda,
            },
        )
    }

    /// Evaluates with this thread's scratch buffers (no allocation after the first call on a
    /// thread), as [`Engine::eval`].
    ///
    /// # Errors
    /// As [`Engine::eval`].
    pub fn eval(&self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), FuzzyError> {
        with_thread_scratch(|s| self.eval_with(s, inputs, outputs))
    }

    /// Evaluates and returns the first output.
    ///
    /// # Errors
    /// As [`Engine::eval`].
    pub fn eval_one(&self, inputs: &[f64]) -> Result<f64, FuzzyError> {
        first_output(self.engine.num_outputs(), |out| self.eval(inputs, out))
    }

    /// Rule strengths, term activations and outputs, as [`Engine::explain`].
    ///
    /// # Errors
    /// As [`Engine::explain`].
    pub fn explain(&self, inputs: &[f64]) -> Result<Explanation, FuzzyError> {
        self.engine.explain_impl(
            inputs,
            Firing::Intuitionistic {
                lambda: self.lambda,
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hesitation_is_non_negative() {
        for k in 0..=100 {
            let mu = f64::from(k) / 100.0;
            for lambda in [0.0, 0.5, 1.0, 5.0] {
                let nu = sugeno_complement(mu, lambda);
                assert!((0.0..=1.0).contains(&nu));
                assert!(1.0 - mu - nu >= -1e-15, "mu {mu} lambda {lambda}");
            }
        }
    }
}
