//! Writing FIS: what MATLAB can express, checked first; then the sections.

use std::fmt::Write as _;

use super::{FIS_DEFAULT_POINTS, MATLAB_METHODS, unsup};
use crate::defuzz::Method;
use crate::fll::num;
use crate::{
    Aggregation, Defuzzifier, Engine, EngineBuilder, Expr, FuzzyError, Implication, Membership,
    NoFirePolicy, RangePolicy, Rule, SNorm, SampleGrid, TNorm, Term, Weighted,
};

fn no<T>(feature: impl Into<String>) -> Result<T, FuzzyError> {
    Err(unsup(0, feature))
}

impl Engine {
    /// Writes the engine as a MATLAB `.fis` file (see the [module docs](crate::fis)).
    ///
    /// # Errors
    /// [`FuzzyError::Unsupported`] for what `.fis` cannot express.
    pub fn to_fis(&self) -> Result<String, FuzzyError> {
        let d = self.definition();
        let (and, or, imp) = operators(d)?;
        let (method, resolution, grid) = defuzzifier(d)?;
        let sugeno = sugeno(d)?;
        let agg = if sugeno { "max" } else { aggregation(d)? };
        let mut s = String::new();
        let n_rules: usize = d.rule_blocks.iter().map(|b| b.rules.len()).sum();
        let _ = writeln!(
            s,
            "[System]\nName='{}'\nType='{}'\nVersion=2.0",
            d.name,
            if sugeno { "sugeno" } else { "mamdani" }
        );
        let _ = writeln!(
            s,
            "NumInputs={}\nNumOutputs={}\nNumRules={n_rules}",
            d.inputs.len(),
            d.outputs.len()
        );
        let pick = |alt: bool, a: &'static str, b: &'static str| if alt { a } else { b };
        let _ = writeln!(
            s,
            "AndMethod='{}'",
            pick(and == TNorm::AlgebraicProduct, "prod", "min")
        );
        let _ = writeln!(
            s,
            "OrMethod='{}'",
            pick(or == SNorm::AlgebraicSum, "probor", "max")
        );
        let _ = writeln!(
            s,
            "ImpMethod='{}'",
            pick(imp == Implication::AlgebraicProduct, "prod", "min")
        );
        let _ = writeln!(s, "AggMethod='{agg}'\nDefuzzMethod='{method}'");
        if resolution != FIS_DEFAULT_POINTS {
            let _ = writeln!(s, "FrtaResolution={resolution}");
        }
        if grid == SampleGrid::Midpoint {
            s.push_str("FrtaGrid='midpoint'\n");
        }
        variables(&mut s, d)?;
        s.push_str("\n[Rules]\n");
        for r in d.rule_blocks.iter().flat_map(|b| &b.rules) {
            rule(&mut s, d, r)?;
        }
        Ok(s)
    }
}

/// Whether the engine is a Sugeno system (every output weighted, with Constant and Linear
/// terms, aggregation none: MATLAB sums every rule's weight), or a Mamdani one (no weighted
/// output); anything between is refused.
fn sugeno(d: &EngineBuilder) -> Result<bool, FuzzyError> {
    let weighted = d
        .outputs
        .iter()
        .filter(|o| o.defuzzifier.weighted().is_some())
        .count();
    if weighted == 0 {
        return Ok(false);
    }
    if weighted != d.outputs.len() {
        return no(
            "Mamdani and Takagi-Sugeno outputs in one engine (a MATLAB system is one or the other)",
        );
    }
    for o in &d.outputs {
        if let Some(t) = o.terms.iter().find(|t| !t.membership.is_takagi_sugeno()) {
            return no(format!(
                "a weighted output with a {} term ('{}'; MATLAB's Sugeno outputs are constant or linear)",
                t.membership.kind(),
                t.name
            ));
        }
        if o.aggregation != Aggregation::None {
            return no(format!(
                "aggregation {} on Sugeno output '{}' (MATLAB sums every rule: only none matches)",
                o.aggregation.snorm().map_or("none", SNorm::name),
                o.name
            ));
        }
    }
    Ok(true)
}

/// MATLAB's name of the one aggregation of every (Mamdani) output: max, probor (fuzzylite's
/// AlgebraicSum) or sum (its UnboundedSum).
fn aggregation(d: &EngineBuilder) -> Result<&'static str, FuzzyError> {
    let first = d
        .outputs
        .first()
        .map_or(Aggregation::Maximum, |o| o.aggregation);
    if d.outputs.iter().any(|o| o.aggregation != first) {
        return no("outputs with different aggregations");
    }
    match first {
        Aggregation::Maximum => Ok("max"),
        Aggregation::Other(SNorm::AlgebraicSum) => Ok("probor"),
        Aggregation::Other(SNorm::UnboundedSum) => Ok("sum"),
        other => no(format!(
            "aggregation {} (MATLAB has max, probor and sum)",
            other.snorm().map_or("none", SNorm::name)
        )),
    }
}

/// The one set of operators of every rule block.
fn operators(d: &EngineBuilder) -> Result<(TNorm, SNorm, Implication), FuzzyError> {
    if let Some(b) = d
        .rule_blocks
        .iter()
        .find(|b| b.activation != crate::Activation::General)
    {
        return no(format!(
            "the activation {:?} of rule block '{}' (MATLAB triggers every rule)",
            b.activation, b.name
        ));
    }
    let ops = d.rule_blocks.first().map_or(
        (TNorm::Minimum, SNorm::Maximum, Implication::Minimum),
        |b| (b.conjunction, b.disjunction, b.implication),
    );
    if d.rule_blocks
        .iter()
        .any(|b| (b.conjunction, b.disjunction, b.implication) != ops)
    {
        return no("rule blocks with different operators");
    }
    Ok(ops)
}

/// MATLAB's name and grid size of the one defuzzifier of every output.
fn defuzzifier(d: &EngineBuilder) -> Result<(&'static str, usize, SampleGrid), FuzzyError> {
    let defuzz = d.outputs.first().map(|o| o.defuzzifier);
    if d.outputs.iter().any(|o| Some(o.defuzzifier) != defuzz) {
        return no("outputs with different defuzzifiers");
    }
    match defuzz {
        Some(Defuzzifier::WeightedAverage { kind }) if kind != Weighted::Tsukamoto => {
            return Ok(("wtaver", FIS_DEFAULT_POINTS, SampleGrid::Inclusive));
        }
        Some(Defuzzifier::WeightedSum { kind }) if kind != Weighted::Tsukamoto => {
            return Ok(("wtsum", FIS_DEFAULT_POINTS, SampleGrid::Inclusive));
        }
        Some(d) if d.weighted().is_some() => {
            return no("Tsukamoto outputs (MATLAB has no Tsukamoto systems)");
        }
        _ => {}
    }
    match defuzz.and_then(Defuzzifier::parts) {
        // fuzzylite's midpoint grid is this writer's extension `FrtaGrid='midpoint'`.
        Some((m, Some((resolution, grid)))) => {
            let name = MATLAB_METHODS
                .iter()
                .find(|x| x.0 == m)
                .map_or("centroid", |x| x.1);
            Ok((name, resolution, grid))
        }
        Some((Method::Centroid, None)) | None => Ok((
            "frta_exact_centroid",
            FIS_DEFAULT_POINTS,
            SampleGrid::Inclusive,
        )),
        Some((m, None)) => no(format!(
            "the exact {} (MATLAB samples; the only exact method FIS can carry is the centroid)",
            m.name()
        )),
    }
}

/// `NumMFs` and the `MFk=` lines of a variable.
fn mfs(s: &mut String, terms: &[Term], inputs: usize) -> Result<(), FuzzyError> {
    let _ = writeln!(s, "NumMFs={}", terms.len());
    for (k, t) in terms.iter().enumerate() {
        let (kind, p) = match &t.membership {
            Membership::Triangle { a, b, c } => ("trimf", vec![a, b, c]),
            Membership::Trapezoid { a, b, c, d } => ("trapmf", vec![a, b, c, d]),
            Membership::Gaussian { mean, sigma } => ("gaussmf", vec![sigma, mean]),
            Membership::Bell {
                center,
                width,
                slope,
            } => ("gbellmf", vec![width, slope, center]),
            Membership::Sigmoid { inflection, slope } => ("sigmf", vec![slope, inflection]),
            Membership::SShape { start, end } => ("smf", vec![start, end]),
            Membership::ZShape { start, end } => ("zmf", vec![start, end]),
            Membership::PiShape {
                bottom_left,
                top_left,
                top_right,
                bottom_right,
            } => ("pimf", vec![bottom_left, top_left, top_right, bottom_right]),
            Membership::SigmoidDifference {
                left,
                rising,
                falling,
                right,
            } => ("dsigmf", vec![rising, left, falling, right]),
            Membership::SigmoidProduct {
                left,
                rising,
                falling,
                right,
            } => ("psigmf", vec![rising, left, falling, right]),
            Membership::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
            } => ("gauss2mf", vec![sigma_a, mean_a, sigma_b, mean_b]),
            Membership::Constant { value } => ("constant", vec![value]),
            Membership::Linear { coefficients } => {
                // MATLAB writes the constant always.
                let mut c: Vec<&f64> = coefficients.iter().collect();
                if c.len() == inputs {
                    c.push(&0.0);
                }
                ("linear", c)
            }
            other => return no(format!("{} terms (term '{}')", other.kind(), t.name)),
        };
        let p: Vec<String> = p.into_iter().map(|x| num(*x)).collect();
        let _ = writeln!(s, "MF{}='{}':'{kind}',[{}]", k + 1, t.name, p.join(" "));
    }
    Ok(())
}

/// The `[InputN]` and `[OutputN]` sections.
fn variables(s: &mut String, d: &EngineBuilder) -> Result<(), FuzzyError> {
    for (k, v) in d.inputs.iter().enumerate() {
        let _ = writeln!(
            s,
            "\n[Input{}]\nName='{}'\nRange=[{} {}]",
            k + 1,
            v.name,
            num(v.min),
            num(v.max)
        );
        match v.range_policy {
            RangePolicy::Clamp => {}
            RangePolicy::AsGiven => s.push_str("FrtaRangePolicy='asgiven'\n"),
            _ => s.push_str("FrtaRangePolicy='error'\n"),
        }
        mfs(s, &v.terms, d.inputs.len())?;
    }
    for (k, v) in d.outputs.iter().enumerate() {
        let _ = writeln!(
            s,
            "\n[Output{}]\nName='{}'\nRange=[{} {}]",
            k + 1,
            v.name,
            num(v.min),
            num(v.max)
        );
        match v.no_fire {
            NoFirePolicy::Value(x) if x == 0.5 * (v.min + v.max) => {}
            NoFirePolicy::Value(x) => {
                let _ = writeln!(s, "FrtaDefault={}", num(x));
            }
            _ => s.push_str("FrtaDefault='error'\n"),
        }
        mfs(s, &v.terms, d.inputs.len())?;
    }
    Ok(())
}

/// One rule in indexed form, if its antecedent is a flat AND or OR with one proposition per
/// input at most.
fn rule(s: &mut String, d: &EngineBuilder, r: &Rule) -> Result<(), FuzzyError> {
    let (props, conn) = match &r.antecedent {
        e @ Expr::Is { .. } => (vec![e], 1),
        Expr::And(v) => (v.iter().collect(), 1),
        Expr::Or(v) => (v.iter().collect(), 2),
    };
    let mut ins = vec![0i64; d.inputs.len()];
    for p in props {
        let Expr::Is {
            variable,
            term,
            hedges,
        } = p
        else {
            return no("nested AND / OR in an antecedent");
        };
        let negated = match hedges.as_slice() {
            [] => false,
            [crate::Hedge::Not] => true,
            _ => return no("hedges other than not (MATLAB has none)"),
        };
        let Some(i) = d.inputs.iter().position(|v| &v.name == variable) else {
            return no("an antecedent on an output variable");
        };
        let t = d.inputs[i]
            .terms
            .iter()
            .position(|x| &x.name == term)
            .map_or(0, |t| t as i64 + 1);
        if ins[i] != 0 {
            return no("two propositions on one input in a rule");
        }
        ins[i] = if negated { -t } else { t };
    }
    let mut outs = vec![0i64; d.outputs.len()];
    for c in &r.consequents {
        if !c.hedges.is_empty() {
            return no("hedges in a consequent (MATLAB has none)");
        }
        let Some(o) = d.outputs.iter().position(|v| v.name == c.variable) else {
            return no("a consequent on an unknown output");
        };
        if outs[o] != 0 {
            return no("two consequents on one output in a rule");
        }
        outs[o] = d.outputs[o]
            .terms
            .iter()
            .position(|x| x.name == c.term)
            .map_or(0, |t| t as i64 + 1);
    }
    let join = |v: &[i64]| v.iter().map(i64::to_string).collect::<Vec<_>>().join(" ");
    let _ = writeln!(
        s,
        "{}, {} ({}) : {conn}",
        join(&ins),
        join(&outs),
        num(r.weight)
    );
    Ok(())
}
