//! The one error type of this crate.

use std::borrow::Cow;

use thiserror::Error;

use crate::limits::MAX_QUOTED_CHARS;

/// A number for a message: plain when moderate, in exponent form when huge or tiny (so that
/// `1.7e308` does not print as 309 digits).
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-6..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// "rule 3 of block 'name'" (or "of rule block 2" when unnamed), counting from 1.
fn rule_at(block: &str, block_index: usize, rule: usize) -> String {
    if block.is_empty() {
        format!("rule {} of rule block {}", rule + 1, block_index + 1)
    } else {
        format!("rule {} of block '{block}'", rule + 1)
    }
}

/// `s`, cut to [`MAX_QUOTED_CHARS`] characters with an ellipsis when longer.
pub(crate) fn short(s: &str) -> Cow<'_, str> {
    match s.char_indices().nth(MAX_QUOTED_CHARS) {
        None => Cow::Borrowed(s),
        Some((at, _)) => Cow::Owned(format!("{}…", &s[..at])),
    }
}

/// Everything that can go wrong when building or evaluating a fuzzy engine.
///
/// Variants are structured: they name the variable, term, rule or row involved so that a
/// user can act on the message without a debugger.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FuzzyError {
    /// A membership function's parameters are invalid (non-finite, out of order, zero width).
    #[error("term '{term}' of variable '{variable}': {reason}")]
    InvalidTerm {
        /// The variable holding the term.
        variable: String,
        /// The term's name.
        term: String,
        /// What is wrong with its parameters.
        reason: String,
    },
    /// A variable's range is empty, reversed or non-finite.
    #[error(
        "variable '{variable}' has an invalid range [{}, {}]: the bounds must be finite, at most 1e150 in magnitude, with min < max", num(*min), num(*max)
    )]
    InvalidRange {
        /// The variable.
        variable: String,
        /// Lower bound given.
        min: f64,
        /// Upper bound given.
        max: f64,
    },
    /// Two variables, two terms of one variable or two rule blocks share a name.
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// What kind of item is duplicated ("variable", "term of 'x'", "rule block").
        kind: String,
        /// The duplicated name.
        name: String,
    },
    /// A name is empty or contains characters that cannot appear in a rule.
    #[error(
        "invalid {kind} name '{name}': names must be non-empty and made of letters, digits, '_' or '.'"
    )]
    InvalidName {
        /// What the name belongs to.
        kind: String,
        /// The offending name.
        name: String,
    },
    /// A variable has no terms.
    #[error("variable '{variable}' has no terms")]
    NoTerms {
        /// The variable.
        variable: String,
    },
    /// The engine has no input or no output variable.
    #[error("the engine needs at least one {0} variable")]
    MissingVariables(&'static str),
    /// A rule names a variable the engine does not have.
    #[error("{}: unknown {role} variable '{variable}'", rule_at(block, *block_index, *rule))]
    UnknownVariable {
        /// The rule block's name (may be empty).
        block: String,
        /// The rule block's index in the engine (0-based).
        block_index: usize,
        /// The rule's index within its block (0-based; messages count from 1).
        rule: usize,
        /// "input" or "output".
        role: &'static str,
        /// The name that was not found.
        variable: String,
    },
    /// A rule's antecedent names an output variable (a chained system), which this engine
    /// does not evaluate.
    #[error(
        "{}: output variable '{variable}' in an antecedent is not supported (chained systems)",
        rule_at(block, *block_index, *rule)
    )]
    OutputInAntecedent {
        /// The rule block's name (may be empty).
        block: String,
        /// The rule block's index in the engine (0-based).
        block_index: usize,
        /// The rule's index within its block (0-based; messages count from 1).
        rule: usize,
        /// The output variable.
        variable: String,
    },
    /// A rule names a term its variable does not have.
    #[error("{}: variable '{variable}' has no term '{term}'", rule_at(block, *block_index, *rule))]
    UnknownTerm {
        /// The rule block's name (may be empty).
        block: String,
        /// The rule block's index in the engine (0-based).
        block_index: usize,
        /// The rule's index within its block (0-based; messages count from 1).
        rule: usize,
        /// The variable.
        variable: String,
        /// The term that was not found.
        term: String,
    },
    /// A rule is structurally invalid (no consequent, empty AND/OR, bad weight, too deep).
    #[error("{}: {reason}", rule_at(block, *block_index, *rule))]
    InvalidRule {
        /// The rule block's name (may be empty).
        block: String,
        /// The rule block's index in the engine (0-based).
        block_index: usize,
        /// The rule's index within its block (0-based; messages count from 1).
        rule: usize,
        /// What is wrong.
        reason: String,
    },
    /// A variable or term is named by a keyword of the rule language, so no rule could name
    /// it and no FLL file could hold it.
    #[error("'{name}' cannot name a {kind}: it is a keyword of the rule language")]
    ReservedName {
        /// "variable" or "term of 'x'".
        kind: String,
        /// The keyword.
        name: String,
    },
    /// A rule's text could not be parsed.
    #[error("cannot parse rule at column {column}: {reason} (in '{}')", short(.text))]
    RuleSyntax {
        /// The rule text.
        text: String,
        /// 1-based column of the problem.
        column: usize,
        /// What was expected.
        reason: String,
    },
    /// A rule uses a construct of the fuzzylite language this engine does not support (a
    /// hedge other than `not`).
    #[error("rule at column {column}: unsupported: {construct} (in '{}')", short(.text))]
    RuleUnsupported {
        /// The rule text.
        text: String,
        /// 1-based column of the construct.
        column: usize,
        /// What is not supported.
        construct: String,
    },
    /// A configuration parameter outside its domain (resolution 0, non-finite default, ...).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: String,
        /// Why it is invalid.
        reason: String,
    },
    /// `eval` got a different number of inputs or output slots than the engine has.
    #[error("expected {expected} {what}, got {got}")]
    Arity {
        /// "inputs" or "outputs".
        what: &'static str,
        /// How many the engine has.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// An input value is NaN or infinite.
    #[error("input '{variable}' is not finite ({value})")]
    NonFiniteInput {
        /// The input variable.
        variable: String,
        /// The value given.
        value: f64,
    },
    /// An input value is outside its variable's range and the variable's policy is
    /// [`RangePolicy::Error`](crate::RangePolicy::Error).
    #[error("input '{variable}' = {} is outside its range [{}, {}]", num(*value), num(*min), num(*max))]
    InputOutOfRange {
        /// The input variable.
        variable: String,
        /// The value given.
        value: f64,
        /// Range lower bound.
        min: f64,
        /// Range upper bound.
        max: f64,
    },
    /// No rule gave the output a non-empty fuzzy set and its policy is
    /// [`NoFirePolicy::Error`](crate::NoFirePolicy::Error).
    #[error("no rule fired for output '{output}'")]
    NoRuleFired {
        /// The output variable.
        output: String,
    },
    /// An error in one row of a batch evaluation.
    #[error("row {row}: {source}")]
    AtRow {
        /// The 0-based row.
        row: usize,
        /// The row's error.
        source: Box<FuzzyError>,
    },
    /// A fuzzylite (FLL) or MATLAB (FIS) file that cannot be read.
    #[error("{format} line {line}, column {column}: {message}")]
    Parse {
        /// "FLL" or "FIS".
        format: &'static str,
        /// 1-based line.
        line: usize,
        /// 1-based column (1 when the whole line is at fault).
        column: usize,
        /// What is wrong, in words a person can act on.
        message: String,
    },
    /// A construct of a file format that this engine does not support.
    #[error("{format} line {line}: unsupported: {feature}")]
    Unsupported {
        /// "FLL" or "FIS".
        format: &'static str,
        /// 1-based line (0 when writing).
        line: usize,
        /// The construct.
        feature: String,
    },
    /// An input grid for a coverage check would be too large.
    #[error("coverage grid of {points} points exceeds the limit of {limit}")]
    GridTooLarge {
        /// Points requested.
        points: u128,
        /// The limit.
        limit: u128,
    },
}
