//! The compiled form of an engine: flat arrays that evaluation walks without allocating.

use crate::defuzz::OutputShape;
use crate::{Defuzzifier, Implication, Membership, NoFirePolicy, RangePolicy};

/// One step of a rule's antecedent program (postfix).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Op {
    /// Push a degree: index into the fuzzified array, which holds every input term's `mu`
    /// followed by every `1 - mu` (so `not` costs nothing at evaluation).
    Lit(u32),
    And(u32),
    Or(u32),
}

/// The form of a rule's antecedent, so the common forms skip the stack machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Form {
    Single,
    /// Two propositions, operator resolved at build time (the shape of every rule-table rule).
    Min2,
    Prod2,
    Max2,
    PSum2,
    FlatAnd,
    FlatOr,
    General,
}

#[derive(Debug, Clone)]
pub(crate) struct CInput {
    pub(super) min: f64,
    pub(super) max: f64,
    pub(super) policy: RangePolicy,
    pub(super) offset: usize,
    pub(super) shapes: Vec<Membership>,
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct CRule {
    /// Whether its antecedent reads an output's activation (fuzzylite's chained rules).
    pub(super) reads_outputs: bool,
    pub(super) ops: (u32, u32),
    /// For the flat forms: the literal indices, in `Engine::lits`.
    pub(super) lits: (u32, u32),
    pub(super) form: Form,
    pub(super) weight: f64,
    pub(super) block: u32,
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct CCons {
    pub(super) term: u32,
    pub(super) imp: Implication,
    pub(super) rule: u32,
    /// Range of its hedges in `Engine::chains`.
    pub(super) hedges: (u32, u32),
}

#[derive(Debug, Clone)]
pub(crate) struct COutput {
    pub(super) shape: OutputShape,
    pub(super) defuzzifier: Defuzzifier,
    pub(super) no_fire: NoFirePolicy,
    /// Indices into `Engine::cons` of the consequents that target this output.
    pub(super) cons: Vec<u32>,
    /// The same consequents as `(rule, activation slot)`, the slot being
    /// `2 * term + (implication is product)`.
    pub(super) slots: Vec<(u32, u32)>,
    /// A weighted output: whether it averages (else sums), and where `z` comes from
    /// (resolved: never `Automatic` unless the terms are neither kind).
    pub(super) weighted: Option<(bool, crate::Weighted)>,
    /// Whether its contributions are listed one per consequent even under maximum
    /// aggregation (an implication other than clip and scale targets it).
    pub(super) listed: bool,
    /// Per term, for a `Function` term: where each of its variables is in the evaluation's
    /// values (inputs, then outputs).
    pub(super) bindings: Vec<Vec<u32>>,
    /// fuzzylite's `lock-previous`.
    pub(super) lock_previous: bool,
}

/// How rule strengths are computed from memberships.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Firing {
    Standard,
    /// Intuitionistic (vague) firing with the Sugeno complement of parameter `lambda`.
    Intuitionistic {
        lambda: f64,
    },
}

/// A literal beyond the fuzzified degrees and their complements, at `mu[2 n_mu + k]`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Extra {
    /// An input's degree at `base` (`u32::MAX`: none, for `any`) under hedges; computed after
    /// fuzzification.
    Hedged {
        base: u32,
        hedges: Vec<crate::Hedge>,
    },
    /// The activation of `term` of `output` from the rules fired before (fuzzylite: the
    /// output's aggregated activation of the term so far), under hedges; computed before each
    /// rule that reads it.
    Output {
        output: u32,
        term: u32,
        hedges: Vec<crate::Hedge>,
    },
}
