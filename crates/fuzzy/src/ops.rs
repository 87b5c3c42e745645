//! Fuzzy operators: conjunction, disjunction, implication, aggregation.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A t-norm, used for AND.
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
}

impl TNorm {
    /// Applies the t-norm.
    #[inline]
    #[must_use]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Minimum => a.min(b),
            TNorm::AlgebraicProduct => a * b,
        }
    }
}

/// An s-norm, used for OR.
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
}

impl SNorm {
    /// Applies the s-norm.
    #[inline]
    #[must_use]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Maximum => a.max(b),
            SNorm::AlgebraicSum => a + b - a * b,
        }
    }
}

/// How a rule's strength shapes its consequent term.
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
}

impl Implication {
    /// Applies the implication to strength `w` and degree `mu`.
    #[inline]
    #[must_use]
    pub fn apply(self, w: f64, mu: f64) -> f64 {
        match self {
            Implication::Minimum => w.min(mu),
            Implication::AlgebraicProduct => w * mu,
        }
    }
}

/// How the implied sets of the rules that target one output are combined.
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
