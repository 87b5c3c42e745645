//! Defuzzifiers and the exact piecewise-linear sweep behind them.
//!
//! The aggregated output set of a Mamdani system with piecewise-linear terms, clip or scale
//! implication and max or bounded-sum aggregation is itself piecewise linear. The sweep below
//! splits the output range at every term vertex and clip point, takes the upper envelope (or
//! the capped sum) of the linear pieces on each interval, splitting again where they cross, and
//! hands each exact linear segment to an accumulator. The centroid, bisector and maxima are then
//! closed-form integrals over those segments: no sampling error at all.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use crate::{Aggregation, Implication, Membership};

mod exact;
mod pl;
mod sampled;
mod sweep;

pub(crate) use pl::PlTerm;
pub(crate) use sweep::SweepBuf;

/// Where a sampled defuzzifier puts its sample points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum SampleGrid {
    /// fuzzylite's midpoint rule: `resolution` cells, one sample at each cell's centre.
    #[default]
    Midpoint,
    /// MATLAB's inclusive grid: `resolution` points from `min` to `max` inclusive
    /// (`linspace`), 101 by default in MATLAB.
    Inclusive,
}

/// Which value a weighted defuzzifier takes from each activated term (fuzzylite's
/// `WeightedDefuzzifier::Type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Weighted {
    /// Inferred from the output's terms, as fuzzylite does: Takagi-Sugeno when every term is
    /// `Constant` or `Linear`, Tsukamoto when every term is monotonic
    /// ([`Membership::is_monotonic`]), otherwise each term's degree at its activation
    /// (fuzzylite's "inverse Tsukamoto"); a mix of the first two kinds is refused.
    #[default]
    Automatic,
    /// `z` = the term's value ([`Membership::weighted_value`]): a Constant's value, a
    /// Linear's combination of the inputs.
    TakagiSugeno,
    /// `z` = where the monotonic term reaches the activation degree
    /// ([`Membership::tsukamoto`]).
    Tsukamoto,
}

/// How an output's aggregated fuzzy set becomes a number.
///
/// The default, [`Defuzzifier::Centroid`], is the **exact** centre of gravity.
///
/// Accuracy: for piecewise-linear output terms (triangle, trapezoid, rectangle, ramp) the exact
/// methods are exact up to floating-point rounding (about 1e-15 relative). Smooth output terms
/// (gaussian, bell, sigmoid) are replaced, for the exact methods only, by their piecewise-linear
/// interpolant on `smooth_knots` evenly spaced knots over the output range (4097 by default, see
/// [`EngineBuilder::smooth_knots`](crate::EngineBuilder::smooth_knots)); the interpolation error
/// is at most `h^2 max|mu''| / 8` with `h` the knot spacing, e.g. below 1e-6 for a gaussian of
/// sigma = 5 % of the range. The sampled methods always evaluate the true shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "method", rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Defuzzifier {
    /// Exact centre of gravity `∫ y mu(y) dy / ∫ mu(y) dy` over the output range.
    #[default]
    Centroid,
    /// Centre of gravity from `resolution` samples on the given grid.
    SampledCentroid {
        /// Number of samples (>= 1 for the midpoint grid, >= 2 for the inclusive grid).
        resolution: usize,
        /// Where the samples go.
        grid: SampleGrid,
    },
    /// Exact bisector: the `y` that splits the area under the set in two equal halves.
    Bisector,
    /// The smallest `y` at which the set reaches its maximum.
    SmallestOfMaximum,
    /// The mean of the set of maximal points: the centre of the maximal plateaus weighted by
    /// length, or the mean of the isolated maximal points when there is no plateau.
    MeanOfMaximum,
    /// The largest `y` at which the set reaches its maximum.
    LargestOfMaximum,
    /// A sampled bisector. On the midpoint grid, fuzzylite 7's: the mean of the samples where
    /// the cumulative area is closest to half the total. On the inclusive grid, MATLAB's: the
    /// first sample at which the cumulative area reaches half the total.
    SampledBisector {
        /// Number of samples (>= 1 midpoint, >= 2 inclusive).
        resolution: usize,
        /// The grid, which also selects the tool's algorithm.
        grid: SampleGrid,
    },
    /// The smallest sample at the maximal degree (on the inclusive grid, MATLAB's: the one of
    /// smallest absolute value).
    SampledSmallestOfMaximum {
        /// Number of samples.
        resolution: usize,
        /// The grid.
        grid: SampleGrid,
    },
    /// The mean of every sample at the maximal degree (fuzzylite 7 and MATLAB alike).
    SampledMeanOfMaximum {
        /// Number of samples.
        resolution: usize,
        /// The grid.
        grid: SampleGrid,
    },
    /// The largest sample at the maximal degree (on the inclusive grid, MATLAB's: the one of
    /// largest absolute value).
    SampledLargestOfMaximum {
        /// Number of samples.
        resolution: usize,
        /// The grid.
        grid: SampleGrid,
    },
    /// Takagi-Sugeno and Tsukamoto outputs: `sum w z / sum w` over the activated terms, `w`
    /// a term's activation (its rules' degrees aggregated with the output's
    /// [`Aggregation`], summed for [`Aggregation::None`]) and `z` its value (see
    /// [`Weighted`]). No rule fired, or all with degree 0: the output's no-fire policy.
    WeightedAverage {
        /// Where `z` comes from.
        kind: Weighted,
    },
    /// `sum w z` over the activated terms (as [`WeightedAverage`](Self::WeightedAverage),
    /// without the division); 0 when rules fired with degree 0.
    WeightedSum {
        /// Where `z` comes from.
        kind: Weighted,
    },
}

/// The five defuzzification methods, each available exact or sampled (crate-internal: the file
/// readers and writers map names through it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Method {
    Centroid,
    Bisector,
    SmallestOfMaximum,
    MeanOfMaximum,
    LargestOfMaximum,
}

impl Method {
    /// Every method, with its fuzzylite name.
    pub(crate) const ALL: [(Method, &'static str); 5] = [
        (Method::Centroid, "Centroid"),
        (Method::Bisector, "Bisector"),
        (Method::SmallestOfMaximum, "SmallestOfMaximum"),
        (Method::MeanOfMaximum, "MeanOfMaximum"),
        (Method::LargestOfMaximum, "LargestOfMaximum"),
    ];

    /// The fuzzylite name.
    pub(crate) fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|m| m.0 == self)
            .map_or("Centroid", |m| m.1)
    }
}

impl Defuzzifier {
    /// The exact defuzzifier of `m`.
    pub(crate) fn exact(m: Method) -> Self {
        match m {
            Method::Centroid => Defuzzifier::Centroid,
            Method::Bisector => Defuzzifier::Bisector,
            Method::SmallestOfMaximum => Defuzzifier::SmallestOfMaximum,
            Method::MeanOfMaximum => Defuzzifier::MeanOfMaximum,
            Method::LargestOfMaximum => Defuzzifier::LargestOfMaximum,
        }
    }

    /// The sampled defuzzifier of `m`.
    pub(crate) fn sampled(m: Method, resolution: usize, grid: SampleGrid) -> Self {
        match m {
            Method::Centroid => Defuzzifier::SampledCentroid { resolution, grid },
            Method::Bisector => Defuzzifier::SampledBisector { resolution, grid },
            Method::SmallestOfMaximum => Defuzzifier::SampledSmallestOfMaximum { resolution, grid },
            Method::MeanOfMaximum => Defuzzifier::SampledMeanOfMaximum { resolution, grid },
            Method::LargestOfMaximum => Defuzzifier::SampledLargestOfMaximum { resolution, grid },
        }
    }

    /// Whether this is a weighted (Takagi-Sugeno or Tsukamoto) defuzzifier, and its kind.
    #[must_use]
    pub fn weighted(self) -> Option<Weighted> {
        match self {
            Defuzzifier::WeightedAverage { kind } | Defuzzifier::WeightedSum { kind } => Some(kind),
            _ => None,
        }
    }

    /// The method, and `(resolution, grid)` for a sampled defuzzifier; `None` for a weighted
    /// one.
    pub(crate) fn parts(self) -> Option<(Method, Option<(usize, SampleGrid)>)> {
        Some(match self {
            Defuzzifier::WeightedAverage { .. } | Defuzzifier::WeightedSum { .. } => return None,
            Defuzzifier::Centroid => (Method::Centroid, None),
            Defuzzifier::Bisector => (Method::Bisector, None),
            Defuzzifier::SmallestOfMaximum => (Method::SmallestOfMaximum, None),
            Defuzzifier::MeanOfMaximum => (Method::MeanOfMaximum, None),
            Defuzzifier::LargestOfMaximum => (Method::LargestOfMaximum, None),
            Defuzzifier::SampledCentroid { resolution, grid } => {
                (Method::Centroid, Some((resolution, grid)))
            }
            Defuzzifier::SampledBisector { resolution, grid } => {
                (Method::Bisector, Some((resolution, grid)))
            }
            Defuzzifier::SampledSmallestOfMaximum { resolution, grid } => {
                (Method::SmallestOfMaximum, Some((resolution, grid)))
            }
            Defuzzifier::SampledMeanOfMaximum { resolution, grid } => {
                (Method::MeanOfMaximum, Some((resolution, grid)))
            }
            Defuzzifier::SampledLargestOfMaximum { resolution, grid } => {
                (Method::LargestOfMaximum, Some((resolution, grid)))
            }
        })
    }
}

/// One rule-consequent's share of an output's fuzzy set.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contribution {
    pub(crate) term: usize,
    pub(crate) w: f64,
    pub(crate) imp: Implication,
}

/// The output variable data the defuzzifiers need.
#[derive(Debug, Clone)]
pub(crate) struct OutputShape {
    pub(crate) min: f64,
    pub(crate) max: f64,
    pub(crate) shapes: Vec<Membership>,
    pub(crate) pl: Vec<PlTerm>,
    pub(crate) aggregation: Aggregation,
}

impl OutputShape {
    /// Defuzzifies; `None` when the set is empty (zero area / zero height).
    pub(crate) fn defuzzify(
        &self,
        method: Defuzzifier,
        contribs: &[Contribution],
        buf: &mut SweepBuf,
    ) -> Option<f64> {
        if contribs.is_empty() {
            return None;
        }
        match method {
            Defuzzifier::Centroid => self.centroid(contribs, buf),
            Defuzzifier::Bisector => self.bisector(contribs, buf),
            Defuzzifier::SmallestOfMaximum => self.maxima(contribs, buf).map(|m| m.smallest),
            Defuzzifier::MeanOfMaximum => self.maxima(contribs, buf).map(|m| m.mean),
            Defuzzifier::LargestOfMaximum => self.maxima(contribs, buf).map(|m| m.largest),
            Defuzzifier::SampledCentroid { resolution, grid } => {
                self.sampled_centroid(contribs, resolution, grid, buf)
            }
            Defuzzifier::SampledBisector { resolution, grid } => {
                self.sampled_bisector(contribs, resolution, grid)
            }
            Defuzzifier::SampledSmallestOfMaximum { resolution, grid } => self
                .sampled_maxima(contribs, resolution, grid)
                .map(|m| m.smallest),
            Defuzzifier::SampledMeanOfMaximum { resolution, grid } => self
                .sampled_maxima(contribs, resolution, grid)
                .map(|m| m.mean),
            Defuzzifier::SampledLargestOfMaximum { resolution, grid } => self
                .sampled_maxima(contribs, resolution, grid)
                .map(|m| m.largest),
            // The engine computes weighted outputs itself (they need the inputs).
            Defuzzifier::WeightedAverage { .. } | Defuzzifier::WeightedSum { .. } => None,
        }
    }
}

/// The maxima of an output set: the smallest and largest points of maximum height and their
/// mean (over plateaus by length).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Maxima {
    pub(crate) smallest: f64,
    pub(crate) largest: f64,
    pub(crate) mean: f64,
}
