//! Writing FLL.

use std::fmt::Write as _;

use super::num;
use crate::{
    Aggregation, DEFAULT_SMOOTH_KNOTS, Engine, FuzzyError, Implication, InputVariable,
    NoFirePolicy, OutputVariable, RangePolicy, RuleBlock, SNorm, SampleGrid, TNorm, Term,
};

impl Engine {
    /// Writes the engine in the fuzzylite language (see the [module docs](crate::fll) for the
    /// extensions used for what fuzzylite cannot express).
    ///
    /// # Errors
    /// [`FuzzyError::Unsupported`] if the engine uses a rule-antecedent form the language cannot
    /// express (none at present; kept for future constructs).
    pub fn to_fll(&self) -> Result<String, FuzzyError> {
        let d = self.definition();
        let mut s = String::new();
        let _ = writeln!(s, "Engine: {}", d.name);
        if d.smooth_knots != DEFAULT_SMOOTH_KNOTS {
            let _ = writeln!(s, "  frta-smooth-knots: {}", d.smooth_knots);
        }
        for v in &d.inputs {
            input(&mut s, v);
        }
        for v in &d.outputs {
            output(&mut s, v);
        }
        for b in &d.rule_blocks {
            block(&mut s, b);
        }
        Ok(s)
    }
}

fn term(s: &mut String, t: &Term) {
    let p: Vec<String> = t.membership.parameters().into_iter().map(num).collect();
    let _ = writeln!(
        s,
        "  term: {} {} {}",
        t.name,
        t.membership.kind(),
        p.join(" ")
    );
}

fn input(s: &mut String, v: &InputVariable) {
    let _ = writeln!(s, "InputVariable: {}", v.name);
    let _ = writeln!(s, "  enabled: true");
    let _ = writeln!(s, "  range: {} {}", num(v.min), num(v.max));
    let lock = match v.range_policy {
        RangePolicy::Clamp => "true",
        RangePolicy::AsGiven => "false",
        _ => "error",
    };
    let _ = writeln!(s, "  lock-range: {lock}");
    for t in &v.terms {
        term(s, t);
    }
}

fn output(s: &mut String, v: &OutputVariable) {
    let _ = writeln!(s, "OutputVariable: {}", v.name);
    let _ = writeln!(s, "  enabled: true");
    let _ = writeln!(s, "  range: {} {}", num(v.min), num(v.max));
    let _ = writeln!(s, "  lock-range: false");
    let agg = match v.aggregation {
        Aggregation::BoundedSum => "BoundedSum",
        _ => "Maximum",
    };
    let _ = writeln!(s, "  aggregation: {agg}");
    let defuzz = match v.defuzzifier.parts() {
        (m, None) => format!("Exact{}", m.name()),
        (m, Some((resolution, grid))) => {
            format!("{}{} {resolution}", prefix(grid), m.name())
        }
    };
    let _ = writeln!(s, "  defuzzifier: {defuzz}");
    let default = match v.no_fire {
        NoFirePolicy::Value(x) => num(x),
        _ => "error".into(),
    };
    let _ = writeln!(s, "  default: {default}");
    let _ = writeln!(s, "  lock-previous: false");
    for t in &v.terms {
        term(s, t);
    }
}

fn block(s: &mut String, b: &RuleBlock) {
    let _ = writeln!(s, "RuleBlock: {}", b.name);
    let _ = writeln!(s, "  enabled: true");
    let conj = if b.conjunction == TNorm::AlgebraicProduct {
        "AlgebraicProduct"
    } else {
        "Minimum"
    };
    let disj = if b.disjunction == SNorm::AlgebraicSum {
        "AlgebraicSum"
    } else {
        "Maximum"
    };
    let imp = if b.implication == Implication::AlgebraicProduct {
        "AlgebraicProduct"
    } else {
        "Minimum"
    };
    let _ = writeln!(s, "  conjunction: {conj}");
    let _ = writeln!(s, "  disjunction: {disj}");
    let _ = writeln!(s, "  implication: {imp}");
    let _ = writeln!(s, "  activation: General");
    for r in &b.rules {
        let mut text = r.to_string();
        if r.weight != 1.0 && !text.contains(" with ") {
            let _ = write!(text, " with {}", num(r.weight));
        }
        let _ = writeln!(s, "  rule: {text}");
    }
}

/// The FLL name prefix of a sampled defuzzifier's grid (fuzzylite's is the default).
fn prefix(grid: SampleGrid) -> &'static str {
    if grid == SampleGrid::Inclusive {
        "Inclusive"
    } else {
        ""
    }
}
