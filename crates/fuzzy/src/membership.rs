//! Membership functions: the shapes a linguistic term can take.

use crate::shapes;

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The shape of a term's membership function.
///
/// Every shape returns a degree in `[0, 1]` for every finite `x`. Piecewise-linear shapes
/// (triangle, trapezoid, rectangle, ramp) follow fuzzylite's conventions outside their
/// support, so an input evaluated "as given" outside its variable's range gives the same
/// degree fuzzylite gives: a triangle is 0 outside `[a, c]` even when it is a shoulder.
/// Inside the support a shoulder (`a == b` or `b == c`) is 1 at the shouldered vertex, which is
/// Eq. (10) of the FRTA paper.
///
/// ```
/// use frta_fuzzy::Membership;
/// let t = Membership::Triangle { a: 0.0, b: 0.5, c: 1.0 };
/// assert_eq!(t.degree(0.25), 0.5);
/// let shoulder = Membership::Triangle { a: 0.0, b: 0.0, c: 0.25 };
/// assert_eq!(shoulder.degree(0.0), 1.0);
/// assert_eq!(shoulder.degree(-0.01), 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "shape", rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Membership {
    /// fuzzylite's `Discrete`: the polyline through `points` (sorted by `x`, degrees in
    /// `[0, 1]`), constant beyond its ends (numpy's `interp`). Piecewise linear: exact in the
    /// exact defuzzifiers.
    Discrete {
        /// `(x, degree)` pairs, by increasing `x`.
        points: Vec<(f64, f64)>,
    },
    /// fuzzylite's `Function`: a formula of `x` (and, in a weighted output, of the inputs and
    /// of the outputs before it), evaluated as written, not clamped. See [`crate::Function`].
    Function {
        /// The parsed formula.
        function: crate::Function,
    },
    /// A Takagi-Sugeno output term: the value `value`, whatever the inputs (fuzzylite's
    /// `Constant`, MATLAB's `constant`). Only in outputs with a weighted defuzzifier
    /// ([`Defuzzifier::WeightedAverage`](crate::Defuzzifier::WeightedAverage),
    /// [`WeightedSum`](crate::Defuzzifier::WeightedSum)); as a fuzzy set its degree is
    /// `value` clamped to `[0, 1]`.
    Constant {
        /// The value.
        value: f64,
    },
    /// A Takagi-Sugeno output term: `c_1 x_1 + ... + c_n x_n + k` over the engine's inputs in
    /// order (fuzzylite's `Linear`, MATLAB's `linear`): `n` coefficients, or `n + 1` with the
    /// constant `k` last (0 when left out). Only in outputs with a weighted defuzzifier; as a
    /// fuzzy set its degree is 0.
    Linear {
        /// `c_1 ... c_n [k]`.
        coefficients: Vec<f64>,
    },
    /// Triangle with feet `a`, `c` and peak `b` (`a <= b <= c`, `a < c`). `a == b` or
    /// `b == c` is a shoulder.
    Triangle {
        /// Left foot.
        a: f64,
        /// Peak.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// Trapezoid rising on `[a, b]`, 1 on `[b, c]`, falling on `[c, d]` (`a <= b <= c <= d`,
    /// `a < d`).
    Trapezoid {
        /// Left foot.
        a: f64,
        /// Left shoulder.
        b: f64,
        /// Right shoulder.
        c: f64,
        /// Right foot.
        d: f64,
    },
    /// 1 on `[start, end]` and 0 elsewhere (`start < end`).
    Rectangle {
        /// First point with degree 1.
        start: f64,
        /// Last point with degree 1.
        end: f64,
    },
    /// A ramp from 0 at `start` to 1 at `end`; rising when `start < end`, falling when
    /// `start > end` (`start != end`). Constant beyond its ends.
    Ramp {
        /// Where the degree is 0.
        start: f64,
        /// Where the degree is 1.
        end: f64,
    },
    /// `exp(-(x - mean)^2 / (2 sigma^2))` with `sigma > 0`.
    Gaussian {
        /// Centre.
        mean: f64,
        /// Standard deviation.
        sigma: f64,
    },
    /// Generalised bell `1 / (1 + |(x - center) / width|^(2 slope))`, `width > 0`, `slope > 0`.
    Bell {
        /// Centre.
        center: f64,
        /// Half width at degree 1/2.
        width: f64,
        /// Steepness.
        slope: f64,
    },
    /// Logistic `1 / (1 + exp(-slope (x - inflection)))`; a negative slope falls.
    Sigmoid {
        /// Where the degree is 1/2.
        inflection: f64,
        /// Steepness (any finite value).
        slope: f64,
    },
    /// fuzzylite's `SShape`: 0 up to `start`, a quadratic rise to 1/2 at the midpoint and to
    /// 1 at `end`, then 1. MATLAB's `smf`.
    SShape {
        /// Where the rise starts (degree 0).
        start: f64,
        /// Where it ends (degree 1).
        end: f64,
    },
    /// fuzzylite's `ZShape`, the mirror of [`SShape`](Self::SShape): 1 up to `start`, falling
    /// quadratically to 0 at `end`. MATLAB's `zmf`.
    ZShape {
        /// Where the fall starts (degree 1).
        start: f64,
        /// Where it ends (degree 0).
        end: f64,
    },
    /// fuzzylite's `PiShape`: `SShape(bottom_left, top_left) * ZShape(top_right,
    /// bottom_right)`. MATLAB's `pimf`.
    PiShape {
        /// Where the rise starts.
        bottom_left: f64,
        /// Where the rise reaches 1.
        top_left: f64,
        /// Where the fall starts.
        top_right: f64,
        /// Where the fall reaches 0.
        bottom_right: f64,
    },
    /// fuzzylite's `Cosine`: `(1 + cos(2π (x - center) / width)) / 2` on `[center - width/2,
    /// center + width/2]`, 0 elsewhere (`width > 0`).
    Cosine {
        /// Centre (degree 1).
        center: f64,
        /// Width of the support.
        width: f64,
    },
    /// fuzzylite's `Spike`: `exp(-|10 (x - center) / width|)` (`width != 0`).
    Spike {
        /// Centre (degree 1).
        center: f64,
        /// Width (a tenth of it is the decay length).
        width: f64,
    },
    /// fuzzylite's `SemiEllipse`: the upper half of the ellipse over `[start, end]`, of
    /// height 1, 0 outside (`start != end`; either order).
    SemiEllipse {
        /// One end of the support.
        start: f64,
        /// The other end.
        end: f64,
    },
    /// fuzzylite's `Concave`: `(end - inflection) / (2 end - inflection - x)` before `end`
    /// when `inflection <= end` (rising to 1 at `end`), `(inflection - end) / (inflection -
    /// 2 end + x)` after `end` when `inflection > end` (falling), 1 elsewhere.
    Concave {
        /// Where the degree is 1/2.
        inflection: f64,
        /// Where the degree reaches 1.
        end: f64,
    },
    /// fuzzylite's `Arc`: a quarter circle rising (or falling) from 0 at `start` to 1 at
    /// `end`, `sqrt(r^2 - (x - end)^2) / |r|` with `r = end - start` between them, 1 beyond
    /// `end` and 0 before `start` (`start != end`).
    Arc {
        /// Where the degree is 0.
        start: f64,
        /// Where it reaches 1.
        end: f64,
    },
    /// fuzzylite's `Binary`: 1 from `start` on in the direction of `direction` (usually
    /// `inf` or `-inf`: 1 for `x >= start` when `direction > start`, for `x <= start` when
    /// `direction < start`), 0 elsewhere. `direction` may be infinite, not NaN.
    Binary {
        /// Where the degree becomes 1.
        start: f64,
        /// Which side is 1: only its order against `start` matters.
        #[cfg_attr(feature = "serde", serde(with = "crate::serde_f64"))]
        direction: f64,
    },
    /// fuzzylite's `SigmoidDifference`: `|sigmoid(left, rising) - sigmoid(right, falling)|`.
    /// MATLAB's `dsigmf` (which has no absolute value; the same for `left < right` and
    /// `rising, falling > 0`).
    SigmoidDifference {
        /// The first sigmoid's inflection.
        left: f64,
        /// The first sigmoid's slope.
        rising: f64,
        /// The second sigmoid's slope.
        falling: f64,
        /// The second sigmoid's inflection.
        right: f64,
    },
    /// fuzzylite's `SigmoidProduct`: `sigmoid(left, rising) * sigmoid(right, falling)`.
    /// MATLAB's `psigmf`.
    SigmoidProduct {
        /// The first sigmoid's inflection.
        left: f64,
        /// The first sigmoid's slope.
        rising: f64,
        /// The second sigmoid's slope.
        falling: f64,
        /// The second sigmoid's inflection.
        right: f64,
    },
    /// fuzzylite's `GaussianProduct`: `gaussian(mean_a, sigma_a)` before `mean_a` times
    /// `gaussian(mean_b, sigma_b)` after `mean_b`, 1 where neither applies (`sigma_a,
    /// sigma_b > 0`). MATLAB's `gauss2mf`.
    GaussianProduct {
        /// The left Gaussian's centre.
        mean_a: f64,
        /// The left Gaussian's standard deviation.
        sigma_a: f64,
        /// The right Gaussian's centre.
        mean_b: f64,
        /// The right Gaussian's standard deviation.
        sigma_b: f64,
    },
}

/// Up to four vertices of a piecewise-linear shape plus its constant values beyond them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Vertices {
    pub(crate) pts: [(f64, f64); 4],
    pub(crate) len: usize,
    pub(crate) left: f64,
    pub(crate) right: f64,
}

impl Membership {
    /// The membership degree of `x`, always in `[0, 1]` for finite `x`.
    ///
    /// # Complexity
    /// O(1).
    #[inline]
    #[must_use]
    pub fn degree(&self, x: f64) -> f64 {
        match *self {
            Membership::Triangle { a, b, c } => {
                if x < a || x > c {
                    0.0
                } else if x == b {
                    1.0
                } else if x < b {
                    (x - a) / (b - a)
                } else {
                    (c - x) / (c - b)
                }
            }
            Membership::Trapezoid { a, b, c, d } => {
                if x < a || x > d {
                    0.0
                } else if x < b {
                    (x - a) / (b - a)
                } else if x <= c {
                    1.0
                } else {
                    (d - x) / (d - c)
                }
            }
            Membership::Rectangle { start, end } => {
                if x >= start && x <= end {
                    1.0
                } else {
                    0.0
                }
            }
            Membership::Ramp { start, end } => {
                if start < end {
                    if x <= start {
                        0.0
                    } else if x >= end {
                        1.0
                    } else {
                        (x - start) / (end - start)
                    }
                } else if x >= start {
                    0.0
                } else if x <= end {
                    1.0
                } else {
                    (start - x) / (start - end)
                }
            }
            Membership::Gaussian { mean, sigma } => shapes::gaussian(mean, sigma, x),
            Membership::Bell {
                center,
                width,
                slope,
            } => 1.0 / (1.0 + ((x - center) / width).abs().powf(2.0 * slope)),
            Membership::Sigmoid { inflection, slope } => shapes::sigmoid(inflection, slope, x),
            Membership::Constant { value } => value.clamp(0.0, 1.0),
            Membership::Linear { .. } => 0.0,
            Membership::Discrete { ref points } => discrete(points, x),
            Membership::Function { ref function } => function.eval(x, &[]),
            _ => self.fuzzylite_degree(x),
        }
    }

    /// The degree of the shapes of [`shapes`].
    fn fuzzylite_degree(&self, x: f64) -> f64 {
        match *self {
            Membership::SShape { start, end } => shapes::s_shape(start, end, x),
            Membership::ZShape { start, end } => shapes::z_shape(start, end, x),
            Membership::PiShape {
                bottom_left,
                top_left,
                top_right,
                bottom_right,
            } => {
                shapes::s_shape(bottom_left, top_left, x)
                    * shapes::z_shape(top_right, bottom_right, x)
            }
            Membership::Cosine { center, width } => shapes::cosine(center, width, x),
            Membership::Spike { center, width } => shapes::spike(center, width, x),
            Membership::SemiEllipse { start, end } => shapes::semi_ellipse(start, end, x),
            Membership::Concave { inflection, end } => shapes::concave(inflection, end, x),
            Membership::SigmoidDifference {
                left,
                rising,
                falling,
                right,
            } => (shapes::sigmoid(left, rising, x) - shapes::sigmoid(right, falling, x)).abs(),
            Membership::SigmoidProduct {
                left,
                rising,
                falling,
                right,
            } => shapes::sigmoid(left, rising, x) * shapes::sigmoid(right, falling, x),
            Membership::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
            } => shapes::gaussian_product(mean_a, sigma_a, mean_b, sigma_b, x),
            Membership::Arc { start, end } => shapes::arc(start, end, x),
            Membership::Binary { start, direction } => f64::from(u8::from(
                (direction > start && x >= start) || (direction < start && x <= start),
            )),
            // The classic shapes are evaluated by `degree` itself.
            _ => 0.0,
        }
    }

    /// The shape's name as fuzzylite spells it (`Triangle`, `Trapezoid`, ...).
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Membership::Triangle { .. } => "Triangle",
            Membership::Trapezoid { .. } => "Trapezoid",
            Membership::Rectangle { .. } => "Rectangle",
            Membership::Ramp { .. } => "Ramp",
            Membership::Gaussian { .. } => "Gaussian",
            Membership::Bell { .. } => "Bell",
            Membership::Sigmoid { .. } => "Sigmoid",
            Membership::SShape { .. } => "SShape",
            Membership::ZShape { .. } => "ZShape",
            Membership::PiShape { .. } => "PiShape",
            Membership::Cosine { .. } => "Cosine",
            Membership::Spike { .. } => "Spike",
            Membership::SemiEllipse { .. } => "SemiEllipse",
            Membership::Concave { .. } => "Concave",
            Membership::SigmoidDifference { .. } => "SigmoidDifference",
            Membership::SigmoidProduct { .. } => "SigmoidProduct",
            Membership::GaussianProduct { .. } => "GaussianProduct",
            Membership::Arc { .. } => "Arc",
            Membership::Binary { .. } => "Binary",
            Membership::Constant { .. } => "Constant",
            Membership::Linear { .. } => "Linear",
            Membership::Discrete { .. } => "Discrete",
            Membership::Function { .. } => "Function",
        }
    }

    /// Whether this is a Takagi-Sugeno output term (`Constant`, `Linear`).
    #[must_use]
    pub fn is_takagi_sugeno(&self) -> bool {
        matches!(
            self,
            Membership::Constant { .. } | Membership::Linear { .. }
        )
    }

    /// Whether fuzzylite counts the shape as monotonic, so that a Tsukamoto output may use it
    /// ([`tsukamoto`](Self::tsukamoto)): Arc, Concave, Ramp, Sigmoid, SShape, ZShape.
    #[must_use]
    pub fn is_monotonic(&self) -> bool {
        matches!(
            self,
            Membership::Arc { .. }
                | Membership::Concave { .. }
                | Membership::Ramp { .. }
                | Membership::Sigmoid { .. }
                | Membership::SShape { .. }
                | Membership::ZShape { .. }
        )
    }

    /// The `x` at which a monotonic shape reaches degree `w` (fuzzylite's `tsukamoto`, with
    /// fuzzylite's formulas, height 1); `None` for a shape that is not monotonic.
    ///
    /// ```
    /// use frta_fuzzy::Membership;
    /// let r = Membership::Ramp { start: 0.0, end: 0.25 };
    /// assert_eq!(r.tsukamoto(0.5), Some(0.125));
    /// ```
    #[must_use]
    pub fn tsukamoto(&self, w: f64) -> Option<f64> {
        Some(match *self {
            Membership::Ramp { start, end } => start + (end - start) * w,
            Membership::Sigmoid { inflection, slope } => inflection + (1.0 / w - 1.0).ln() / -slope,
            Membership::SShape { start, end } => {
                if w <= 0.5 {
                    start + (end - start) * (w / 2.0).sqrt()
                } else {
                    end - (end - start) * ((1.0 - w) / 2.0).sqrt()
                }
            }
            Membership::ZShape { start, end } => {
                if w <= 0.5 {
                    end - (end - start) * (w / 2.0).sqrt()
                } else {
                    start + (end - start) * ((1.0 - w) / 2.0).sqrt()
                }
            }
            Membership::Concave { inflection, end } => {
                (inflection - end) / w + 2.0 * end - inflection
            }
            Membership::Arc { start, end } => {
                let r = end - start;
                let sign = if start < end { -1.0 } else { 1.0 };
                (start + r) + sign * (r * r - (w * r).powi(2)).sqrt()
            }
            _ => return None,
        })
    }

    /// The value a weighted defuzzifier takes from this term at activation degree `w` with
    /// the engine's `inputs` (fuzzylite's `membership(w)`): a Constant's value, a Linear's
    /// combination of the inputs, any other shape's degree at `w`.
    #[must_use]
    pub fn weighted_value(&self, w: f64, inputs: &[f64]) -> f64 {
        match self {
            Membership::Constant { value } => *value,
            Membership::Linear { coefficients } => {
                let n = inputs.len();
                let sum: f64 = coefficients.iter().zip(inputs).map(|(c, x)| c * x).sum();
                sum + if coefficients.len() > n {
                    coefficients[n]
                } else {
                    0.0
                }
            }
            other => other.degree(w),
        }
    }

    /// How many parameters a shape of fuzzylite's name `kind` takes (`None`: not a shape of
    /// fixed arity; `Discrete` and `Linear` take a variable count).
    #[must_use]
    pub fn arity(kind: &str) -> Option<usize> {
        SHAPES.iter().find(|s| s.0 == kind).map(|s| s.1)
    }

    /// The shape of fuzzylite's name `kind` with `p`, its parameters in FLL order (the order
    /// of [`parameters`](Self::parameters)); `None` for an unknown name or a wrong count. The
    /// shape is not checked: call [`check`](Self::check).
    ///
    /// ```
    /// use frta_fuzzy::Membership;
    /// let z = Membership::from_parameters("ZShape", &[0.2, 0.8]).unwrap();
    /// assert_eq!(z.degree(0.5), 0.5);
    /// assert_eq!(z.parameters(), vec![0.2, 0.8]);
    /// ```
    #[must_use]
    pub fn from_parameters(kind: &str, p: &[f64]) -> Option<Membership> {
        match kind {
            "Discrete" => (p.len() >= 2
                && p.len().is_multiple_of(2)
                && p.len() / 2 <= crate::limits::MAX_DISCRETE_POINTS)
                .then(|| Membership::Discrete {
                    points: p.chunks_exact(2).map(|c| (c[0], c[1])).collect(),
                }),
            "Linear" => {
                (!p.is_empty() && p.len() <= crate::limits::MAX_LINEAR_COEFFICIENTS).then(|| {
                    Membership::Linear {
                        coefficients: p.to_vec(),
                    }
                })
            }
            _ => {
                let &(_, n, build) = SHAPES.iter().find(|s| s.0 == kind)?;
                (p.len() == n).then(|| build(p))
            }
        }
    }

    /// The shape's parameters in declaration order.
    #[must_use]
    pub fn parameters(&self) -> Vec<f64> {
        match *self {
            Membership::Constant { value } => vec![value],
            Membership::Linear { ref coefficients } => coefficients.clone(),
            Membership::Discrete { ref points } => points.iter().flat_map(|p| [p.0, p.1]).collect(),
            Membership::Function { .. } => Vec::new(),
            Membership::Triangle { a, b, c } => vec![a, b, c],
            Membership::Trapezoid { a, b, c, d } => vec![a, b, c, d],
            Membership::Rectangle { start, end } | Membership::Ramp { start, end } => {
                vec![start, end]
            }
            Membership::Gaussian { mean, sigma } => vec![mean, sigma],
            Membership::Bell {
                center,
                width,
                slope,
            } => vec![center, width, slope],
            Membership::Sigmoid { inflection, slope } => vec![inflection, slope],
            Membership::SShape { start, end }
            | Membership::ZShape { start, end }
            | Membership::SemiEllipse { start, end }
            | Membership::Arc { start, end } => vec![start, end],
            Membership::Binary { start, direction } => vec![start, direction],
            Membership::PiShape {
                bottom_left,
                top_left,
                top_right,
                bottom_right,
            } => vec![bottom_left, top_left, top_right, bottom_right],
            Membership::Cosine { center, width } | Membership::Spike { center, width } => {
                vec![center, width]
            }
            Membership::Concave { inflection, end } => vec![inflection, end],
            Membership::SigmoidDifference {
                left,
                rising,
                falling,
                right,
            }
            | Membership::SigmoidProduct {
                left,
                rising,
                falling,
                right,
            } => vec![left, rising, falling, right],
            Membership::GaussianProduct {
                mean_a,
                sigma_a,
                mean_b,
                sigma_b,
            } => vec![mean_a, sigma_a, mean_b, sigma_b],
        }
    }

    /// Whether the shape is piecewise linear, so that the exact centroid is exact for it.
    #[must_use]
    pub fn is_piecewise_linear(&self) -> bool {
        matches!(
            self,
            Membership::Triangle { .. }
                | Membership::Trapezoid { .. }
                | Membership::Rectangle { .. }
                | Membership::Ramp { .. }
                | Membership::Discrete { .. }
        )
    }

    /// Checks the parameters; returns a human-readable reason on failure.
    ///
    /// # Errors
    /// A description of the first problem found: a non-finite parameter, vertices out of
    /// order, zero width, or a non-positive spread.
    pub fn check(&self) -> Result<(), String> {
        let mut params = self.parameters();
        if let Membership::Binary { direction, .. } = *self {
            // Only the side of `direction` matters, and fuzzylite writes it as ±inf.
            if direction.is_nan() {
                return Err("is a Binary with a NaN direction".to_owned());
            }
            params.truncate(1);
        }
        if let Some(p) = params.iter().find(|p| !p.is_finite()) {
            return Err(format!(
                "is a {} with a non-finite parameter ({p})",
                self.kind()
            ));
        }
        if let Some(p) = params
            .iter()
            .find(|p| p.abs() > crate::limits::MAX_MAGNITUDE)
        {
            return Err(format!(
                "is a {} with a parameter of magnitude above {:e} ({p}; frta_fuzzy::limits::MAX_MAGNITUDE)",
                self.kind(),
                crate::limits::MAX_MAGNITUDE
            ));
        }
        let ordered = |v: &[f64]| v.windows(2).all(|w| w[0] <= w[1]);
        match *self {
            Membership::Triangle { a, b, c } => {
                if !ordered(&[a, b, c]) {
                    return Err(format!(
                        "is a Triangle with vertices out of order ({a}, {b}, {c}); need a <= b <= c"
                    ));
                }
                if a == c {
                    return Err(format!("is a Triangle of zero width ({a}, {b}, {c})"));
                }
            }
            Membership::Trapezoid { a, b, c, d } => {
                if !ordered(&[a, b, c, d]) {
                    return Err(format!(
                        "is a Trapezoid with vertices out of order ({a}, {b}, {c}, {d}); need a <= b <= c <= d"
                    ));
                }
                if a == d {
                    return Err(format!("is a Trapezoid of zero width ({a}, {b}, {c}, {d})"));
                }
            }
            Membership::Rectangle { start, end } => {
                if start >= end {
                    return Err(format!("is a Rectangle with start >= end ({start}, {end})"));
                }
            }
            Membership::Ramp { start, end } => {
                if start == end {
                    return Err(format!("is a Ramp with start == end ({start})"));
                }
            }
            Membership::Gaussian { sigma, .. } => {
                if sigma <= 0.0 {
                    return Err(format!("is a Gaussian with sigma <= 0 ({sigma})"));
                }
            }
            Membership::Bell { width, slope, .. } => {
                if width <= 0.0 || slope <= 0.0 {
                    return Err(format!(
                        "is a Bell with width or slope <= 0 (width {width}, slope {slope})"
                    ));
                }
            }
            _ => self.check_fuzzylite()?,
        }
        Ok(())
    }

    /// [`check`](Self::check) for the shapes of [`shapes`].
    fn check_fuzzylite(&self) -> Result<(), String> {
        if let Membership::Discrete { points } = self {
            if points.is_empty() || points.len() > crate::limits::MAX_DISCRETE_POINTS {
                return Err(format!(
                    "is a Discrete with {} points (1 to {}, frta_fuzzy::limits::MAX_DISCRETE_POINTS)",
                    points.len(),
                    crate::limits::MAX_DISCRETE_POINTS
                ));
            }
            if points.windows(2).any(|w| w[0].0 > w[1].0) {
                return Err("is a Discrete whose points are not sorted by x".to_owned());
            }
            if let Some(p) = points.iter().find(|p| !(0.0..=1.0).contains(&p.1)) {
                return Err(format!(
                    "is a Discrete with a degree outside [0, 1] ({})",
                    p.1
                ));
            }
        }
        match *self {
            Membership::Cosine { width, .. } if width <= 0.0 => {
                return Err(format!("is a Cosine with width <= 0 ({width})"));
            }
            Membership::Spike { width: 0.0, .. } => {
                return Err("is a Spike of width 0".to_owned());
            }
            Membership::SemiEllipse { start, end } if start == end => {
                return Err(format!("is a SemiEllipse with start == end ({start})"));
            }
            Membership::Arc { start, end } if start == end => {
                return Err(format!("is an Arc with start == end ({start})"));
            }
            Membership::GaussianProduct {
                sigma_a, sigma_b, ..
            } if sigma_a <= 0.0 || sigma_b <= 0.0 => {
                return Err(format!(
                    "is a GaussianProduct with a standard deviation <= 0 ({sigma_a}, {sigma_b})"
                ));
            }
            // S, Z and Pi shapes, Concave and the sigmoid pairs are defined (in [0, 1]) for
            // every finite parameter, as in fuzzylite.
            _ => {}
        }
        Ok(())
    }

    /// The vertices of a piecewise-linear shape (`None` for smooth shapes). Jumps are two
    /// vertices at the same `x`.
    pub(crate) fn vertices(&self) -> Option<Vertices> {
        let mut v = Vertices {
            pts: [(0.0, 0.0); 4],
            len: 0,
            left: 0.0,
            right: 0.0,
        };
        let mut push = |p: (f64, f64)| {
            v.pts[v.len] = p;
            v.len += 1;
        };
        match *self {
            Membership::Triangle { a, b, c } => {
                // A shoulder is a jump: (a, 0), (a, 1) on the left, (c, 1), (c, 0) on the right.
                push((a, 0.0));
                push((b, 1.0));
                push((c, 0.0));
            }
            Membership::Trapezoid { a, b, c, d } => {
                push((a, 0.0));
                push((b, 1.0));
                push((c, 1.0));
                push((d, 0.0));
            }
            Membership::Rectangle { start, end } => {
                push((start, 0.0));
                push((start, 1.0));
                push((end, 1.0));
                push((end, 0.0));
            }
            Membership::Ramp { start, end } => {
                if start < end {
                    push((start, 0.0));
                    push((end, 1.0));
                    v.right = 1.0;
                } else {
                    push((end, 1.0));
                    push((start, 0.0));
                    v.left = 1.0;
                }
            }
            _ => return None,
        }
        Some(v)
    }
}

/// numpy's `interp` over `points` (sorted by x): the polyline, constant beyond its ends.
fn discrete(points: &[(f64, f64)], x: f64) -> f64 {
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return 0.0;
    };
    if x <= first.0 {
        return first.1;
    }
    if x >= last.0 {
        return last.1;
    }
    // The last point at or left of x; x < last.0, so one lies to its right.
    let j = points.partition_point(|p| p.0 <= x) - 1;
    let (a, b) = (points[j], points[j + 1]);
    if x == a.0 || b.0 == a.0 {
        a.1
    } else {
        a.1 + (x - a.0) * (b.1 - a.1) / (b.0 - a.0)
    }
}

/// The shapes of fixed arity: fuzzylite's name, the parameter count, and the shape built from
/// parameters in FLL order (the slice has exactly that many).
type Build = fn(&[f64]) -> Membership;
#[rustfmt::skip]
const SHAPES: [(&str, usize, Build); 20] = [
    ("Constant", 1, |p| Membership::Constant { value: p[0] }),
    ("Triangle", 3, |p| Membership::Triangle { a: p[0], b: p[1], c: p[2] }),
    ("Trapezoid", 4, |p| Membership::Trapezoid { a: p[0], b: p[1], c: p[2], d: p[3] }),
    ("Rectangle", 2, |p| Membership::Rectangle { start: p[0], end: p[1] }),
    ("Ramp", 2, |p| Membership::Ramp { start: p[0], end: p[1] }),
    ("Gaussian", 2, |p| Membership::Gaussian { mean: p[0], sigma: p[1] }),
    ("Bell", 3, |p| Membership::Bell { center: p[0], width: p[1], slope: p[2] }),
    ("Sigmoid", 2, |p| Membership::Sigmoid { inflection: p[0], slope: p[1] }),
    ("SShape", 2, |p| Membership::SShape { start: p[0], end: p[1] }),
    ("ZShape", 2, |p| Membership::ZShape { start: p[0], end: p[1] }),
    ("PiShape", 4, |p| Membership::PiShape {
        bottom_left: p[0], top_left: p[1], top_right: p[2], bottom_right: p[3],
    }),
    ("Cosine", 2, |p| Membership::Cosine { center: p[0], width: p[1] }),
    ("Spike", 2, |p| Membership::Spike { center: p[0], width: p[1] }),
    ("SemiEllipse", 2, |p| Membership::SemiEllipse { start: p[0], end: p[1] }),
    ("Concave", 2, |p| Membership::Concave { inflection: p[0], end: p[1] }),
    ("SigmoidDifference", 4, |p| Membership::SigmoidDifference {
        left: p[0], rising: p[1], falling: p[2], right: p[3],
    }),
    ("SigmoidProduct", 4, |p| Membership::SigmoidProduct {
        left: p[0], rising: p[1], falling: p[2], right: p[3],
    }),
    ("GaussianProduct", 4, |p| Membership::GaussianProduct {
        mean_a: p[0], sigma_a: p[1], mean_b: p[2], sigma_b: p[3],
    }),
    ("Arc", 2, |p| Membership::Arc { start: p[0], end: p[1] }),
    ("Binary", 2, |p| Membership::Binary { start: p[0], direction: p[1] }),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_and_shoulders() {
        let t = Membership::Triangle {
            a: 0.0,
            b: 0.25,
            c: 0.5,
        };
        assert_eq!(t.degree(0.125), 0.5);
        assert_eq!(t.degree(0.25), 1.0);
        assert_eq!(t.degree(0.6), 0.0);
        let right = Membership::Triangle {
            a: 0.75,
            b: 1.0,
            c: 1.0,
        };
        assert_eq!(right.degree(1.0), 1.0);
        assert_eq!(right.degree(0.875), 0.5);
        assert_eq!(right.degree(1.01), 0.0);
    }

    #[test]
    fn ramps_rise_and_fall() {
        let up = Membership::Ramp {
            start: 0.0,
            end: 2.0,
        };
        assert_eq!(up.degree(-1.0), 0.0);
        assert_eq!(up.degree(1.0), 0.5);
        assert_eq!(up.degree(3.0), 1.0);
        let down = Membership::Ramp {
            start: 2.0,
            end: 0.0,
        };
        assert_eq!(down.degree(-1.0), 1.0);
        assert_eq!(down.degree(1.5), 0.25);
        assert_eq!(down.degree(3.0), 0.0);
    }

    #[test]
    fn smooth_shapes_at_their_centres() {
        let g = Membership::Gaussian {
            mean: 1.0,
            sigma: 0.5,
        };
        assert_eq!(g.degree(1.0), 1.0);
        let b = Membership::Bell {
            center: 0.0,
            width: 2.0,
            slope: 3.0,
        };
        assert!((b.degree(2.0) - 0.5).abs() < 1e-15);
        let s = Membership::Sigmoid {
            inflection: 0.5,
            slope: 10.0,
        };
        assert_eq!(s.degree(0.5), 0.5);
    }

    #[test]
    fn fuzzylite_shapes_at_their_landmarks() {
        let m = |k: &str, p: &[f64]| Membership::from_parameters(k, p).expect("a shape");
        let s = m("SShape", &[0.0, 1.0]);
        assert_eq!(
            (s.degree(0.0), s.degree(0.25), s.degree(0.5)),
            (0.0, 0.125, 0.5)
        );
        assert_eq!((s.degree(0.75), s.degree(1.0)), (0.875, 1.0));
        let z = m("ZShape", &[0.0, 1.0]);
        assert_eq!(
            (z.degree(0.25), z.degree(0.5), z.degree(2.0)),
            (0.875, 0.5, 0.0)
        );
        let pi = m("PiShape", &[0.0, 1.0, 2.0, 3.0]);
        assert_eq!(
            (pi.degree(0.5), pi.degree(1.5), pi.degree(2.5)),
            (0.5, 1.0, 0.5)
        );
        let c = m("Cosine", &[1.0, 2.0]);
        assert_eq!(
            (c.degree(1.0), c.degree(0.0), c.degree(2.5)),
            (1.0, 0.0, 0.0)
        );
        assert!((c.degree(0.5) - 0.5).abs() < 1e-15);
        let sp = m("Spike", &[0.0, 10.0]);
        assert_eq!(sp.degree(0.0), 1.0);
        assert!((sp.degree(1.0) - (-1.0f64).exp()).abs() < 1e-15);
        let e = m("SemiEllipse", &[2.0, 0.0]);
        assert_eq!(
            (e.degree(1.0), e.degree(0.0), e.degree(3.0)),
            (1.0, 0.0, 0.0)
        );
        let up = m("Concave", &[0.5, 1.0]);
        assert_eq!(
            (up.degree(0.5), up.degree(1.0), up.degree(2.0)),
            (0.5, 1.0, 1.0)
        );
        let down = m("Concave", &[1.0, 0.5]);
        assert_eq!((down.degree(1.0), down.degree(0.0)), (0.5, 1.0));
        let d = m("SigmoidDifference", &[0.0, 10.0, 10.0, 1.0]);
        assert!((d.degree(0.5) - 0.986_614_298_151_430_4).abs() < 1e-12);
        let p = m("SigmoidProduct", &[0.0, 10.0, -10.0, 1.0]);
        assert!((p.degree(0.5) - 0.986_659_092_404_925_2).abs() < 1e-12);
        let g = m("GaussianProduct", &[0.0, 1.0, 1.0, 1.0]);
        assert_eq!(g.degree(0.5), 1.0);
        assert!((g.degree(-1.0) - (-0.5f64).exp()).abs() < 1e-15);
        // Every shape stays in [0, 1], also far outside its support.
        for k in [
            "SShape",
            "ZShape",
            "Cosine",
            "Spike",
            "SemiEllipse",
            "Concave",
        ] {
            let sh = m(k, &[0.3, 0.9]);
            sh.check().expect("valid");
            for x in [-1e9, -1.0, 0.3, 0.6, 0.9, 1.0, 1e9] {
                assert!((0.0..=1.0).contains(&sh.degree(x)), "{k} at {x}");
            }
        }
        assert!(m("Cosine", &[0.0, 0.0]).check().is_err());
        assert!(m("Spike", &[0.0, 0.0]).check().is_err());
        assert!(m("SemiEllipse", &[1.0, 1.0]).check().is_err());
        assert!(m("GaussianProduct", &[0.0, 0.0, 1.0, 1.0]).check().is_err());
        assert_eq!(Membership::from_parameters("ZShape", &[0.0]), None);
        assert_eq!(Membership::from_parameters("Blob", &[0.0, 1.0]), None);
    }

    #[test]
    fn every_named_shape_builds_with_its_arity_and_keeps_its_name() {
        for kind in [
            "Triangle",
            "Trapezoid",
            "Rectangle",
            "Ramp",
            "Gaussian",
            "Bell",
            "Sigmoid",
            "SShape",
            "ZShape",
            "PiShape",
            "Cosine",
            "Spike",
            "SemiEllipse",
            "Concave",
            "SigmoidDifference",
            "SigmoidProduct",
            "GaussianProduct",
            "Arc",
            "Binary",
        ] {
            let n = Membership::arity(kind).expect("a shape");
            let p: Vec<f64> = (0..n).map(|k| k as f64).collect();
            let m = Membership::from_parameters(kind, &p).expect("builds");
            assert_eq!(m.kind(), kind);
            assert_eq!(m.parameters(), p, "{kind}");
            assert_eq!(Membership::from_parameters(kind, &p[1..]), None);
        }
        let arc = Membership::from_parameters("Arc", &[1.0, 0.0]).expect("a shape");
        assert_eq!(
            (arc.degree(1.0), arc.degree(0.0), arc.degree(-1.0)),
            (0.0, 1.0, 1.0)
        );
        assert!((arc.degree(0.5) - 0.75f64.sqrt()).abs() < 1e-15);
        let bin = Membership::Binary {
            start: 0.5,
            direction: f64::NEG_INFINITY,
        };
        bin.check().expect("an infinite direction is fine");
        assert_eq!((bin.degree(0.5), bin.degree(0.6)), (1.0, 0.0));
    }

    #[test]
    fn check_rejects_bad_shapes() {
        let bad = [
            Membership::Triangle {
                a: 0.5,
                b: 0.2,
                c: 1.0,
            },
            Membership::Triangle {
                a: 0.5,
                b: 0.5,
                c: 0.5,
            },
            Membership::Trapezoid {
                a: 0.0,
                b: 0.3,
                c: 0.2,
                d: 1.0,
            },
            Membership::Rectangle {
                start: 1.0,
                end: 1.0,
            },
            Membership::Ramp {
                start: 1.0,
                end: 1.0,
            },
            Membership::Gaussian {
                mean: 0.0,
                sigma: 0.0,
            },
            Membership::Bell {
                center: 0.0,
                width: 1.0,
                slope: -1.0,
            },
            Membership::Sigmoid {
                inflection: f64::NAN,
                slope: 1.0,
            },
        ];
        for m in bad {
            assert!(m.check().is_err(), "{m:?} should be rejected");
        }
        let msg = Membership::Triangle {
            a: 0.5,
            b: 0.2,
            c: 1.0,
        }
        .check()
        .unwrap_err();
        assert!(msg.contains("out of order"), "{msg}");
    }

    #[test]
    fn vertices_reproduce_degrees() {
        let shapes = [
            Membership::Triangle {
                a: 0.0,
                b: 0.0,
                c: 0.25,
            },
            Membership::Triangle {
                a: 0.75,
                b: 1.0,
                c: 1.0,
            },
            Membership::Triangle {
                a: 0.0,
                b: 0.3,
                c: 1.0,
            },
            Membership::Trapezoid {
                a: 0.0,
                b: 0.2,
                c: 0.4,
                d: 0.9,
            },
            Membership::Rectangle {
                start: 0.2,
                end: 0.4,
            },
            Membership::Ramp {
                start: 0.2,
                end: 0.8,
            },
            Membership::Ramp {
                start: 0.8,
                end: 0.2,
            },
        ];
        for m in shapes {
            let v = m.vertices().expect("piecewise linear");
            for k in 1..200 {
                let x = -0.5 + 2.0 * f64::from(k) / 200.0 + 1e-7;
                let got = eval_vertices(&v, x);
                assert!((got - m.degree(x)).abs() < 1e-9, "{m:?} at {x}: {got}");
            }
        }
    }

    fn eval_vertices(v: &Vertices, x: f64) -> f64 {
        let pts = &v.pts[..v.len];
        if x < pts[0].0 {
            return v.left;
        }
        if x > pts[v.len - 1].0 {
            return v.right;
        }
        for w in pts.windows(2) {
            if x >= w[0].0 && x <= w[1].0 && w[1].0 > w[0].0 {
                return w[0].1 + (w[1].1 - w[0].1) * (x - w[0].0) / (w[1].0 - w[0].0);
            }
        }
        pts[v.len - 1].1
    }
}
