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
}

/// One rule-consequent's share of an output's fuzzy set.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contribution {
    pub(crate) term: usize,
    pub(crate) w: f64,
    pub(crate) imp: Implication,
}

/// An output term as the exact sweep sees it: sorted vertices plus constant tails.
#[derive(Debug, Clone)]
pub(crate) struct PlTerm {
    pub(crate) pts: Vec<(f64, f64)>,
    pub(crate) left: f64,
    pub(crate) right: f64,
}

impl PlTerm {
    pub(crate) fn new(m: &Membership, min: f64, max: f64, knots: usize) -> Self {
        if let Some(v) = m.vertices() {
            return Self {
                pts: v.pts[..v.len].to_vec(),
                left: v.left,
                right: v.right,
            };
        }
        let n = knots.max(2);
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let x = if k + 1 == n {
                    max
                } else {
                    min + (max - min) * (k as f64) / ((n - 1) as f64)
                };
                (x, m.degree(x))
            })
            .collect();
        let left = pts[0].1;
        let right = pts[n - 1].1;
        Self { pts, left, right }
    }

    /// The line of this term on an interval with no vertex inside, as values at `xa`, `xb`.
    #[inline]
    fn line(&self, xa: f64, xb: f64) -> (f64, f64) {
        let mid = 0.5 * (xa + xb);
        let pts = &self.pts;
        let n = pts.len();
        if mid < pts[0].0 {
            return (self.left, self.left);
        }
        if mid > pts[n - 1].0 {
            return (self.right, self.right);
        }
        let idx = if n <= 8 {
            pts.iter().position(|p| p.0 > mid).unwrap_or(n)
        } else {
            pts.partition_point(|p| p.0 <= mid)
        };
        if idx == 0 || idx >= n {
            return (pts[n - 1].1, pts[n - 1].1);
        }
        let (x0, y0) = pts[idx - 1];
        let (x1, y1) = pts[idx];
        let k = (y1 - y0) / (x1 - x0);
        (y0 + k * (xa - x0), y0 + k * (xb - x0))
    }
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

/// Reusable buffers for the sweep.
#[derive(Debug, Default, Clone)]
pub(crate) struct SweepBuf {
    pub(crate) xs: Vec<f64>,
    pub(crate) lines: Vec<(f64, f64)>,
}

impl OutputShape {
    /// Calls `emit(x0, y0, x1, y1)` for every linear segment of the aggregated set, left to
    /// right, covering the output range wherever the set is non-zero.
    pub(crate) fn sweep(
        &self,
        contribs: &[Contribution],
        buf: &mut SweepBuf,
        mut emit: impl FnMut(f64, f64, f64, f64),
    ) {
        let (lo, hi) = (self.min, self.max);
        let xs = &mut buf.xs;
        xs.clear();
        xs.push(lo);
        xs.push(hi);
        for c in contribs {
            let t = &self.pl[c.term];
            for &(x, _) in &t.pts {
                if x > lo && x < hi {
                    xs.push(x);
                }
            }
            if c.imp == Implication::Minimum && c.w < 1.0 {
                for w in t.pts.windows(2) {
                    let ((x0, y0), (x1, y1)) = (w[0], w[1]);
                    if x1 > x0 && (y0 - c.w) * (y1 - c.w) < 0.0 {
                        let x = x0 + (c.w - y0) * (x1 - x0) / (y1 - y0);
                        if x > lo && x < hi {
                            xs.push(x);
                        }
                    }
                }
            }
        }
        xs.sort_unstable_by(f64::total_cmp);
        xs.dedup();
        let lines = &mut buf.lines;
        for k in 1..xs.len() {
            let (xa, xb) = (xs[k - 1], xs[k]);
            if xb <= xa {
                continue;
            }
            lines.clear();
            for c in contribs {
                let (ya, yb) = self.pl[c.term].line(xa, xb);
                let (ya, yb) = match c.imp {
                    Implication::Minimum => {
                        if 0.5 * (ya + yb) >= c.w {
                            (c.w, c.w)
                        } else {
                            (ya.min(c.w), yb.min(c.w))
                        }
                    }
                    Implication::AlgebraicProduct => (c.w * ya, c.w * yb),
                };
                if ya > 0.0 || yb > 0.0 {
                    lines.push((ya, yb));
                }
            }
            if lines.is_empty() {
                continue;
            }
            match self.aggregation {
                Aggregation::Maximum => envelope(xa, xb, lines, &mut emit),
                Aggregation::BoundedSum => {
                    let (sa, sb) = lines
                        .iter()
                        .fold((0.0, 0.0), |acc, l| (acc.0 + l.0, acc.1 + l.1));
                    capped(xa, xb, sa, sb, &mut emit);
                }
            }
        }
    }

    /// The aggregated degree at `y`, from the true term shapes.
    #[inline]
    pub(crate) fn degree(&self, contribs: &[Contribution], y: f64) -> f64 {
        match self.aggregation {
            Aggregation::Maximum => contribs.iter().fold(0.0, |acc: f64, c| {
                acc.max(c.imp.apply(c.w, self.shapes[c.term].degree(y)))
            }),
            Aggregation::BoundedSum => contribs
                .iter()
                .fold(0.0, |acc: f64, c| {
                    acc + c.imp.apply(c.w, self.shapes[c.term].degree(y))
                })
                .min(1.0),
        }
    }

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
            Defuzzifier::Centroid => {
                let (mut area, mut moment) = (0.0, 0.0);
                self.sweep(contribs, buf, |x0, y0, x1, y1| {
                    let dx = x1 - x0;
                    area += 0.5 * (y0 + y1) * dx;
                    moment += dx * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)) / 6.0;
                });
                (area > 0.0).then(|| (moment / area).clamp(self.min, self.max))
            }
            Defuzzifier::SampledCentroid { resolution, grid } => {
                let (mut area, mut moment) = (0.0, 0.0);
                let n = resolution;
                let span = self.max - self.min;
                for k in 0..n {
                    let y = match grid {
                        SampleGrid::Midpoint => self.min + span * ((k as f64) + 0.5) / (n as f64),
                        SampleGrid::Inclusive => {
                            if k + 1 == n {
                                self.max
                            } else {
                                self.min + span * (k as f64) / ((n - 1) as f64)
                            }
                        }
                    };
                    let mu = self.degree(contribs, y);
                    area += mu;
                    moment += mu * y;
                }
                (area > 0.0).then(|| (moment / area).clamp(self.min, self.max))
            }
            Defuzzifier::Bisector => {
                let mut area = 0.0;
                self.sweep(contribs, buf, |x0, y0, x1, y1| {
                    area += 0.5 * (y0 + y1) * (x1 - x0);
                });
                if area <= 0.0 {
                    return None;
                }
                let half = 0.5 * area;
                let mut acc = 0.0;
                let mut found: Option<f64> = None;
                self.sweep(contribs, buf, |x0, y0, x1, y1| {
                    if found.is_some() {
                        return;
                    }
                    let dx = x1 - x0;
                    let seg = 0.5 * (y0 + y1) * dx;
                    if acc + seg >= half && seg > 0.0 {
                        let r = half - acc;
                        let k = (y1 - y0) / dx;
                        let disc = (y0 * y0 + 2.0 * k * r).max(0.0);
                        let denom = y0 + disc.sqrt();
                        let t = if denom > 0.0 { 2.0 * r / denom } else { 0.0 };
                        found = Some(x0 + t.clamp(0.0, dx));
                    }
                    acc += seg;
                });
                Some(found.unwrap_or(self.max).clamp(self.min, self.max))
            }
            Defuzzifier::SmallestOfMaximum
            | Defuzzifier::MeanOfMaximum
            | Defuzzifier::LargestOfMaximum => {
                let m = self.maxima(contribs, buf)?;
                Some(match method {
                    Defuzzifier::SmallestOfMaximum => m.smallest,
                    Defuzzifier::LargestOfMaximum => m.largest,
                    _ => m.mean,
                })
            }
        }
    }

    fn maxima(&self, contribs: &[Contribution], buf: &mut SweepBuf) -> Option<Maxima> {
        const EPS: f64 = 1e-12;
        let mut best = 0.0_f64;
        let mut st = Maxima {
            smallest: f64::INFINITY,
            largest: f64::NEG_INFINITY,
            mean: 0.0,
        };
        let (mut plat_len, mut plat_mom, mut pts_sum, mut pts_n) = (0.0, 0.0, 0.0, 0.0);
        self.sweep(contribs, buf, |x0, y0, x1, y1| {
            let top = y0.max(y1);
            if top <= 0.0 {
                return;
            }
            if top > best + EPS {
                best = top;
                st.smallest = f64::INFINITY;
                st.largest = f64::NEG_INFINITY;
                plat_len = 0.0;
                plat_mom = 0.0;
                pts_sum = 0.0;
                pts_n = 0.0;
            }
            if top >= best - EPS {
                let a = (y0 - best).abs() <= EPS;
                let b = (y1 - best).abs() <= EPS;
                if a && b {
                    plat_len += x1 - x0;
                    plat_mom += 0.5 * (x0 + x1) * (x1 - x0);
                    st.smallest = st.smallest.min(x0);
                    st.largest = st.largest.max(x1);
                } else {
                    let x = if a { x0 } else { x1 };
                    pts_sum += x;
                    pts_n += 1.0;
                    st.smallest = st.smallest.min(x);
                    st.largest = st.largest.max(x);
                }
            }
        });
        if best <= 0.0 {
            return None;
        }
        st.mean = if plat_len > 0.0 {
            plat_mom / plat_len
        } else if pts_n > 0.0 {
            pts_sum / pts_n
        } else {
            0.5 * (st.smallest + st.largest)
        };
        Some(st)
    }
}

struct Maxima {
    smallest: f64,
    largest: f64,
    mean: f64,
}

/// Emits the upper envelope of `lines` (values at `xa` and `xb`) on `[xa, xb]`.
#[inline]
fn envelope(xa: f64, xb: f64, lines: &[(f64, f64)], emit: &mut impl FnMut(f64, f64, f64, f64)) {
    if lines.len() == 1 {
        emit(xa, lines[0].0, xb, lines[0].1);
        return;
    }
    let dx = xb - xa;
    let slope = |l: &(f64, f64)| (l.1 - l.0) / dx;
    let at = |l: &(f64, f64), x: f64| l.0 + (l.1 - l.0) * ((x - xa) / dx);
    let mut cur = 0;
    for (i, l) in lines.iter().enumerate().skip(1) {
        let c = &lines[cur];
        if l.0 > c.0 || (l.0 == c.0 && slope(l) > slope(c)) {
            cur = i;
        }
    }
    let mut x = xa;
    loop {
        let c = lines[cur];
        let sc = slope(&c);
        let vc = at(&c, x);
        let mut next_t = xb;
        let mut next = usize::MAX;
        for (i, l) in lines.iter().enumerate() {
            let si = slope(l);
            if i == cur || si <= sc {
                continue;
            }
            let d = vc - at(l, x);
            let t = x + d.max(0.0) / (si - sc);
            if t < next_t {
                next_t = t;
                next = i;
            }
        }
        let end = if next == usize::MAX { xb } else { next_t };
        let y_end = if end == xb { c.1 } else { at(&c, end) };
        if end > x {
            emit(x, vc, end, y_end);
        }
        if next == usize::MAX {
            return;
        }
        x = end;
        cur = next;
    }
}

/// Emits `min(1, line)` on `[xa, xb]` for the line with values `sa`, `sb`.
#[inline]
fn capped(xa: f64, xb: f64, sa: f64, sb: f64, emit: &mut impl FnMut(f64, f64, f64, f64)) {
    if sa <= 1.0 && sb <= 1.0 {
        emit(xa, sa, xb, sb);
    } else if sa >= 1.0 && sb >= 1.0 {
        emit(xa, 1.0, xb, 1.0);
    } else {
        let t = xa + (1.0 - sa) * (xb - xa) / (sb - sa);
        if sa < 1.0 {
            emit(xa, sa, t, 1.0);
            emit(t, 1.0, xb, 1.0);
        } else {
            emit(xa, 1.0, t, 1.0);
            emit(t, 1.0, xb, sb);
        }
    }
}
