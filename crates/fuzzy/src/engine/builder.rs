//! The definition of an engine, as users write it.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use super::DEFAULT_SMOOTH_KNOTS;
use crate::{
    Defuzzifier, Engine, FuzzyError, InputVariable, NoFirePolicy, OutputVariable, RangePolicy,
    RuleBlock,
};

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
