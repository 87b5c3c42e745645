//! Stimulus, threshold and the tendency function.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::ThresholdError;

/// The exponent `n` of the paper (and of Swarm-GAP): 2.
pub const DEFAULT_EXPONENT: f64 = 2.0;

/// The stimulus of the paper: every task has `s = 0.6` (spec §2, Eq. 1).
pub const PAPER_STIMULUS: f64 = 0.6;

/// A task's stimulus `s >= 0`: how strongly the task calls for being done.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "f64", into = "f64"))]
pub struct Stimulus(f64);

impl Stimulus {
    /// A validated stimulus.
    ///
    /// # Errors
    /// [`ThresholdError::InvalidStimulus`] if `s` is negative, NaN or infinite.
    pub fn new(s: f64) -> Result<Self, ThresholdError> {
        if s.is_finite() && s >= 0.0 {
            Ok(Self(s))
        } else {
            Err(ThresholdError::InvalidStimulus(s))
        }
    }

    /// The value.
    #[must_use]
    pub fn get(self) -> f64 {
        self.0
    }
}

impl TryFrom<f64> for Stimulus {
    type Error = ThresholdError;
    fn try_from(s: f64) -> Result<Self, ThresholdError> {
        Self::new(s)
    }
}

impl From<Stimulus> for f64 {
    fn from(s: Stimulus) -> f64 {
        s.0
    }
}

/// A robot's response threshold `θ >= 0` for a task: the lower, the more eager.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "f64", into = "f64"))]
pub struct Threshold(f64);

impl Threshold {
    /// The zero threshold: respond whenever the stimulus is positive.
    pub const ZERO: Threshold = Threshold(0.0);

    /// A validated threshold.
    ///
    /// # Errors
    /// [`ThresholdError::InvalidThreshold`] if `theta` is negative, NaN or infinite.
    pub fn new(theta: f64) -> Result<Self, ThresholdError> {
        if theta.is_finite() && theta >= 0.0 {
            Ok(Self(theta))
        } else {
            Err(ThresholdError::InvalidThreshold(theta))
        }
    }

    /// The value.
    #[must_use]
    pub fn get(self) -> f64 {
        self.0
    }
}

impl TryFrom<f64> for Threshold {
    type Error = ThresholdError;
    fn try_from(t: f64) -> Result<Self, ThresholdError> {
        Self::new(t)
    }
}

impl From<Threshold> for f64 {
    fn from(t: Threshold) -> f64 {
        t.0
    }
}

/// The response threshold function `T(s, θ) = s^n / (s^n + θ^n)` with a validated exponent.
///
/// Edges, where the formula is `0 / 0` or overflows, are defined by continuity:
///
/// * `θ = 0, s > 0`: `T = 1` (a robot with zero threshold always responds);
/// * `s = 0, θ > 0`: `T = 0`;
/// * `s = θ = 0`: `T = 1/2`, the value `T` takes everywhere on the diagonal `s = θ`;
/// * huge ratios: `T` is computed as `1 / (1 + (θ/s)^n)`, so it tends to 0 or 1 without
///   overflowing to NaN.
///
/// ```
/// use frta_threshold::{ResponseThreshold, Stimulus, Threshold};
/// let rt = ResponseThreshold::default(); // n = 2
/// let s = Stimulus::new(0.6)?;
/// // The paper: θ = 1 - C; at C = 0.5, T = 0.36 / (0.36 + 0.25).
/// let t = rt.tendency(s, Threshold::new(0.5)?);
/// assert!((t - 0.36 / 0.61).abs() < 1e-15);
/// assert_eq!(rt.tendency(s, Threshold::new(0.0)?), 1.0);
/// # Ok::<(), frta_threshold::ThresholdError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "f64", into = "f64"))]
pub struct ResponseThreshold {
    n: f64,
}

impl Default for ResponseThreshold {
    fn default() -> Self {
        Self {
            n: DEFAULT_EXPONENT,
        }
    }
}

impl TryFrom<f64> for ResponseThreshold {
    type Error = ThresholdError;
    fn try_from(n: f64) -> Result<Self, ThresholdError> {
        Self::new(n)
    }
}

impl From<ResponseThreshold> for f64 {
    fn from(r: ResponseThreshold) -> f64 {
        r.n
    }
}

impl ResponseThreshold {
    /// The function with exponent `n` (steepness; 2 in the paper).
    ///
    /// # Errors
    /// [`ThresholdError::InvalidExponent`] unless `n` is finite and positive.
    pub fn new(n: f64) -> Result<Self, ThresholdError> {
        if n.is_finite() && n > 0.0 {
            Ok(Self { n })
        } else {
            Err(ThresholdError::InvalidExponent(n))
        }
    }

    /// The exponent.
    #[must_use]
    pub fn exponent(&self) -> f64 {
        self.n
    }

    /// The tendency `T(s, θ)` in `[0, 1]`.
    ///
    /// # Complexity
    /// O(1); one `powf` (one multiplication for `n = 2`).
    #[inline]
    #[must_use]
    pub fn tendency(&self, s: Stimulus, theta: Threshold) -> f64 {
        let (s, t) = (s.0, theta.0);
        if s == 0.0 {
            return if t == 0.0 { 0.5 } else { 0.0 };
        }
        let r = t / s;
        let rn = if self.n == 2.0 { r * r } else { r.powf(self.n) };
        1.0 / (1.0 + rn)
    }

    /// [`tendency`](Self::tendency) from raw numbers, validating them.
    ///
    /// # Errors
    /// [`ThresholdError::InvalidStimulus`] or [`ThresholdError::InvalidThreshold`].
    pub fn tendency_of(&self, s: f64, theta: f64) -> Result<f64, ThresholdError> {
        Ok(self.tendency(Stimulus::new(s)?, Threshold::new(theta)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_two_matches_the_formula() {
        let rt = ResponseThreshold::default();
        for (s, t) in [(0.6, 0.4), (0.6, 1.0), (0.1, 0.9), (2.0, 0.5)] {
            let want: f64 = s * s / (s * s + t * t);
            assert!((rt.tendency_of(s, t).expect("valid") - want).abs() < 1e-15);
        }
        let r3 = ResponseThreshold::new(3.0).expect("valid");
        let want = 0.6f64.powi(3) / (0.6f64.powi(3) + 0.4f64.powi(3));
        assert!((r3.tendency_of(0.6, 0.4).expect("valid") - want).abs() < 1e-15);
    }
}
