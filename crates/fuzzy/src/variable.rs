//! Linguistic variables: a range and named terms.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::{Aggregation, Defuzzifier, Membership};

/// A named term of a linguistic variable, such as `"VeryLow"`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Term {
    /// The term's name, as rules refer to it.
    pub name: String,
    /// Its membership function.
    pub membership: Membership,
}

impl Term {
    /// A term with the given name and shape.
    #[must_use]
    pub fn new(name: impl Into<String>, membership: Membership) -> Self {
        Self {
            name: name.into(),
            membership,
        }
    }
}

/// What an input variable does with a value outside its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum RangePolicy {
    /// Refuse it with [`FuzzyError::InputOutOfRange`](crate::FuzzyError::InputOutOfRange)
    /// (the default: an out-of-range value is usually a bug upstream).
    #[default]
    Error,
    /// Clamp it to the range (fuzzylite's `lock-range: true`).
    Clamp,
    /// Evaluate the membership functions at the value as given (fuzzylite's
    /// `lock-range: false`).
    AsGiven,
}

/// What an output does when no rule gives it a non-empty fuzzy set.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum NoFirePolicy {
    /// Return [`FuzzyError::NoRuleFired`](crate::FuzzyError::NoRuleFired) (the default).
    #[default]
    Error,
    /// Return this value instead (it may be NaN, as fuzzylite's `default: nan`; serialised
    /// as the string `"nan"` since JSON has no NaN).
    Value(#[cfg_attr(feature = "serde", serde(with = "crate::serde_f64"))] f64),
}

/// An input variable: a name, a closed range `[min, max]` and its terms.
///
/// ```
/// use frta_fuzzy::{InputVariable, Membership, RangePolicy};
/// let v = InputVariable::new("distance", 0.0, 1.0)
///     .term("near", Membership::Ramp { start: 0.5, end: 0.0 })
///     .term("far", Membership::Ramp { start: 0.5, end: 1.0 })
///     .range_policy(RangePolicy::Clamp);
/// assert_eq!(v.terms.len(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct InputVariable {
    /// The variable's name.
    pub name: String,
    /// Lower bound of the range.
    pub min: f64,
    /// Upper bound of the range.
    pub max: f64,
    /// The terms, in order.
    pub terms: Vec<Term>,
    /// What to do with a value outside `[min, max]`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub range_policy: RangePolicy,
}

impl InputVariable {
    /// An input variable without terms yet.
    #[must_use]
    pub fn new(name: impl Into<String>, min: f64, max: f64) -> Self {
        Self {
            name: name.into(),
            min,
            max,
            terms: Vec::new(),
            range_policy: RangePolicy::default(),
        }
    }

    /// Adds a term.
    #[must_use]
    pub fn term(mut self, name: impl Into<String>, membership: Membership) -> Self {
        self.terms.push(Term::new(name, membership));
        self
    }

    /// Sets the out-of-range policy.
    #[must_use]
    pub fn range_policy(mut self, policy: RangePolicy) -> Self {
        self.range_policy = policy;
        self
    }
}

/// An output variable: a range, terms, and how its fuzzy set becomes a number.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct OutputVariable {
    /// The variable's name.
    pub name: String,
    /// Lower bound of the range (the defuzzifier integrates over `[min, max]`).
    pub min: f64,
    /// Upper bound of the range.
    pub max: f64,
    /// The terms, in order.
    pub terms: Vec<Term>,
    /// How the rules' implied sets are combined.
    #[cfg_attr(feature = "serde", serde(default))]
    pub aggregation: Aggregation,
    /// How the aggregated set becomes a number.
    #[cfg_attr(feature = "serde", serde(default))]
    pub defuzzifier: Defuzzifier,
    /// What to return when no rule fires.
    #[cfg_attr(feature = "serde", serde(default))]
    pub no_fire: NoFirePolicy,
    /// fuzzylite's `lock-previous`: when the output comes out NaN (no rule fired), the value of
    /// the previous evaluation of a [`Session`](crate::Session), before the no-fire policy.
    /// [`Engine::eval`](crate::Engine::eval) starts afresh every call, so it has none.
    #[cfg_attr(feature = "serde", serde(default))]
    pub lock_previous: bool,
}

impl OutputVariable {
    /// An output with max aggregation, the exact centroid and the error no-fire policy.
    #[must_use]
    pub fn new(name: impl Into<String>, min: f64, max: f64) -> Self {
        Self {
            name: name.into(),
            min,
            max,
            terms: Vec::new(),
            aggregation: Aggregation::default(),
            defuzzifier: Defuzzifier::default(),
            no_fire: NoFirePolicy::default(),
            lock_previous: false,
        }
    }

    /// Adds a term.
    #[must_use]
    pub fn term(mut self, name: impl Into<String>, membership: Membership) -> Self {
        self.terms.push(Term::new(name, membership));
        self
    }

    /// Sets the aggregation operator.
    #[must_use]
    pub fn aggregation(mut self, aggregation: Aggregation) -> Self {
        self.aggregation = aggregation;
        self
    }

    /// Sets the defuzzifier.
    #[must_use]
    pub fn defuzzifier(mut self, defuzzifier: Defuzzifier) -> Self {
        self.defuzzifier = defuzzifier;
        self
    }

    /// Sets what to return when no rule fires.
    #[must_use]
    pub fn no_fire(mut self, policy: NoFirePolicy) -> Self {
        self.no_fire = policy;
        self
    }

    /// Sets fuzzylite's `lock-previous` (see [`lock_previous`](Self::lock_previous)).
    #[must_use]
    pub fn lock_previous(mut self, lock: bool) -> Self {
        self.lock_previous = lock;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builders_set_their_fields() {
        let o = OutputVariable::new("y", -1.0, 2.0)
            .term(
                "t",
                Membership::Ramp {
                    start: 0.0,
                    end: 1.0,
                },
            )
            .aggregation(Aggregation::BoundedSum)
            .defuzzifier(Defuzzifier::Bisector)
            .no_fire(NoFirePolicy::Value(0.5));
        assert_eq!((o.min, o.max, o.terms.len()), (-1.0, 2.0, 1));
        assert_eq!(o.aggregation, Aggregation::BoundedSum);
        assert_eq!(o.defuzzifier, Defuzzifier::Bisector);
        assert_eq!(o.no_fire, NoFirePolicy::Value(0.5));
        let i = InputVariable::new("x", 0.0, 1.0);
        assert_eq!(
            i.range_policy,
            RangePolicy::Error,
            "out of range is an error by default"
        );
        assert_eq!(
            OutputVariable::new("z", 0.0, 1.0).no_fire,
            NoFirePolicy::Error
        );
    }
}
