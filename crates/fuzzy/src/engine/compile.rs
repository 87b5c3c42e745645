//! Validation and compilation of a definition into an [`Engine`], stage by stage: settings,
//! inputs, outputs, rules (antecedent programs and consequent links), buffer sizes.

use std::collections::HashSet;

use super::compiled::{CCons, CInput, COutput, CRule, Extra, Form, Op};
use crate::defuzz::{OutputShape, PlTerm};
use crate::limits::{MAX_MAGNITUDE, MAX_RESOLUTION, MAX_RULE_DEPTH, MAX_SMOOTH_KNOTS};
use crate::rule::RESERVED_WORDS;
use crate::{
    Aggregation, Defuzzifier, Engine, EngineBuilder, Expr, FuzzyError, Hedge, Implication, Rule,
    RuleBlock, SNorm, SampleGrid, TNorm, Term,
};

fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '.')
}

/// A variable's or term's name: valid characters, and not a word of the rule language.
fn check_name(kind: impl Fn() -> String, name: &str) -> Result<(), FuzzyError> {
    if !valid_name(name) {
        return Err(FuzzyError::InvalidName {
            kind: kind(),
            name: name.into(),
        });
    }
    if RESERVED_WORDS.contains(&name) {
        return Err(FuzzyError::ReservedName {
            kind: kind(),
            name: name.into(),
        });
    }
    Ok(())
}

impl Engine {
    pub(crate) fn compile(def: EngineBuilder) -> Result<Engine, FuzzyError> {
        check_settings(&def)?;
        let mut names = HashSet::new();
        let (inputs, n_mu) = compile_inputs(&def, &mut names)?;
        let mut outputs = compile_outputs(&def, &mut names)?;
        let mut p = Program::default();
        for (bi, b) in def.rule_blocks.iter().enumerate() {
            p.block(&def, n_mu, bi, b, &mut outputs)?;
        }
        check_exact(&def, &outputs)?;
        let (max_terms, max_contribs, max_xs) = buffer_sizes(&outputs);
        Ok(Engine {
            def,
            inputs,
            n_mu,
            ops: p.ops,
            lits: p.lits,
            max_stack: p.max_stack,
            rules: p.rules,
            cons: p.cons,
            extras: p.extras,
            chains: p.chains,
            blocks: p.blocks,
            activations: p.activations,
            outputs,
            max_terms,
            max_contribs,
            max_xs,
        })
    }
}

/// The exact defuzzifiers integrate piecewise-linear sets: they need maximum or bounded-sum
/// aggregation and clip or scale implication.
fn check_exact(def: &EngineBuilder, outputs: &[COutput]) -> Result<(), FuzzyError> {
    for (v, o) in def.outputs.iter().zip(outputs) {
        let exact = matches!(v.defuzzifier.parts(), Some((_, None)));
        let linear_agg = matches!(
            v.aggregation,
            Aggregation::Maximum | Aggregation::BoundedSum
        );
        if exact && (!linear_agg || o.listed) {
            return Err(FuzzyError::InvalidParameter {
                name: format!("defuzzifier of output '{}'", v.name),
                reason: "an exact defuzzifier needs Maximum or BoundedSum aggregation and Minimum or AlgebraicProduct implication; use a sampled one".into(),
            });
        }
    }
    Ok(())
}

/// At least one input and one output, and a usable knot count.
fn check_settings(def: &EngineBuilder) -> Result<(), FuzzyError> {
    if def.inputs.is_empty() {
        return Err(FuzzyError::MissingVariables("input"));
    }
    if def.outputs.is_empty() {
        return Err(FuzzyError::MissingVariables("output"));
    }
    if !(2..=MAX_SMOOTH_KNOTS).contains(&def.smooth_knots) {
        return Err(FuzzyError::InvalidParameter {
            name: "smooth_knots".into(),
            reason: format!(
                "must be from 2 to {MAX_SMOOTH_KNOTS} (frta_fuzzy::limits::MAX_SMOOTH_KNOTS), got {}",
                def.smooth_knots
            ),
        });
    }
    let bad_char = |c: char| c.is_control() || matches!(c, '#' | '%' | '\'');
    if def.name.contains(bad_char) || def.name.trim() != def.name {
        return Err(FuzzyError::InvalidParameter {
            name: "engine name".into(),
            reason: format!(
                "'{}' has a control character, '#', '%', a quote, or space at an end: FLL and FIS files could not hold it",
                crate::error::short(&def.name).escape_debug()
            ),
        });
    }
    Ok(())
}

/// A variable's name (valid, unique among all variables), range and terms.
/// What a variable may lack: an input may have no terms (a Takagi-Sugeno `Linear` term can
/// still read it), a weighted output an empty range (its value is not bounded by it).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Role {
    Input,
    WeightedOutput,
    MamdaniOutput,
}

fn check_variable(
    name: &str,
    (min, max): (f64, f64),
    terms: &[Term],
    role: Role,
    names: &mut HashSet<String>,
) -> Result<(), FuzzyError> {
    check_name(|| "variable".into(), name)?;
    if !names.insert(name.to_owned()) {
        return Err(FuzzyError::DuplicateName {
            kind: "variable".into(),
            name: name.into(),
        });
    }
    let ordered = if role == Role::WeightedOutput {
        min <= max
    } else {
        min < max
    };
    if !(min.is_finite() && max.is_finite() && ordered) || min.abs().max(max.abs()) > MAX_MAGNITUDE
    {
        return Err(FuzzyError::InvalidRange {
            variable: name.into(),
            min,
            max,
        });
    }
    if terms.is_empty() && role != Role::Input {
        return Err(FuzzyError::NoTerms {
            variable: name.into(),
        });
    }
    let mut term_names = HashSet::new();
    for t in terms {
        check_name(|| format!("term of '{name}'"), &t.name)?;
        if !term_names.insert(t.name.as_str()) {
            return Err(FuzzyError::DuplicateName {
                kind: format!("term of '{name}'"),
                name: t.name.clone(),
            });
        }
        t.membership
            .check()
            .map_err(|reason| FuzzyError::InvalidTerm {
                variable: name.into(),
                term: t.name.clone(),
                reason,
            })?;
    }
    Ok(())
}

/// The inputs, each with its offset in the fuzzified array; and the array's half length.
fn compile_inputs(
    def: &EngineBuilder,
    names: &mut HashSet<String>,
) -> Result<(Vec<CInput>, usize), FuzzyError> {
    let mut inputs = Vec::with_capacity(def.inputs.len());
    let mut n_mu = 0;
    for v in &def.inputs {
        check_variable(&v.name, (v.min, v.max), &v.terms, Role::Input, names)?;
        if let Some(t) = v.terms.iter().find(|t| t.membership.is_takagi_sugeno()) {
            return Err(FuzzyError::InvalidTerm {
                variable: v.name.clone(),
                term: t.name.clone(),
                reason: format!(
                    "is a {} (Takagi-Sugeno) term: those are output terms",
                    t.membership.kind()
                ),
            });
        }
        for t in &v.terms {
            if let crate::Membership::Function { function } = &t.membership
                && let Some(name) = function.variables().first()
            {
                return Err(FuzzyError::InvalidTerm {
                    variable: v.name.clone(),
                    term: t.name.clone(),
                    reason: format!(
                        "is a Function reading '{}': only a weighted output's Function may read variables",
                        crate::error::short(name)
                    ),
                });
            }
        }
        inputs.push(CInput {
            min: v.min,
            max: v.max,
            policy: v.range_policy,
            offset: n_mu,
            shapes: v.terms.iter().map(|t| t.membership.clone()).collect(),
        });
        n_mu += v.terms.len();
    }
    Ok((inputs, n_mu))
}

/// A sampled defuzzifier needs at least one sample (two on the inclusive grid).
fn check_defuzzifier(output: &str, d: Defuzzifier) -> Result<(), FuzzyError> {
    let (resolution, grid) = match d {
        Defuzzifier::SampledCentroid { resolution, grid }
        | Defuzzifier::SampledBisector { resolution, grid }
        | Defuzzifier::SampledSmallestOfMaximum { resolution, grid }
        | Defuzzifier::SampledMeanOfMaximum { resolution, grid }
        | Defuzzifier::SampledLargestOfMaximum { resolution, grid } => (resolution, grid),
        Defuzzifier::Centroid
        | Defuzzifier::Bisector
        | Defuzzifier::SmallestOfMaximum
        | Defuzzifier::MeanOfMaximum
        | Defuzzifier::LargestOfMaximum
        | Defuzzifier::WeightedAverage { .. }
        | Defuzzifier::WeightedSum { .. } => return Ok(()),
    };
    let least = if grid == SampleGrid::Inclusive { 2 } else { 1 };
    if !(least..=MAX_RESOLUTION).contains(&resolution) {
        return Err(FuzzyError::InvalidParameter {
            name: format!("resolution of output '{output}'"),
            reason: format!(
                "must be from {least} to {MAX_RESOLUTION} (frta_fuzzy::limits::MAX_RESOLUTION), got {resolution}"
            ),
        });
    }
    Ok(())
}

/// The outputs with their shapes linearised; consequents are linked later, rule by rule.
fn compile_outputs(
    def: &EngineBuilder,
    names: &mut HashSet<String>,
) -> Result<Vec<COutput>, FuzzyError> {
    let mut outputs = Vec::with_capacity(def.outputs.len());
    for v in &def.outputs {
        let role = if v.defuzzifier.weighted().is_some() {
            Role::WeightedOutput
        } else {
            Role::MamdaniOutput
        };
        check_variable(&v.name, (v.min, v.max), &v.terms, role, names)?;
        check_defuzzifier(&v.name, v.defuzzifier)?;
        let weighted = weighted_kind(v, def.inputs.len())?;
        let bindings = function_bindings(def, outputs.len(), weighted.is_some())?;
        outputs.push(COutput {
            shape: OutputShape {
                min: v.min,
                max: v.max,
                shapes: v.terms.iter().map(|t| t.membership.clone()).collect(),
                pl: v
                    .terms
                    .iter()
                    .map(|t| PlTerm::new(&t.membership, v.min, v.max, def.smooth_knots))
                    .collect(),
                aggregation: v.aggregation,
            },
            defuzzifier: v.defuzzifier,
            no_fire: v.no_fire,
            cons: Vec::new(),
            slots: Vec::new(),
            weighted,
            listed: false,
            bindings,
            lock_previous: v.lock_previous,
        });
    }
    Ok(outputs)
}

/// Where each variable of each `Function` term of output `oi` is in the values of an
/// evaluation (the inputs, then the outputs): a weighted output's may read any input and the
/// outputs before it (fuzzylite reads their values of this evaluation); elsewhere a Function
/// reads only `x`.
fn function_bindings(
    def: &EngineBuilder,
    oi: usize,
    weighted: bool,
) -> Result<Vec<Vec<u32>>, FuzzyError> {
    let v = &def.outputs[oi];
    v.terms
        .iter()
        .map(|t| {
            let crate::Membership::Function { function } = &t.membership else {
                return Ok(Vec::new());
            };
            function
                .variables()
                .iter()
                .map(|name| {
                    let input = def.inputs.iter().position(|i| i.name == *name);
                    let output = def.outputs[..oi].iter().position(|o| o.name == *name);
                    match (weighted, input, output) {
                        (true, Some(i), _) => Ok(i as u32),
                        (true, None, Some(j)) => Ok((def.inputs.len() + j) as u32),
                        _ => Err(FuzzyError::InvalidTerm {
                            variable: v.name.clone(),
                            term: t.name.clone(),
                            reason: format!(
                                "is a Function reading '{}': {}",
                                crate::error::short(name),
                                if weighted {
                                    "not an input nor an output before this one (fuzzylite would read its previous value)"
                                } else {
                                    "only a weighted output's Function may read variables"
                                }
                            ),
                        }),
                    }
                })
                .collect()
        })
        .collect()
}

/// For a weighted output, whether it averages and the kind of its terms (resolved as
/// fuzzylite infers it); `None` for a Mamdani output. Refuses Takagi-Sugeno terms in a Mamdani
/// output, `aggregation: none` with a Mamdani defuzzifier, terms of both kinds under an
/// automatic weighted defuzzifier, non-monotonic terms under Tsukamoto, and `Linear` terms
/// whose coefficients do not match the inputs.
fn weighted_kind(
    v: &crate::OutputVariable,
    n_inputs: usize,
) -> Result<Option<(bool, crate::Weighted)>, FuzzyError> {
    use crate::Weighted;
    let term_err = |t: &Term, reason: String| FuzzyError::InvalidTerm {
        variable: v.name.clone(),
        term: t.name.clone(),
        reason,
    };
    let Some(kind) = v.defuzzifier.weighted() else {
        if let Some(t) = v.terms.iter().find(|t| t.membership.is_takagi_sugeno()) {
            return Err(term_err(
                t,
                format!(
                    "is a {} (Takagi-Sugeno) term: it needs a weighted defuzzifier (WeightedAverage, WeightedSum)",
                    t.membership.kind()
                ),
            ));
        }
        if v.aggregation == Aggregation::None {
            return Err(FuzzyError::InvalidParameter {
                name: format!("aggregation of output '{}'", v.name),
                reason: "none needs a weighted defuzzifier (WeightedAverage, WeightedSum)".into(),
            });
        }
        return Ok(None);
    };
    for t in &v.terms {
        if let crate::Membership::Linear { coefficients } = &t.membership
            && coefficients.len() != n_inputs
            && coefficients.len() != n_inputs + 1
        {
            return Err(term_err(
                t,
                format!(
                    "is a Linear term with {} coefficients; the engine has {n_inputs} inputs (one coefficient each, and the constant)",
                    coefficients.len()
                ),
            ));
        }
    }
    // fuzzylite counts a Function as a Takagi-Sugeno term.
    let ts = v
        .terms
        .iter()
        .filter(|t| {
            t.membership.is_takagi_sugeno()
                || matches!(t.membership, crate::Membership::Function { .. })
        })
        .count();
    let mono = v
        .terms
        .iter()
        .filter(|t| t.membership.is_monotonic())
        .count();
    let resolved = match kind {
        Weighted::Automatic if ts == v.terms.len() => Weighted::TakagiSugeno,
        Weighted::Automatic if mono == v.terms.len() => Weighted::Tsukamoto,
        Weighted::Automatic if ts > 0 => {
            return Err(FuzzyError::InvalidParameter {
                name: format!("defuzzifier of output '{}'", v.name),
                reason: "its terms mix Takagi-Sugeno and other kinds: name the type (TakagiSugeno or Tsukamoto)".into(),
            });
        }
        Weighted::Tsukamoto => {
            if let Some(t) = v.terms.iter().find(|t| !t.membership.is_monotonic()) {
                return Err(term_err(
                    t,
                    format!(
                        "is a {}: a Tsukamoto output needs monotonic terms (Arc, Concave, Ramp, Sigmoid, SShape, ZShape)",
                        t.membership.kind()
                    ),
                ));
            }
            Weighted::Tsukamoto
        }
        other => other,
    };
    let average = matches!(v.defuzzifier, crate::Defuzzifier::WeightedAverage { .. });
    Ok(Some((average, resolved)))
}

/// The rules compiled so far: antecedent programs, flat literal lists, consequents.
#[derive(Default)]
struct Program {
    activations: Vec<(crate::Activation, u32, u32)>,
    ops: Vec<Op>,
    lits: Vec<u32>,
    /// Literals beyond the degrees and complements (hedged propositions, outputs read by
    /// chained rules); literal index `2 n_mu + k`.
    extras: Vec<Extra>,
    /// The consequents' hedges, flat (each `CCons` holds its range).
    chains: Vec<Hedge>,
    rules: Vec<CRule>,
    cons: Vec<CCons>,
    blocks: Vec<(TNorm, SNorm)>,
    max_stack: usize,
    block_names: HashSet<String>,
}

impl Program {
    /// Rule block `bi`: a unique name (or none), then each rule.
    fn block(
        &mut self,
        def: &EngineBuilder,
        n_mu: usize,
        bi: usize,
        b: &RuleBlock,
        outputs: &mut [COutput],
    ) -> Result<(), FuzzyError> {
        if !b.name.is_empty() && !self.block_names.insert(b.name.clone()) {
            return Err(FuzzyError::DuplicateName {
                kind: "rule block".into(),
                name: b.name.clone(),
            });
        }
        self.blocks.push((b.conjunction, b.disjunction));
        let first = self.rules.len() as u32;
        for (ri, r) in b.rules.iter().enumerate() {
            self.rule(def, n_mu, bi, b, ri, r, outputs)?;
        }
        if b.activation != crate::Activation::General {
            check_activation(b, bi, &self.rules[first as usize..])?;
            self.activations
                .push((b.activation, first, self.rules.len() as u32));
        }
        Ok(())
    }

    /// One rule: its weight and consequents checked, its antecedent compiled to a program
    /// (and a flat form where it has one), its consequents linked to their outputs.
    #[allow(clippy::too_many_arguments)]
    fn rule(
        &mut self,
        def: &EngineBuilder,
        n_mu: usize,
        bi: usize,
        b: &RuleBlock,
        ri: usize,
        r: &Rule,
        outputs: &mut [COutput],
    ) -> Result<(), FuzzyError> {
        let rule_err = |reason: String| FuzzyError::InvalidRule {
            block: b.name.clone(),
            block_index: bi,
            rule: ri,
            reason,
        };
        if !(r.weight.is_finite() && (0.0..=1.0).contains(&r.weight)) {
            return Err(rule_err(format!("weight {} is outside [0, 1]", r.weight)));
        }
        if r.consequents.is_empty() {
            return Err(rule_err("it has no consequent".into()));
        }
        // Checked before the recursive compilation below, so that it cannot overflow.
        let nesting = r.antecedent.depth();
        if nesting > MAX_RULE_DEPTH {
            return Err(rule_err(format!(
                "its antecedent is nested {nesting} deep, more than {MAX_RULE_DEPTH} (frta_fuzzy::limits::MAX_RULE_DEPTH)"
            )));
        }
        let start = self.ops.len();
        let at = RuleAt {
            block: &b.name,
            block_index: bi,
            rule: ri,
        };
        let depth = compile_expr(
            &r.antecedent,
            def,
            n_mu,
            (&mut self.ops, &mut self.extras),
            &at,
        )?;
        let reads_outputs = r
            .antecedent
            .reads_any(|v| def.outputs.iter().any(|o| o.name == v));
        self.max_stack = self.max_stack.max(depth);
        let prog = &self.ops[start..];
        let form = form_of(prog, b);
        let lstart = self.lits.len();
        if form != Form::General {
            self.lits.extend(prog.iter().filter_map(|op| match op {
                Op::Lit(i) => Some(*i),
                Op::And(_) | Op::Or(_) => None,
            }));
        }
        let rule = self.rules.len() as u32;
        self.consequents(def, bi, b, ri, r, rule, outputs)?;
        self.rules.push(CRule {
            reads_outputs,
            ops: (start as u32, self.ops.len() as u32),
            lits: (lstart as u32, self.lits.len() as u32),
            form,
            weight: r.weight,
            block: bi as u32,
        });
        Ok(())
    }

    /// Rule `ri`'s consequents linked to their outputs' terms, each with its implication, its
    /// hedge chain and the slot it aggregates into; `rule` is the rule's compiled index.
    #[allow(clippy::too_many_arguments)]
    fn consequents(
        &mut self,
        def: &EngineBuilder,
        bi: usize,
        b: &RuleBlock,
        ri: usize,
        r: &Rule,
        rule: u32,
        outputs: &mut [COutput],
    ) -> Result<(), FuzzyError> {
        // fuzzylite (C++ and Python alike) applies a consequent's hedges to the rule's
        // activation and goes on with the hedged value: hedges carry over to the consequents
        // after them in the rule. Kept, for the same outputs: each consequent's chain is its
        // own hedges, then those before it (applied last to first).
        let mut carried: Vec<Hedge> = Vec::new();
        for c in &r.consequents {
            let mut chain = c.hedges.clone();
            chain.extend_from_slice(&carried);
            carried.clone_from(&chain);
            let Some(oi) = def.outputs.iter().position(|o| o.name == c.variable) else {
                return Err(FuzzyError::UnknownVariable {
                    block: b.name.clone(),
                    block_index: bi,
                    rule: ri,
                    role: "output",
                    variable: c.variable.clone(),
                });
            };
            let Some(ti) = def.outputs[oi].terms.iter().position(|t| t.name == c.term) else {
                return Err(FuzzyError::UnknownTerm {
                    block: b.name.clone(),
                    block_index: bi,
                    rule: ri,
                    variable: c.variable.clone(),
                    term: c.term.clone(),
                });
            };
            outputs[oi].cons.push(self.cons.len() as u32);
            // Listed one per consequent when the slot per term and implication cannot hold
            // them: another implication, or hedges on this consequent's activation.
            outputs[oi].listed |=
                matches!(b.implication, Implication::Other(_)) || !chain.is_empty();
            let h0 = self.chains.len() as u32;
            self.chains.extend_from_slice(&chain);
            let hedges = (h0, self.chains.len() as u32);
            let slot = 2 * ti + usize::from(b.implication != Implication::Minimum);
            outputs[oi].slots.push((rule, slot as u32));
            self.cons.push(CCons {
                term: ti as u32,
                imp: b.implication,
                rule,
                hedges,
            });
        }
        Ok(())
    }
}

/// The form of an antecedent program, so that the common forms skip the stack machine.
fn form_of(prog: &[Op], b: &RuleBlock) -> Form {
    match prog {
        [_] => Form::Single,
        [_, _, Op::And(2)] if b.conjunction == TNorm::Minimum => Form::Min2,
        [_, _, Op::And(2)] if b.conjunction == TNorm::AlgebraicProduct => Form::Prod2,
        [_, _, Op::Or(2)] if b.disjunction == SNorm::Maximum => Form::Max2,
        [_, _, Op::Or(2)] if b.disjunction == SNorm::AlgebraicSum => Form::PSum2,
        [l @ .., Op::And(n)] if *n as usize == l.len() => Form::FlatAnd,
        [l @ .., Op::Or(n)] if *n as usize == l.len() => Form::FlatOr,
        _ => Form::General,
    }
}

/// The largest output term count, consequent contribution count and sweep length, so that
/// evaluation buffers can be sized once.
fn buffer_sizes(outputs: &[COutput]) -> (usize, usize, usize) {
    let max_terms = outputs
        .iter()
        .map(|o| o.shape.shapes.len())
        .max()
        .unwrap_or(0);
    let mut max_contribs = 0;
    let mut max_xs = 0;
    for o in outputs {
        let n = match o.shape.aggregation {
            Aggregation::Maximum if !o.listed => o.cons.len().min(2 * o.shape.shapes.len()),
            _ => o.cons.len(),
        };
        let verts = o.shape.pl.iter().map(|t| t.pts.len()).max().unwrap_or(0);
        max_contribs = max_contribs.max(n);
        // Each implied polyline holds the term's vertices plus at most one clip point per
        // segment.
        max_xs = max_xs.max(n * 2 * verts + 2);
    }
    (max_terms, max_contribs, max_xs)
}

/// An activation method's parameters are in range, and its block has no chained rule (which
/// would read the outputs in an order only General defines).
fn check_activation(b: &RuleBlock, bi: usize, rules: &[CRule]) -> Result<(), FuzzyError> {
    let bad = |reason: String| FuzzyError::InvalidParameter {
        name: format!("activation of rule block {bi} ('{}')", b.name),
        reason,
    };
    match b.activation {
        crate::Activation::First { threshold, .. }
        | crate::Activation::Last { threshold, .. }
        | crate::Activation::Threshold { threshold, .. }
            if !threshold.is_finite() =>
        {
            return Err(bad(format!("the threshold {threshold} is not finite")));
        }
        _ => {}
    }
    if let Some(k) = rules.iter().position(|r| r.reads_outputs) {
        return Err(bad(format!(
            "rule {k} reads an output: chained rules need the General activation"
        )));
    }
    Ok(())
}

/// Where a rule is, for its errors.
struct RuleAt<'a> {
    block: &'a str,
    block_index: usize,
    rule: usize,
}

/// Appends the postfix program of `e` to `ops`; returns its stack depth. Recursive: callers
/// check the tree's depth first.
fn compile_expr(
    e: &Expr,
    def: &EngineBuilder,
    n_mu: usize,
    (ops, extras): (&mut Vec<Op>, &mut Vec<Extra>),
    at: &RuleAt<'_>,
) -> Result<usize, FuzzyError> {
    match e {
        Expr::Is {
            variable,
            term,
            hedges,
        } => {
            let unknown_term = || FuzzyError::UnknownTerm {
                block: at.block.into(),
                block_index: at.block_index,
                rule: at.rule,
                variable: variable.clone(),
                term: term.clone(),
            };
            let mut offset = 0;
            for v in &def.inputs {
                if v.name == *variable {
                    let any = hedges.contains(&Hedge::Any) && term.is_empty();
                    let k = v.terms.iter().position(|t| t.name == *term);
                    if k.is_none() && !any {
                        return Err(unknown_term());
                    }
                    let base = k.map_or(u32::MAX, |k| (offset + k) as u32);
                    ops.push(Op::Lit(literal(base, hedges, n_mu, extras)));
                    return Ok(1);
                }
                offset += v.terms.len();
            }
            if let Some(oi) = def.outputs.iter().position(|o| o.name == *variable) {
                // A chained rule: it reads the output's activation so far.
                let any = hedges.contains(&Hedge::Any) && term.is_empty();
                let Some(ti) = def.outputs[oi].terms.iter().position(|t| t.name == *term) else {
                    if any {
                        ops.push(Op::Lit(literal(u32::MAX, hedges, n_mu, extras)));
                        return Ok(1);
                    }
                    return Err(unknown_term());
                };
                let extra = Extra::Output {
                    output: oi as u32,
                    term: ti as u32,
                    hedges: hedges.clone(),
                };
                let k = extras.iter().position(|e| *e == extra).unwrap_or_else(|| {
                    extras.push(extra);
                    extras.len() - 1
                });
                ops.push(Op::Lit((2 * n_mu + k) as u32));
                return Ok(1);
            }
            Err(FuzzyError::UnknownVariable {
                block: at.block.into(),
                block_index: at.block_index,
                rule: at.rule,
                role: "input",
                variable: variable.clone(),
            })
        }
        Expr::And(items) | Expr::Or(items) => {
            if items.is_empty() {
                return Err(FuzzyError::InvalidRule {
                    block: at.block.into(),
                    block_index: at.block_index,
                    rule: at.rule,
                    reason: "an empty AND/OR".into(),
                });
            }
            let mut depth = 0;
            for (k, it) in items.iter().enumerate() {
                depth = depth.max(k + compile_expr(it, def, n_mu, (&mut *ops, &mut *extras), at)?);
            }
            let n = items.len() as u32;
            ops.push(if matches!(e, Expr::And(_)) {
                Op::And(n)
            } else {
                Op::Or(n)
            });
            Ok(depth)
        }
    }
}

/// The literal index of the degree at `base` (`u32::MAX`: none, for `any`) under `hedges`:
/// the degree itself, its complement (`not`), or a hedged slot (shared by equal propositions).
fn literal(base: u32, hedges: &[Hedge], n_mu: usize, extras: &mut Vec<Extra>) -> u32 {
    match hedges {
        [] if base != u32::MAX => base,
        [Hedge::Not] if base != u32::MAX => base + n_mu as u32,
        _ => {
            let extra = Extra::Hedged {
                base,
                hedges: hedges.to_vec(),
            };
            let k = extras.iter().position(|e| *e == extra).unwrap_or_else(|| {
                extras.push(extra);
                extras.len() - 1
            });
            (2 * n_mu + k) as u32
        }
    }
}
