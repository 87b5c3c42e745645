//! Rules: antecedent expressions over input terms, consequents, weights, rule blocks.

use std::fmt;

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::limits::MAX_RULE_DEPTH;
use crate::{FuzzyError, Implication, SNorm, TNorm};

/// A hedge: fuzzylite's, with its formula, applied to a proposition's degree (in a rule's
/// antecedent) or to a rule's activation (in a consequent). Several apply from the one next to
/// the term outwards: `x is not very low` is `1 - low(x)^2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Hedge {
    /// `1 - x`.
    Not,
    /// `x^2`.
    Very,
    /// `sqrt(x)`.
    Somewhat,
    /// `sqrt(x / 2)` up to 1/2, `1 - sqrt((1 - x) / 2)` above.
    Seldom,
    /// `2 x^2` up to 1/2, `1 - 2 (1 - x)^2` above.
    Extremely,
    /// 1, whatever `x` (`variable is any` needs no term).
    Any,
}

impl Hedge {
    /// Every hedge with its word.
    pub const ALL: [(Hedge, &'static str); 6] = [
        (Hedge::Not, "not"),
        (Hedge::Very, "very"),
        (Hedge::Somewhat, "somewhat"),
        (Hedge::Seldom, "seldom"),
        (Hedge::Extremely, "extremely"),
        (Hedge::Any, "any"),
    ];

    /// Applies the hedge.
    #[inline]
    #[must_use]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Hedge::Not => 1.0 - x,
            Hedge::Very => x * x,
            Hedge::Somewhat => x.sqrt(),
            Hedge::Seldom => {
                if x <= 0.5 {
                    (0.5 * x).sqrt()
                } else {
                    1.0 - (0.5 * (1.0 - x)).sqrt()
                }
            }
            Hedge::Extremely => {
                if x <= 0.5 {
                    2.0 * x * x
                } else {
                    1.0 - 2.0 * (1.0 - x) * (1.0 - x)
                }
            }
            Hedge::Any => 1.0,
        }
    }

    /// Applies `hedges` as written before a term: the last first.
    #[inline]
    #[must_use]
    pub fn apply_all(hedges: &[Hedge], x: f64) -> f64 {
        hedges.iter().rev().fold(x, |y, h| h.apply(y))
    }

    /// The word.
    #[must_use]
    pub fn word(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|e| e.0 == self)
            .map_or("not", |e| e.1)
    }

    /// The hedge of `word`.
    #[must_use]
    pub fn from_word(word: &str) -> Option<Self> {
        Self::ALL.iter().find(|e| e.1 == word).map(|e| e.0)
    }
}

/// An antecedent expression: propositions joined by AND and OR.
///
/// A variable that a rule does not mention is a don't-care for that rule.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Expr {
    /// `variable is [hedges] term`: the term's degree with the hedges applied (`not` gives
    /// `1 - mu`). `term` is empty only after `any`.
    Is {
        /// The input variable.
        variable: String,
        /// One of its terms.
        term: String,
        /// The hedges, as written (the last is applied first).
        #[cfg_attr(
            feature = "serde",
            serde(default, skip_serializing_if = "Vec::is_empty")
        )]
        hedges: Vec<Hedge>,
    },
    /// Conjunction of two or more expressions (the block's t-norm).
    And(Vec<Expr>),
    /// Disjunction of two or more expressions (the block's s-norm).
    Or(Vec<Expr>),
}

impl Expr {
    /// `variable is term`.
    #[must_use]
    pub fn is(variable: impl Into<String>, term: impl Into<String>) -> Self {
        Expr::Is {
            variable: variable.into(),
            term: term.into(),
            hedges: Vec::new(),
        }
    }

    /// `variable is not term`.
    #[must_use]
    pub fn is_not(variable: impl Into<String>, term: impl Into<String>) -> Self {
        Expr::hedged(variable, vec![Hedge::Not], term)
    }

    /// `variable is hedges term` (the hedges as written: the last is applied first).
    #[must_use]
    pub fn hedged(
        variable: impl Into<String>,
        hedges: Vec<Hedge>,
        term: impl Into<String>,
    ) -> Self {
        Expr::Is {
            variable: variable.into(),
            term: term.into(),
            hedges,
        }
    }

    /// `self and other`, flattening nested conjunctions.
    #[must_use]
    pub fn and(mut self, other: Expr) -> Self {
        if let Expr::And(v) = &mut self {
            v.push(other);
            self
        } else {
            Expr::And(vec![self, other])
        }
    }

    /// `self or other`, flattening nested disjunctions.
    #[must_use]
    pub fn or(mut self, other: Expr) -> Self {
        if let Expr::Or(v) = &mut self {
            v.push(other);
            self
        } else {
            Expr::Or(vec![self, other])
        }
    }

    /// Whether a proposition names a variable for which `is_one` holds (without recursion).
    #[must_use]
    pub fn reads_any(&self, is_one: impl Fn(&str) -> bool) -> bool {
        let mut stack = vec![self];
        while let Some(e) = stack.pop() {
            match e {
                Expr::Is { variable, .. } if is_one(variable) => return true,
                Expr::Is { .. } => {}
                Expr::And(v) | Expr::Or(v) => stack.extend(v.iter()),
            }
        }
        false
    }

    /// The depth of the tree: 1 for a proposition, one more for each AND / OR level. Computed
    /// without recursion, so it is safe on any tree.
    #[must_use]
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut stack = vec![(self, 1usize)];
        while let Some((e, d)) = stack.pop() {
            deepest = deepest.max(d);
            if let Expr::And(v) | Expr::Or(v) = e {
                stack.extend(v.iter().map(|c| (c, d + 1)));
            }
        }
        deepest
    }
}

/// A piece of an expression's text: a sub-expression still to write, or literal text.
enum Piece<'a> {
    Expr(&'a Expr),
    Text(&'static str),
}

impl fmt::Display for Expr {
    /// Every nested AND / OR is parenthesised, so the text keeps the tree exactly whatever
    /// precedence the reader gives `and` and `or`. Written with an explicit stack: any depth
    /// is safe.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut stack = vec![Piece::Expr(self)];
        while let Some(p) = stack.pop() {
            match p {
                Piece::Text(t) => f.write_str(t)?,
                Piece::Expr(Expr::Is {
                    variable,
                    term,
                    hedges,
                }) => {
                    write!(f, "{variable} is")?;
                    for h in hedges {
                        write!(f, " {}", h.word())?;
                    }
                    if !term.is_empty() {
                        write!(f, " {term}")?;
                    }
                }
                Piece::Expr(e @ (Expr::And(v) | Expr::Or(v))) => {
                    let sep = if matches!(e, Expr::And(_)) {
                        " and "
                    } else {
                        " or "
                    };
                    for (k, c) in v.iter().enumerate().rev() {
                        let nested = matches!(c, Expr::And(_) | Expr::Or(_));
                        if nested {
                            stack.push(Piece::Text(")"));
                        }
                        stack.push(Piece::Expr(c));
                        if nested {
                            stack.push(Piece::Text("("));
                        }
                        if k > 0 {
                            stack.push(Piece::Text(sep));
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

impl Drop for Expr {
    /// Drops the tree without recursion, so that a tree of any depth is safe to drop.
    fn drop(&mut self) {
        let mut stack = match self {
            Expr::And(v) | Expr::Or(v) => std::mem::take(v),
            Expr::Is { .. } => return,
        };
        while let Some(mut e) = stack.pop() {
            if let Expr::And(v) | Expr::Or(v) = &mut e {
                stack.append(v);
            }
        }
    }
}

/// `output is term`: one consequent of a rule.
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Consequent {
    /// The output variable.
    pub variable: String,
    /// One of its terms.
    pub term: String,
    /// Hedges on the rule's activation for this consequent, as written (fuzzylite's `then y is
    /// very z`).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub hedges: Vec<Hedge>,
}

/// `if antecedent then consequents with weight`.
///
/// A rule's activation is `weight * antecedent`; each consequent term is then shaped by the
/// block's implication.
///
/// ```
/// use frta_fuzzy::Rule;
/// let r = Rule::parse("if d is near and not_used is x or q is high then c is good with 0.5")?;
/// assert_eq!(r.weight, 0.5);
/// // Nested AND / OR are written with parentheses, whatever precedence a reader assumes.
/// assert_eq!(r.to_string(), "if (d is near and not_used is x) or q is high then c is good with 0.5");
/// # Ok::<(), frta_fuzzy::FuzzyError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Rule {
    /// The condition.
    pub antecedent: Expr,
    /// What the rule concludes; at least one.
    pub consequents: Vec<Consequent>,
    /// A weight in `[0, 1]` that scales the activation.
    pub weight: f64,
}

impl Rule {
    /// A rule with weight 1 and no consequent yet.
    #[must_use]
    pub fn when(antecedent: Expr) -> Self {
        Self {
            antecedent,
            consequents: Vec::new(),
            weight: 1.0,
        }
    }

    /// Adds a consequent `output is term`.
    #[must_use]
    pub fn then(mut self, output: impl Into<String>, term: impl Into<String>) -> Self {
        self.consequents.push(Consequent {
            variable: output.into(),
            term: term.into(),
            hedges: Vec::new(),
        });
        self
    }

    /// Sets the weight.
    #[must_use]
    pub fn weight(mut self, weight: f64) -> Self {
        self.weight = weight;
        self
    }

    /// Parses the fuzzylite rule language:
    /// `if A is X [and|or B is [not] Y ...] then O is Z [and P is W ...] [with w]`.
    ///
    /// `and` binds tighter than `or`; parentheses group. Keywords are lower case.
    ///
    /// # Errors
    /// [`FuzzyError::RuleSyntax`] with the 1-based column of the first problem.
    pub fn parse(text: &str) -> Result<Self, FuzzyError> {
        Parser::new(text).rule()
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "if {} then ", self.antecedent)?;
        for (k, c) in self.consequents.iter().enumerate() {
            if k > 0 {
                f.write_str(" and ")?;
            }
            write!(f, "{} is", c.variable)?;
            for h in &c.hedges {
                write!(f, " {}", h.word())?;
            }
            write!(f, " {}", c.term)?;
        }
        if self.weight != 1.0 {
            write!(f, " with {}", self.weight)?;
        }
        Ok(())
    }
}

/// A set of rules sharing their operators.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct RuleBlock {
    /// The block's name (may be empty).
    pub name: String,
    /// AND operator.
    #[cfg_attr(feature = "serde", serde(default))]
    pub conjunction: TNorm,
    /// OR operator.
    #[cfg_attr(feature = "serde", serde(default))]
    pub disjunction: SNorm,
    /// Implication operator.
    #[cfg_attr(feature = "serde", serde(default))]
    pub implication: Implication,
    /// Which rules are triggered, from their activation degrees (fuzzylite's activation).
    #[cfg_attr(feature = "serde", serde(default))]
    pub activation: Activation,
    /// The rules.
    pub rules: Vec<Rule>,
}

/// How a rule's strength is compared with a [`Activation::Threshold`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Comparator {
    /// `<`.
    Less,
    /// `<=`.
    LessOrEqual,
    /// `==`.
    Equal,
    /// `!=`.
    NotEqual,
    /// `>=`.
    GreaterOrEqual,
    /// `>`.
    Greater,
}

impl Comparator {
    /// Every comparator with its symbol.
    pub const ALL: [(Comparator, &'static str); 6] = [
        (Comparator::Less, "<"),
        (Comparator::LessOrEqual, "<="),
        (Comparator::Equal, "=="),
        (Comparator::NotEqual, "!="),
        (Comparator::GreaterOrEqual, ">="),
        (Comparator::Greater, ">"),
    ];

    /// Whether `a` compares so with `b`.
    #[must_use]
    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Comparator::Less => a < b,
            Comparator::LessOrEqual => a <= b,
            Comparator::Equal => a == b,
            Comparator::NotEqual => a != b,
            Comparator::GreaterOrEqual => a >= b,
            Comparator::Greater => a > b,
        }
    }

    /// The symbol.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        Self::ALL.iter().find(|e| e.0 == self).map_or(">", |e| e.1)
    }
}

/// fuzzylite's activation methods: which rules of a block are triggered (contribute to the
/// outputs), once every rule's strength is known.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "method", rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Activation {
    /// Every rule (the default).
    #[default]
    General,
    /// The first `rules` rules, in order, whose strength is above 0 and at least `threshold`.
    First {
        /// How many.
        rules: u32,
        /// The least strength.
        threshold: f64,
    },
    /// The last `rules` rules likewise, from the end.
    Last {
        /// How many.
        rules: u32,
        /// The least strength.
        threshold: f64,
    },
    /// The `rules` strongest rules above 0 (ties: the earlier rule).
    Highest {
        /// How many.
        rules: u32,
    },
    /// The `rules` weakest rules above 0 (ties: the earlier rule).
    Lowest {
        /// How many.
        rules: u32,
    },
    /// Every rule above 0, its strength divided by the sum of those strengths.
    Proportional,
    /// Every rule whose strength compares with `threshold` by `comparator` (0 included).
    Threshold {
        /// The comparison.
        comparator: Comparator,
        /// The threshold.
        threshold: f64,
    },
}

impl Default for RuleBlock {
    fn default() -> Self {
        Self::new("")
    }
}

impl RuleBlock {
    /// An empty block with min AND, max OR and min implication.
    #[must_use]
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            conjunction: TNorm::default(),
            disjunction: SNorm::default(),
            implication: Implication::default(),
            activation: Activation::default(),
            rules: Vec::new(),
        }
    }

    /// Sets the activation method.
    #[must_use]
    pub fn activation(mut self, a: Activation) -> Self {
        self.activation = a;
        self
    }

    /// Sets the AND operator.
    #[must_use]
    pub fn conjunction(mut self, t: TNorm) -> Self {
        self.conjunction = t;
        self
    }

    /// Sets the OR operator.
    #[must_use]
    pub fn disjunction(mut self, s: SNorm) -> Self {
        self.disjunction = s;
        self
    }

    /// Sets the implication operator.
    #[must_use]
    pub fn implication(mut self, i: Implication) -> Self {
        self.implication = i;
        self
    }

    /// Adds a rule.
    #[must_use]
    pub fn rule(mut self, rule: Rule) -> Self {
        self.rules.push(rule);
        self
    }

    /// Parses and adds a rule.
    ///
    /// # Errors
    /// As [`Rule::parse`].
    pub fn parse_rule(mut self, text: &str) -> Result<Self, FuzzyError> {
        self.rules.push(Rule::parse(text)?);
        Ok(self)
    }
}

struct Parser<'a> {
    text: &'a str,
    toks: Vec<(usize, &'a str)>,
    pos: usize,
    /// Open parentheses around the current position.
    depth: usize,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str) -> Self {
        let mut toks = Vec::new();
        let bytes = text.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            let c = bytes[i];
            if c.is_ascii_whitespace() {
                i += 1;
            } else if c == b'(' || c == b')' {
                toks.push((i, &text[i..=i]));
                i += 1;
            } else {
                let start = i;
                while i < bytes.len()
                    && !bytes[i].is_ascii_whitespace()
                    && bytes[i] != b'('
                    && bytes[i] != b')'
                {
                    i += 1;
                }
                toks.push((start, &text[start..i]));
            }
        }
        Self {
            text,
            toks,
            pos: 0,
            depth: 0,
        }
    }

    /// The 1-based column (in characters) of the current token, or one past the end.
    fn column(&self) -> usize {
        self.toks
            .get(self.pos)
            .map_or(self.text.chars().count(), |t| {
                self.text[..t.0].chars().count()
            })
            + 1
    }

    fn err(&self, reason: impl Into<String>) -> FuzzyError {
        FuzzyError::RuleSyntax {
            text: self.text.to_owned(),
            column: self.column(),
            reason: reason.into(),
        }
    }

    fn peek(&self) -> Option<&'a str> {
        self.toks.get(self.pos).map(|t| t.1)
    }

    fn expect(&mut self, kw: &str) -> Result<(), FuzzyError> {
        if self.peek() == Some(kw) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(format!(
                "expected '{kw}', found {}",
                self.peek()
                    .map_or("end of rule".to_owned(), |t| format!("'{t}'"))
            )))
        }
    }

    fn name(&mut self, what: &str) -> Result<String, FuzzyError> {
        match self.peek() {
            Some(t) if !is_keyword(t) && t != "(" && t != ")" => {
                self.pos += 1;
                Ok(t.to_owned())
            }
            other => Err(self.err(format!(
                "expected {what}, found {}",
                other.map_or("end of rule".to_owned(), |t| format!("'{t}'"))
            ))),
        }
    }

    fn rule(&mut self) -> Result<Rule, FuzzyError> {
        self.expect("if")?;
        let antecedent = self.or_expr()?;
        self.expect("then")?;
        let mut consequents = Vec::new();
        loop {
            let variable = self.name("an output variable")?;
            self.expect("is")?;
            let hedges = self.hedges();
            if hedges.contains(&Hedge::Any) {
                return Err(self.err("'any' has no meaning in a consequent"));
            }
            let term = self.name("a term")?;
            consequents.push(Consequent {
                variable,
                term,
                hedges,
            });
            if self.peek() == Some("and") {
                self.pos += 1;
            } else {
                break;
            }
        }
        let mut weight = 1.0;
        if self.peek() == Some("with") {
            self.pos += 1;
            let tok = self.name("a weight")?;
            weight = tok.parse::<f64>().map_err(|_| {
                self.pos -= 1;
                self.err(format!("weight '{tok}' is not a number"))
            })?;
        }
        if self.pos < self.toks.len() {
            return Err(self.err("unexpected text after the rule"));
        }
        let depth = antecedent.depth();
        if depth > MAX_RULE_DEPTH {
            self.pos = 0;
            return Err(self.err(format!(
                "the antecedent is nested {depth} deep, more than {MAX_RULE_DEPTH} (frta_fuzzy::limits::MAX_RULE_DEPTH)"
            )));
        }
        Ok(Rule {
            antecedent,
            consequents,
            weight,
        })
    }

    fn or_expr(&mut self) -> Result<Expr, FuzzyError> {
        let mut items = vec![self.and_expr()?];
        while self.peek() == Some("or") {
            self.pos += 1;
            items.push(self.and_expr()?);
        }
        Ok(if items.len() == 1 {
            items.swap_remove(0)
        } else {
            Expr::Or(items)
        })
    }

    fn and_expr(&mut self) -> Result<Expr, FuzzyError> {
        let mut items = vec![self.atom()?];
        while self.peek() == Some("and") {
            self.pos += 1;
            items.push(self.atom()?);
        }
        Ok(if items.len() == 1 {
            items.swap_remove(0)
        } else {
            Expr::And(items)
        })
    }

    fn atom(&mut self) -> Result<Expr, FuzzyError> {
        if self.peek() == Some("(") {
            if self.depth >= MAX_RULE_DEPTH {
                return Err(self.err(format!(
                    "parentheses nested deeper than {MAX_RULE_DEPTH} (frta_fuzzy::limits::MAX_RULE_DEPTH)"
                )));
            }
            self.pos += 1;
            self.depth += 1;
            let e = self.or_expr()?;
            self.expect(")")?;
            self.depth -= 1;
            return Ok(e);
        }
        let variable = self.name("an input variable or '('")?;
        self.expect("is")?;
        let hedges = self.hedges();
        // `any` stands alone: `x is any`.
        let bare = hedges.last() == Some(&Hedge::Any)
            && !matches!(self.peek(), Some(t) if !is_keyword(t) && t != "(" && t != ")");
        let term = if bare {
            String::new()
        } else {
            self.name("a term")?
        };
        Ok(Expr::Is {
            variable,
            term,
            hedges,
        })
    }

    /// The hedges before a term (at most `MAX_RULE_DEPTH`, like the nesting).
    fn hedges(&mut self) -> Vec<Hedge> {
        let mut hedges = Vec::new();
        while let Some(h) = self.peek().and_then(Hedge::from_word) {
            if hedges.len() >= MAX_RULE_DEPTH {
                break;
            }
            hedges.push(h);
            self.pos += 1;
        }
        hedges
    }
}

/// The words of the rule language: keywords and hedges. No variable or term may be named by
/// one (a rule could not name it); [`crate::EngineBuilder::build`] refuses them.
pub const RESERVED_WORDS: [&str; 12] = [
    "if",
    "then",
    "is",
    "and",
    "or",
    "with",
    "not",
    "very",
    "somewhat",
    "seldom",
    "extremely",
    "any",
];

fn is_keyword(t: &str) -> bool {
    RESERVED_WORDS.contains(&t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence_and_parentheses() {
        let r = Rule::parse("if a is x or b is y and c is not z then o is t").expect("parses");
        assert_eq!(
            r.antecedent,
            Expr::Or(vec![
                Expr::is("a", "x"),
                Expr::And(vec![Expr::is("b", "y"), Expr::is_not("c", "z")])
            ])
        );
        let r = Rule::parse("if (a is x or b is y) and c is z then o is t and p is u with 0.25")
            .expect("parses");
        assert_eq!(r.consequents.len(), 2);
        assert_eq!(r.weight, 0.25);
        let back = Rule::parse(&r.to_string()).expect("round trip");
        assert_eq!(back, r);
    }

    #[test]
    fn syntax_errors_point_at_the_column() {
        let e = Rule::parse("if a is then o is t").unwrap_err();
        match e {
            FuzzyError::RuleSyntax { column, .. } => assert_eq!(column, 9),
            other => panic!("unexpected {other:?}"),
        }
        assert!(Rule::parse("a is x then o is t").is_err());
        assert!(Rule::parse("if a is x then o is t with heavy").is_err());
        assert!(Rule::parse("if a is x then o is t extra").is_err());
        assert!(Rule::parse("if a is very then o is t").is_err());
        let r =
            Rule::parse("if a is not extremely x and b is any then o is very t").expect("parses");
        assert_eq!(
            r.antecedent,
            Expr::And(vec![
                Expr::hedged("a", vec![Hedge::Not, Hedge::Extremely], "x"),
                Expr::hedged("b", vec![Hedge::Any], ""),
            ])
        );
        assert_eq!(r.consequents[0].hedges, vec![Hedge::Very]);
        assert_eq!(Rule::parse(&r.to_string()).expect("round trip"), r);
        // not very x = 1 - x^2, applied from the term outwards.
        assert!((Hedge::apply_all(&[Hedge::Not, Hedge::Very], 0.5) - 0.75).abs() < 1e-15);
        assert!(Rule::parse("if (a is x then o is t").is_err());
        assert!(Rule::parse("").is_err());
    }
}
