//! Writing FLL.

use std::fmt::Write as _;

use super::{FLL_DEFAULT_RESOLUTION, num};
use crate::{
    DEFAULT_SMOOTH_KNOTS, Defuzzifier, Engine, FuzzyError, InputVariable, NoFirePolicy,
    OutputVariable, RangePolicy, RuleBlock, SNorm, SampleGrid, Term, Weighted,
};

impl Engine {
    /// Writes the engine in the fuzzylite language (see the [module docs](crate::fll) for the
    /// extensions used for what fuzzylite cannot express).
    ///
    /// # Errors
    /// [`FuzzyError::Unsupported`] if the engine uses a rule-antecedent form the language cannot
    /// express (none at present; kept for future constructs).
    pub fn to_fll(&self) -> Result<String, FuzzyError> {
        Ok(write(self, false))
    }

    /// Writes the engine in the fuzzylite language as fuzzylite 7 reads it: what only this
    /// crate understands is replaced by the nearest fuzzylite setting, each change explained
    /// by a `# frta:` comment above it. The exact defuzzifiers become fuzzylite's sampled ones
    /// with [`FLL_DEFAULT_RESOLUTION`](super::FLL_DEFAULT_RESOLUTION) samples, MATLAB's
    /// inclusive grid becomes fuzzylite's midpoint grid, `lock-range: error` becomes `true`
    /// (fuzzylite clamps, it cannot refuse), `default: error` becomes `nan`, and
    /// `frta-smooth-knots` is left out (fuzzylite samples the true shapes). Reading the file
    /// back with [`Engine::from_fll`] gives the engine fuzzylite evaluates.
    ///
    /// ```
    /// let fll = frta_fuzzy::presets::frta().to_fll_portable()?;
    /// assert!(fll.contains("defuzzifier: Centroid 1000"));
    /// assert!(fll.contains("# frta: the exact centroid"));
    /// let back = frta_fuzzy::Engine::from_fll(&fll)?;
    /// let c = back.eval_one(&[0.25, 1.0])?;
    /// assert!((c - 0.8333).abs() < 1e-3); // sampled now, close to the exact 0.8333
    /// # Ok::<(), frta_fuzzy::FuzzyError>(())
    /// ```
    ///
    /// # Errors
    /// None at present (kept for constructs fuzzylite cannot express at all).
    pub fn to_fll_portable(&self) -> Result<String, FuzzyError> {
        Ok(write(self, true))
    }
}

/// The engine as FLL; `portable` for what fuzzylite 7 reads.
fn write(e: &Engine, portable: bool) -> String {
    let d = e.definition();
    let mut s = String::new();
    let _ = writeln!(s, "Engine: {}", d.name);
    if d.smooth_knots != DEFAULT_SMOOTH_KNOTS {
        if portable {
            let _ = writeln!(
                s,
                "  # frta: frta-smooth-knots {} left out (fuzzylite samples the true shapes)",
                d.smooth_knots
            );
        } else {
            let _ = writeln!(s, "  frta-smooth-knots: {}", d.smooth_knots);
        }
    }
    for v in &d.inputs {
        input(&mut s, v, portable);
    }
    for v in &d.outputs {
        output(&mut s, v, portable);
    }
    for b in &d.rule_blocks {
        block(&mut s, b);
    }
    s
}

fn term(s: &mut String, t: &Term) {
    if let crate::Membership::Function { function } = &t.membership {
        let _ = writeln!(s, "  term: {} Function {}", t.name, function.formula());
        return;
    }
    let p: Vec<String> = t.membership.parameters().into_iter().map(num).collect();
    let _ = writeln!(
        s,
        "  term: {} {} {}",
        t.name,
        t.membership.kind(),
        p.join(" ")
    );
}

fn input(s: &mut String, v: &InputVariable, portable: bool) {
    let _ = writeln!(s, "InputVariable: {}", v.name);
    let _ = writeln!(s, "  enabled: true");
    let _ = writeln!(s, "  range: {} {}", num(v.min), num(v.max));
    let lock = match v.range_policy {
        RangePolicy::Clamp => "true",
        RangePolicy::AsGiven => "false",
        _ if portable => {
            s.push_str("  # frta: an input out of range was an error; fuzzylite clamps it\n");
            "true"
        }
        _ => "error",
    };
    let _ = writeln!(s, "  lock-range: {lock}");
    for t in &v.terms {
        term(s, t);
    }
}

fn output(s: &mut String, v: &OutputVariable, portable: bool) {
    let _ = writeln!(s, "OutputVariable: {}", v.name);
    let _ = writeln!(s, "  enabled: true");
    let _ = writeln!(s, "  range: {} {}", num(v.min), num(v.max));
    let _ = writeln!(s, "  lock-range: false");
    let agg = v.aggregation.snorm().map_or("none", SNorm::name);
    let _ = writeln!(s, "  aggregation: {agg}");
    let defuzz = match v.defuzzifier.parts() {
        None => weighted(v.defuzzifier),
        Some((m, None)) if portable => {
            let _ = writeln!(
                s,
                "  # frta: the exact {} written as fuzzylite's, sampled at {FLL_DEFAULT_RESOLUTION} midpoints",
                m.name().to_lowercase().replace("ofmaximum", " of maximum")
            );
            format!("{} {FLL_DEFAULT_RESOLUTION}", m.name())
        }
        Some((m, None)) => format!("Exact{}", m.name()),
        Some((m, Some((resolution, SampleGrid::Inclusive)))) if portable => {
            let _ = writeln!(
                s,
                "  # frta: MATLAB's inclusive grid of {resolution} points written as fuzzylite's {resolution} midpoints"
            );
            format!("{} {resolution}", m.name())
        }
        Some((m, Some((resolution, grid)))) => {
            format!("{}{} {resolution}", prefix(grid), m.name())
        }
    };
    let _ = writeln!(s, "  defuzzifier: {defuzz}");
    let default = match v.no_fire {
        NoFirePolicy::Value(x) => num(x),
        _ if portable => {
            s.push_str("  # frta: no rule firing was an error; fuzzylite gives nan\n");
            "nan".into()
        }
        _ => "error".into(),
    };
    let _ = writeln!(s, "  default: {default}");
    let _ = writeln!(s, "  lock-previous: {}", v.lock_previous);
    for t in &v.terms {
        term(s, t);
    }
}

fn block(s: &mut String, b: &RuleBlock) {
    let _ = writeln!(s, "RuleBlock: {}", b.name);
    let _ = writeln!(s, "  enabled: true");
    let conj = b.conjunction.name();
    let disj = b.disjunction.name();
    let imp = b.implication.tnorm().name();
    let _ = writeln!(s, "  conjunction: {conj}");
    let _ = writeln!(s, "  disjunction: {disj}");
    let _ = writeln!(s, "  implication: {imp}");
    let _ = writeln!(s, "  activation: {}", activation(b.activation));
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

/// A weighted defuzzifier in FLL: `WeightedAverage` or `WeightedSum`, then its type unless
/// automatic.
fn weighted(d: Defuzzifier) -> String {
    let (name, kind) = match d {
        Defuzzifier::WeightedSum { kind } => ("WeightedSum", kind),
        Defuzzifier::WeightedAverage { kind } => ("WeightedAverage", kind),
        _ => ("WeightedAverage", Weighted::Automatic),
    };
    match kind {
        Weighted::TakagiSugeno => format!("{name} TakagiSugeno"),
        Weighted::Tsukamoto => format!("{name} Tsukamoto"),
        _ => name.to_owned(),
    }
}

/// The activation method in FLL.
fn activation(a: crate::Activation) -> String {
    use crate::Activation as A;
    match a {
        A::First { rules, threshold } => format!("First {rules} {}", num(threshold)),
        A::Last { rules, threshold } => format!("Last {rules} {}", num(threshold)),
        A::Highest { rules } => format!("Highest {rules}"),
        A::Lowest { rules } => format!("Lowest {rules}"),
        A::Proportional => "Proportional".into(),
        A::Threshold {
            comparator,
            threshold,
        } => format!("Threshold {} {}", comparator.symbol(), num(threshold)),
        _ => "General".into(),
    }
}
