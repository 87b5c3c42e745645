//! The one error type of this crate.

use thiserror::Error;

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
        "variable '{variable}' has an invalid range [{min}, {max}]: the bounds must be finite with min < max"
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
    /// A rule names a variable the engine does not have (or names an output in an antecedent).
    #[error("rule {rule} of block '{block}': unknown {role} variable '{variable}'")]
    UnknownVariable {
        /// The rule block.
        block: String,
        /// The rule's index within its block (0-based).
        rule: usize,
        /// "input" or "output".
        role: &'static str,
        /// The name that was not found.
        variable: String,
    },
    /// A rule names a term its variable does not have.
    #[error("rule {rule} of block '{block}': variable '{variable}' has no term '{term}'")]
    UnknownTerm {
        /// The rule block.
        block: String,
        /// The rule's index within its block (0-based).
        rule: usize,
        /// The variable.
        variable: String,
        /// The term that was not found.
        term: String,
    },
    /// A rule is structurally invalid (no consequent, empty AND/OR, bad weight).
    #[error("rule {rule} of block '{block}': {reason}")]
    InvalidRule {
        /// The rule block.
        block: String,
        /// The rule's index within its block (0-based).
        rule: usize,
        /// What is wrong.
        reason: String,
    },
    /// A rule's text could not be parsed.
    #[error("cannot parse rule at column {column}: {reason} (in '{text}')")]
    RuleSyntax {
        /// The rule text.
        text: String,
        /// 1-based column of the problem.
        column: usize,
        /// What was expected.
        reason: String,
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
    #[error("input '{variable}' = {value} is outside its range [{min}, {max}]")]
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
