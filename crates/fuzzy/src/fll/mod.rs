//! The fuzzylite language (FLL): read and write Mamdani, Takagi-Sugeno, Tsukamoto and hybrid
//! engines.
//!
//! Reading follows fuzzylite (checked against pyfuzzylite 8.0.6 on all 61 engines of its
//! example suite, worst difference 3.5e-13; `tests/fuzzylite_examples.rs`): sampled
//! defuzzifiers use its midpoint rule with the file's resolution (1 000 when none is given),
//! `lock-range: false` (its default) evaluates an input outside its range as given and `true`
//! clamps it, `default:` is the output when no rule fires (`nan` by default), `lock-previous:
//! true` keeps the previous value of a [`Session`](crate::Session). Writing keeps every number
//! at full precision (shortest representation that reads back to the same `f64`), so
//! `Engine::from_fll(&e.to_fll())` evaluates exactly as `e`.
//!
//! Everything fuzzylite 8 defines is read, with its formulas and parameter order:
//!
//! * terms: Triangle, Trapezoid, Rectangle, Ramp, Gaussian, Bell, Sigmoid, SShape, ZShape,
//!   PiShape, Cosine, Spike, SemiEllipse, Concave, SigmoidDifference, SigmoidProduct,
//!   GaussianProduct, Arc, Binary, Discrete, Function (its expression language:
//!   [`crate::Function`]), and the Takagi-Sugeno Constant and Linear;
//! * defuzzifiers: Centroid, Bisector, SmallestOfMaximum, MeanOfMaximum, LargestOfMaximum
//!   (sampled, fuzzylite's grid), WeightedAverage and WeightedSum with their types
//!   (Automatic, TakagiSugeno, Tsukamoto; [`crate::Weighted`]);
//! * operators: every t-norm and s-norm ([`crate::TNorm`], [`crate::SNorm`]) as conjunction,
//!   disjunction, implication and aggregation (`none` included);
//! * hedges `not`, `very`, `somewhat`, `seldom`, `extremely`, `any` ([`crate::Hedge`]), rule
//!   weights, rules that read an output's activation (chained systems), and the activation
//!   methods General, First, Last, Highest, Lowest, Proportional and Threshold
//!   ([`crate::Activation`]).
//!
//! What fuzzylite cannot say is written with extensions this reader understands and fuzzylite
//! would refuse: the exact defuzzifiers (`ExactCentroid`, `ExactBisector`,
//! `ExactSmallestOfMaximum`, `ExactMeanOfMaximum`, `ExactLargestOfMaximum`), MATLAB's
//! inclusive grid and algorithms (`InclusiveCentroid N`, `InclusiveBisector N`, ...), the error
//! policies (`lock-range: error`, `default: error`) and `frta-smooth-knots: N`.
//!
//! The remaining differences from fuzzylite, each refused with [`FuzzyError::Unsupported`] or
//! a parse error rather than read differently: term heights other than 1; disabled variables
//! and rule blocks; `lock-range: true` on an output (fuzzylite clips the output); a Function
//! of an input or a Mamdani output that reads a variable, and a Function of a weighted output
//! that reads an output defined after it (fuzzylite would read its value from the previous
//! evaluation); chained rules in a block whose activation is not General; `any` in a
//! consequent. Where fuzzylite's own behaviour is surprising it is kept, so that outputs match:
//! a consequent's hedges carry over to the consequents after it in the same rule, and of two
//! terms with one name the rules reach the last (the reader renames the earlier `NAME_2`, ...).
//! `activation: none`, an error in fuzzylite, reads as General; `disjunction: none` and
//! `implication: none` read as Maximum and Minimum.

mod read;
mod write;

use crate::FuzzyError;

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
