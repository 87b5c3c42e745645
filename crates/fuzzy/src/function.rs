//! fuzzylite's `Function` term: a formula in its expression language, parsed once (with
//! fuzzylite's tokenizer and shunting-yard, so that a formula means here what it means there)
//! into a postfix program evaluated on a fixed stack.
//!
//! The language: numbers; `x` (the term's argument); the engine's variables by name; `pi`;
//! operators `!` and `~` (not, negate), `^` and `**` (power), `.-` and `.+` (unary minus and
//! plus), `*`, `/`, `%` (Python's modulo), `+`, `-`, `and`, `or`; functions `gt`, `ge`, `eq`,
//! `neq`, `le`, `lt` (1 or 0), `min`, `max`, `acos`, `asin`, `atan`, `ceil`, `cos`, `cosh`, `exp`,
//! `abs`, `fabs`, `floor`, `log`, `log10`, `round` (half to even), `sin`, `sinh`, `sqrt`, `tan`,
//! `tanh`, `log1p`, `acosh`, `asinh`, `atanh`, `pow`, `atan2`, `fmod`; parentheses and commas.
//! As in fuzzylite, `-` is always binary (write `.-x` or `~x` for a negation), and a number in
//! exponent form (`1e-3`) is split at its sign.

use crate::FuzzyError;
use crate::limits::{MAX_FUNCTION_CHARS, MAX_FUNCTION_STACK};

/// One step of a compiled formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Op {
    Const(f64),
    X,
    /// The `k`-th distinct variable name of the formula.
    Var(u32),
    Pi,
    Unary(Unary),
    Binary(Binary),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Unary {
    Not,
    Neg,
    Pos,
    Acos,
    Asin,
    Atan,
    Ceil,
    Cos,
    Cosh,
    Exp,
    Abs,
    Floor,
    Log,
    Log10,
    Round,
    Sin,
    Sinh,
    Sqrt,
    Tan,
    Tanh,
    Log1p,
    Acosh,
    Asinh,
    Atanh,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Binary {
    Pow,
    Mul,
    Div,
    Rem,
    Add,
    Sub,
    And,
    Or,
    Gt,
    Ge,
    Eq,
    Neq,
    Le,
    Lt,
    Min,
    Max,
    Atan2,
    Fmod,
}

/// What a token of the language is: an operator (precedence, right-associative) or a
/// function, and what it computes.
#[derive(Debug, Clone, Copy)]
struct Element {
    op: Option<Op>,
    operator: bool,
    precedence: i32,
    right: bool,
}

fn element(token: &str) -> Option<Element> {
    use Binary as B;
    use Unary as U;
    let operator = |op, precedence, right| {
        Some(Element {
            op: Some(op),
            operator: true,
            precedence,
            right,
        })
    };
    let function = |op| {
        Some(Element {
            op: Some(op),
            operator: false,
            precedence: 100,
            right: false,
        })
    };
    match token {
        "!" => operator(Op::Unary(U::Not), 100, true),
        "~" => operator(Op::Unary(U::Neg), 100, true),
        "^" | "**" => operator(Op::Binary(B::Pow), 90, true),
        ".-" => operator(Op::Unary(U::Neg), 90, true),
        ".+" => operator(Op::Unary(U::Pos), 90, true),
        "*" => operator(Op::Binary(B::Mul), 80, false),
        "/" => operator(Op::Binary(B::Div), 80, false),
        "%" => operator(Op::Binary(B::Rem), 80, false),
        "+" => operator(Op::Binary(B::Add), 70, false),
        "-" => operator(Op::Binary(B::Sub), 70, false),
        "and" => operator(Op::Binary(B::And), 60, false),
        "or" => operator(Op::Binary(B::Or), 50, false),
        "gt" => function(Op::Binary(B::Gt)),
        "ge" => function(Op::Binary(B::Ge)),
        "eq" => function(Op::Binary(B::Eq)),
        "neq" => function(Op::Binary(B::Neq)),
        "le" => function(Op::Binary(B::Le)),
        "lt" => function(Op::Binary(B::Lt)),
        "min" => function(Op::Binary(B::Min)),
        "max" => function(Op::Binary(B::Max)),
        "pow" => function(Op::Binary(B::Pow)),
        "atan2" => function(Op::Binary(B::Atan2)),
        "fmod" => function(Op::Binary(B::Fmod)),
        "pi" => function(Op::Pi),
        _ => unary_function(token).and_then(function),
    }
}

fn unary_function(token: &str) -> Option<Op> {
    use Unary as U;
    Some(Op::Unary(match token {
        "acos" => U::Acos,
        "asin" => U::Asin,
        "atan" => U::Atan,
        "ceil" => U::Ceil,
        "cos" => U::Cos,
        "cosh" => U::Cosh,
        "exp" => U::Exp,
        "abs" | "fabs" => U::Abs,
        "floor" => U::Floor,
        "log" => U::Log,
        "log10" => U::Log10,
        "round" => U::Round,
        "sin" => U::Sin,
        "sinh" => U::Sinh,
        "sqrt" => U::Sqrt,
        "tan" => U::Tan,
        "tanh" => U::Tanh,
        "log1p" => U::Log1p,
        "acosh" => U::Acosh,
        "asinh" => U::Asinh,
        "atanh" => U::Atanh,
        _ => return None,
    }))
}

fn arity(op: Op) -> usize {
    match op {
        Op::Const(_) | Op::X | Op::Var(_) | Op::Pi => 0,
        Op::Unary(_) => 1,
        Op::Binary(_) => 2,
    }
}

/// fuzzylite's `format_infix`: every operator, parenthesis and comma spaced out (longest
/// first, as its sorted alternation does), then split at whitespace.
fn tokens(formula: &str) -> Vec<String> {
    const OPS: [&str; 14] = [
        "~", "^", "/", ".-", ".+", ",", "-", "+", "**", "*", ")", "(", "%", "!",
    ];
    let mut spaced = String::with_capacity(formula.len() * 2);
    let mut rest = formula;
    'outer: while let Some(c) = rest.chars().next() {
        for op in OPS {
            if let Some(after) = rest.strip_prefix(op) {
                spaced.push(' ');
                spaced.push_str(op);
                spaced.push(' ');
                rest = after;
                continue 'outer;
            }
        }
        spaced.push(c);
        rest = &rest[c.len_utf8()..];
    }
    spaced.split_whitespace().map(str::to_owned).collect()
}

/// A parsed formula of fuzzylite's `Function` term. One pointer wide, so that it does not
/// widen [`Membership`](crate::Membership), which evaluation walks for every term.
#[derive(Debug, Clone)]
pub struct Function(Box<Parsed>);

#[derive(Debug, Clone)]
struct Parsed {
    formula: String,
    program: Vec<Op>,
    names: Vec<String>,
}

impl PartialEq for Function {
    fn eq(&self, other: &Self) -> bool {
        self.0.formula == other.0.formula
    }
}

impl Function {
    /// Parses `formula`.
    ///
    /// # Errors
    /// [`FuzzyError::InvalidParameter`] naming the problem: a mismatched parenthesis, an
    /// operator without its operands, a formula over [`MAX_FUNCTION_CHARS`] characters or
    /// holding more than [`MAX_FUNCTION_STACK`] operands pending at once.
    ///
    /// ```
    /// use frta_fuzzy::Function;
    /// let f = Function::parse("lt(x, 0.5) * 2 * x + ge(x, 0.5)")?;
    /// assert_eq!(f.eval(0.25, &[]), 0.5);
    /// assert_eq!(f.eval(0.75, &[]), 1.0);
    /// # Ok::<(), frta_fuzzy::FuzzyError>(())
    /// ```
    pub fn parse(formula: &str) -> Result<Self, FuzzyError> {
        let bad = |reason: String| FuzzyError::InvalidParameter {
            name: "Function formula".into(),
            reason,
        };
        if formula.chars().count() > MAX_FUNCTION_CHARS {
            return Err(bad(format!(
                "longer than {MAX_FUNCTION_CHARS} characters (frta_fuzzy::limits::MAX_FUNCTION_CHARS)"
            )));
        }
        let postfix = shunting_yard(&tokens(formula)).map_err(bad)?;
        let mut names: Vec<String> = Vec::new();
        let mut program = Vec::with_capacity(postfix.len());
        let (mut depth, mut deepest) = (0usize, 0usize);
        for t in &postfix {
            let op = match element(t).and_then(|e| e.op) {
                Some(op) => op,
                None if t == "x" => Op::X,
                None => match t.parse::<f64>() {
                    Ok(v) => Op::Const(v),
                    Err(_) => {
                        let k = names.iter().position(|n| n == t).unwrap_or_else(|| {
                            names.push(t.clone());
                            names.len() - 1
                        });
                        Op::Var(k as u32)
                    }
                },
            };
            let a = arity(op);
            if depth < a {
                return Err(bad(format!(
                    "'{}' needs {a} operands in '{}'",
                    crate::error::short(t),
                    crate::error::short(formula)
                )));
            }
            depth = depth - a + 1;
            deepest = deepest.max(depth);
            program.push(op);
        }
        if depth != 1 {
            return Err(bad(format!(
                "invalid formula '{}'",
                crate::error::short(formula)
            )));
        }
        if deepest > MAX_FUNCTION_STACK {
            return Err(bad(format!(
                "nested too deep (more than {MAX_FUNCTION_STACK} pending operands, frta_fuzzy::limits::MAX_FUNCTION_STACK)"
            )));
        }
        Ok(Function(Box::new(Parsed {
            formula: formula.trim().to_owned(),
            program,
            names,
        })))
    }

    /// The formula as written.
    #[must_use]
    pub fn formula(&self) -> &str {
        &self.0.formula
    }

    /// The variables the formula reads besides `x`, in order of first use.
    #[must_use]
    pub fn variables(&self) -> &[String] {
        &self.0.names
    }

    /// Evaluates at `x` with `vars[k]` the value of [`variables`](Self::variables)`[k]`
    /// (NaN for a missing one). Never allocates: the stack is bounded at parse.
    #[must_use]
    pub fn eval(&self, x: f64, vars: &[f64]) -> f64 {
        self.eval_with(x, |k| vars.get(k).copied().unwrap_or(f64::NAN))
    }

    /// Evaluates at `x`, reading variable `k` through `var`.
    pub(crate) fn eval_with(&self, x: f64, var: impl Fn(usize) -> f64) -> f64 {
        let mut stack = [0.0_f64; MAX_FUNCTION_STACK];
        let mut n = 0;
        for &op in &self.0.program {
            match op {
                Op::Const(v) => {
                    stack[n] = v;
                    n += 1;
                }
                Op::X => {
                    stack[n] = x;
                    n += 1;
                }
                Op::Var(k) => {
                    stack[n] = var(k as usize);
                    n += 1;
                }
                Op::Pi => {
                    stack[n] = std::f64::consts::PI;
                    n += 1;
                }
                Op::Unary(u) => stack[n - 1] = unary(u, stack[n - 1]),
                Op::Binary(b) => {
                    stack[n - 2] = binary(b, stack[n - 2], stack[n - 1]);
                    n -= 1;
                }
            }
        }
        stack[0]
    }
}

/// fuzzylite's `infix_to_postfix`, token for token.
fn shunting_yard(tokens: &[String]) -> Result<Vec<String>, String> {
    let mut queue: Vec<String> = Vec::new();
    let mut stack: Vec<String> = Vec::new();
    let known = |t: &str| element(t).is_some();
    for token in tokens {
        let el = element(token);
        let punct = matches!(token.as_str(), "(" | ")" | ",");
        match el {
            None if !punct => queue.push(token.clone()),
            Some(e) if !e.operator => stack.push(token.clone()),
            None if token == "," => {
                while stack.last().is_some_and(|t| t != "(") {
                    queue.extend(stack.pop());
                }
                if stack.last().is_none_or(|t| t != "(") {
                    return Err("mismatched parentheses".into());
                }
            }
            Some(e) => {
                while let Some(top) = stack.last().and_then(|t| element(t)) {
                    let pops = (!e.right && e.precedence <= top.precedence)
                        || (e.right && e.precedence < top.precedence);
                    if !pops {
                        break;
                    }
                    queue.extend(stack.pop());
                }
                stack.push(token.clone());
            }
            None if token == "(" => stack.push(token.clone()),
            None => {
                while stack.last().is_some_and(|t| t != "(") {
                    queue.extend(stack.pop());
                }
                if stack.last().is_none_or(|t| t != "(") {
                    return Err("mismatched parentheses".into());
                }
                stack.pop();
                if stack
                    .last()
                    .is_some_and(|t| known(t) && element(t).is_some_and(|e| !e.operator))
                {
                    queue.extend(stack.pop());
                }
            }
        }
    }
    while let Some(t) = stack.pop() {
        if t == "(" || t == ")" {
            return Err("mismatched parentheses".into());
        }
        queue.push(t);
    }
    Ok(queue)
}

fn truth(b: bool) -> f64 {
    f64::from(u8::from(b))
}

/// numpy's semantics for the unary elements.
fn unary(u: Unary, a: f64) -> f64 {
    match u {
        // NaN is true for numpy, as any non-zero number.
        Unary::Not => truth(a == 0.0),
        Unary::Neg => -a,
        Unary::Pos => a,
        Unary::Acos => a.acos(),
        Unary::Asin => a.asin(),
        Unary::Atan => a.atan(),
        Unary::Ceil => a.ceil(),
        Unary::Cos => a.cos(),
        Unary::Cosh => a.cosh(),
        Unary::Exp => a.exp(),
        Unary::Abs => a.abs(),
        Unary::Floor => a.floor(),
        Unary::Log => a.ln(),
        Unary::Log10 => a.log10(),
        Unary::Round => a.round_ties_even(),
        Unary::Sin => a.sin(),
        Unary::Sinh => a.sinh(),
        Unary::Sqrt => a.sqrt(),
        Unary::Tan => a.tan(),
        Unary::Tanh => a.tanh(),
        Unary::Log1p => a.ln_1p(),
        Unary::Acosh => a.acosh(),
        Unary::Asinh => a.asinh(),
        Unary::Atanh => a.atanh(),
    }
}

/// numpy's (and Python's builtin `min` / `max`) semantics for the binary elements.
fn binary(b: Binary, l: f64, r: f64) -> f64 {
    let same = l == r || (l.is_nan() && r.is_nan());
    match b {
        Binary::Pow => l.powf(r),
        Binary::Mul => l * r,
        Binary::Div => l / r,
        // Python's modulo: the sign of the divisor.
        Binary::Rem => {
            if r == 0.0 {
                f64::NAN
            } else {
                let m = l % r;
                if m != 0.0 && (m < 0.0) != (r < 0.0) {
                    m + r
                } else {
                    m
                }
            }
        }
        Binary::Add => l + r,
        Binary::Sub => l - r,
        Binary::And => truth(l != 0.0 && r != 0.0),
        Binary::Or => truth(l != 0.0 || r != 0.0),
        Binary::Gt => truth(l > r),
        Binary::Ge => truth(l >= r || same),
        Binary::Eq => truth(same),
        Binary::Neq => truth(!same),
        Binary::Le => truth(l <= r || same),
        Binary::Lt => truth(l < r),
        Binary::Min => {
            if r < l {
                r
            } else {
                l
            }
        }
        Binary::Max => {
            if r > l {
                r
            } else {
                l
            }
        }
        Binary::Atan2 => l.atan2(r),
        Binary::Fmod => l % r,
    }
}

#[cfg(feature = "serde")]
impl serde::Serialize for Function {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0.formula)
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for Function {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let formula = String::deserialize(d)?;
        Function::parse(&formula).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence_associativity_and_functions() {
        let f = |s: &str, x: f64| Function::parse(s).expect(s).eval(x, &[]);
        assert_eq!(f("1 + 2 * 3", 0.0), 7.0);
        assert_eq!(f("2 ^ 3 ^ 2", 0.0), 512.0); // right-associative
        assert_eq!(f("10 - 4 - 3", 0.0), 3.0); // left-associative
        assert_eq!(f("max(x, 2) + min(1, x)", 5.0), 6.0);
        assert_eq!(f(".-x + ~x", 2.0), -4.0);
        assert_eq!(f(".-7 % 3", 0.0), 2.0); // Python's modulo
        assert!(Function::parse("-7 % 3").is_err()); // '-' is binary, as in fuzzylite
        assert_eq!(f("fmod(.-7, 3)", 0.0), -1.0);
        assert_eq!(f("round(2.5) + round(3.5)", 0.0), 6.0);
        assert_eq!(f("gt(x, 1) and lt(x, 3)", 2.0), 1.0);
        assert!((f("sin(pi / 2)", 0.0) - 1.0).abs() < 1e-15);
        let g = Function::parse("sin(inputX) / inputX").expect("parses");
        assert_eq!(g.variables(), ["inputX".to_owned()]);
        assert!((g.eval(0.0, &[1.0]) - 1f64.sin()).abs() < 1e-15);
        for bad in ["(1 + 2", "1 + 2)", "*", "1 2", "max(1)"] {
            assert!(Function::parse(bad).is_err(), "{bad}");
        }
        let deep = format!("{}1{}", "(1+".repeat(40), ")".repeat(40));
        assert!(Function::parse(&deep).is_err(), "bounded stack");
    }

    /// Random token soups never panic the parser or the evaluator.
    #[test]
    fn random_formulas_never_panic() {
        const ALPHABET: [&str; 22] = [
            "x", "1", "2.5", "(", ")", ",", "+", "-", "*", "/", "%", "^", "**", ".-", "~", "!",
            "and", "or", "max", "sin", "pi", "v",
        ];
        let mut z = 0x1234_5678_u64;
        let mut next = || {
            z = z
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (z >> 33) as usize
        };
        let mut parsed = 0;
        for _ in 0..20_000 {
            let n = 1 + next() % 12;
            let text: Vec<&str> = (0..n).map(|_| ALPHABET[next() % ALPHABET.len()]).collect();
            if let Ok(f) = Function::parse(&text.join(" ")) {
                parsed += 1;
                let _ = f.eval(0.5, &[2.0]);
            }
        }
        assert!(parsed > 100, "{parsed} formulas parsed");
    }
}
