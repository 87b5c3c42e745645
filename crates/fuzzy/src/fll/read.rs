//! Reading FLL: one function per section and key, builder errors put on their line.

use std::collections::HashMap;

use super::{FLL_DEFAULT_RESOLUTION, parse_err, parse_num, unsupported};
use crate::defuzz::Method;
use crate::error::short;
use crate::limits::{MAX_RESOLUTION, MAX_SMOOTH_KNOTS, MAX_VARIABLES};
use crate::{
    Aggregation, Defuzzifier, Engine, EngineBuilder, FuzzyError, Implication, InputVariable,
    Membership, NoFirePolicy, OutputVariable, RangePolicy, Rule, RuleBlock, SNorm, SampleGrid,
    TNorm, Term,
};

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
    /// Rule block index to its header line.
    blocks: Vec<usize>,
    block_names: HashMap<String, usize>,
    rules: HashMap<(usize, usize), usize>,
}

/// One `key: value` line.
struct Entry<'a> {
    line: usize,
    /// 1-based column of the key.
    col: usize,
    key: &'a str,
    value: &'a str,
    /// 1-based column of the value.
    vcol: usize,
}

impl<'a> Entry<'a> {
    /// The entry of a non-blank line, its comment removed; `None` for a blank one.
    fn of(line: usize, raw: &'a str) -> Result<Option<Self>, FuzzyError> {
        let body = raw.split('#').next().unwrap_or("");
        let indent = body.len() - body.trim_start().len();
        let body = body.trim();
        if body.is_empty() {
            return Ok(None);
        }
        let Some(colon) = body.find(':') else {
            return Err(parse_err(
                line,
                indent + 1,
                format!("expected 'key: value', found '{}'", short(body)),
            ));
        };
        let after = &body[colon + 1..];
        Ok(Some(Entry {
            line,
            col: indent + 1,
            key: body[..colon].trim(),
            value: after.trim(),
            vcol: indent + colon + 2 + (after.len() - after.trim_start().len()),
        }))
    }

    fn err(&self, message: impl Into<String>) -> FuzzyError {
        parse_err(self.line, self.vcol, message)
    }

    fn name(&self, what: &str) -> Result<String, FuzzyError> {
        if self.value.is_empty() {
            Err(self.err(format!("{what} needs a name")))
        } else {
            Ok(self.value.to_owned())
        }
    }
}

/// The reader's state: the definition so far, the current section, and line numbers.
struct Reader {
    def: EngineBuilder,
    sec: Section,
    lines: Lines,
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
        let mut r = Reader {
            def: EngineBuilder::new(""),
            sec: Section::None,
            lines: Lines::default(),
        };
        for (k, raw) in text.lines().enumerate() {
            if let Some(e) = Entry::of(k + 1, raw.trim_start_matches('\u{feff}'))? {
                r.entry(&e)?;
            }
        }
        r.finish()
    }
}

impl Reader {
    fn entry(&mut self, e: &Entry<'_>) -> Result<(), FuzzyError> {
        if self.header(e)? {
            return Ok(());
        }
        match (self.sec, e.key) {
            (Section::None, _) => Err(parse_err(
                e.line,
                e.col,
                format!("'{}' outside of any section", short(e.key)),
            )),
            (_, "description") => Ok(()),
            (Section::Engine, "frta-smooth-knots") => {
                self.def.smooth_knots = e
                    .value
                    .parse()
                    .ok()
                    .filter(|n| (2..=MAX_SMOOTH_KNOTS).contains(n))
                    .ok_or_else(|| {
                        e.err(format!(
                            "frta-smooth-knots needs a whole number from 2 to {MAX_SMOOTH_KNOTS} (frta_fuzzy::limits::MAX_SMOOTH_KNOTS), found '{}'",
                            short(e.value)
                        ))
                    })?;
                Ok(())
            }
            (Section::Input(_) | Section::Output(_) | Section::Block(_), "enabled") => {
                if boolean(e.line, e.vcol, e.value)? {
                    Ok(())
                } else {
                    Err(unsupported(e.line, "disabled variables and rule blocks"))
                }
            }
            (Section::Input(i), _) => self.input_key(i, e),
            (Section::Output(i), _) => self.output_key(i, e),
            (Section::Block(b), _) => self.block_key(b, e),
            (Section::Engine, _) => Err(unknown_key(e)),
        }
    }

    /// A section header (`Engine:`, `InputVariable:`, ...): opens the section. Returns whether
    /// the line was one.
    fn header(&mut self, e: &Entry<'_>) -> Result<bool, FuzzyError> {
        match e.key {
            "Engine" => {
                self.def.name = e.value.to_owned();
                self.lines.engine = e.line;
                self.sec = Section::Engine;
            }
            "InputVariable" | "OutputVariable" => {
                let name = e.name(if e.key == "InputVariable" {
                    "an input variable"
                } else {
                    "an output variable"
                })?;
                if self.def.inputs.len() + self.def.outputs.len() >= 2 * MAX_VARIABLES {
                    return Err(e.err(format!(
                        "more than {MAX_VARIABLES} variables of a kind (frta_fuzzy::limits::MAX_VARIABLES)"
                    )));
                }
                reserved(e, &name, "a variable")?;
                if self.lines.variables.insert(name.clone(), e.line).is_some() {
                    return Err(e.err(format!("duplicate variable name '{}'", short(&name))));
                }
                self.sec = if e.key == "InputVariable" {
                    self.def.inputs.push(
                        InputVariable::new(name, 0.0, 1.0).range_policy(RangePolicy::AsGiven),
                    );
                    Section::Input(self.def.inputs.len() - 1)
                } else {
                    self.def.outputs.push(
                        OutputVariable::new(name, 0.0, 1.0)
                            .no_fire(NoFirePolicy::Value(f64::NAN))
                            .defuzzifier(Defuzzifier::SampledCentroid {
                                resolution: FLL_DEFAULT_RESOLUTION,
                                grid: SampleGrid::Midpoint,
                            }),
                    );
                    Section::Output(self.def.outputs.len() - 1)
                };
            }
            "RuleBlock" => {
                if !e.value.is_empty()
                    && self
                        .lines
                        .block_names
                        .insert(e.value.to_owned(), e.line)
                        .is_some()
                {
                    return Err(e.err(format!("duplicate rule block name '{}'", short(e.value))));
                }
                self.def.rule_blocks.push(RuleBlock::new(e.value));
                self.lines.blocks.push(e.line);
                self.sec = Section::Block(self.def.rule_blocks.len() - 1);
            }
            "TakagiSugeno" | "Hybrid" => {
                return Err(unsupported(
                    e.line,
                    format!("{} engines (only Mamdani)", e.key),
                ));
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    fn input_key(&mut self, i: usize, e: &Entry<'_>) -> Result<(), FuzzyError> {
        match e.key {
            "range" => {
                let (lo, hi) = self.range(&self.def.inputs[i].name.clone(), e)?;
                let v = &mut self.def.inputs[i];
                (v.min, v.max) = (lo, hi);
            }
            "lock-range" => {
                self.def.inputs[i].range_policy = match e.value {
                    "error" => RangePolicy::Error,
                    v if boolean(e.line, e.vcol, v)? => RangePolicy::Clamp,
                    _ => RangePolicy::AsGiven,
                };
            }
            "term" => {
                let var = self.def.inputs[i].name.clone();
                let t = self.term(&var, e)?;
                Self::push_term(&mut self.lines, &mut self.def.inputs[i].terms, t, &var, e)?;
            }
            _ => return Err(unknown_key(e)),
        }
        Ok(())
    }

    fn output_key(&mut self, i: usize, e: &Entry<'_>) -> Result<(), FuzzyError> {
        let line = e.line;
        match e.key {
            "range" => {
                let (lo, hi) = self.range(&self.def.outputs[i].name.clone(), e)?;
                let v = &mut self.def.outputs[i];
                (v.min, v.max) = (lo, hi);
            }
            "lock-range" => {
                if e.value != "error" && boolean(line, e.vcol, e.value)? {
                    return Err(unsupported(
                        line,
                        "lock-range: true on an output (fuzzylite clips the output to its range)",
                    ));
                }
            }
            "aggregation" => {
                self.def.outputs[i].aggregation = match e.value {
                    "none" | "" => Aggregation::None,
                    other => SNorm::from_name(other)
                        .map(Aggregation::of)
                        .ok_or_else(|| {
                            unsupported(line, format!("aggregation '{}'", short(other)))
                        })?,
                };
            }
            "defuzzifier" => {
                self.def.outputs[i].defuzzifier = defuzzifier(line, e.vcol, e.value)?;
            }
            "default" => self.def.outputs[i].no_fire = no_fire(e)?,
            "lock-previous" => {
                self.def.outputs[i].lock_previous = boolean(line, e.vcol, e.value)?;
            }
            "term" => {
                let var = self.def.outputs[i].name.clone();
                let t = self.term(&var, e)?;
                Self::push_term(&mut self.lines, &mut self.def.outputs[i].terms, t, &var, e)?;
            }
            _ => return Err(unknown_key(e)),
        }
        Ok(())
    }

    fn block_key(&mut self, b: usize, e: &Entry<'_>) -> Result<(), FuzzyError> {
        let (line, v) = (e.line, e.value);
        let block = &mut self.def.rule_blocks[b];
        match e.key {
            "conjunction" => {
                block.conjunction = match v {
                    "none" | "" => TNorm::Minimum,
                    other => TNorm::from_name(other).ok_or_else(|| {
                        unsupported(line, format!("conjunction '{}'", short(other)))
                    })?,
                };
            }
            "disjunction" => {
                block.disjunction = match v {
                    "none" | "" => SNorm::Maximum,
                    other => SNorm::from_name(other).ok_or_else(|| {
                        unsupported(line, format!("disjunction '{}'", short(other)))
                    })?,
                };
            }
            "implication" => {
                block.implication = match v {
                    "none" | "" => Implication::Minimum,
                    other => TNorm::from_name(other)
                        .map(Implication::of)
                        .ok_or_else(|| {
                            unsupported(line, format!("implication '{}'", short(other)))
                        })?,
                };
            }
            "activation" => block.activation = activation(line, e.vcol, v)?,
            "rule" => {
                let rule = Rule::parse(v).map_err(|err| match err {
                    FuzzyError::RuleSyntax { column, reason, .. } => {
                        parse_err(line, e.vcol + column - 1, reason)
                    }
                    FuzzyError::RuleUnsupported { construct, .. } => unsupported(line, construct),
                    other => e.err(other.to_string()),
                })?;
                self.lines.rules.insert((b, block.rules.len()), line);
                block.rules.push(rule);
            }
            _ => return Err(unknown_key(e)),
        }
        Ok(())
    }

    /// `range: lo hi` of variable `name`.
    fn range(&mut self, name: &str, e: &Entry<'_>) -> Result<(f64, f64), FuzzyError> {
        let nums: Vec<f64> = e
            .value
            .split_whitespace()
            .take(3)
            .map(parse_num)
            .collect::<Option<_>>()
            .ok_or_else(|| {
                e.err(format!(
                    "range needs two finite numbers, found '{}'",
                    short(e.value)
                ))
            })?;
        let [lo, hi] = nums[..] else {
            return Err(e.err(format!(
                "range needs two numbers, found '{}'",
                short(e.value)
            )));
        };
        // An empty range is for the builder to judge (an input's, a weighted output's is
        // fine); a reversed one is an error here.
        if lo > hi {
            return Err(e.err(format!(
                "variable '{name}' has range [{}, {}]: the minimum must be below the maximum",
                crate::error::num(lo),
                crate::error::num(hi)
            )));
        }
        self.lines.ranges.insert(name.to_owned(), e.line);
        Ok((lo, hi))
    }

    /// `term: name Shape p1 p2 ...` of variable `var`.
    fn term(&mut self, var: &str, e: &Entry<'_>) -> Result<Term, FuzzyError> {
        let mut toks = e.value.split_whitespace();
        let (Some(name), Some(kind)) = (toks.next(), toks.next()) else {
            return Err(e.err("a term needs a name and a shape"));
        };
        reserved(e, name, &format!("a term of '{var}'"))?;
        if kind == "Function" {
            // The rest of the line is the formula.
            let formula = e.value.split_once("Function").map_or("", |x| x.1).trim();
            let function = crate::Function::parse(formula).map_err(|err| {
                e.err(format!("term '{}' of variable '{var}': {err}", short(name)))
            })?;
            return Ok(Term::new(name, Membership::Function { function }));
        }
        if Membership::arity(kind).is_none() && !matches!(kind, "Linear" | "Discrete") {
            // Before the parameters: a Function's are an expression, not numbers.
            return Err(unsupported(e.line, format!("term shape '{}'", short(kind))));
        }
        // No shape takes more than five parameters, a Linear one per input and a constant:
        // more is an error, not an allocation.
        let most = match kind {
            "Linear" => crate::limits::MAX_LINEAR_COEFFICIENTS + 1,
            "Discrete" => 2 * crate::limits::MAX_DISCRETE_POINTS + 2,
            _ => 6,
        };
        let params: Vec<f64> = toks
            .take(most)
            .map(parse_num)
            .collect::<Option<_>>()
            .ok_or_else(|| {
                e.err(format!(
                    "the parameters of term '{}' must be finite numbers",
                    short(name)
                ))
            })?;
        let m = shape(e.line, e.vcol, kind, &params)?;
        if let Err(reason) = m.check() {
            return Err(e.err(format!(
                "term '{}' of variable '{var}' {reason}",
                short(name)
            )));
        }
        Ok(Term::new(name, m))
    }

    /// Adds term `t` to `terms` (of variable `var`). fuzzylite keeps terms of the same name
    /// and its rules reach only the last one: an earlier one is renamed `NAME_2`, `NAME_3`,
    /// ... (unreachable by name, as in fuzzylite).
    fn push_term(
        lines: &mut Lines,
        terms: &mut Vec<Term>,
        t: Term,
        var: &str,
        e: &Entry<'_>,
    ) -> Result<(), FuzzyError> {
        let key = |n: &str| (var.to_owned(), n.to_owned());
        if let Some(old_line) = lines.terms.get(&key(&t.name)).copied() {
            let mut k = 1;
            let unique = loop {
                k += 1;
                let candidate = format!("{}_{k}", t.name);
                if !lines.terms.contains_key(&key(&candidate)) {
                    break candidate;
                }
                if k > crate::limits::MAX_TERMS {
                    return Err(e.err(format!(
                        "variable '{var}' has too many terms named '{}'",
                        short(&t.name)
                    )));
                }
            };
            if let Some(old) = terms.iter_mut().find(|o| o.name == t.name) {
                old.name.clone_from(&unique);
            }
            lines.terms.insert(key(&unique), old_line);
        }
        lines.terms.insert(key(&t.name), e.line);
        terms.push(t);
        Ok(())
    }

    /// The definition, built; a builder error is put on the line it comes from.
    fn finish(self) -> Result<Engine, FuzzyError> {
        let Reader { def, lines, .. } = self;
        if lines.engine == 0 && def.inputs.is_empty() && def.outputs.is_empty() {
            return Err(parse_err(
                1,
                1,
                "not an FLL engine: no 'Engine:', no variables",
            ));
        }
        def.clone().build().map_err(|e| locate(e, &lines))
    }
}

/// A name that is a word of the rule language could never be used in a rule.
fn reserved(e: &Entry<'_>, name: &str, what: &str) -> Result<(), FuzzyError> {
    if crate::rule::RESERVED_WORDS.contains(&name) {
        Err(e.err(format!(
            "'{name}' cannot name {what}: it is a keyword of the rule language"
        )))
    } else {
        Ok(())
    }
}

fn unknown_key(e: &Entry<'_>) -> FuzzyError {
    parse_err(
        e.line,
        e.col,
        format!("unknown key '{}' here", short(e.key)),
    )
}

/// `default: x | nan | error`.
fn no_fire(e: &Entry<'_>) -> Result<NoFirePolicy, FuzzyError> {
    Ok(match e.value {
        "error" => NoFirePolicy::Error,
        "nan" | "NaN" => NoFirePolicy::Value(f64::NAN),
        v => NoFirePolicy::Value(
            parse_num(v)
                .ok_or_else(|| e.err(format!("default '{}' is not a number or nan", short(v))))?,
        ),
    })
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
    let unknown = || unsupported(line, format!("term shape '{}'", short(kind)));
    if kind == "Discrete" {
        // `x1 y1 ... xn yn [height]`.
        let pairs = if p.len() % 2 == 1 {
            if p[p.len() - 1] != 1.0 {
                return Err(unsupported(
                    line,
                    format!("term height {} (only 1 is supported)", p[p.len() - 1]),
                ));
            }
            &p[..p.len() - 1]
        } else {
            p
        };
        return Membership::from_parameters(kind, pairs).ok_or_else(|| {
            parse_err(
                line,
                col,
                format!(
                    "a Discrete takes 1 to {} pairs x y (frta_fuzzy::limits::MAX_DISCRETE_POINTS), got {} numbers",
                    crate::limits::MAX_DISCRETE_POINTS,
                    p.len()
                ),
            )
        });
    }
    if kind == "Linear" {
        return Membership::from_parameters(kind, p).ok_or_else(|| {
            parse_err(
                line,
                col,
                format!(
                    "a Linear takes 1 to {} coefficients (frta_fuzzy::limits::MAX_LINEAR_COEFFICIENTS), got {}",
                    crate::limits::MAX_LINEAR_COEFFICIENTS,
                    p.len()
                ),
            )
        });
    }
    let n = Membership::arity(kind).ok_or_else(unknown)?;
    need(n)?;
    Membership::from_parameters(kind, &p[..n]).ok_or_else(unknown)
}

fn defuzzifier(line: usize, col: usize, v: &str) -> Result<Defuzzifier, FuzzyError> {
    let mut it = v.split_whitespace();
    let name = it.next().unwrap_or("");
    if matches!(name, "WeightedAverage" | "WeightedSum") {
        return weighted(line, col, name, it.next(), it.next().is_some());
    }
    let res = match it.next() {
        Some(r) => r
            .parse::<usize>()
            .ok()
            .filter(|n| *n <= MAX_RESOLUTION)
            .ok_or_else(|| {
                parse_err(
                    line,
                    col,
                    format!(
                        "resolution '{}' is not a whole number from 1 to {MAX_RESOLUTION} (frta_fuzzy::limits::MAX_RESOLUTION)",
                        short(r)
                    ),
                )
            })?,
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
        "" | "none" => parse_err(line, col, "an output variable needs a defuzzifier"),
        other => unsupported(line, format!("defuzzifier '{}'", short(other))),
    })
}

/// `WeightedAverage [Automatic | TakagiSugeno | Tsukamoto]`, likewise `WeightedSum`.
fn weighted(
    line: usize,
    col: usize,
    name: &str,
    kind: Option<&str>,
    more: bool,
) -> Result<Defuzzifier, FuzzyError> {
    let kind = match kind {
        None | Some("Automatic") => crate::Weighted::Automatic,
        Some("TakagiSugeno") => crate::Weighted::TakagiSugeno,
        Some("Tsukamoto") => crate::Weighted::Tsukamoto,
        Some(other) => {
            return Err(parse_err(
                line,
                col,
                format!(
                    "'{}' is not a type of {name} (Automatic, TakagiSugeno, Tsukamoto)",
                    short(other)
                ),
            ));
        }
    };
    if more {
        return Err(parse_err(
            line,
            col,
            format!("{name} takes at most its type"),
        ));
    }
    Ok(if name == "WeightedSum" {
        Defuzzifier::WeightedSum { kind }
    } else {
        Defuzzifier::WeightedAverage { kind }
    })
}

fn boolean(line: usize, col: usize, v: &str) -> Result<bool, FuzzyError> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        other => Err(parse_err(
            line,
            col,
            format!("expected true or false, found '{}'", short(other)),
        )),
    }
}

/// Puts a line number on a builder error.
fn locate(e: FuzzyError, lines: &Lines) -> FuzzyError {
    let fallback = lines.engine.max(1);
    let at = |line: Option<&usize>| parse_err(line.copied().unwrap_or(fallback), 1, e.to_string());
    match &e {
        FuzzyError::OutputInAntecedent {
            block_index, rule, ..
        } => unsupported(
            rule_line(lines, *block_index, *rule),
            "an output variable in a rule antecedent (chained systems)",
        ),
        FuzzyError::UnknownVariable {
            block_index, rule, ..
        }
        | FuzzyError::UnknownTerm {
            block_index, rule, ..
        }
        | FuzzyError::InvalidRule {
            block_index, rule, ..
        } => parse_err(rule_line(lines, *block_index, *rule), 1, e.to_string()),
        FuzzyError::NoTerms { variable } => at(lines.variables.get(variable)),
        FuzzyError::InvalidRange { variable, .. } => {
            at(lines.ranges.get(variable).or(lines.variables.get(variable)))
        }
        FuzzyError::InvalidTerm { variable, term, .. } => {
            at(lines.terms.get(&(variable.clone(), term.clone())))
        }
        FuzzyError::InvalidName { name, .. }
        | FuzzyError::ReservedName { name, .. }
        | FuzzyError::DuplicateName { name, .. } => at(lines
            .variables
            .get(name)
            .or(lines.block_names.get(name))
            .or_else(|| {
                lines
                    .terms
                    .iter()
                    .find(|((_, t), _)| t == name)
                    .map(|(_, l)| l)
            })),
        // "defuzzifier of output 'y'", "aggregation of output 'y'": the output's line.
        FuzzyError::InvalidParameter { name, .. } => at(name
            .split_once(" of output '")
            .and_then(|(_, rest)| rest.strip_suffix('\''))
            .and_then(|v| lines.variables.get(v))),
        _ => at(None),
    }
}

/// The line of rule `rule` of block `block`, else its block's header, else the engine's.
fn rule_line(lines: &Lines, block: usize, rule: usize) -> usize {
    lines
        .rules
        .get(&(block, rule))
        .or(lines.blocks.get(block))
        .copied()
        .unwrap_or(lines.engine.max(1))
}

/// `activation: General | First [rules threshold] | Last [rules threshold] | Highest [rules] |
/// Lowest [rules] | Proportional | Threshold [comparator threshold]` (fuzzylite's defaults: 1
/// rule, threshold 0, `>`).
fn activation(line: usize, col: usize, v: &str) -> Result<crate::Activation, FuzzyError> {
    use crate::Activation as A;
    let mut it = v.split_whitespace();
    let name = it.next().unwrap_or("none");
    let args: Vec<&str> = it.by_ref().take(3).collect();
    let bad = |what: &str| parse_err(line, col, format!("activation {name}: {what}"));
    let count = |s: Option<&&str>| -> Result<u32, FuzzyError> {
        s.map_or(Ok(1), |s| {
            s.parse::<u32>()
                .map_err(|_| bad("the rule count must be a whole number"))
        })
    };
    let threshold = |s: Option<&&str>| -> Result<f64, FuzzyError> {
        s.map_or(Ok(0.0), |s| {
            parse_num(s).ok_or_else(|| bad("the threshold must be a finite number"))
        })
    };
    let most = match name {
        "General" | "none" | "Proportional" => 0,
        "Highest" | "Lowest" => 1,
        _ => 2,
    };
    if args.len() > most {
        return Err(bad(&format!("takes at most {most} parameters")));
    }
    Ok(match name {
        "General" | "none" => A::General,
        "Proportional" => A::Proportional,
        "First" => A::First {
            rules: count(args.first())?,
            threshold: threshold(args.get(1))?,
        },
        "Last" => A::Last {
            rules: count(args.first())?,
            threshold: threshold(args.get(1))?,
        },
        "Highest" => A::Highest {
            rules: count(args.first())?,
        },
        "Lowest" => A::Lowest {
            rules: count(args.first())?,
        },
        "Threshold" => {
            let comparator = match args.first() {
                None => crate::Comparator::Greater,
                Some(c) => crate::Comparator::ALL
                    .iter()
                    .find(|e| e.1 == *c)
                    .map(|e| e.0)
                    .ok_or_else(|| bad("the comparator must be one of < <= == != >= >"))?,
            };
            A::Threshold {
                comparator,
                threshold: threshold(args.get(1))?,
            }
        }
        other => return Err(unsupported(line, format!("activation '{}'", short(other)))),
    })
}
