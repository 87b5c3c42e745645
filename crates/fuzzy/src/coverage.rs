//! Where in the input space no rule can fire.

use crate::{Engine, FuzzyError, Scratch};

/// Largest grid [`Engine::no_fire_regions`] will walk.
pub const MAX_COVERAGE_POINTS: u128 = 4_000_000;

/// A box of the input space where no rule fires for an output, found on a grid.
///
/// The box runs from `lower` to `upper` (inclusive grid points) along the last input and is a
/// single grid coordinate along every other input.
#[derive(Debug, Clone, PartialEq)]
pub struct NoFireRegion {
    /// The output variable left without a fired rule.
    pub output: String,
    /// The box's lower corner.
    pub lower: Vec<f64>,
    /// The box's upper corner.
    pub upper: Vec<f64>,
}

impl Engine {
    /// Reports the input regions where no rule can fire, for every output.
    ///
    /// Each input's range is walked on `samples_per_input` evenly spaced points (ends
    /// included) together with every breakpoint of its terms that lies in the range, so a
    /// gap between two terms that touch only at a point is found. Consecutive uncovered
    /// points along the last input are merged into one region. It is a sampled check: a gap
    /// narrower than the grid spacing and away from every breakpoint can be missed.
    ///
    /// # Errors
    /// [`FuzzyError::InvalidParameter`] if `samples_per_input < 2`;
    /// [`FuzzyError::GridTooLarge`] if the grid exceeds [`MAX_COVERAGE_POINTS`].
    ///
    /// ```
    /// use frta_fuzzy::{Engine, InputVariable, OutputVariable, Membership, RuleBlock};
    /// let e = Engine::builder("gap")
    ///     .input(InputVariable::new("x", 0.0, 1.0)
    ///         .term("low", Membership::Triangle { a: 0.0, b: 0.0, c: 0.4 })
    ///         .term("high", Membership::Triangle { a: 0.6, b: 1.0, c: 1.0 }))
    ///     .output(OutputVariable::new("y", 0.0, 1.0)
    ///         .term("t", Membership::Triangle { a: 0.0, b: 0.5, c: 1.0 }))
    ///     .rule_block(RuleBlock::new("r")
    ///         .parse_rule("if x is low then y is t")?
    ///         .parse_rule("if x is high then y is t")?)
    ///     .build()?;
    /// let gaps = e.no_fire_regions(11)?;
    /// assert_eq!(gaps.len(), 1);
    /// assert_eq!((gaps[0].lower[0], gaps[0].upper[0]), (0.4, 0.6));
    /// # Ok::<(), frta_fuzzy::FuzzyError>(())
    /// ```
    pub fn no_fire_regions(
        &self,
        samples_per_input: usize,
    ) -> Result<Vec<NoFireRegion>, FuzzyError> {
        if samples_per_input < 2 {
            return Err(FuzzyError::InvalidParameter {
                name: "samples_per_input".into(),
                reason: format!("must be at least 2, got {samples_per_input}"),
            });
        }
        // The grid's size, checked before any grid is built (saturating: no overflow).
        let planned = (0..self.num_inputs()).fold(1u128, |acc, _| {
            acc.saturating_mul(samples_per_input as u128)
        });
        if planned > MAX_COVERAGE_POINTS {
            return Err(FuzzyError::GridTooLarge {
                points: planned,
                limit: MAX_COVERAGE_POINTS,
            });
        }
        let grids: Vec<Vec<f64>> = self
            .input_ranges()
            .zip(&self.definition().inputs)
            .map(|((lo, hi), v)| {
                let n = samples_per_input;
                let mut g: Vec<f64> = (0..n)
                    .map(|k| lo + (hi - lo) * (k as f64) / ((n - 1) as f64))
                    .collect();
                for t in &v.terms {
                    g.extend(
                        t.membership
                            .parameters()
                            .into_iter()
                            .filter(|p| *p >= lo && *p <= hi),
                    );
                }
                g.sort_by(f64::total_cmp);
                g.dedup();
                g
            })
            .collect();
        let points = grids
            .iter()
            .fold(1u128, |acc, g| acc.saturating_mul(g.len() as u128));
        if points > MAX_COVERAGE_POINTS {
            return Err(FuzzyError::GridTooLarge {
                points,
                limit: MAX_COVERAGE_POINTS,
            });
        }
        let n_in = grids.len();
        let mut regions = Vec::new();
        let mut scratch = Scratch::new();
        let mut idx = vec![0usize; n_in];
        let mut x = vec![0.0; n_in];
        // One open region per output along the last axis.
        let mut open: Vec<Option<(Vec<f64>, Vec<f64>)>> = vec![None; self.num_outputs()];
        let last = n_in - 1;
        loop {
            for (k, g) in grids.iter().enumerate() {
                x[k] = g[idx[k]];
            }
            for (oi, slot) in open.iter_mut().enumerate() {
                if self.fires(&mut scratch, &x, oi)? {
                    if let Some((lo, hi)) = slot.take() {
                        regions.push(self.region(oi, lo, hi));
                    }
                } else {
                    match slot {
                        Some((_, hi)) => hi.clone_from(&x),
                        None => *slot = Some((x.clone(), x.clone())),
                    }
                }
            }
            // Advance the odometer; close open regions when the last axis wraps.
            let mut k = last;
            loop {
                idx[k] += 1;
                if idx[k] < grids[k].len() {
                    break;
                }
                idx[k] = 0;
                if k == last {
                    for (oi, slot) in open.iter_mut().enumerate() {
                        if let Some((lo, hi)) = slot.take() {
                            regions.push(self.region(oi, lo, hi));
                        }
                    }
                }
                if k == 0 {
                    return Ok(regions);
                }
                k -= 1;
            }
        }
    }

    fn region(&self, oi: usize, lower: Vec<f64>, upper: Vec<f64>) -> NoFireRegion {
        NoFireRegion {
            output: self.definition().outputs[oi].name.clone(),
            lower,
            upper,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{Engine, InputVariable, Membership, OutputVariable, RuleBlock};

    #[test]
    fn gaps_in_two_dimensions_are_merged_along_the_last_input() {
        let tri = |a, b, c| Membership::Triangle { a, b, c };
        let e = Engine::builder("g")
            .input(
                InputVariable::new("x", 0.0, 1.0)
                    .term("lo", tri(0.0, 0.0, 0.5))
                    .term("hi", tri(0.5, 1.0, 1.0)),
            )
            .input(InputVariable::new("y", 0.0, 1.0).term(
                "every",
                Membership::Rectangle {
                    start: 0.0,
                    end: 1.0,
                },
            ))
            .output(OutputVariable::new("z", 0.0, 1.0).term("t", tri(0.0, 0.5, 1.0)))
            .rule_block(
                RuleBlock::new("r")
                    .parse_rule("if x is lo and y is every then z is t")
                    .expect("parses")
                    .parse_rule("if x is hi then z is t")
                    .expect("parses"),
            )
            .build()
            .expect("valid");
        let gaps = e.no_fire_regions(5).expect("small");
        // x = 0.5 is the only uncovered x; the whole y range there is one region.
        assert_eq!(gaps.len(), 1);
        assert_eq!(gaps[0].lower, vec![0.5, 0.0]);
        assert_eq!(gaps[0].upper, vec![0.5, 1.0]);
        assert_eq!(gaps[0].output, "z");
    }
}
