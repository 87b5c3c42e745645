//! The validated engine, its builder and evaluation.
//!
//! `builder` holds the definition users write; `compile` validates it and flattens it into
//! the arrays of `compiled`; `fire` fuzzifies and fires the rules; `scratch` holds the
//! buffers evaluation reuses; `explain` reports one evaluation in detail. This file holds the
//! `Engine` type and its public evaluation API.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

mod builder;
mod compile;
mod compiled;
mod explain;
mod fire;
mod scratch;

pub use builder::EngineBuilder;
pub(crate) use compiled::Firing;
use compiled::{CCons, CInput, COutput, CRule, Op};
pub use explain::Explanation;
pub use scratch::Scratch;
pub(crate) use scratch::{first_output, with_thread_scratch};

use crate::{Defuzzifier, FuzzyError, NoFirePolicy, SNorm, TNorm};

/// Knots used to linearise smooth output terms for the exact defuzzifiers (see
/// [`Defuzzifier`]).
pub const DEFAULT_SMOOTH_KNOTS: usize = 4097;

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
    /// Literals beyond the degrees and complements, at `mu[2 n_mu + k]`.
    extras: Vec<compiled::Extra>,
    /// The consequents' hedges, flat.
    chains: Vec<crate::Hedge>,
    blocks: Vec<(TNorm, SNorm)>,
    /// The blocks whose activation is not General: method and rule range.
    activations: Vec<(crate::Activation, u32, u32)>,
    outputs: Vec<COutput>,
    max_terms: usize,
    max_contribs: usize,
    max_xs: usize,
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
        self.eval_full(s, inputs, outputs, firing, None)
    }

    /// [`eval_impl`](Self::eval_impl) with the previous evaluation's outputs for
    /// `lock-previous` (updated with this evaluation's).
    pub(crate) fn eval_full(
        &self,
        s: &mut Scratch,
        inputs: &[f64],
        outputs: &mut [f64],
        firing: Firing,
        previous: Option<&mut [f64]>,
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
            let before = previous.as_deref().map(|p| p[oi]);
            *slot = self.defuzzify_output(s, oi, before)?;
            s.outputs[oi] = *slot;
        }
        if let Some(p) = previous {
            p.copy_from_slice(outputs);
        }
        Ok(())
    }

    pub(super) fn defuzzify_output(
        &self,
        s: &mut Scratch,
        oi: usize,
        previous: Option<f64>,
    ) -> Result<f64, FuzzyError> {
        let o = &self.outputs[oi];
        let value = match o.weighted {
            Some((average, kind)) => self.weighted_output(s, oi, average, kind),
            None => {
                self.collect(s, oi);
                o.shape.defuzzify(o.defuzzifier, &s.contribs, &mut s.sweep)
            }
        };
        // fuzzylite: a NaN output takes the previous value when locked, then the default.
        let value = value
            .filter(|y| !y.is_nan())
            .or_else(|| previous.filter(|p| o.lock_previous && !p.is_nan()));
        match value {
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

    pub(crate) fn input_ranges(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.inputs.iter().map(|v| (v.min, v.max))
    }
}

impl Engine {
    /// A weighted output (Takagi-Sugeno, Tsukamoto): each term's activation is its rules'
    /// degrees aggregated with the output's aggregation (summed for none), then `sum w z`
    /// (divided by `sum w` when averaging), fuzzylite's `WeightedAverage` and `WeightedSum`.
    /// `None` when no rule concludes on the output, or the result is not a number (no
    /// weight).
    fn weighted_output(
        &self,
        s: &mut Scratch,
        oi: usize,
        average: bool,
        kind: crate::Weighted,
    ) -> Option<f64> {
        let o = &self.outputs[oi];
        if o.cons.is_empty() {
            return None;
        }
        let nt = o.shape.shapes.len();
        let (act, seen) = s.slots[..2 * nt].split_at_mut(nt);
        seen.fill(0.0);
        for &ci in &o.cons {
            if !self.triggered(&s.triggered, self.cons[ci as usize].rule) {
                continue;
            }
            let k = self.cons[ci as usize].term as usize;
            let w = self.cons_strength(&s.strengths, ci);
            act[k] = if seen[k] == 0.0 {
                w
            } else {
                o.shape.aggregation.combine(act[k], w)
            };
            seen[k] = 1.0;
        }
        if seen.iter().all(|f| *f == 0.0) {
            return None;
        }
        let (mut sum, mut weights) = (0.0, 0.0);
        for k in 0..nt {
            if seen[k] == 0.0 {
                continue;
            }
            let (w, term) = (act[k], &o.shape.shapes[k]);
            let ni = self.inputs.len();
            let z = match (kind, term) {
                (crate::Weighted::Tsukamoto, _) => term.tsukamoto(w).unwrap_or(f64::NAN),
                (_, crate::Membership::Function { function }) => {
                    let (inputs, outputs) = (&s.inputs, &s.outputs);
                    function.eval_with(w, |v| {
                        let at = o.bindings[k][v] as usize;
                        if at < ni {
                            inputs[at]
                        } else {
                            outputs[at - ni]
                        }
                    })
                }
                _ => term.weighted_value(w, &s.inputs[..ni]),
            };
            sum += w * z;
            weights += w;
        }
        let y = if average { sum / weights } else { sum };
        (!y.is_nan()).then_some(y)
    }
}

/// A sequence of evaluations of one engine that carries each output's previous value, for
/// fuzzylite's `lock-previous` (the only state an evaluation can need): each
/// [`eval`](Self::eval) sees the outputs of the one before. Owns its scratch buffers, so a
/// session allocates nothing once warm.
///
/// ```
/// use frta_fuzzy::Engine;
/// let fll = "Engine: e
/// InputVariable: x
///   range: 0 1
///   term: low Triangle 0 0 0.5
/// OutputVariable: y
///   range: 0 1
///   lock-previous: true
///   default: nan
///   defuzzifier: Centroid 100
///   term: a Triangle 0 0.5 1
/// RuleBlock:
///   rule: if x is low then y is a";
/// let e = Engine::from_fll(fll)?;
/// let mut session = e.session();
/// let mut y = [0.0];
/// session.eval(&[0.1], &mut y)?;
/// let first = y[0];
/// session.eval(&[0.9], &mut y)?; // no rule fires: the previous value
/// assert_eq!(y[0], first);
/// assert!(e.eval_one(&[0.9])?.is_nan()); // a fresh evaluation has none
/// # Ok::<(), frta_fuzzy::FuzzyError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Session<'e> {
    engine: &'e Engine,
    scratch: Scratch,
    previous: Vec<f64>,
}

impl Engine {
    /// A [`Session`] of evaluations that carry the previous outputs (all NaN at first).
    #[must_use]
    pub fn session(&self) -> Session<'_> {
        Session {
            engine: self,
            scratch: Scratch::new(),
            previous: vec![f64::NAN; self.outputs.len()],
        }
    }
}

impl Session<'_> {
    /// Evaluates `inputs` into `outputs`, a `lock-previous` output that comes out NaN taking
    /// its value of the previous call.
    ///
    /// # Errors
    /// As [`Engine::eval`].
    pub fn eval(&mut self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), FuzzyError> {
        self.engine.eval_full(
            &mut self.scratch,
            inputs,
            outputs,
            Firing::Standard,
            Some(&mut self.previous),
        )
    }

    /// The outputs of the last evaluation (NaN before the first).
    #[must_use]
    pub fn previous(&self) -> &[f64] {
        &self.previous
    }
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
