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
//! defuzzifiers, the term shapes Discrete and Function (every other shape of fuzzylite is
//! read: Triangle, Trapezoid, Rectangle, Ramp, Gaussian, Bell, Sigmoid, SShape, ZShape,
//! PiShape, Cosine, Spike, SemiEllipse, Concave, SigmoidDifference, SigmoidProduct,
//! GaussianProduct, Arc and Binary, with fuzzylite's formulas and parameter order), term heights other than 1, hedges other than `not`, activation methods other than
//! General, aggregation and norm operators other than those of [`crate::TNorm`],
//! [`crate::SNorm`], [`crate::Implication`] and [`crate::Aggregation`], disabled variables or
//! rule blocks, `lock-previous: true` (it needs state an immutable engine does not keep), and
//! output variables in antecedents (chained systems).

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
