//! Fuzzy operators: conjunction, disjunction, implication, aggregation.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A t-norm, used for AND (and, as [`Implication`], for implication). fuzzylite's set, with
/// its formulas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum TNorm {
    /// `min(a, b)` (Mamdani's choice, the default).
    #[default]
    Minimum,
    /// `a * b`.
    AlgebraicProduct,
    /// `max(0, a + b - 1)` (Lukasiewicz).
    BoundedDifference,
    /// `min(a, b)` if `max(a, b) = 1`, else 0.
    DrasticProduct,
    /// `a b / (2 - (a + b - a b))`.
    EinsteinProduct,
    /// `a b / (a + b - a b)`, 0 when `a + b = 0`.
    HamacherProduct,
    /// `min(a, b)` if `a + b > 1`, else 0.
    NilpotentMinimum,
}

impl TNorm {
    /// Every t-norm with fuzzylite's name.
    pub const ALL: [(TNorm, &'static str); 7] = [
        (TNorm::Minimum, "Minimum"),
        (TNorm::AlgebraicProduct, "AlgebraicProduct"),
        (TNorm::BoundedDifference, "BoundedDifference"),
        (TNorm::DrasticProduct, "DrasticProduct"),
        (TNorm::EinsteinProduct, "EinsteinProduct"),
        (TNorm::HamacherProduct, "HamacherProduct"),
        (TNorm::NilpotentMinimum, "NilpotentMinimum"),
    ];

    /// Applies the t-norm.
    #[inline]
    #[must_use]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Minimum => a.min(b),
            TNorm::AlgebraicProduct => a * b,
            TNorm::BoundedDifference => (a + b - 1.0).max(0.0),
            TNorm::DrasticProduct => {
                if a.max(b) == 1.0 {
                    a.min(b)
                } else {
                    0.0
                }
            }
            TNorm::EinsteinProduct => (a * b) / (2.0 - (a + b - a * b)),
            TNorm::HamacherProduct => {
                if a + b != 0.0 {
                    (a * b) / (a + b - a * b)
                } else {
                    0.0
                }
            }
            TNorm::NilpotentMinimum => {
                if a + b > 1.0 {
                    a.min(b)
                } else {
                    0.0
                }
            }
        }
    }

    /// fuzzylite's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|e| e.0 == self)
            .map_or("Minimum", |e| e.1)
    }

    /// The t-norm of fuzzylite's name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|e| e.1 == name).map(|e| e.0)
    }
}

/// An s-norm, used for OR (and, as [`Aggregation`], to combine rules). fuzzylite's set, with
/// its formulas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum SNorm {
    /// `max(a, b)` (the default).
    #[default]
    Maximum,
    /// `a + b - a b`.
    AlgebraicSum,
    /// `min(1, a + b)`.
    BoundedSum,
    /// `max(a, b)` if `min(a, b) = 0`, else 1.
    DrasticSum,
    /// `(a + b) / (1 + a b)`.
    EinsteinSum,
    /// `(a + b - 2 a b) / (1 - a b)`, 1 when `a b = 1`.
    HamacherSum,
    /// `max(a, b)` if `a + b < 1`, else 1.
    NilpotentMaximum,
    /// `(a + b) / max(1, a + b)`.
    NormalizedSum,
    /// `a + b` (not bounded by 1).
    UnboundedSum,
}

impl SNorm {
    /// Every s-norm with fuzzylite's name.
    pub const ALL: [(SNorm, &'static str); 9] = [
        (SNorm::Maximum, "Maximum"),
        (SNorm::AlgebraicSum, "AlgebraicSum"),
        (SNorm::BoundedSum, "BoundedSum"),
        (SNorm::DrasticSum, "DrasticSum"),
        (SNorm::EinsteinSum, "EinsteinSum"),
        (SNorm::HamacherSum, "HamacherSum"),
        (SNorm::NilpotentMaximum, "NilpotentMaximum"),
        (SNorm::NormalizedSum, "NormalizedSum"),
        (SNorm::UnboundedSum, "UnboundedSum"),
    ];

    /// Applies the s-norm.
    #[inline]
    #[must_use]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Maximum => a.max(b),
            SNorm::AlgebraicSum => a + b - a * b,
            SNorm::BoundedSum => (a + b).min(1.0),
            SNorm::DrasticSum => {
                if a.min(b) == 0.0 {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::EinsteinSum => (a + b) / (1.0 + a * b),
            SNorm::HamacherSum => {
                if a * b != 1.0 {
                    (a + b - 2.0 * a * b) / (1.0 - a * b)
                } else {
                    1.0
                }
            }
            SNorm::NilpotentMaximum => {
                if a + b < 1.0 {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::NormalizedSum => (a + b) / (a + b).max(1.0),
            SNorm::UnboundedSum => a + b,
        }
    }

    /// fuzzylite's name.
    #[must_use]
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|e| e.0 == self)
            .map_or("Maximum", |e| e.1)
    }

    /// The s-norm of fuzzylite's name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|e| e.1 == name).map(|e| e.0)
    }
}

/// How a rule's strength shapes its consequent term: a t-norm of the strength and the term's
/// degree. The exact defuzzifiers take the first two (clip, scale); the sampled ones every one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Implication {
    /// Clip the term at the strength: `min(w, mu(y))` (the default).
    #[default]
    Minimum,
    /// Scale the term by the strength: `w * mu(y)`.
    AlgebraicProduct,
    /// Any other t-norm of `w` and `mu(y)`.
    Other(TNorm),
}

impl Implication {
    /// The implication of t-norm `t` (`Minimum` and `AlgebraicProduct` as themselves).
    #[must_use]
    pub fn of(t: TNorm) -> Self {
        match t {
            TNorm::Minimum => Implication::Minimum,
            TNorm::AlgebraicProduct => Implication::AlgebraicProduct,
            other => Implication::Other(other),
        }
    }

    /// Its t-norm.
    #[must_use]
    pub fn tnorm(self) -> TNorm {
        match self {
            Implication::Minimum => TNorm::Minimum,
            Implication::AlgebraicProduct => TNorm::AlgebraicProduct,
            Implication::Other(t) => t,
        }
    }

    /// Applies the implication to strength `w` and degree `mu`.
    #[inline]
    #[must_use]
    pub fn apply(self, w: f64, mu: f64) -> f64 {
        match self {
            Implication::Minimum => w.min(mu),
            Implication::AlgebraicProduct => w * mu,
            // fuzzylite computes implication(mu, w); every t-norm is symmetric.
            Implication::Other(t) => t.apply(mu, w),
        }
    }
}

/// How the implied sets of the rules that target one output are combined: an s-norm, or none
/// (for weighted outputs). The exact defuzzifiers take `Maximum` and `BoundedSum`; the
/// sampled and weighted ones every one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Aggregation {
    /// Pointwise maximum (the default).
    #[default]
    Maximum,
    /// Pointwise `min(1, sum)`.
    BoundedSum,
    /// No aggregation (fuzzylite's `none`): only for weighted defuzzifiers, which then sum
    /// the activations of a term (fuzzylite's unbounded sum); a Mamdani defuzzifier refuses
    /// it.
    None,
    /// Any other s-norm, pointwise.
    Other(SNorm),
}

impl Aggregation {
    /// The aggregation of s-norm `s` (`Maximum` and `BoundedSum` as themselves).
    #[must_use]
    pub fn of(s: SNorm) -> Self {
        match s {
            SNorm::Maximum => Aggregation::Maximum,
            SNorm::BoundedSum => Aggregation::BoundedSum,
            other => Aggregation::Other(other),
        }
    }

    /// Its s-norm (`None` for no aggregation).
    #[must_use]
    pub fn snorm(self) -> Option<SNorm> {
        match self {
            Aggregation::Maximum => Some(SNorm::Maximum),
            Aggregation::BoundedSum => Some(SNorm::BoundedSum),
            Aggregation::None => None,
            Aggregation::Other(s) => Some(s),
        }
    }

    /// Combines two activations of the same term (fuzzylite's grouping for the weighted
    /// defuzzifiers): the s-norm, or their sum for none.
    #[inline]
    #[must_use]
    pub fn combine(self, a: f64, b: f64) -> f64 {
        match self.snorm() {
            Some(s) => s.apply(a, b),
            None => a + b,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_on_known_values() {
        assert_eq!(TNorm::Minimum.apply(0.3, 0.7), 0.3);
        assert!((TNorm::AlgebraicProduct.apply(0.5, 0.4) - 0.2).abs() < 1e-15);
        assert_eq!(SNorm::Maximum.apply(0.3, 0.7), 0.7);
        assert!((SNorm::AlgebraicSum.apply(0.5, 0.4) - 0.7).abs() < 1e-15);
        assert_eq!(Implication::Minimum.apply(0.4, 0.9), 0.4);
        assert!((Implication::AlgebraicProduct.apply(0.5, 0.9) - 0.45).abs() < 1e-15);
    }

    #[test]
    fn norms_have_their_identities() {
        for x in [0.0, 0.25, 1.0] {
            assert_eq!(TNorm::Minimum.apply(x, 1.0), x);
            assert_eq!(TNorm::AlgebraicProduct.apply(x, 1.0), x);
            assert_eq!(SNorm::Maximum.apply(x, 0.0), x);
            assert_eq!(SNorm::AlgebraicSum.apply(x, 0.0), x);
        }
    }
}
