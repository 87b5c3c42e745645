//! The fuzzy systems of the FRTA paper and its baselines.
//!
//! All inputs are normalised: `distance` is `d̂ = D / max D` and `affinity` is
//! `q̂ = q / max q` (Eq. 9 of the paper), both on `[0, 1]`; the output `capability` is on
//! `[0, 1]`. Every system uses min AND, min (clip) implication, max aggregation and the exact
//! centroid, and errors when no rule fires (which cannot happen on `[0, 1]²`: every point fires
//! at least one rule).
//!
//! The paper's Table 1 and Fig. 2 are lost; these are the reconstructions of the project's
//! specification (§3, §6.5, §6.6), labelled RECONSTRUCTED there. Each preset has a `*_builder`
//! twin returning the editable definition, so any breakpoint, term or rule can be changed.

use crate::intuitionistic::IntuitionisticEngine;
use crate::{
    Engine, EngineBuilder, Expr, InputVariable, Membership, OutputVariable, Rule, RuleBlock,
};

/// Name of the normalised-distance input of every preset.
pub const DISTANCE: &str = "distance";
/// Name of the normalised-affinity input of every preset.
pub const AFFINITY: &str = "affinity";
/// Name of the capability output of every preset.
pub const CAPABILITY: &str = "capability";

const fn tri(a: f64, b: f64, c: f64) -> Membership {
    Membership::Triangle { a, b, c }
}

/// The five distance terms VL, L, M, H, VH: an evenly spaced Ruspini partition of `[0, 1]`.
fn distance5() -> InputVariable {
    InputVariable::new(DISTANCE, 0.0, 1.0)
        .term("VL", tri(0.0, 0.0, 0.25))
        .term("L", tri(0.0, 0.25, 0.5))
        .term("M", tri(0.25, 0.5, 0.75))
        .term("H", tri(0.5, 0.75, 1.0))
        .term("VH", tri(0.75, 1.0, 1.0))
}

/// Three terms L, M, H: an evenly spaced Ruspini partition of `[0, 1]`.
fn three(name: &str) -> InputVariable {
    InputVariable::new(name, 0.0, 1.0)
        .term("L", tri(0.0, 0.0, 0.5))
        .term("M", tri(0.0, 0.5, 1.0))
        .term("H", tri(0.5, 1.0, 1.0))
}

fn output5() -> OutputVariable {
    OutputVariable::new(CAPABILITY, 0.0, 1.0)
        .term("VL", tri(0.0, 0.0, 0.25))
        .term("L", tri(0.0, 0.25, 0.5))
        .term("M", tri(0.25, 0.5, 0.75))
        .term("H", tri(0.5, 0.75, 1.0))
        .term("VH", tri(0.75, 1.0, 1.0))
}

fn table(name: &str, rows: &[&str], cols: &[&str], cells: &[&[&str]]) -> RuleBlock {
    let mut b = RuleBlock::new(name);
    for (r, row) in rows.iter().zip(cells) {
        for (c, out) in cols.iter().zip(row.iter()) {
            b = b.rule(
                Rule::when(Expr::is(DISTANCE, *r).and(Expr::is(AFFINITY, *c)))
                    .then(CAPABILITY, *out),
            );
        }
    }
    b
}

/// The family of calibrated capability systems the FRTA default belongs to (spec §3): the
/// five-term distance and three-term affinity inputs, `terms` evenly spaced output triangles
/// peaking at `k / (terms - 1)`, and rule `(i, j)` concluding the term nearest to the
/// distance-dominant blend `w (1 - i/4) + (1 - w) j/2` (round half up). The default is
/// [`Calibration::PAPER`]: seven terms, `w = 0.85`, shoulders at the ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Output terms, at least 2.
    pub terms: usize,
    /// The blend's weight on distance, in `[0, 1]`.
    pub distance_weight: f64,
    /// MATLAB-style full end triangles extending past `[0, 1]` (the output range grows by
    /// one term spacing on each side) instead of shoulders.
    pub extended: bool,
}

impl Calibration {
    /// The FRTA default: seven terms, distance weight 0.85, shoulders.
    pub const PAPER: Calibration = Calibration {
        terms: 7,
        distance_weight: 0.85,
        extended: false,
    };
}

/// The calibrated FRTA capability system (the FRTA default), as an editable definition.
///
/// Distance: five terms; affinity: three terms; capability: seven triangles `c0..c6` peaking
/// at `k/6` (shoulders at the ends). Rule `(i, j)` concludes
/// `c[round_half_up(6 (0.85 (1 - i/4) + 0.15 j/2))]`. [`calibrated_builder`] gives the other
/// members of the family.
#[must_use]
pub fn frta_builder() -> EngineBuilder {
    calibrated_builder(Calibration::PAPER)
}

/// A member of the calibrated family (see [`Calibration`]), as an editable definition; its
/// `build` refuses a term count below 2 or a weight outside `[0, 1]`.
///
/// ```
/// use frta_fuzzy::presets::{Calibration, calibrated_builder, frta_builder};
/// assert_eq!(calibrated_builder(Calibration::PAPER), frta_builder());
/// let nine = calibrated_builder(Calibration { terms: 9, ..Calibration::PAPER }).build()?;
/// assert!((nine.eval_one(&[0.0, 1.0])? - 0.9444).abs() > 1e-3); // a finer output
/// # Ok::<(), frta_fuzzy::FuzzyError>(())
/// ```
#[must_use]
pub fn calibrated_builder(c: Calibration) -> EngineBuilder {
    let n = c.terms.max(2);
    let last = (n - 1) as f64;
    let step = 1.0 / last;
    let (lo, hi) = if c.extended {
        (-step, 1.0 + step)
    } else {
        (0.0, 1.0)
    };
    let mut out = OutputVariable::new(CAPABILITY, lo, hi);
    for k in 0..n {
        let p = k as f64 / last;
        let a = if k == 0 && !c.extended {
            0.0
        } else {
            (k as f64 - 1.0) / last
        };
        let b = if k == n - 1 && !c.extended {
            1.0
        } else {
            (k as f64 + 1.0) / last
        };
        out = out.term(format!("c{k}"), tri(a, p, b));
    }
    let rows = ["VL", "L", "M", "H", "VH"];
    let cols = ["L", "M", "H"];
    let w = c.distance_weight;
    let mut block = RuleBlock::new("capability");
    for (i, r) in rows.iter().enumerate() {
        for (j, col) in cols.iter().enumerate() {
            let blend = w * (1.0 - i as f64 / 4.0) + (1.0 - w) * j as f64 / 2.0;
            let k = ((last * blend + 0.5).floor() as i64).clamp(0, n as i64 - 1);
            block = block.rule(
                Rule::when(Expr::is(DISTANCE, *r).and(Expr::is(AFFINITY, *col)))
                    .then(CAPABILITY, format!("c{k}")),
            );
        }
    }
    let terms = if c.terms < 2 || !(0.0..=1.0).contains(&w) {
        // An invalid calibration builds to an error, not to another system.
        OutputVariable::new(CAPABILITY, lo, hi)
    } else {
        out
    };
    Engine::builder("FRTA")
        .input(distance5())
        .input(three(AFFINITY))
        .output(terms)
        .rule_block(block)
}

/// The calibrated FRTA capability system (spec §3), the FRTA allocator's default.
///
/// ```
/// let e = frta_fuzzy::presets::frta();
/// let c = e.eval_one(&[0.25, 1.0])?;
/// assert!((c - 0.8333).abs() < 1e-4);
/// # Ok::<(), frta_fuzzy::FuzzyError>(())
/// ```
#[must_use]
pub fn frta() -> Engine {
    frta_builder()
        .build()
        .expect("the FRTA preset is valid (checked by the crate's tests)")
}

/// Table D (the first reconstruction of the paper's Table 1), as an editable definition:
/// five output terms like the distance input, 15 rules.
#[must_use]
pub fn frta_table_d_builder() -> EngineBuilder {
    let block = table(
        "table_d",
        &["VL", "L", "M", "H", "VH"],
        &["L", "M", "H"],
        &[
            &["H", "VH", "VH"],
            &["M", "H", "H"],
            &["L", "M", "M"],
            &["L", "L", "M"],
            &["VL", "VL", "L"],
        ],
    );
    Engine::builder("FRTA table D")
        .input(distance5())
        .input(three(AFFINITY))
        .output(output5())
        .rule_block(block)
}

/// Table D (spec §3).
#[must_use]
pub fn frta_table_d() -> Engine {
    frta_table_d_builder()
        .build()
        .expect("the table D preset is valid (checked by the crate's tests)")
}

/// FIA's system (spec §6.5), as an editable definition: three terms per input, the
/// five-term output, nine rules (table D coarsened to its VL, M and VH rows).
#[must_use]
pub fn fia_builder() -> EngineBuilder {
    let block = table(
        "fia",
        &["L", "M", "H"],
        &["L", "M", "H"],
        &[&["H", "VH", "VH"], &["L", "M", "M"], &["VL", "VL", "L"]],
    );
    Engine::builder("FIA")
        .input(three(DISTANCE))
        .input(three(AFFINITY))
        .output(output5())
        .rule_block(block)
}

/// FIA's system (spec §6.5).
///
/// ```
/// let e = frta_fuzzy::presets::fia();
/// assert!((e.eval_one(&[0.5, 0.5])? - 0.5).abs() < 1e-12);
/// # Ok::<(), frta_fuzzy::FuzzyError>(())
/// ```
#[must_use]
pub fn fia() -> Engine {
    fia_builder()
        .build()
        .expect("the FIA preset is valid (checked by the crate's tests)")
}

/// IFIS's Mamdani part (spec §6.6), as an editable definition: FIA's inputs and output with
/// the balanced rule table.
#[must_use]
pub fn ifis_builder() -> EngineBuilder {
    let block = table(
        "ifis",
        &["L", "M", "H"],
        &["L", "M", "H"],
        &[&["M", "H", "VH"], &["L", "M", "H"], &["VL", "L", "M"]],
    );
    Engine::builder("IFIS")
        .input(three(DISTANCE))
        .input(three(AFFINITY))
        .output(output5())
        .rule_block(block)
}

/// The Sugeno parameter of IFIS's non-membership (spec §6.6).
pub const IFIS_LAMBDA: f64 = 1.0;

/// IFIS's intuitionistic system (spec §6.6): Sugeno complement with λ = 1, vague-interval
/// midpoint firing, clip, max, exact centroid.
#[must_use]
pub fn ifis() -> IntuitionisticEngine {
    let engine = ifis_builder()
        .build()
        .expect("the IFIS preset is valid (checked by the crate's tests)");
    IntuitionisticEngine::new(engine, IFIS_LAMBDA).expect("lambda = 1 is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_build_with_the_documented_shape() {
        let e = frta();
        assert_eq!((e.num_inputs(), e.num_outputs()), (2, 1));
        assert_eq!(e.definition().outputs[0].terms.len(), 7);
        assert_eq!(e.definition().rule_blocks[0].rules.len(), 15);
        assert_eq!(frta_table_d().definition().outputs[0].terms.len(), 5);
        assert_eq!(fia().definition().rule_blocks[0].rules.len(), 9);
        assert_eq!(ifis().lambda(), IFIS_LAMBDA);
    }
}
