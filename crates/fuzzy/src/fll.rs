//! The fuzzylite language (FLL): read and write Mamdani engines.
//!
//! Reading follows fuzzylite 7: sampled defuzzifiers use its midpoint rule with the file's
//! resolution (1 000 when none is given), `lock-range: false` (its default) evaluates an input
//! outside its range as given and `true` clamps it, `default:` is the output when no rule
//! fires (`nan` by default). Writing keeps every number at full precision (shortest
//! representation that reads back to the same `f64`), so `Engine::from_fll(&e.to_fll())`
//! evaluates exactly as `e`.
//!
//! What fuzzylite cannot say is written with extensions this reader understands and fuzzylite
//! would refuse: the exact defuzzifiers (`ExactCentroid`, `ExactBisector`,
//! `ExactSmallestOfMaximum`, `ExactMeanOfMaximum`, `ExactLargestOfMaximum`), MATLAB's
//! inclusive grid and algorithms (`InclusiveCentroid N`, `InclusiveBisector N`, ...), the error policies (`lock-range: error`,
//! `default: error`) and `frta-smooth-knots: N`.
//!
//! Not supported, refused with [`FuzzyError::Unsupported`]: Takagi-Sugeno outputs and
//! defuzzifiers, term shapes other than Triangle, Trapezoid, Rectangle, Ramp, Gaussian, Bell and
//! Sigmoid, term heights other than 1, hedges other than `not`, activation methods other than
//! General, aggregation and norm operators other than those of [`crate::TNorm`],
//! [`crate::SNorm`], [`crate::Implication`] and [`crate::Aggregation`], disabled variables or
//! rule blocks, `lock-previous: true` (it needs state an immutable engine does not keep), and
//! output variables in antecedents (chained systems).

use std::collections::HashMap;
use std::fmt::Write as _;

use crate::defuzz::Method;
use crate::{
    Aggregation, DEFAULT_SMOOTH_KNOTS, Defuzzifier, Engine, EngineBuilder, FuzzyError, Implication,
    InputVariable, Membership, NoFirePolicy, OutputVariable, RangePolicy, Rule, RuleBlock, SNorm,
    SampleGrid, TNorm, Term,
};

/// fuzzylite's resolution when a file gives none.
pub const FLL_DEFAULT_RESOLUTION: usize = 1000;

const FLL: &str = "FLL";

fn parse_err(line: usize, column: usize, message: impl Into<String>) -> FuzzyError {
    FuzzyError::Parse {
        format: FLL,
        line,
        column,
        message: message.into(),
    }
}

fn unsupported(line: usize, feature: impl Into<String>) -> FuzzyError {
    FuzzyError::Unsupported {
        format: FLL,
        line,
        feature: feature.into(),
    }
}

/// Writes an `f64` so that it reads back identically; `nan`, `inf`, `-inf` as fuzzylite does.
pub(crate) fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v}")
    }
}

pub(crate) fn parse_num(s: &str) -> Option<f64> {
    match s {
        "nan" | "NaN" => Some(f64::NAN),
        "inf" | "+inf" | "Inf" => Some(f64::INFINITY),
        "-inf" | "-Inf" => Some(f64::NEG_INFINITY),
        _ => s.parse::<f64>().ok().filter(|v| v.is_finite()),
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Section {
    None,
    Engine,
    Input(usize),
    Output(usize),
    Block(usize),
}

/// Line numbers of what the builder may complain about.
#[derive(Default)]
struct Lines {
    engine: usize,
    variables: HashMap<String, usize>,
    ranges: HashMap<String, usize>,
    terms: HashMap<(String, String), usize>,
    blocks: HashMap<String, usize>,
    rules: HashMap<(usize, usize), usize>,
}

fn shape(line: usize, col: usize, kind: &str, p: &[f64]) -> Result<Membership, FuzzyError> {
    let need = |n: usize| -> Result<(), FuzzyError> {
        if p.len() == n || (p.len() == n + 1 && p[n] == 1.0) {
            Ok(())
        } else if p.len() == n + 1 {
            Err(unsupported(
                line,
                format!("term height {} (only 1 is supported)", p[n]),
            ))
        } else {
            Err(parse_err(
                line,
                col,
                format!(
                    "a {kind} takes {n} parameters (and an optional height), got {}",
                    p.len()
                ),
            ))
        }
    };
    Ok(match kind {
        "Triangle" => {
            need(3)?;
            Membership::Triangle {
                a: p[0],
                b: p[1],
                c: p[2],
            }
        }
        "Trapezoid" => {
            need(4)?;
            Membership::Trapezoid {
                a: p[0],
                b: p[1],
                c: p[2],
                d: p[3],
            }
        }
        "Rectangle" => {
            need(2)?;
            Membership::Rectangle {
                start: p[0],
                end: p[1],
            }
        }
        "Ramp" => {
            need(2)?;
            Membership::Ramp {
                start: p[0],
                end: p[1],
            }
        }
        "Gaussian" => {
            need(2)?;
            Membership::Gaussian {
                mean: p[0],
                sigma: p[1],
            }
        }
        "Bell" => {
            need(3)?;
            Membership::Bell {
                center: p[0],
                width: p[1],
                slope: p[2],
            }
        }
        "Sigmoid" => {
            need(2)?;
            Membership::Sigmoid {
                inflection: p[0],
                slope: p[1],
            }
        }
        other => return Err(unsupported(line, format!("term shape '{other}'"))),
    })
}

fn defuzzifier(line: usize, col: usize, v: &str) -> Result<Defuzzifier, FuzzyError> {
    let mut it = v.split_whitespace();
    let name = it.next().unwrap_or("");
    let res = match it.next() {
        Some(r) => r
            .parse::<usize>()
            .map_err(|_| parse_err(line, col, format!("resolution '{r}' is not a whole number")))?,
        None => FLL_DEFAULT_RESOLUTION,
    };
    if it.next().is_some() {
        return Err(parse_err(
            line,
            col,
            "a defuzzifier takes at most a resolution",
        ));
    }
    // `Name`, `InclusiveName` (MATLAB's grid) or `ExactName` for each method.
    let (base, kind) = match (name.strip_prefix("Exact"), name.strip_prefix("Inclusive")) {
        (Some(b), _) => (b, None),
        (_, Some(b)) => (b, Some(SampleGrid::Inclusive)),
        _ => (name, Some(SampleGrid::Midpoint)),
    };
    if let Some(&(m, _)) = Method::ALL.iter().find(|(_, n)| *n == base) {
        return Ok(match kind {
            None => Defuzzifier::exact(m),
            Some(grid) => Defuzzifier::sampled(m, res, grid),
        });
    }
    Err(match name {
        "WeightedAverage" | "WeightedSum" => {
            unsupported(line, format!("Takagi-Sugeno defuzzifier '{name}'"))
        }
        "" | "none" => parse_err(line, col, "an output variable needs a defuzzifier"),
        other => unsupported(line, format!("defuzzifier '{other}'")),
    })
}

fn boolean(line: usize, col: usize, v: &str) -> Result<bool, FuzzyError> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        other => Err(parse_err(
            line,
            col,
            format!("expected true or false, found '{other}'"),
        )),
    }
}

impl Engine {
    /// Reads a Mamdani engine from the fuzzylite language (see the [module docs](crate::fll)).
    ///
    /// # Errors
    /// [`FuzzyError::Parse`] with the line and column of the first problem (for example
    /// `line 12: term 'HIGH' of variable 'Power' is a Triangle with vertices out of order`),
    /// or [`FuzzyError::Unsupported`] naming a construct this engine does not support.
    /// Never panics, whatever the text.
    ///
    /// ```
    /// let fll = "Engine: tip
    /// InputVariable: service
    ///   range: 0 10
    ///   term: poor Triangle 0 0 5
    ///   term: good Triangle 0 5 10
    ///   term: excellent Triangle 5 10 10
    /// OutputVariable: tip
    ///   range: 0 30
    ///   aggregation: Maximum
    ///   defuzzifier: Centroid 1000
    ///   default: nan
    ///   term: low Triangle 0 5 10
    ///   term: medium Triangle 10 15 20
    ///   term: high Triangle 20 25 30
    /// RuleBlock: rules
    ///   conjunction: Minimum
    ///   implication: Minimum
    ///   rule: if service is poor then tip is low
    ///   rule: if service is good then tip is medium
    ///   rule: if service is excellent then tip is high
    /// ";
    /// let e = frta_fuzzy::Engine::from_fll(fll)?;
    /// assert!((e.eval_one(&[5.0])? - 15.0).abs() < 1e-9);
    /// let again = frta_fuzzy::Engine::from_fll(&e.to_fll()?)?;
    /// assert_eq!(again.eval_one(&[7.3])?, e.eval_one(&[7.3])?);
    /// # Ok::<(), frta_fuzzy::FuzzyError>(())
    /// ```
    pub fn from_fll(text: &str) -> Result<Engine, FuzzyError> {
        let mut def = EngineBuilder::new("");
        let mut sec = Section::None;
        let mut lines = Lines::default();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let body = raw.split('#').next().unwrap_or("");
            let indent = body.len() - body.trim_start().len();
            let body = body.trim();
            if body.is_empty() {
                continue;
            }
            let Some(colon) = body.find(':') else {
                return Err(parse_err(
                    line,
                    indent + 1,
                    format!("expected 'key: value', found '{body}'"),
                ));
            };
            let key = body[..colon].trim();
            let value = body[colon + 1..].trim();
            let vcol = indent
                + colon
                + 2
                + (body[colon + 1..].len() - body[colon + 1..].trim_start().len());
            let need_name = |what: &str| -> Result<String, FuzzyError> {
                if value.is_empty() {
                    Err(parse_err(line, vcol, format!("{what} needs a name")))
                } else {
                    Ok(value.to_owned())
                }
            };
            match key {
                "Engine" => {
                    def.name = value.to_owned();
                    lines.engine = line;
                    sec = Section::Engine;
                    continue;
                }
                "InputVariable" => {
                    let name = need_name("an input variable")?;
                    if lines.variables.insert(name.clone(), line).is_some() {
                        return Err(parse_err(
                            line,
                            vcol,
                            format!("duplicate variable name '{name}'"),
                        ));
                    }
                    def.inputs.push(
                        InputVariable::new(name, 0.0, 1.0).range_policy(RangePolicy::AsGiven),
                    );
                    sec = Section::Input(def.inputs.len() - 1);
                    continue;
                }
                "OutputVariable" => {
                    let name = need_name("an output variable")?;
                    if lines.variables.insert(name.clone(), line).is_some() {
                        return Err(parse_err(
                            line,
                            vcol,
                            format!("duplicate variable name '{name}'"),
                        ));
                    }
                    def.outputs.push(
                        OutputVariable::new(name, 0.0, 1.0)
                            .no_fire(NoFirePolicy::Value(f64::NAN))
                            .defuzzifier(Defuzzifier::SampledCentroid {
                                resolution: FLL_DEFAULT_RESOLUTION,
                                grid: SampleGrid::Midpoint,
                            }),
                    );
                    sec = Section::Output(def.outputs.len() - 1);
                    continue;
                }
                "RuleBlock" => {
                    if !value.is_empty() && lines.blocks.insert(value.to_owned(), line).is_some() {
                        return Err(parse_err(
                            line,
                            vcol,
                            format!("duplicate rule block name '{value}'"),
                        ));
                    }
                    def.rule_blocks.push(RuleBlock::new(value));
                    sec = Section::Block(def.rule_blocks.len() - 1);
                    continue;
                }
                "TakagiSugeno" | "Hybrid" => {
                    return Err(unsupported(line, format!("{key} engines (only Mamdani)")));
                }
                _ => {}
            }
            match (sec, key) {
                (Section::None, _) => {
                    return Err(parse_err(
                        line,
                        indent + 1,
                        format!("'{key}' outside of any section"),
                    ));
                }
                (_, "description") => {}
                (Section::Engine, "frta-smooth-knots") => {
                    def.smooth_knots = value.parse().map_err(|_| {
                        parse_err(line, vcol, "frta-smooth-knots needs a whole number")
                    })?;
                }
                (Section::Input(_) | Section::Output(_) | Section::Block(_), "enabled") => {
                    if !boolean(line, vcol, value)? {
                        return Err(unsupported(line, "disabled variables and rule blocks"));
                    }
                }
                (Section::Input(i), "range") | (Section::Output(i), "range") => {
                    let nums: Vec<f64> = value
                        .split_whitespace()
                        .map(parse_num)
                        .collect::<Option<_>>()
                        .ok_or_else(|| {
                            parse_err(
                                line,
                                vcol,
                                format!("range needs two finite numbers, found '{value}'"),
                            )
                        })?;
                    let [lo, hi] = nums[..] else {
                        return Err(parse_err(
                            line,
                            vcol,
                            format!("range needs two numbers, found {}", nums.len()),
                        ));
                    };
                    let name = if let Section::Input(_) = sec {
                        def.inputs[i].name.clone()
                    } else {
                        def.outputs[i].name.clone()
                    };
                    if lo >= hi {
                        return Err(parse_err(
                            line,
                            vcol,
                            format!(
                                "variable '{name}' has range [{lo}, {hi}]: the minimum must be below the maximum"
                            ),
                        ));
                    }
                    lines.ranges.insert(name, line);
                    if let Section::Input(_) = sec {
                        def.inputs[i].min = lo;
                        def.inputs[i].max = hi;
                    } else {
                        def.outputs[i].min = lo;
                        def.outputs[i].max = hi;
                    }
                }
                (Section::Input(i), "lock-range") => {
                    def.inputs[i].range_policy = match value {
                        "error" => RangePolicy::Error,
                        v => {
                            if boolean(line, vcol, v)? {
                                RangePolicy::Clamp
                            } else {
                                RangePolicy::AsGiven
                            }
                        }
                    };
                }
                (Section::Output(_), "lock-range") => {
                    if value != "error" {
                        boolean(line, vcol, value)?;
                    }
                }
                (Section::Output(i), "aggregation") => {
                    def.outputs[i].aggregation = match value {
                        "Maximum" => Aggregation::Maximum,
                        "BoundedSum" => Aggregation::BoundedSum,
                        other => return Err(unsupported(line, format!("aggregation '{other}'"))),
                    };
                }
                (Section::Output(i), "defuzzifier") => {
                    def.outputs[i].defuzzifier = defuzzifier(line, vcol, value)?
                }
                (Section::Output(i), "default") => {
                    def.outputs[i].no_fire = if value == "error" {
                        NoFirePolicy::Error
                    } else {
                        let v = match value {
                            "nan" | "NaN" => f64::NAN,
                            v => parse_num(v).ok_or_else(|| {
                                parse_err(
                                    line,
                                    vcol,
                                    format!("default '{v}' is not a number or nan"),
                                )
                            })?,
                        };
                        NoFirePolicy::Value(v)
                    };
                }
                (Section::Output(_), "lock-previous") => {
                    if boolean(line, vcol, value)? {
                        return Err(unsupported(
                            line,
                            "lock-previous: true (it needs state an immutable engine does not keep)",
                        ));
                    }
                }
                (Section::Input(_) | Section::Output(_), "term") => {
                    let mut toks = value.split_whitespace();
                    let (Some(name), Some(kind)) = (toks.next(), toks.next()) else {
                        return Err(parse_err(line, vcol, "a term needs a name and a shape"));
                    };
                    let params: Vec<f64> =
                        toks.map(parse_num).collect::<Option<_>>().ok_or_else(|| {
                            parse_err(
                                line,
                                vcol,
                                format!("the parameters of term '{name}' must be finite numbers"),
                            )
                        })?;
                    let m = shape(line, vcol, kind, &params)?;
                    let (var, terms) = match sec {
                        Section::Input(i) => (def.inputs[i].name.clone(), &mut def.inputs[i].terms),
                        Section::Output(i) => {
                            (def.outputs[i].name.clone(), &mut def.outputs[i].terms)
                        }
                        _ => return Err(parse_err(line, 1, "a term outside of a variable")),
                    };
                    if let Err(reason) = m.check() {
                        return Err(parse_err(
                            line,
                            vcol,
                            format!("term '{name}' of variable '{var}' {reason}"),
                        ));
                    }
                    if lines
                        .terms
                        .insert((var.clone(), name.to_owned()), line)
                        .is_some()
                    {
                        return Err(parse_err(
                            line,
                            vcol,
                            format!("variable '{var}' has two terms named '{name}'"),
                        ));
                    }
                    terms.push(Term::new(name, m));
                }
                (Section::Block(b), "conjunction") => {
                    def.rule_blocks[b].conjunction = match value {
                        "Minimum" | "none" | "" => TNorm::Minimum,
                        "AlgebraicProduct" => TNorm::AlgebraicProduct,
                        other => return Err(unsupported(line, format!("conjunction '{other}'"))),
                    };
                }
                (Section::Block(b), "disjunction") => {
                    def.rule_blocks[b].disjunction = match value {
                        "Maximum" | "none" | "" => SNorm::Maximum,
                        "AlgebraicSum" => SNorm::AlgebraicSum,
                        other => return Err(unsupported(line, format!("disjunction '{other}'"))),
                    };
                }
                (Section::Block(b), "implication") => {
                    def.rule_blocks[b].implication = match value {
                        "Minimum" | "none" | "" => Implication::Minimum,
                        "AlgebraicProduct" => Implication::AlgebraicProduct,
                        other => return Err(unsupported(line, format!("implication '{other}'"))),
                    };
                }
                (Section::Block(_), "activation") => {
                    if !matches!(value, "General" | "none" | "") {
                        return Err(unsupported(
                            line,
                            format!("activation '{value}' (only General)"),
                        ));
                    }
                }
                (Section::Block(b), "rule") => {
                    let rule = Rule::parse(value).map_err(|e| match e {
                        FuzzyError::RuleSyntax { column, reason, .. } => {
                            if reason.contains("hedge") {
                                unsupported(line, reason)
                            } else {
                                parse_err(line, vcol + column - 1, reason)
                            }
                        }
                        other => parse_err(line, vcol, other.to_string()),
                    })?;
                    let r = def.rule_blocks[b].rules.len();
                    lines.rules.insert((b, r), line);
                    def.rule_blocks[b].rules.push(rule);
                }
                (_, other) => {
                    return Err(parse_err(
                        line,
                        indent + 1,
                        format!("unknown key '{other}' here"),
                    ));
                }
            }
        }
        if lines.engine == 0 && def.inputs.is_empty() && def.outputs.is_empty() {
            return Err(parse_err(
                1,
                1,
                "not an FLL engine: no 'Engine:', no variables",
            ));
        }
        def.clone().build().map_err(|e| locate(e, &lines, &def))
    }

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
        let term = |s: &mut String, t: &Term| {
            let p: Vec<String> = t.membership.parameters().into_iter().map(num).collect();
            let _ = writeln!(
                s,
                "  term: {} {} {}",
                t.name,
                t.membership.kind(),
                p.join(" ")
            );
        };
        for v in &d.inputs {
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
                term(&mut s, t);
            }
        }
        for v in &d.outputs {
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
                term(&mut s, t);
            }
        }
        for b in &d.rule_blocks {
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
        Ok(s)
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

/// Puts a line number on a builder error.
fn locate(e: FuzzyError, lines: &Lines, def: &EngineBuilder) -> FuzzyError {
    let at = |line: Option<&usize>, msg: String| {
        parse_err(line.copied().unwrap_or(lines.engine.max(1)), 1, msg)
    };
    match &e {
        FuzzyError::UnknownVariable { block, rule, .. }
        | FuzzyError::UnknownTerm { block, rule, .. }
        | FuzzyError::InvalidRule { block, rule, .. } => {
            let b = def
                .rule_blocks
                .iter()
                .position(|x| &x.name == block)
                .unwrap_or(0);
            let line = lines
                .rules
                .get(&(b, *rule))
                .copied()
                .unwrap_or(lines.engine.max(1));
            if e.to_string().contains("not supported") {
                unsupported(
                    line,
                    "an output variable in a rule antecedent (chained systems)",
                )
            } else {
                let text = e.to_string();
                let msg = text
                    .split_once(": ")
                    .map_or(text.clone(), |x| x.1.to_owned());
                parse_err(line, 1, msg)
            }
        }
        FuzzyError::NoTerms { variable } => at(lines.variables.get(variable), e.to_string()),
        FuzzyError::InvalidRange { variable, .. } => at(
            lines.ranges.get(variable).or(lines.variables.get(variable)),
            e.to_string(),
        ),
        FuzzyError::InvalidTerm { variable, term, .. } => at(
            lines.terms.get(&(variable.clone(), term.clone())),
            e.to_string(),
        ),
        FuzzyError::InvalidName { name, .. } | FuzzyError::DuplicateName { name, .. } => at(
            lines.variables.get(name).or(lines.blocks.get(name)),
            e.to_string(),
        ),
        _ => at(None, e.to_string()),
    }
}
