//! The validated engine, its builder and evaluation.

use std::cell::RefCell;
use std::collections::HashSet;

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::defuzz::{Contribution, OutputShape, PlTerm, SweepBuf};
use crate::{
    Aggregation, Defuzzifier, Expr, FuzzyError, Implication, InputVariable, Membership,
    NoFirePolicy, OutputVariable, RangePolicy, RuleBlock, SNorm, SampleGrid, TNorm,
};

/// Knots used to linearise smooth output terms for the exact defuzzifiers (see
/// [`Defuzzifier`]).
pub const DEFAULT_SMOOTH_KNOTS: usize = 4097;

/// The definition of an engine: variables, rule blocks and settings. [`build`](Self::build)
/// validates it into an [`Engine`].
///
/// Fields are public so definitions can be written, inspected, serialised (feature `serde`)
/// and edited freely; nothing is checked until `build`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct EngineBuilder {
    /// The engine's name.
    pub name: String,
    /// Input variables, in the order `eval` takes their values.
    pub inputs: Vec<InputVariable>,
    /// Output variables, in the order `eval` writes their values.
    pub outputs: Vec<OutputVariable>,
    /// Rule blocks.
    pub rule_blocks: Vec<RuleBlock>,
    /// Knots per smooth output term for the exact defuzzifiers.
    #[cfg_attr(feature = "serde", serde(default = "default_knots"))]
    pub smooth_knots: usize,
}

#[cfg(feature = "serde")]
fn default_knots() -> usize {
    DEFAULT_SMOOTH_KNOTS
}

impl EngineBuilder {
    /// An empty definition.
    #[must_use]
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            rule_blocks: Vec::new(),
            smooth_knots: DEFAULT_SMOOTH_KNOTS,
        }
    }

    /// Adds an input variable.
    #[must_use]
    pub fn input(mut self, v: InputVariable) -> Self {
        self.inputs.push(v);
        self
    }

    /// Adds an output variable.
    #[must_use]
    pub fn output(mut self, v: OutputVariable) -> Self {
        self.outputs.push(v);
        self
    }

    /// Adds a rule block.
    #[must_use]
    pub fn rule_block(mut self, b: RuleBlock) -> Self {
        self.rule_blocks.push(b);
        self
    }

    /// Sets the out-of-range policy of every input.
    #[must_use]
    pub fn range_policy(mut self, p: RangePolicy) -> Self {
        for v in &mut self.inputs {
            v.range_policy = p;
        }
        self
    }

    /// Sets the no-fire policy of every output.
    #[must_use]
    pub fn no_fire(mut self, p: NoFirePolicy) -> Self {
        for v in &mut self.outputs {
            v.no_fire = p;
        }
        self
    }

    /// Sets the defuzzifier of every output.
    #[must_use]
    pub fn defuzzifier(mut self, d: Defuzzifier) -> Self {
        for v in &mut self.outputs {
            v.defuzzifier = d;
        }
        self
    }

    /// Sets the number of knots used to linearise smooth output terms (at least 2).
    #[must_use]
    pub fn smooth_knots(mut self, knots: usize) -> Self {
        self.smooth_knots = knots;
        self
    }

    /// Validates the definition and compiles it.
    ///
    /// # Errors
    /// The first problem found, as a [`FuzzyError`]: invalid names, duplicate names, invalid
    /// ranges or terms, variables without terms, rules naming unknown variables or terms, rules
    /// without consequents, weights outside `[0, 1]`, invalid defuzzifier parameters.
    pub fn build(self) -> Result<Engine, FuzzyError> {
        Engine::compile(self)
    }
}

/// One step of a rule's antecedent program (postfix).
#[derive(Debug, Clone, Copy)]
enum Op {
    /// Push a degree: index into the fuzzified array, which holds every input term's `mu`
    /// followed by every `1 - mu` (so `not` costs nothing at evaluation).
    Lit(u32),
    And(u32),
    Or(u32),
}

/// The form of a rule's antecedent, so the common forms skip the stack machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Form {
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
struct CInput {
    min: f64,
    max: f64,
    policy: RangePolicy,
    offset: usize,
    shapes: Vec<Membership>,
}

#[derive(Debug, Clone, Copy)]
struct CRule {
    ops: (u32, u32),
    /// For the flat forms: the literal indices, in `Engine::lits`.
    lits: (u32, u32),
    form: Form,
    weight: f64,
    block: u32,
}

#[derive(Debug, Clone, Copy)]
struct CCons {
    term: u32,
    imp: Implication,
    rule: u32,
}

#[derive(Debug, Clone)]
struct COutput {
    shape: OutputShape,
    defuzzifier: Defuzzifier,
    no_fire: NoFirePolicy,
    /// Indices into `Engine::cons` of the consequents that target this output.
    cons: Vec<u32>,
    /// The same consequents as `(rule, activation slot)`, the slot being
    /// `2 * term + (implication is product)`.
    slots: Vec<(u32, u32)>,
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

/// A validated, immutable Mamdani fuzzy inference engine.
///
/// Built by [`EngineBuilder::build`]. `Engine` is `Send + Sync`: wrap it in an `Arc` to share
/// it across threads. Evaluation never allocates once a thread's scratch buffers have grown to
/// the engine's size (the first call on each thread).
///
/// ```
/// use frta_fuzzy::{Engine, InputVariable, OutputVariable, Membership, RuleBlock};
/// let engine = Engine::builder("tip")
///     .input(InputVariable::new("service", 0.0, 10.0)
///         .term("poor", Membership::Triangle { a: 0.0, b: 0.0, c: 5.0 })
///         .term("good", Membership::Triangle { a: 0.0, b: 5.0, c: 10.0 })
///         .term("excellent", Membership::Triangle { a: 5.0, b: 10.0, c: 10.0 }))
///     .output(OutputVariable::new("tip", 0.0, 30.0)
///         .term("low", Membership::Triangle { a: 0.0, b: 5.0, c: 10.0 })
///         .term("medium", Membership::Triangle { a: 10.0, b: 15.0, c: 20.0 })
///         .term("high", Membership::Triangle { a: 20.0, b: 25.0, c: 30.0 }))
///     .rule_block(RuleBlock::new("rules")
///         .parse_rule("if service is poor then tip is low")?
///         .parse_rule("if service is good then tip is medium")?
///         .parse_rule("if service is excellent then tip is high")?)
///     .build()?;
/// let tip = engine.eval_one(&[5.0])?;
/// assert!((tip - 15.0).abs() < 1e-12);
/// # Ok::<(), frta_fuzzy::FuzzyError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Engine {
    def: EngineBuilder,
    inputs: Vec<CInput>,
    n_mu: usize,
    ops: Vec<Op>,
    lits: Vec<u32>,
    max_stack: usize,
    rules: Vec<CRule>,
    cons: Vec<CCons>,
    blocks: Vec<(TNorm, SNorm)>,
    outputs: Vec<COutput>,
    max_terms: usize,
    max_contribs: usize,
    max_xs: usize,
}

/// Reusable evaluation buffers for [`Engine::eval_with`].
///
/// A `Scratch` can serve any number of engines; it grows to the largest it has seen and then
/// never allocates again.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    mu: Vec<f64>,
    nu: Vec<f64>,
    stack: Vec<f64>,
    stack_nu: Vec<f64>,
    strengths: Vec<f64>,
    slots: Vec<f64>,
    contribs: Vec<Contribution>,
    sweep: SweepBuf,
}

impl Scratch {
    /// Empty buffers; they grow on first use.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    fn ensure(&mut self, e: &Engine) {
        fn grow<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
            if v.len() < n {
                v.resize(n, fill);
            }
        }
        fn reserve<T>(v: &mut Vec<T>, n: usize) {
            if v.capacity() < n {
                v.reserve(n - v.len());
            }
        }
        grow(&mut self.mu, 2 * e.n_mu, 0.0);
        grow(&mut self.nu, 2 * e.n_mu, 0.0);
        grow(&mut self.strengths, e.rules.len(), 0.0);
        grow(&mut self.slots, 2 * e.max_terms, 0.0);
        reserve(&mut self.stack, e.max_stack);
        reserve(&mut self.stack_nu, e.max_stack);
        reserve(&mut self.contribs, e.max_contribs);
        reserve(&mut self.sweep.xs, e.max_xs);
        reserve(&mut self.sweep.polys, e.max_contribs);
        reserve(&mut self.sweep.lines, e.max_contribs);
    }
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::new());
}

/// Runs `f` with this thread's scratch buffers (fresh ones if they are already in use).
pub(crate) fn with_thread_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        Err(_) => f(&mut Scratch::new()),
    })
}

/// Evaluates through `eval` and returns the first of `n` outputs, allocating only when the
/// engine has several outputs.
pub(crate) fn first_output(
    n: usize,
    eval: impl FnOnce(&mut [f64]) -> Result<(), FuzzyError>,
) -> Result<f64, FuzzyError> {
    if n == 1 {
        let mut one = [0.0];
        eval(&mut one)?;
        return Ok(one[0]);
    }
    let mut out = vec![0.0; n];
    eval(&mut out)?;
    Ok(out[0])
}

/// What [`Engine::explain`] reports about one evaluation.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Explanation {
    /// Each rule's activation (`weight * antecedent`), block by block, rule by rule.
    pub rule_strengths: Vec<Vec<f64>>,
    /// For each output, each term's aggregated activation degree (max of the strengths of
    /// the rules concluding it, or their capped sum under bounded-sum aggregation).
    pub term_activations: Vec<Vec<f64>>,
    /// The outputs, as `eval` would return them (`None` where no rule fired and the output's
    /// policy is an error).
    pub outputs: Vec<Option<f64>>,
}

fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_alphanumeric() || c == '_' || c == '.')
}

impl Engine {
    /// Starts a definition.
    #[must_use]
    pub fn builder(name: impl Into<String>) -> EngineBuilder {
        EngineBuilder::new(name)
    }

    /// The definition this engine was built from.
    #[must_use]
    pub fn definition(&self) -> &EngineBuilder {
        &self.def
    }

    /// A copy of the definition, for building a modified engine.
    #[must_use]
    pub fn to_builder(&self) -> EngineBuilder {
        self.def.clone()
    }

    /// The engine's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.def.name
    }

    /// Number of input variables.
    #[must_use]
    pub fn num_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Number of output variables.
    #[must_use]
    pub fn num_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The same engine with every output's defuzzifier replaced.
    ///
    /// # Errors
    /// As [`EngineBuilder::build`] (e.g. a sampled defuzzifier with resolution 0).
    pub fn with_defuzzifier(&self, d: Defuzzifier) -> Result<Engine, FuzzyError> {
        self.to_builder().defuzzifier(d).build()
    }

    fn compile(def: EngineBuilder) -> Result<Engine, FuzzyError> {
        if def.inputs.is_empty() {
            return Err(FuzzyError::MissingVariables("input"));
        }
        if def.outputs.is_empty() {
            return Err(FuzzyError::MissingVariables("output"));
        }
        if def.smooth_knots < 2 {
            return Err(FuzzyError::InvalidParameter {
                name: "smooth_knots".into(),
                reason: format!("must be at least 2, got {}", def.smooth_knots),
            });
        }
        let mut names = HashSet::new();
        let check_var = |name: &str,
                         min: f64,
                         max: f64,
                         terms: &[crate::Term],
                         names: &mut HashSet<String>|
         -> Result<(), FuzzyError> {
            if !valid_name(name) {
                return Err(FuzzyError::InvalidName {
                    kind: "variable".into(),
                    name: name.into(),
                });
            }
            if !names.insert(name.to_owned()) {
                return Err(FuzzyError::DuplicateName {
                    kind: "variable".into(),
                    name: name.into(),
                });
            }
            if !(min.is_finite() && max.is_finite() && min < max) {
                return Err(FuzzyError::InvalidRange {
                    variable: name.into(),
                    min,
                    max,
                });
            }
            if terms.is_empty() {
                return Err(FuzzyError::NoTerms {
                    variable: name.into(),
                });
            }
            let mut tn = HashSet::new();
            for t in terms {
                if !valid_name(&t.name) {
                    return Err(FuzzyError::InvalidName {
                        kind: format!("term of '{name}'"),
                        name: t.name.clone(),
                    });
                }
                if !tn.insert(t.name.as_str()) {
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
        };
        let mut inputs = Vec::with_capacity(def.inputs.len());
        let mut n_mu = 0;
        for v in &def.inputs {
            check_var(&v.name, v.min, v.max, &v.terms, &mut names)?;
            inputs.push(CInput {
                min: v.min,
                max: v.max,
                policy: v.range_policy,
                offset: n_mu,
                shapes: v.terms.iter().map(|t| t.membership).collect(),
            });
            n_mu += v.terms.len();
        }
        let mut outputs = Vec::with_capacity(def.outputs.len());
        for v in &def.outputs {
            check_var(&v.name, v.min, v.max, &v.terms, &mut names)?;
            match v.defuzzifier {
                Defuzzifier::SampledCentroid { resolution, grid } => {
                    let least = if grid == SampleGrid::Inclusive { 2 } else { 1 };
                    if resolution < least {
                        return Err(FuzzyError::InvalidParameter {
                            name: format!("resolution of output '{}'", v.name),
                            reason: format!("must be at least {least}, got {resolution}"),
                        });
                    }
                }
                Defuzzifier::SampledBisector { resolution, grid }
                | Defuzzifier::SampledSmallestOfMaximum { resolution, grid }
                | Defuzzifier::SampledMeanOfMaximum { resolution, grid }
                | Defuzzifier::SampledLargestOfMaximum { resolution, grid } => {
                    let least = if grid == SampleGrid::Inclusive { 2 } else { 1 };
                    if resolution < least {
                        return Err(FuzzyError::InvalidParameter {
                            name: format!("resolution of output '{}'", v.name),
                            reason: format!("must be at least {least}, got {resolution}"),
                        });
                    }
                }
                Defuzzifier::Centroid
                | Defuzzifier::Bisector
                | Defuzzifier::SmallestOfMaximum
                | Defuzzifier::MeanOfMaximum
                | Defuzzifier::LargestOfMaximum => {}
            }
            outputs.push(COutput {
                shape: OutputShape {
                    min: v.min,
                    max: v.max,
                    shapes: v.terms.iter().map(|t| t.membership).collect(),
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
            });
        }
        let mut block_names = HashSet::new();
        let mut ops = Vec::new();
        let mut lits = Vec::new();
        let mut rules = Vec::new();
        let mut cons = Vec::new();
        let mut blocks = Vec::new();
        let mut max_stack = 0;
        for (bi, b) in def.rule_blocks.iter().enumerate() {
            if !b.name.is_empty() && !block_names.insert(b.name.as_str()) {
                return Err(FuzzyError::DuplicateName {
                    kind: "rule block".into(),
                    name: b.name.clone(),
                });
            }
            blocks.push((b.conjunction, b.disjunction));
            for (ri, r) in b.rules.iter().enumerate() {
                let rule_err = |reason: String| FuzzyError::InvalidRule {
                    block: b.name.clone(),
                    rule: ri,
                    reason,
                };
                if !(r.weight.is_finite() && (0.0..=1.0).contains(&r.weight)) {
                    return Err(rule_err(format!("weight {} is outside [0, 1]", r.weight)));
                }
                if r.consequents.is_empty() {
                    return Err(rule_err("it has no consequent".into()));
                }
                let start = ops.len();
                let depth = compile_expr(&r.antecedent, &def, n_mu, &mut ops, &b.name, ri)?;
                max_stack = max_stack.max(depth);
                let prog = &ops[start..];
                let form = match prog {
                    [_] => Form::Single,
                    [_, _, Op::And(2)] => match b.conjunction {
                        TNorm::Minimum => Form::Min2,
                        TNorm::AlgebraicProduct => Form::Prod2,
                    },
                    [_, _, Op::Or(2)] => match b.disjunction {
                        SNorm::Maximum => Form::Max2,
                        SNorm::AlgebraicSum => Form::PSum2,
                    },
                    [l @ .., Op::And(n)] if *n as usize == l.len() => Form::FlatAnd,
                    [l @ .., Op::Or(n)] if *n as usize == l.len() => Form::FlatOr,
                    _ => Form::General,
                };
                let lstart = lits.len();
                if form != Form::General {
                    lits.extend(prog.iter().filter_map(|op| match op {
                        Op::Lit(i) => Some(*i),
                        Op::And(_) | Op::Or(_) => None,
                    }));
                }
                for c in &r.consequents {
                    let Some(oi) = def.outputs.iter().position(|o| o.name == c.variable) else {
                        return Err(FuzzyError::UnknownVariable {
                            block: b.name.clone(),
                            rule: ri,
                            role: "output",
                            variable: c.variable.clone(),
                        });
                    };
                    let Some(ti) = def.outputs[oi].terms.iter().position(|t| t.name == c.term)
                    else {
                        return Err(FuzzyError::UnknownTerm {
                            block: b.name.clone(),
                            rule: ri,
                            variable: c.variable.clone(),
                            term: c.term.clone(),
                        });
                    };
                    outputs[oi].cons.push(cons.len() as u32);
                    let slot = 2 * ti + usize::from(b.implication != Implication::Minimum);
                    outputs[oi].slots.push((rules.len() as u32, slot as u32));
                    cons.push(CCons {
                        term: ti as u32,
                        imp: b.implication,
                        rule: rules.len() as u32,
                    });
                }
                rules.push(CRule {
                    ops: (start as u32, ops.len() as u32),
                    lits: (lstart as u32, lits.len() as u32),
                    form,
                    weight: r.weight,
                    block: bi as u32,
                });
            }
        }
        let max_terms = outputs
            .iter()
            .map(|o| o.shape.shapes.len())
            .max()
            .unwrap_or(0);
        let mut max_contribs = 0;
        let mut max_xs = 0;
        for o in &outputs {
            let n = match o.shape.aggregation {
                Aggregation::Maximum => o.cons.len().min(2 * o.shape.shapes.len()),
                Aggregation::BoundedSum => o.cons.len(),
            };
            let verts = o.shape.pl.iter().map(|t| t.pts.len()).max().unwrap_or(0);
            max_contribs = max_contribs.max(n);
            // Each implied polyline holds the term's vertices plus at most one clip point
            // per segment.
            max_xs = max_xs.max(n * 2 * verts + 2);
        }
        Ok(Engine {
            def,
            inputs,
            n_mu,
            ops,
            lits,
            max_stack,
            rules,
            cons,
            blocks,
            outputs,
            max_terms,
            max_contribs,
            max_xs,
        })
    }

    /// Evaluates the engine: `inputs` in input order, results written to `outputs` in
    /// output order.
    ///
    /// Uses a per-thread [`Scratch`]: no heap allocation after the first call on a thread.
    ///
    /// # Errors
    /// [`FuzzyError::Arity`] for wrong slice lengths, [`FuzzyError::NonFiniteInput`] for NaN
    /// or infinite inputs, [`FuzzyError::InputOutOfRange`] under the error range policy,
    /// [`FuzzyError::NoRuleFired`] under the error no-fire policy. On error `outputs` may be
    /// partly written.
    ///
    /// # Complexity
    /// O(terms + rule size) for firing; for the exact centroid, O(k² v log(kv)) per output
    /// with `k` active consequent terms of `v` vertices each.
    pub fn eval(&self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), FuzzyError> {
        with_thread_scratch(|s| self.eval_with(s, inputs, outputs))
    }

    /// Evaluates and returns the first output (convenient for single-output engines).
    ///
    /// # Errors
    /// As [`eval`](Self::eval).
    pub fn eval_one(&self, inputs: &[f64]) -> Result<f64, FuzzyError> {
        first_output(self.outputs.len(), |out| self.eval(inputs, out))
    }

    /// [`eval`](Self::eval) with caller-owned buffers (no thread-local access).
    ///
    /// # Errors
    /// As [`eval`](Self::eval).
    pub fn eval_with(
        &self,
        scratch: &mut Scratch,
        inputs: &[f64],
        outputs: &mut [f64],
    ) -> Result<(), FuzzyError> {
        self.eval_impl(scratch, inputs, outputs, Firing::Standard)
    }

    pub(crate) fn eval_impl(
        &self,
        s: &mut Scratch,
        inputs: &[f64],
        outputs: &mut [f64],
        firing: Firing,
    ) -> Result<(), FuzzyError> {
        if outputs.len() != self.outputs.len() {
            return Err(FuzzyError::Arity {
                what: "outputs",
                expected: self.outputs.len(),
                got: outputs.len(),
            });
        }
        s.ensure(self);
        self.fire(s, inputs, firing)?;
        for (oi, slot) in outputs.iter_mut().enumerate() {
            *slot = self.defuzzify_output(s, oi)?;
        }
        Ok(())
    }

    /// Fuzzifies the inputs and computes every rule's strength into `s.strengths`.
    fn fire(&self, s: &mut Scratch, inputs: &[f64], firing: Firing) -> Result<(), FuzzyError> {
        if inputs.len() != self.inputs.len() {
            return Err(FuzzyError::Arity {
                what: "inputs",
                expected: self.inputs.len(),
                got: inputs.len(),
            });
        }
        for (i, (v, &x)) in self.inputs.iter().zip(inputs).enumerate() {
            if !x.is_finite() {
                return Err(FuzzyError::NonFiniteInput {
                    variable: self.def.inputs[i].name.clone(),
                    value: x,
                });
            }
            let x = if x < v.min || x > v.max {
                match v.policy {
                    RangePolicy::Error => {
                        return Err(FuzzyError::InputOutOfRange {
                            variable: self.def.inputs[i].name.clone(),
                            value: x,
                            min: v.min,
                            max: v.max,
                        });
                    }
                    RangePolicy::Clamp => x.clamp(v.min, v.max),
                    RangePolicy::AsGiven => x,
                }
            } else {
                x
            };
            for (k, m) in v.shapes.iter().enumerate() {
                s.mu[v.offset + k] = m.degree(x);
            }
        }
        let n = self.n_mu;
        let (mu, neg) = s.mu.split_at_mut(n);
        for (d, m) in neg[..n].iter_mut().zip(mu.iter()) {
            *d = 1.0 - *m;
        }
        match firing {
            Firing::Standard => {
                let mu = &s.mu[..2 * n];
                for (ri, r) in self.rules.iter().enumerate() {
                    let (l0, l1) = (r.lits.0 as usize, r.lits.1 as usize);
                    let v = match r.form {
                        Form::Single => mu[self.lits[l0] as usize],
                        Form::Min2 | Form::Prod2 | Form::Max2 | Form::PSum2 => {
                            let a = mu[self.lits[l0] as usize];
                            let b = mu[self.lits[l0 + 1] as usize];
                            match r.form {
                                Form::Min2 => {
                                    if b < a {
                                        b
                                    } else {
                                        a
                                    }
                                }
                                Form::Prod2 => a * b,
                                Form::Max2 => {
                                    if b > a {
                                        b
                                    } else {
                                        a
                                    }
                                }
                                _ => a + b - a * b,
                            }
                        }
                        Form::FlatAnd => {
                            let and = self.blocks[r.block as usize].0;
                            fold(&self.lits[l0..l1], mu, |a, b| and.apply(a, b))
                        }
                        Form::FlatOr => {
                            let or = self.blocks[r.block as usize].1;
                            fold(&self.lits[l0..l1], mu, |a, b| or.apply(a, b))
                        }
                        Form::General => {
                            let (and, or) = self.blocks[r.block as usize];
                            let ops = &self.ops[r.ops.0 as usize..r.ops.1 as usize];
                            run_ops(ops, mu, &mut s.stack, and, or)
                        }
                    };
                    s.strengths[ri] = r.weight * v;
                }
            }
            Firing::Intuitionistic { lambda } => {
                for k in 0..n {
                    let m = s.mu[k];
                    let nu = (1.0 - m) / (1.0 + lambda * m);
                    s.nu[k] = nu;
                    // A negated proposition swaps membership and non-membership.
                    s.mu[n + k] = nu;
                    s.nu[n + k] = m;
                }
                for (ri, r) in self.rules.iter().enumerate() {
                    let l0 = r.lits.0 as usize;
                    let (m, nu) = match r.form {
                        // Two propositions: intuitionistic AND is (min mu, max nu), OR the
                        // reverse, whatever the block's operators.
                        Form::Min2 | Form::Prod2 | Form::Max2 | Form::PSum2 => {
                            let (a, b) = (self.lits[l0] as usize, self.lits[l0 + 1] as usize);
                            let (ma, mb, na, nb) = (s.mu[a], s.mu[b], s.nu[a], s.nu[b]);
                            if matches!(r.form, Form::Min2 | Form::Prod2) {
                                (ma.min(mb), na.max(nb))
                            } else {
                                (ma.max(mb), na.min(nb))
                            }
                        }
                        Form::Single => {
                            let a = self.lits[l0] as usize;
                            (s.mu[a], s.nu[a])
                        }
                        Form::FlatAnd | Form::FlatOr | Form::General => {
                            let ops = &self.ops[r.ops.0 as usize..r.ops.1 as usize];
                            run_ops_ifs(ops, &s.mu, &s.nu, &mut s.stack, &mut s.stack_nu)
                        }
                    };
                    // The midpoint of the vague interval [mu, 1 - nu].
                    s.strengths[ri] = r.weight * (0.5 * (1.0 + m - nu)).clamp(0.0, 1.0);
                }
            }
        }
        Ok(())
    }

    /// Collects output `oi`'s contributions into `s.contribs` (and per-term activations into
    /// `s.slots`).
    fn collect(&self, s: &mut Scratch, oi: usize) {
        let o = &self.outputs[oi];
        s.contribs.clear();
        let nt = o.shape.shapes.len();
        match o.shape.aggregation {
            Aggregation::Maximum => {
                let slots = &mut s.slots[..2 * nt];
                slots.fill(0.0);
                for &(ri, k) in &o.slots {
                    let w = s.strengths[ri as usize];
                    let k = k as usize;
                    if w > slots[k] {
                        slots[k] = w;
                    }
                }
                for (k, &w) in slots.iter().enumerate() {
                    if w > 0.0 {
                        s.contribs.push(Contribution {
                            term: k / 2,
                            w,
                            imp: if k % 2 == 0 {
                                Implication::Minimum
                            } else {
                                Implication::AlgebraicProduct
                            },
                        });
                    }
                }
            }
            Aggregation::BoundedSum => {
                for &ci in &o.cons {
                    let c = self.cons[ci as usize];
                    let w = s.strengths[self.rule_of(ci)];
                    if w > 0.0 {
                        s.contribs.push(Contribution {
                            term: c.term as usize,
                            w,
                            imp: c.imp,
                        });
                    }
                }
            }
        }
    }

    #[inline]
    fn rule_of(&self, ci: u32) -> usize {
        self.cons[ci as usize].rule as usize
    }

    fn defuzzify_output(&self, s: &mut Scratch, oi: usize) -> Result<f64, FuzzyError> {
        self.collect(s, oi);
        let o = &self.outputs[oi];
        match o.shape.defuzzify(o.defuzzifier, &s.contribs, &mut s.sweep) {
            Some(y) => Ok(y),
            None => match o.no_fire {
                NoFirePolicy::Value(v) => Ok(v),
                NoFirePolicy::Error => Err(FuzzyError::NoRuleFired {
                    output: self.def.outputs[oi].name.clone(),
                }),
            },
        }
    }

    /// Evaluates many rows: `inputs` holds `rows * num_inputs()` values row by row, and
    /// `outputs` receives `rows * num_outputs()` values row by row.
    ///
    /// # Errors
    /// [`FuzzyError::Arity`] when the slice lengths do not match; the first failing row as
    /// [`FuzzyError::AtRow`].
    pub fn eval_batch(&self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), FuzzyError> {
        let (ni, no) = (self.inputs.len(), self.outputs.len());
        if !inputs.len().is_multiple_of(ni) {
            return Err(FuzzyError::Arity {
                what: "inputs (a multiple of the input count)",
                expected: inputs.len().div_ceil(ni) * ni,
                got: inputs.len(),
            });
        }
        let rows = inputs.len() / ni;
        if outputs.len() != rows * no {
            return Err(FuzzyError::Arity {
                what: "outputs",
                expected: rows * no,
                got: outputs.len(),
            });
        }
        with_thread_scratch(|s| {
            for (row, (x, y)) in inputs
                .chunks_exact(ni)
                .zip(outputs.chunks_exact_mut(no))
                .enumerate()
            {
                self.eval_with(s, x, y).map_err(|e| FuzzyError::AtRow {
                    row,
                    source: Box::new(e),
                })?;
            }
            Ok(())
        })
    }

    /// Evaluates and reports every rule's strength and every output term's activation.
    ///
    /// # Errors
    /// As [`eval`](Self::eval), except that an output for which no rule fired is reported as
    /// `None` rather than an error.
    pub fn explain(&self, inputs: &[f64]) -> Result<Explanation, FuzzyError> {
        self.explain_impl(inputs, Firing::Standard)
    }

    pub(crate) fn explain_impl(
        &self,
        inputs: &[f64],
        firing: Firing,
    ) -> Result<Explanation, FuzzyError> {
        let mut s = Scratch::new();
        s.ensure(self);
        self.fire(&mut s, inputs, firing)?;
        let mut rule_strengths = vec![Vec::new(); self.blocks.len()];
        for (ri, r) in self.rules.iter().enumerate() {
            rule_strengths[r.block as usize].push(s.strengths[ri]);
        }
        let mut term_activations = Vec::with_capacity(self.outputs.len());
        let mut outputs = Vec::with_capacity(self.outputs.len());
        for oi in 0..self.outputs.len() {
            let o = &self.outputs[oi];
            let mut act = vec![0.0_f64; o.shape.shapes.len()];
            for &ci in &o.cons {
                let t = self.cons[ci as usize].term as usize;
                let w = s.strengths[self.rule_of(ci)];
                act[t] = match o.shape.aggregation {
                    Aggregation::Maximum => act[t].max(w),
                    Aggregation::BoundedSum => (act[t] + w).min(1.0),
                };
            }
            term_activations.push(act);
            outputs.push(match self.defuzzify_output(&mut s, oi) {
                Ok(y) => Some(y),
                Err(FuzzyError::NoRuleFired { .. }) => None,
                Err(e) => return Err(e),
            });
        }
        Ok(Explanation {
            rule_strengths,
            term_activations,
            outputs,
        })
    }

    /// Whether any rule gives output `oi` a non-zero activation at `inputs` (no range or
    /// finiteness checks beyond `eval`'s).
    pub(crate) fn fires(
        &self,
        s: &mut Scratch,
        inputs: &[f64],
        oi: usize,
    ) -> Result<bool, FuzzyError> {
        s.ensure(self);
        self.fire(s, inputs, Firing::Standard)?;
        self.collect(s, oi);
        Ok(!s.contribs.is_empty())
    }

    pub(crate) fn input_ranges(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.inputs.iter().map(|v| (v.min, v.max))
    }
}

fn compile_expr(
    e: &Expr,
    def: &EngineBuilder,
    n_mu: usize,
    ops: &mut Vec<Op>,
    block: &str,
    rule: usize,
) -> Result<usize, FuzzyError> {
    match e {
        Expr::Is {
            variable,
            term,
            negated,
        } => {
            let mut offset = 0;
            for v in &def.inputs {
                if v.name == *variable {
                    let Some(k) = v.terms.iter().position(|t| t.name == *term) else {
                        return Err(FuzzyError::UnknownTerm {
                            block: block.into(),
                            rule,
                            variable: variable.clone(),
                            term: term.clone(),
                        });
                    };
                    let idx = offset + k + if *negated { n_mu } else { 0 };
                    ops.push(Op::Lit(idx as u32));
                    return Ok(1);
                }
                offset += v.terms.len();
            }
            Err(FuzzyError::UnknownVariable {
                block: block.into(),
                rule,
                role: if def.outputs.iter().any(|o| o.name == *variable) {
                    "input (outputs in antecedents are not supported)"
                } else {
                    "input"
                },
                variable: variable.clone(),
            })
        }
        Expr::And(items) | Expr::Or(items) => {
            if items.is_empty() {
                return Err(FuzzyError::InvalidRule {
                    block: block.into(),
                    rule,
                    reason: "an empty AND/OR".into(),
                });
            }
            let mut depth = 0;
            for (k, it) in items.iter().enumerate() {
                depth = depth.max(k + compile_expr(it, def, n_mu, ops, block, rule)?);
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

#[inline]
fn fold(lits: &[u32], mu: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    let mut acc = mu[lits[0] as usize];
    for &i in &lits[1..] {
        acc = f(acc, mu[i as usize]);
    }
    acc
}

fn run_ops(ops: &[Op], mu: &[f64], stack: &mut Vec<f64>, and: TNorm, or: SNorm) -> f64 {
    stack.clear();
    for op in ops {
        match *op {
            Op::Lit(i) => stack.push(mu[i as usize]),
            Op::And(n) | Op::Or(n) => {
                let at = stack.len() - n as usize;
                let mut acc = stack[at];
                for &v in &stack[at + 1..] {
                    acc = if matches!(op, Op::And(_)) {
                        and.apply(acc, v)
                    } else {
                        or.apply(acc, v)
                    };
                }
                stack.truncate(at);
                stack.push(acc);
            }
        }
    }
    stack.pop().unwrap_or(0.0)
}

fn run_ops_ifs(
    ops: &[Op],
    mu: &[f64],
    nu: &[f64],
    sm: &mut Vec<f64>,
    sn: &mut Vec<f64>,
) -> (f64, f64) {
    sm.clear();
    sn.clear();
    for op in ops {
        match *op {
            Op::Lit(i) => {
                sm.push(mu[i as usize]);
                sn.push(nu[i as usize]);
            }
            Op::And(n) | Op::Or(n) => {
                let at = sm.len() - n as usize;
                let (mut am, mut an) = (sm[at], sn[at]);
                for k in at + 1..sm.len() {
                    if matches!(op, Op::And(_)) {
                        am = am.min(sm[k]);
                        an = an.max(sn[k]);
                    } else {
                        am = am.max(sm[k]);
                        an = an.min(sn[k]);
                    }
                }
                sm.truncate(at);
                sn.truncate(at);
                sm.push(am);
                sn.push(an);
            }
        }
    }
    (sm.pop().unwrap_or(0.0), sn.pop().unwrap_or(1.0))
}

#[cfg(feature = "serde")]
impl Serialize for Engine {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.def.serialize(serializer)
    }
}

#[cfg(feature = "serde")]
impl<'de> Deserialize<'de> for Engine {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        EngineBuilder::deserialize(deserializer)?
            .build()
            .map_err(serde::de::Error::custom)
    }
}
