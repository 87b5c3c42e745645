//! MATLAB's Fuzzy Logic Toolbox `.fis` files: read and write Mamdani and Sugeno engines.
//!
//! Sugeno systems (`Type='sugeno'`) have `constant` and `linear` output functions and
//! `DefuzzMethod` `wtaver` or `wtsum`; they read as outputs with Takagi-Sugeno terms, a
//! weighted defuzzifier and aggregation none (MATLAB sums every rule's weight). `AggMethod`
//! `max`, `probor` and `sum` read as Maximum, AlgebraicSum and UnboundedSum.
//! `FrtaGrid='midpoint'` (this writer's extension) carries fuzzylite's sampling grid, so the
//! fuzzylite example engines that FIS can express round-trip exactly (39 of 61; the others are
//! refused with their reason: Tsukamoto and hybrid systems, hedges, activation methods,
//! shapes MATLAB lacks, several rule blocks with different operators).
//!
//! Reading follows MATLAB: `DefuzzMethod` `centroid`, `bisector`, `mom`, `som` and `lom` are
//! MATLAB's algorithms on its 101-point inclusive grid (the first point where the running area
//! reaches half for the bisector; the smallest / largest absolute value among the maxima for
//! `som` / `lom`), inputs outside their range are clamped, and when no rule fires
//! the output is the middle of its range. Rules are in indexed form
//! (`1 2 0, 3 (0.5) : 1`: term indices per input, 0 for don't-care, negative for NOT; output
//! terms; weight; 1 for AND, 2 for OR). Membership functions: `trimf`, `trapmf`, `gaussmf`,
//! `gbellmf`, `sigmf`, `smf`, `zmf`, `pimf`, `dsigmf`, `psigmf` and `gauss2mf` (read as
//! fuzzylite's SShape, ZShape, PiShape, SigmoidDifference, SigmoidProduct and
//! GaussianProduct; `dsigmf` is fuzzylite's absolute difference, which is MATLAB's where
//! the first sigmoid is the larger, as for `a1, a2 > 0` and `c1 < c2`). Numbers are written at full precision.
//!
//! Extensions (MATLAB would ignore or refuse them, this reader understands them):
//! `DefuzzMethod='frta_exact_centroid'`, `FrtaResolution=N` (a centroid grid other than 101),
//! `FrtaDefault=x` / `FrtaDefault='error'` and `FrtaRangePolicy='error'|'asgiven'` on a
//! variable, so that engines round-trip exactly.
//!
//! [`Engine::to_fis`](crate::Engine::to_fis) refuses, with [`FuzzyError::Unsupported`], what MATLAB cannot express:
//! rectangle, ramp, cosine, spike, semi-ellipse, concave, arc and binary terms, several rule blocks with different operators, antecedents that
//! are not a flat AND or OR of propositions (one per input at most), bounded-sum aggregation,
//! midpoint-grid (fuzzylite) sampled defuzzifiers and the exact ones other than the centroid.

mod read;
mod write;

use crate::defuzz::Method;
use crate::error::short;
use crate::{FuzzyError, Membership};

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

/// MATLAB's membership functions of fixed arity: name, parameter count, and the shape built
/// from parameters in MATLAB's order (the slice has exactly that many).
type Build = fn(&[f64]) -> Membership;
#[rustfmt::skip]
const MATLAB_SHAPES: [(&str, usize, Build); 12] = [
    ("trimf", 3, |p| Membership::Triangle { a: p[0], b: p[1], c: p[2] }),
    ("trapmf", 4, |p| Membership::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] }),
    ("gaussmf", 2, |p| Membership::Gaussian { sigma: p[0], mean: p[1] }),
    ("gbellmf", 3, |p| Membership::Bell { width: p[0], slope: p[1], center: p[2] }),
    ("sigmf", 2, |p| Membership::Sigmoid { slope: p[0], inflection: p[1] }),
    ("smf", 2, |p| Membership::SShape { start: p[0], end: p[1] }),
    ("zmf", 2, |p| Membership::ZShape { start: p[0], end: p[1] }),
    ("pimf", 4, |p| Membership::PiShape {
        bottom_left: p[0], top_left: p[1], top_right: p[2], bottom_right: p[3],
    }),
    // MATLAB's [a1 c1 a2 c2]: slope and centre of each sigmoid.
    ("dsigmf", 4, |p| Membership::SigmoidDifference {
        rising: p[0], left: p[1], falling: p[2], right: p[3],
    }),
    ("psigmf", 4, |p| Membership::SigmoidProduct {
        rising: p[0], left: p[1], falling: p[2], right: p[3],
    }),
    ("gauss2mf", 4, |p| Membership::GaussianProduct {
        sigma_a: p[0], mean_a: p[1], sigma_b: p[2], mean_b: p[3],
    }),
    ("constant", 1, |p| Membership::Constant { value: p[0] }),
];

fn mf(line: usize, kind: &str, p: &[f64]) -> Result<Membership, FuzzyError> {
    if kind == "linear" && !p.is_empty() {
        return Ok(Membership::Linear {
            coefficients: p.to_vec(),
        });
    }
    let Some(&(_, n, build)) = MATLAB_SHAPES.iter().find(|s| s.0 == kind) else {
        return Err(unsup(
            line,
            format!("membership function '{}'", short(kind)),
        ));
    };
    if p.len() != n {
        return Err(perr(
            line,
            format!("'{kind}' takes {n} parameters, got {}", p.len()),
        ));
    }
    Ok(build(p))
}
