//! MATLAB's Fuzzy Logic Toolbox `.fis` files: read and write Mamdani engines.
//!
//! Reading follows MATLAB: `DefuzzMethod` `centroid`, `bisector`, `mom`, `som` and `lom` are
//! MATLAB's algorithms on its 101-point inclusive grid (the first point where the running area
//! reaches half for the bisector; the smallest / largest absolute value among the maxima for
//! `som` / `lom`), inputs outside their range are clamped, and when no rule fires
//! the output is the middle of its range. Rules are in indexed form
//! (`1 2 0, 3 (0.5) : 1`: term indices per input, 0 for don't-care, negative for NOT; output
//! terms; weight; 1 for AND, 2 for OR). Membership functions: `trimf`, `trapmf`, `gaussmf`,
//! `gbellmf`, `sigmf`. Numbers are written at full precision.
//!
//! Extensions (MATLAB would ignore or refuse them, this reader understands them):
//! `DefuzzMethod='frta_exact_centroid'`, `FrtaResolution=N` (a centroid grid other than 101),
//! `FrtaDefault=x` / `FrtaDefault='error'` and `FrtaRangePolicy='error'|'asgiven'` on a
//! variable, so that engines round-trip exactly.
//!
//! [`Engine::to_fis`] refuses, with [`FuzzyError::Unsupported`], what MATLAB cannot express:
//! rectangle and ramp terms, several rule blocks with different operators, antecedents that
//! are not a flat AND or OR of propositions (one per input at most), bounded-sum aggregation,
//! midpoint-grid (fuzzylite) sampled defuzzifiers and the exact ones other than the centroid.

use std::fmt::Write as _;

use crate::defuzz::Method;
use crate::fll::{num, parse_num};
use crate::{
    Aggregation, Defuzzifier, Engine, EngineBuilder, Expr, FuzzyError, Implication, InputVariable,
    Membership, NoFirePolicy, OutputVariable, RangePolicy, Rule, RuleBlock, SNorm, SampleGrid,
    TNorm,
};

const FIS: &str = "FIS";

/// MATLAB's `DefuzzMethod` names.
const MATLAB_METHODS: [(Method, &str); 5] = [
    (Method::Centroid, "centroid"),
    (Method::Bisector, "bisector"),
    (Method::SmallestOfMaximum, "som"),
    (Method::MeanOfMaximum, "mom"),
    (Method::LargestOfMaximum, "lom"),
];

/// MATLAB's sampling grid for the centroid.
pub const FIS_DEFAULT_POINTS: usize = 101;

fn perr(line: usize, message: impl Into<String>) -> FuzzyError {
    FuzzyError::Parse {
        format: FIS,
        line,
        column: 1,
        message: message.into(),
    }
}

fn unsup(line: usize, feature: impl Into<String>) -> FuzzyError {
    FuzzyError::Unsupported {
        format: FIS,
        line,
        feature: feature.into(),
    }
}

fn unquote(v: &str) -> &str {
    v.trim().trim_matches('\'')
}

#[derive(Default)]
struct Var {
    name: String,
    range: Option<(f64, f64)>,
    mfs: Vec<(String, Membership)>,
    default: Option<NoFirePolicy>,
    policy: Option<RangePolicy>,
}

fn mf(line: usize, kind: &str, p: &[f64]) -> Result<Membership, FuzzyError> {
    let need = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            Err(perr(
                line,
                format!("'{kind}' takes {n} parameters, got {}", p.len()),
            ))
        }
    };
    Ok(match kind {
        "trimf" => {
            need(3)?;
            Membership::Triangle {
                a: p[0],
                b: p[1],
                c: p[2],
            }
        }
        "trapmf" => {
            need(4)?;
            Membership::Trapezoid {
                a: p[0],
                b: p[1],
                c: p[2],
                d: p[3],
            }
        }
        "gaussmf" => {
            need(2)?;
            Membership::Gaussian {
                sigma: p[0],
                mean: p[1],
            }
        }
        "gbellmf" => {
            need(3)?;
            Membership::Bell {
                width: p[0],
                slope: p[1],
                center: p[2],
            }
        }
        "sigmf" => {
            need(2)?;
            Membership::Sigmoid {
                slope: p[0],
                inflection: p[1],
            }
        }
        other => return Err(unsup(line, format!("membership function '{other}'"))),
    })
}

impl Engine {
    /// Reads a Mamdani engine from a MATLAB `.fis` file (see the [module docs](crate::fis)).
    ///
    /// # Errors
    /// [`FuzzyError::Parse`] with the line of the first problem, [`FuzzyError::Unsupported`]
    /// for constructs this engine does not support. Never panics, whatever the text.
    ///
    /// ```
    /// let fis = "[System]
    /// Name='tip'
    /// Type='mamdani'
    /// NumInputs=1
    /// NumOutputs=1
    /// AndMethod='min'
    /// OrMethod='max'
    /// ImpMethod='min'
    /// AggMethod='max'
    /// DefuzzMethod='centroid'
    ///
    /// [Input1]
    /// Name='service'
    /// Range=[0 10]
    /// NumMFs=2
    /// MF1='poor':'trimf',[0 0 10]
    /// MF2='good':'trimf',[0 10 10]
    ///
    /// [Output1]
    /// Name='tip'
    /// Range=[0 30]
    /// NumMFs=2
    /// MF1='low':'trimf',[0 5 10]
    /// MF2='high':'trimf',[20 25 30]
    ///
    /// [Rules]
    /// 1, 1 (1) : 1
    /// 2, 2 (1) : 1
    /// ";
    /// let e = frta_fuzzy::Engine::from_fis(fis)?;
    /// // MATLAB samples 101 points of [0, 30]: close to, not exactly, the exact centroid 5.
    /// assert!((e.eval_one(&[0.0])? - 5.0).abs() < 0.05);
    /// let back = frta_fuzzy::Engine::from_fis(&e.to_fis()?)?;
    /// assert_eq!(back.eval_one(&[3.3])?, e.eval_one(&[3.3])?);
    /// # Ok::<(), frta_fuzzy::FuzzyError>(())
    /// ```
    pub fn from_fis(text: &str) -> Result<Engine, FuzzyError> {
        #[derive(PartialEq)]
        enum Sec {
            None,
            System,
            Input(usize),
            Output(usize),
            Rules,
        }
        let mut sec = Sec::None;
        let mut name = String::new();
        let (mut and, mut or, mut imp) = (TNorm::Minimum, SNorm::Maximum, Implication::Minimum);
        let mut defuzz = Defuzzifier::SampledCentroid {
            resolution: FIS_DEFAULT_POINTS,
            grid: SampleGrid::Inclusive,
        };
        let mut resolution = FIS_DEFAULT_POINTS;
        let (mut inputs, mut outputs): (Vec<Var>, Vec<Var>) = (Vec::new(), Vec::new());
        let mut rules: Vec<(usize, String)> = Vec::new();
        let mut saw_system = false;
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let body = raw.split('%').next().unwrap_or("").trim();
            if body.is_empty() {
                continue;
            }
            if body.starts_with('[') {
                let head = body.trim_matches(|c| c == '[' || c == ']');
                let index = |prefix: &str| -> Option<usize> {
                    head.strip_prefix(prefix)
                        .and_then(|n| n.parse::<usize>().ok())
                        .filter(|n| *n >= 1)
                };
                sec = if head == "System" {
                    saw_system = true;
                    Sec::System
                } else if head == "Rules" {
                    Sec::Rules
                } else if let Some(n) = index("Input") {
                    if n > inputs.len() {
                        inputs.resize_with(n, Var::default);
                    }
                    Sec::Input(n - 1)
                } else if let Some(n) = index("Output") {
                    if n > outputs.len() {
                        outputs.resize_with(n, Var::default);
                    }
                    Sec::Output(n - 1)
                } else {
                    return Err(perr(line, format!("unknown section '{body}'")));
                };
                continue;
            }
            if sec == Sec::Rules {
                rules.push((line, body.to_owned()));
                continue;
            }
            let Some((key, value)) = body.split_once('=') else {
                return Err(perr(line, format!("expected 'Key=value', found '{body}'")));
            };
            let (key, value) = (key.trim(), value.trim());
            match (&sec, key) {
                (Sec::None, _) => return Err(perr(line, format!("'{key}' before any section"))),
                (Sec::System, "Name") => name = unquote(value).to_owned(),
                (Sec::System, "Type") => {
                    if !unquote(value).eq_ignore_ascii_case("mamdani") {
                        return Err(unsup(
                            line,
                            format!("'{}' systems (only Mamdani)", unquote(value)),
                        ));
                    }
                }
                (Sec::System, "AndMethod") => {
                    and = match unquote(value) {
                        "min" => TNorm::Minimum,
                        "prod" => TNorm::AlgebraicProduct,
                        o => return Err(unsup(line, format!("AndMethod '{o}'"))),
                    }
                }
                (Sec::System, "OrMethod") => {
                    or = match unquote(value) {
                        "max" => SNorm::Maximum,
                        "probor" => SNorm::AlgebraicSum,
                        o => return Err(unsup(line, format!("OrMethod '{o}'"))),
                    }
                }
                (Sec::System, "ImpMethod") => {
                    imp = match unquote(value) {
                        "min" => Implication::Minimum,
                        "prod" => Implication::AlgebraicProduct,
                        o => return Err(unsup(line, format!("ImpMethod '{o}'"))),
                    }
                }
                (Sec::System, "AggMethod") => {
                    if unquote(value) != "max" {
                        return Err(unsup(
                            line,
                            format!("AggMethod '{}' (only max)", unquote(value)),
                        ));
                    }
                }
                (Sec::System, "DefuzzMethod") => {
                    let m = MATLAB_METHODS.iter().find(|(_, n)| *n == unquote(value));
                    defuzz = match (m, unquote(value)) {
                        (Some(&(m, _)), _) => {
                            Defuzzifier::sampled(m, FIS_DEFAULT_POINTS, SampleGrid::Inclusive)
                        }
                        (None, "frta_exact_centroid") => Defuzzifier::Centroid,
                        (None, o) => return Err(unsup(line, format!("DefuzzMethod '{o}'"))),
                    }
                }
                (Sec::System, "FrtaResolution") => {
                    resolution =
                        value.parse().ok().filter(|n| *n >= 2).ok_or_else(|| {
                            perr(line, "FrtaResolution needs a whole number >= 2")
                        })?;
                }
                (Sec::System, _) => {}
                (Sec::Input(i) | Sec::Output(i), _) => {
                    let v = if let Sec::Input(_) = sec {
                        &mut inputs[*i]
                    } else {
                        &mut outputs[*i]
                    };
                    match key {
                        "Name" => v.name = unquote(value).to_owned(),
                        "Range" => {
                            let nums: Option<Vec<f64>> = value
                                .trim_matches(|c| c == '[' || c == ']')
                                .split_whitespace()
                                .map(parse_num)
                                .collect();
                            match nums.as_deref() {
                                Some([lo, hi]) => v.range = Some((*lo, *hi)),
                                _ => {
                                    return Err(perr(
                                        line,
                                        format!("Range needs [min max], found '{value}'"),
                                    ));
                                }
                            }
                        }
                        "FrtaDefault" => {
                            v.default = Some(if unquote(value) == "error" {
                                NoFirePolicy::Error
                            } else {
                                NoFirePolicy::Value(match unquote(value) {
                                    "nan" | "NaN" => f64::NAN,
                                    s => parse_num(s).ok_or_else(|| {
                                        perr(line, format!("FrtaDefault '{s}' is not a number"))
                                    })?,
                                })
                            });
                        }
                        "FrtaRangePolicy" => {
                            v.policy = Some(match unquote(value) {
                                "error" => RangePolicy::Error,
                                "asgiven" => RangePolicy::AsGiven,
                                "clamp" => RangePolicy::Clamp,
                                o => return Err(perr(line, format!("FrtaRangePolicy '{o}'"))),
                            });
                        }
                        k if k.starts_with("MF") => {
                            // MF1='name':'trimf',[a b c]
                            let Some((mname, rest)) = value.split_once(':') else {
                                return Err(perr(
                                    line,
                                    format!("expected 'name':'type',[params], found '{value}'"),
                                ));
                            };
                            let Some((kind, params)) = rest.split_once(',') else {
                                return Err(perr(
                                    line,
                                    format!("expected 'type',[params], found '{rest}'"),
                                ));
                            };
                            let p: Option<Vec<f64>> = params
                                .trim()
                                .trim_matches(|c| c == '[' || c == ']')
                                .split_whitespace()
                                .map(parse_num)
                                .collect();
                            let p = p.ok_or_else(|| {
                                perr(
                                    line,
                                    format!(
                                        "the parameters of '{}' must be finite numbers",
                                        unquote(mname)
                                    ),
                                )
                            })?;
                            let m = mf(line, unquote(kind), &p)?;
                            if let Err(reason) = m.check() {
                                return Err(perr(
                                    line,
                                    format!(
                                        "term '{}' of variable '{}' {reason}",
                                        unquote(mname),
                                        v.name
                                    ),
                                ));
                            }
                            v.mfs.push((unquote(mname).to_owned(), m));
                        }
                        _ => {}
                    }
                }
                (Sec::Rules, _) => {}
            }
        }
        if !saw_system {
            return Err(perr(1, "not a FIS file: no [System] section"));
        }
        // A grid other than MATLAB's 101 points, for every sampled method.
        if let (m, Some(_)) = defuzz.parts() {
            defuzz = Defuzzifier::sampled(m, resolution, SampleGrid::Inclusive);
        }
        let mut def = EngineBuilder::new(name);
        for (k, v) in inputs.iter().enumerate() {
            let (lo, hi) = v
                .range
                .ok_or_else(|| perr(1, format!("[Input{}] has no Range", k + 1)))?;
            let mut iv = InputVariable::new(v.name.clone(), lo, hi)
                .range_policy(v.policy.unwrap_or(RangePolicy::Clamp));
            for (n, m) in &v.mfs {
                iv = iv.term(n.clone(), *m);
            }
            def.inputs.push(iv);
        }
        for (k, v) in outputs.iter().enumerate() {
            let (lo, hi) = v
                .range
                .ok_or_else(|| perr(1, format!("[Output{}] has no Range", k + 1)))?;
            let mut ov = OutputVariable::new(v.name.clone(), lo, hi)
                .defuzzifier(defuzz)
                .no_fire(v.default.unwrap_or(NoFirePolicy::Value(0.5 * (lo + hi))));
            for (n, m) in &v.mfs {
                ov = ov.term(n.clone(), *m);
            }
            def.outputs.push(ov);
        }
        let mut block = RuleBlock::new("rules")
            .conjunction(and)
            .disjunction(or)
            .implication(imp);
        let (ni, no) = (def.inputs.len(), def.outputs.len());
        for (line, r) in &rules {
            let bad = |why: &str| perr(*line, format!("rule '{r}': {why}"));
            let (lhs, rest) = r
                .split_once(',')
                .ok_or_else(|| bad("expected 'inputs, outputs (weight) : connective'"))?;
            let (mid, conn) = rest
                .split_once(':')
                .ok_or_else(|| bad("missing ': connective'"))?;
            let (outs, weight) = match mid.split_once('(') {
                Some((o, w)) => (o, w.trim().trim_end_matches(')').trim()),
                None => (mid, "1"),
            };
            let ints = |s: &str| -> Option<Vec<i64>> {
                s.split_whitespace()
                    .map(|t| {
                        t.parse::<f64>()
                            .ok()
                            .filter(|v| v.fract() == 0.0 && v.abs() < 1e6)
                            .map(|v| v as i64)
                    })
                    .collect()
            };
            let ins = ints(lhs).ok_or_else(|| bad("input indices must be whole numbers"))?;
            let outs = ints(outs).ok_or_else(|| bad("output indices must be whole numbers"))?;
            if ins.len() != ni || outs.len() != no {
                return Err(bad(&format!("expected {ni} input and {no} output indices")));
            }
            let w = parse_num(weight).ok_or_else(|| bad("the weight must be a number"))?;
            let props: Vec<Expr> =
                ins.iter()
                    .enumerate()
                    .filter(|(_, t)| **t != 0)
                    .map(|(i, t)| -> Result<Expr, FuzzyError> {
                        let v = &def.inputs[i];
                        let term = v.terms.get(t.unsigned_abs() as usize - 1).ok_or_else(|| {
                            bad(&format!("input {} has no term {}", i + 1, t.abs()))
                        })?;
                        Ok(if *t < 0 {
                            Expr::is_not(&v.name, &term.name)
                        } else {
                            Expr::is(&v.name, &term.name)
                        })
                    })
                    .collect::<Result<_, _>>()?;
            if props.is_empty() {
                return Err(bad("every input is a don't-care"));
            }
            let ante = match (props.len(), conn.trim()) {
                (1, _) => props
                    .into_iter()
                    .next()
                    .ok_or_else(|| bad("no proposition"))?,
                (_, "1") => Expr::And(props),
                (_, "2") => Expr::Or(props),
                (_, c) => return Err(bad(&format!("connective '{c}' must be 1 (AND) or 2 (OR)"))),
            };
            let mut rule = Rule::when(ante).weight(w);
            for (o, t) in outs.iter().enumerate() {
                if *t == 0 {
                    continue;
                }
                if *t < 0 {
                    return Err(unsup(*line, "negated consequents"));
                }
                let v = &def.outputs[o];
                let term = v
                    .terms
                    .get(*t as usize - 1)
                    .ok_or_else(|| bad(&format!("output {} has no term {t}", o + 1)))?;
                rule = rule.then(&v.name, &term.name);
            }
            block = block.rule(rule);
        }
        def.rule_blocks.push(block);
        def.build().map_err(|e| match e {
            e @ (FuzzyError::Parse { .. } | FuzzyError::Unsupported { .. }) => e,
            other => perr(1, other.to_string()),
        })
    }

    /// Writes the engine as a MATLAB `.fis` file (see the [module docs](crate::fis)).
    ///
    /// # Errors
    /// [`FuzzyError::Unsupported`] for what `.fis` cannot express.
    pub fn to_fis(&self) -> Result<String, FuzzyError> {
        let d = self.definition();
        let no = |f: &str| Err(unsup(0, f.to_owned()));
        let first = d.rule_blocks.first();
        let (and, or, imp) = first.map_or(
            (TNorm::Minimum, SNorm::Maximum, Implication::Minimum),
            |b| (b.conjunction, b.disjunction, b.implication),
        );
        if d.rule_blocks
            .iter()
            .any(|b| (b.conjunction, b.disjunction, b.implication) != (and, or, imp))
        {
            return no("rule blocks with different operators");
        }
        let defuzz = d.outputs.first().map(|o| o.defuzzifier);
        if d.outputs.iter().any(|o| Some(o.defuzzifier) != defuzz) {
            return no("outputs with different defuzzifiers");
        }
        let (method, resolution) = match defuzz.map(Defuzzifier::parts) {
            Some((m, Some((resolution, SampleGrid::Inclusive)))) => {
                let name = MATLAB_METHODS
                    .iter()
                    .find(|x| x.0 == m)
                    .map_or("centroid", |x| x.1);
                (name, resolution)
            }
            Some((Method::Centroid, None)) | None => ("frta_exact_centroid", FIS_DEFAULT_POINTS),
            Some(_) => {
                return no(&format!(
                    "the defuzzifier {:?} (MATLAB samples on its inclusive grid; the only exact one is the centroid)",
                    defuzz
                ));
            }
        };
        if d.outputs
            .iter()
            .any(|o| o.aggregation != Aggregation::Maximum)
        {
            return no("aggregation other than max");
        }
        let n_rules: usize = d.rule_blocks.iter().map(|b| b.rules.len()).sum();
        let mut s = String::new();
        let _ = writeln!(
            s,
            "[System]\nName='{}'\nType='mamdani'\nVersion=2.0",
            d.name
        );
        let _ = writeln!(
            s,
            "NumInputs={}\nNumOutputs={}\nNumRules={n_rules}",
            d.inputs.len(),
            d.outputs.len()
        );
        let _ = writeln!(
            s,
            "AndMethod='{}'",
            if and == TNorm::AlgebraicProduct {
                "prod"
            } else {
                "min"
            }
        );
        let _ = writeln!(
            s,
            "OrMethod='{}'",
            if or == SNorm::AlgebraicSum {
                "probor"
            } else {
                "max"
            }
        );
        let _ = writeln!(
            s,
            "ImpMethod='{}'",
            if imp == Implication::AlgebraicProduct {
                "prod"
            } else {
                "min"
            }
        );
        let _ = writeln!(s, "AggMethod='max'\nDefuzzMethod='{method}'");
        if resolution != FIS_DEFAULT_POINTS {
            let _ = writeln!(s, "FrtaResolution={resolution}");
        }
        let mfs = |s: &mut String, terms: &[crate::Term]| -> Result<(), FuzzyError> {
            let _ = writeln!(s, "NumMFs={}", terms.len());
            for (k, t) in terms.iter().enumerate() {
                let (kind, p) = match t.membership {
                    Membership::Triangle { a, b, c } => ("trimf", vec![a, b, c]),
                    Membership::Trapezoid { a, b, c, d } => ("trapmf", vec![a, b, c, d]),
                    Membership::Gaussian { mean, sigma } => ("gaussmf", vec![sigma, mean]),
                    Membership::Bell {
                        center,
                        width,
                        slope,
                    } => ("gbellmf", vec![width, slope, center]),
                    Membership::Sigmoid { inflection, slope } => ("sigmf", vec![slope, inflection]),
                    other => {
                        return Err(unsup(
                            0,
                            format!("{} terms (term '{}')", other.kind(), t.name),
                        ));
                    }
                };
                let p: Vec<String> = p.into_iter().map(num).collect();
                let _ = writeln!(s, "MF{}='{}':'{kind}',[{}]", k + 1, t.name, p.join(" "));
            }
            Ok(())
        };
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
            mfs(&mut s, &v.terms)?;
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
            mfs(&mut s, &v.terms)?;
        }
        s.push_str("\n[Rules]\n");
        for b in &d.rule_blocks {
            for r in &b.rules {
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
                        negated,
                    } = p
                    else {
                        return no("nested AND / OR in an antecedent");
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
                    ins[i] = if *negated { -t } else { t };
                }
                let mut outs = vec![0i64; d.outputs.len()];
                for c in &r.consequents {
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
            }
        }
        Ok(s)
    }
}
