//! Reading FIS: one function per section and key, then the variables and indexed rules.

use super::{FIS_DEFAULT_POINTS, MATLAB_METHODS, mf, perr, unquote, unsup};
use crate::error::short;
use crate::fll::parse_num;
use crate::limits::{MAX_RESOLUTION, MAX_TERMS, MAX_VARIABLES};
use crate::{
    Aggregation, Defuzzifier, Engine, EngineBuilder, Expr, FuzzyError, Implication, InputVariable,
    Membership, NoFirePolicy, OutputVariable, RangePolicy, Rule, RuleBlock, SNorm, SampleGrid,
    TNorm,
};

#[derive(Clone, Copy, PartialEq, Eq)]
enum Sec {
    None,
    System,
    Input(usize),
    Output(usize),
    Rules,
}

/// One `[InputN]` or `[OutputN]` section as read.
#[derive(Default)]
struct Var {
    /// The line of its section header (0 if it was only implied by a higher number).
    line: usize,
    name: String,
    range: Option<(f64, f64)>,
    mfs: Vec<(String, Membership)>,
    default: Option<NoFirePolicy>,
    policy: Option<RangePolicy>,
}

/// The reader's state.
struct Reader {
    sec: Sec,
    name: String,
    and: TNorm,
    or: SNorm,
    imp: Implication,
    defuzz: Defuzzifier,
    resolution: usize,
    /// `AggMethod` of a Mamdani system.
    agg: Aggregation,
    /// `FrtaGrid='midpoint'`: fuzzylite's sampling grid.
    grid: SampleGrid,
    inputs: Vec<Var>,
    outputs: Vec<Var>,
    /// `(line, text)` of each rule.
    rules: Vec<(usize, String)>,
    saw_system: bool,
    /// `Type='sugeno'`: the outputs are Takagi-Sugeno.
    sugeno: bool,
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
        let mut r = Reader {
            sec: Sec::None,
            name: String::new(),
            and: TNorm::Minimum,
            or: SNorm::Maximum,
            imp: Implication::Minimum,
            defuzz: Defuzzifier::SampledCentroid {
                resolution: FIS_DEFAULT_POINTS,
                grid: SampleGrid::Inclusive,
            },
            resolution: FIS_DEFAULT_POINTS,
            grid: SampleGrid::Inclusive,
            agg: Aggregation::Maximum,
            inputs: Vec::new(),
            outputs: Vec::new(),
            rules: Vec::new(),
            saw_system: false,
            sugeno: false,
        };
        for (k, raw) in text.lines().enumerate() {
            let body = raw
                .trim_start_matches('\u{feff}')
                .split('%')
                .next()
                .unwrap_or("")
                .trim();
            if !body.is_empty() {
                r.line(k + 1, body)?;
            }
        }
        r.finish()
    }
}

impl Reader {
    fn line(&mut self, line: usize, body: &str) -> Result<(), FuzzyError> {
        if body.starts_with('[') {
            return self.section(line, body);
        }
        if self.sec == Sec::Rules {
            self.rules.push((line, body.to_owned()));
            return Ok(());
        }
        let Some((key, value)) = body.split_once('=') else {
            return Err(perr(
                line,
                format!("expected 'Key=value', found '{}'", short(body)),
            ));
        };
        let (key, value) = (key.trim(), value.trim());
        match self.sec {
            Sec::None => Err(perr(line, format!("'{}' before any section", short(key)))),
            Sec::System => self.system_key(line, key, value),
            Sec::Input(i) => var_key(&mut self.inputs[i], line, key, value),
            Sec::Output(i) => var_key(&mut self.outputs[i], line, key, value),
            Sec::Rules => Ok(()),
        }
    }

    /// `[System]`, `[InputN]`, `[OutputN]` or `[Rules]`; N from 1 to [`MAX_VARIABLES`],
    /// checked before any variable is made.
    fn section(&mut self, line: usize, body: &str) -> Result<(), FuzzyError> {
        let head = body.trim_matches(|c| c == '[' || c == ']');
        let numbered = |prefix: &str| -> Option<Result<usize, FuzzyError>> {
            let n = head.strip_prefix(prefix)?;
            Some(
                n.parse::<usize>()
                    .ok()
                    .filter(|n| (1..=MAX_VARIABLES).contains(n))
                    .ok_or_else(|| {
                        perr(
                            line,
                            format!(
                                "section '{}': the number must be from 1 to {MAX_VARIABLES} (frta_fuzzy::limits::MAX_VARIABLES)",
                                short(body)
                            ),
                        )
                    }),
            )
        };
        self.sec = match head {
            "System" => {
                self.saw_system = true;
                Sec::System
            }
            "Rules" => Sec::Rules,
            _ => {
                if let Some(n) = numbered("Input") {
                    Sec::Input(open(&mut self.inputs, n?, line))
                } else if let Some(n) = numbered("Output") {
                    Sec::Output(open(&mut self.outputs, n?, line))
                } else {
                    return Err(perr(line, format!("unknown section '{}'", short(body))));
                }
            }
        };
        Ok(())
    }

    fn system_key(&mut self, line: usize, key: &str, value: &str) -> Result<(), FuzzyError> {
        let v = unquote(value);
        match key {
            "Name" => self.name = v.to_owned(),
            "Type" if v.eq_ignore_ascii_case("sugeno") => self.sugeno = true,
            "Type" if !v.eq_ignore_ascii_case("mamdani") => {
                return Err(unsup(
                    line,
                    format!("'{}' systems (Mamdani and Sugeno only)", short(v)),
                ));
            }
            "AndMethod" => {
                self.and = match v {
                    "min" => TNorm::Minimum,
                    "prod" => TNorm::AlgebraicProduct,
                    o => return Err(unsup(line, format!("AndMethod '{}'", short(o)))),
                }
            }
            "OrMethod" => {
                self.or = match v {
                    "max" => SNorm::Maximum,
                    "probor" => SNorm::AlgebraicSum,
                    o => return Err(unsup(line, format!("OrMethod '{}'", short(o)))),
                }
            }
            "ImpMethod" => {
                self.imp = match v {
                    "min" => Implication::Minimum,
                    "prod" => Implication::AlgebraicProduct,
                    o => return Err(unsup(line, format!("ImpMethod '{}'", short(o)))),
                }
            }
            // A Sugeno system sums every rule's weight, whatever its AggMethod.
            "AggMethod" if !self.sugeno => {
                self.agg = match v {
                    "max" => Aggregation::Maximum,
                    "probor" => Aggregation::Other(SNorm::AlgebraicSum),
                    "sum" => Aggregation::Other(SNorm::UnboundedSum),
                    o => {
                        return Err(unsup(
                            line,
                            format!("AggMethod '{}' (max, probor, sum)", short(o)),
                        ));
                    }
                }
            }
            "DefuzzMethod" => {
                let m = MATLAB_METHODS.iter().find(|(_, n)| *n == v);
                self.defuzz = match (m, v) {
                    (Some(&(m, _)), _) => {
                        Defuzzifier::sampled(m, FIS_DEFAULT_POINTS, SampleGrid::Inclusive)
                    }
                    (None, "frta_exact_centroid") => Defuzzifier::Centroid,
                    (None, "wtaver") => Defuzzifier::WeightedAverage {
                        kind: crate::Weighted::TakagiSugeno,
                    },
                    (None, "wtsum") => Defuzzifier::WeightedSum {
                        kind: crate::Weighted::TakagiSugeno,
                    },
                    (None, o) => return Err(unsup(line, format!("DefuzzMethod '{}'", short(o)))),
                }
            }
            "FrtaGrid" => {
                self.grid = match v {
                    "midpoint" => SampleGrid::Midpoint,
                    "inclusive" => SampleGrid::Inclusive,
                    o => return Err(unsup(line, format!("FrtaGrid '{}'", short(o)))),
                }
            }
            "FrtaResolution" => {
                self.resolution = value
                    .parse()
                    .ok()
                    .filter(|n| (2..=MAX_RESOLUTION).contains(n))
                    .ok_or_else(|| {
                        perr(
                            line,
                            format!(
                                "FrtaResolution needs a whole number from 2 to {MAX_RESOLUTION} (frta_fuzzy::limits::MAX_RESOLUTION), found '{}'",
                                short(value)
                            ),
                        )
                    })?;
            }
            _ => {}
        }
        Ok(())
    }

    /// The definition: variables with their ranges and terms, the indexed rules, built; a
    /// builder error is put on the line it comes from.
    fn finish(self) -> Result<Engine, FuzzyError> {
        if !self.saw_system {
            return Err(perr(1, "not a FIS file: no [System] section"));
        }
        // A grid other than MATLAB's 101 points, for every sampled method.
        let defuzz = match self.defuzz.parts() {
            Some((m, Some(_))) => Defuzzifier::sampled(m, self.resolution, self.grid),
            _ => self.defuzz,
        };
        let mut def = EngineBuilder::new(self.name.clone());
        for (k, v) in self.inputs.iter().enumerate() {
            let (lo, hi) = range(v, "Input", k)?;
            let mut iv = InputVariable::new(v.name.clone(), lo, hi)
                .range_policy(v.policy.unwrap_or(RangePolicy::Clamp));
            for (n, m) in &v.mfs {
                iv = iv.term(n.clone(), m.clone());
            }
            def.inputs.push(iv);
        }
        if self.sugeno != defuzz.weighted().is_some() {
            return Err(perr(
                1,
                "a Sugeno system needs DefuzzMethod 'wtaver' or 'wtsum', and those need Type='sugeno'",
            ));
        }
        for (k, v) in self.outputs.iter().enumerate() {
            let (lo, hi) = range(v, "Output", k)?;
            let mut ov = OutputVariable::new(v.name.clone(), lo, hi)
                .defuzzifier(defuzz)
                .aggregation(if self.sugeno {
                    Aggregation::None
                } else {
                    self.agg
                })
                .no_fire(v.default.unwrap_or(NoFirePolicy::Value(0.5 * (lo + hi))));
            for (n, m) in &v.mfs {
                ov = ov.term(n.clone(), m.clone());
            }
            def.outputs.push(ov);
        }
        let mut block = RuleBlock::new("rules")
            .conjunction(self.and)
            .disjunction(self.or)
            .implication(self.imp);
        for (line, r) in &self.rules {
            block = block.rule(rule(&def, *line, r)?);
        }
        def.rule_blocks.push(block);
        def.build().map_err(|e| self.locate(e))
    }

    /// Puts a builder error on its line: a rule's, or its variable's section header.
    fn locate(&self, e: FuzzyError) -> FuzzyError {
        let var_line = |name: &str| {
            self.inputs
                .iter()
                .chain(&self.outputs)
                .find(|v| v.name == name)
                .map(|v| v.line)
        };
        let line = match &e {
            FuzzyError::Parse { .. } | FuzzyError::Unsupported { .. } => return e,
            FuzzyError::UnknownVariable { rule, .. }
            | FuzzyError::UnknownTerm { rule, .. }
            | FuzzyError::InvalidRule { rule, .. }
            | FuzzyError::OutputInAntecedent { rule, .. } => self.rules.get(*rule).map(|r| r.0),
            FuzzyError::NoTerms { variable }
            | FuzzyError::InvalidRange { variable, .. }
            | FuzzyError::InvalidTerm { variable, .. } => var_line(variable),
            FuzzyError::InvalidName { name, .. }
            | FuzzyError::ReservedName { name, .. }
            | FuzzyError::DuplicateName { name, .. } => var_line(name),
            _ => None,
        };
        perr(line.filter(|l| *l > 0).unwrap_or(1), e.to_string())
    }
}

/// Variable `n` (1-based) of `vars`, made (with any missing before it) if new; its index.
fn open(vars: &mut Vec<Var>, n: usize, line: usize) -> usize {
    if n > vars.len() {
        vars.resize_with(n, Var::default);
    }
    vars[n - 1].line = line;
    n - 1
}

/// A variable's range, or where it is missing.
fn range(v: &Var, kind: &str, k: usize) -> Result<(f64, f64), FuzzyError> {
    v.range
        .ok_or_else(|| perr(v.line.max(1), format!("[{kind}{}] has no Range", k + 1)))
}

/// Numbers of a MATLAB vector `[a b c]`, at most `most` of them.
fn vector(value: &str, most: usize) -> Option<Vec<f64>> {
    let mut it = value
        .trim()
        .trim_matches(|c| c == '[' || c == ']')
        .split_whitespace();
    let v: Option<Vec<f64>> = it.by_ref().take(most).map(parse_num).collect();
    if it.next().is_some() { None } else { v }
}

/// A key of an `[InputN]` or `[OutputN]` section.
fn var_key(v: &mut Var, line: usize, key: &str, value: &str) -> Result<(), FuzzyError> {
    match key {
        "Name" => v.name = unquote(value).to_owned(),
        "Range" => match vector(value, 2).as_deref() {
            Some([lo, hi]) => v.range = Some((*lo, *hi)),
            _ => {
                return Err(perr(
                    line,
                    format!("Range needs [min max], found '{}'", short(value)),
                ));
            }
        },
        "FrtaDefault" => {
            v.default = Some(match unquote(value) {
                "error" => NoFirePolicy::Error,
                "nan" | "NaN" => NoFirePolicy::Value(f64::NAN),
                s => NoFirePolicy::Value(parse_num(s).ok_or_else(|| {
                    perr(line, format!("FrtaDefault '{}' is not a number", short(s)))
                })?),
            });
        }
        "FrtaRangePolicy" => {
            v.policy = Some(match unquote(value) {
                "error" => RangePolicy::Error,
                "asgiven" => RangePolicy::AsGiven,
                "clamp" => RangePolicy::Clamp,
                o => return Err(perr(line, format!("FrtaRangePolicy '{}'", short(o)))),
            });
        }
        k if k.starts_with("MF") => {
            if v.mfs.len() >= MAX_TERMS {
                return Err(perr(
                    line,
                    format!("more than {MAX_TERMS} terms (frta_fuzzy::limits::MAX_TERMS)"),
                ));
            }
            let term = membership(line, &v.name, value)?;
            v.mfs.push(term);
        }
        _ => {}
    }
    Ok(())
}

/// `'name':'type',[params]`.
fn membership(line: usize, var: &str, value: &str) -> Result<(String, Membership), FuzzyError> {
    let Some((mname, rest)) = value.split_once(':') else {
        return Err(perr(
            line,
            format!("expected 'name':'type',[params], found '{}'", short(value)),
        ));
    };
    let Some((kind, params)) = rest.split_once(',') else {
        return Err(perr(
            line,
            format!("expected 'type',[params], found '{}'", short(rest)),
        ));
    };
    let name = unquote(mname);
    // No membership function takes more than four parameters.
    // No membership function takes more than four parameters but MATLAB's `linear`, one per
    // input and the constant.
    let most = if unquote(kind) == "linear" {
        crate::limits::MAX_LINEAR_COEFFICIENTS
    } else {
        5
    };
    let p = vector(params, most).ok_or_else(|| {
        perr(
            line,
            format!(
                "the parameters of '{}' must be at most five finite numbers",
                short(name)
            ),
        )
    })?;
    let m = mf(line, unquote(kind), &p)?;
    if let Err(reason) = m.check() {
        return Err(perr(
            line,
            format!("term '{}' of variable '{var}' {reason}", short(name)),
        ));
    }
    Ok((name.to_owned(), m))
}

/// One indexed rule: `1 2 0, 3 (0.5) : 1` (term indices per input, 0 don't-care, negative
/// NOT; output terms; weight; 1 AND, 2 OR).
fn rule(def: &EngineBuilder, line: usize, r: &str) -> Result<Rule, FuzzyError> {
    let bad = |why: &str| perr(line, format!("rule '{}': {why}", short(r)));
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
    let (ni, no) = (def.inputs.len(), def.outputs.len());
    let ints = |s: &str, n: usize| -> Option<Vec<i64>> {
        let mut it = s.split_whitespace();
        let v: Option<Vec<i64>> = it
            .by_ref()
            .take(n)
            .map(|t| {
                t.parse::<f64>()
                    .ok()
                    .filter(|v| v.fract() == 0.0 && v.abs() <= MAX_TERMS as f64)
                    .map(|v| v as i64)
            })
            .collect();
        v.filter(|v| v.len() == n && it.next().is_none())
    };
    let counts = format!("expected {ni} input and {no} output indices, whole numbers");
    let ins = ints(lhs, ni).ok_or_else(|| bad(&counts))?;
    let outs = ints(outs, no).ok_or_else(|| bad(&counts))?;
    let w = parse_num(weight).ok_or_else(|| bad("the weight must be a number"))?;
    let mut props = Vec::with_capacity(ni);
    for (i, t) in ins.iter().enumerate().filter(|(_, t)| **t != 0) {
        let v = &def.inputs[i];
        let term = v
            .terms
            .get(t.unsigned_abs() as usize - 1)
            .ok_or_else(|| bad(&format!("input {} has no term {}", i + 1, t.abs())))?;
        props.push(if *t < 0 {
            Expr::is_not(&v.name, &term.name)
        } else {
            Expr::is(&v.name, &term.name)
        });
    }
    let ante = match (props.len(), conn.trim()) {
        (0, _) => return Err(bad("every input is a don't-care")),
        (1, _) => props.swap_remove(0),
        (_, "1") => Expr::And(props),
        (_, "2") => Expr::Or(props),
        (_, c) => {
            return Err(bad(&format!(
                "connective '{}' must be 1 (AND) or 2 (OR)",
                short(c)
            )));
        }
    };
    let mut rule = Rule::when(ante).weight(w);
    for (o, t) in outs.iter().enumerate().filter(|(_, t)| **t != 0) {
        if *t < 0 {
            return Err(unsup(line, "negated consequents"));
        }
        let v = &def.outputs[o];
        let term = v
            .terms
            .get(*t as usize - 1)
            .ok_or_else(|| bad(&format!("output {} has no term {t}", o + 1)))?;
        rule = rule.then(&v.name, &term.name);
    }
    Ok(rule)
}
