//! What one evaluation did, rule by rule and term by term.

use super::Firing;
use super::scratch::Scratch;
use crate::{Engine, FuzzyError};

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

impl Engine {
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
                if !self.triggered(&s.triggered, self.cons[ci as usize].rule) {
                    continue;
                }
                let t = self.cons[ci as usize].term as usize;
                let w = self.cons_strength(&s.strengths, ci);
                act[t] = o.shape.aggregation.combine(act[t], w);
            }
            term_activations.push(act);
            let y = match self.defuzzify_output(&mut s, oi, None) {
                Ok(y) => Some(y),
                Err(FuzzyError::NoRuleFired { .. }) => None,
                Err(e) => return Err(e),
            };
            s.outputs[oi] = y.unwrap_or(f64::NAN);
            outputs.push(y);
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
}
