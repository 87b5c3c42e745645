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

    /// The method, and `(resolution, grid)` for a sampled defuzzifier.
    pub(crate) fn parts(self) -> (Method, Option<(usize, SampleGrid)>) {
        match self {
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
        }
    }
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
    /// Per vertex: the slope of the segment to the next vertex and its inverse (0 for the
    /// last vertex, for jumps and for flat segments), so evaluation needs no division.
    slopes: Vec<(f64, f64)>,
    pub(crate) left: f64,
    pub(crate) right: f64,
    /// The term as a unit trapezoid `(a, b, c, d)` (see `Trap`), for piecewise-linear shapes.
    trap: Option<(f64, f64, f64, f64)>,
}

impl PlTerm {
    pub(crate) fn new(m: &Membership, min: f64, max: f64, knots: usize) -> Self {
        if let Some(v) = m.vertices() {
            let mut t = Self::with_slopes(v.pts[..v.len].to_vec(), v.left, v.right);
            t.trap = Some(match *m {
                Membership::Triangle { a, b, c } => (a, b, b, c),
                Membership::Trapezoid { a, b, c, d } => (a, b, c, d),
                Membership::Rectangle { start, end } => (start, start, end, end),
                Membership::Ramp { start, end } if start < end => {
                    (start, end, f64::INFINITY, f64::INFINITY)
                }
                Membership::Ramp { start, end } => {
                    (f64::NEG_INFINITY, f64::NEG_INFINITY, end, start)
                }
                _ => return t,
            });
            return t;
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
        Self::with_slopes(pts, left, right)
    }

    fn with_slopes(pts: Vec<(f64, f64)>, left: f64, right: f64) -> Self {
        let slopes = (0..pts.len())
            .map(|k| match pts.get(k + 1) {
                Some(&(x1, y1)) if x1 > pts[k].0 && y1 != pts[k].1 => {
                    let s = (y1 - pts[k].1) / (x1 - pts[k].0);
                    (s, 1.0 / s)
                }
                _ => (0.0, 0.0),
            })
            .collect();
        Self {
            pts,
            slopes,
            left,
            right,
            trap: None,
        }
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

/// One contribution's implied polyline inside [`SweepBuf::xs`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Poly {
    start: usize,
    end: usize,
    left: f64,
    right: f64,
    /// The first vertex strictly right of the sweep's current position.
    cursor: usize,
    /// Where the polyline is non-zero: `(s0, s1)`; outside it the sweep skips it.
    s0: f64,
    s1: f64,
}

/// Reusable buffers for the sweep.
#[derive(Debug, Default, Clone)]
pub(crate) struct SweepBuf {
    /// Vertices of every implied polyline, back to back, as `(x, y, slope to the next)`.
    pub(crate) xs: Vec<(f64, f64, f64)>,
    pub(crate) polys: Vec<Poly>,
    pub(crate) lines: Vec<(f64, f64)>,
}

impl OutputShape {
    /// Calls `emit(x0, y0, x1, y1)` for every linear segment of the aggregated set, left to
    /// right, covering the output range wherever the set is non-zero.
    ///
    /// Each contribution is first turned into its own implied polyline (the term clipped or
    /// scaled by its strength, with the clip points as extra vertices); then one cursor per
    /// polyline walks the range, so every interval between consecutive vertices is linear for
    /// every polyline and needs no search.
    pub(crate) fn sweep(
        &self,
        contribs: &[Contribution],
        buf: &mut SweepBuf,
        mut emit: impl FnMut(f64, f64, f64, f64),
    ) {
        self.build_polys(contribs, buf);
        self.walk(buf, &mut emit);
    }

    /// Turns each contribution into its implied polyline in `buf`.
    fn build_polys(&self, contribs: &[Contribution], buf: &mut SweepBuf) {
        let lo = self.min;
        let poly = &mut buf.xs;
        let polys = &mut buf.polys;
        poly.clear();
        polys.clear();
        for c in contribs {
            let t = &self.pl[c.term];
            let start = poly.len();
            let (left, right) = match c.imp {
                Implication::Minimum => {
                    let w = c.w;
                    let n = t.pts.len();
                    for k in 0..n {
                        let (x, y) = t.pts[k];
                        let (sl, inv) = t.slopes[k];
                        let yc = y.min(w);
                        if k + 1 < n {
                            let y1 = t.pts[k + 1].1;
                            if (y - w) * (y1 - w) < 0.0 {
                                // The segment crosses the clip level: split it there.
                                let xc = x + (w - y) * inv;
                                poly.push((x, yc, if y < w { sl } else { 0.0 }));
                                poly.push((xc, w, if y1 < w { sl } else { 0.0 }));
                                continue;
                            }
                            let flat = y.min(y1) >= w;
                            poly.push((x, yc, if flat { 0.0 } else { sl }));
                        } else {
                            poly.push((x, yc, 0.0));
                        }
                    }
                    (t.left.min(w), t.right.min(w))
                }
                Implication::AlgebraicProduct => {
                    poly.extend(
                        t.pts
                            .iter()
                            .zip(&t.slopes)
                            .map(|(&(x, y), &(sl, _))| (x, c.w * y, c.w * sl)),
                    );
                    (c.w * t.left, c.w * t.right)
                }
            };
            let end = poly.len();
            // Cursor: the first vertex strictly right of the range's start.
            let mut cursor = start;
            while cursor < end && poly[cursor].0 <= lo {
                cursor += 1;
            }
            let s0 = if left > 0.0 {
                f64::NEG_INFINITY
            } else {
                poly[start].0
            };
            let s1 = if right > 0.0 {
                f64::INFINITY
            } else {
                poly[end - 1].0
            };
            polys.push(Poly {
                start,
                end,
                left,
                right,
                cursor,
                s0,
                s1,
            });
        }
    }

    /// The cursor sweep over the polylines built by [`build_polys`](Self::build_polys).
    fn walk(&self, buf: &mut SweepBuf, emit: &mut impl FnMut(f64, f64, f64, f64)) {
        let (lo, hi) = (self.min, self.max);
        let poly = &buf.xs;
        let polys = &mut buf.polys;
        let lines = &mut buf.lines;
        let mut x = lo;
        while x < hi {
            let mut next = hi;
            for p in polys.iter() {
                if p.s1 > x && p.cursor < p.end && poly[p.cursor].0 < next {
                    next = poly[p.cursor].0;
                }
            }
            lines.clear();
            for p in polys.iter_mut() {
                // Dead (zero from here on) or dormant (zero until after `next`): skip.
                if p.s1 <= x || p.s0 > next {
                    continue;
                }
                let k = p.cursor;
                let (v, slope) = if k == p.start {
                    (p.left, 0.0)
                } else if k == p.end {
                    (p.right, 0.0)
                } else {
                    let (x0, y0, s0) = poly[k - 1];
                    (y0 + s0 * (x - x0), s0)
                };
                if v > 0.0 || slope > 0.0 {
                    lines.push((v, slope));
                }
                while p.cursor < p.end && poly[p.cursor].0 <= next {
                    p.cursor += 1;
                }
            }
            match lines.len() {
                0 => {}
                1 => {
                    let (v, sl) = lines[0];
                    emit(x, v, next, v + sl * (next - x));
                }
                _ => match self.aggregation {
                    Aggregation::Maximum => envelope(x, next, lines, emit),
                    Aggregation::BoundedSum => {
                        let (sa, ss) = lines
                            .iter()
                            .fold((0.0, 0.0), |acc, l| (acc.0 + l.0, acc.1 + l.1));
                        capped(x, next, sa, sa + ss * (next - x), emit);
                    }
                },
            }
            x = next;
        }
    }

    /// Sample `k` of `n` on `grid` over the output range.
    #[inline]
    fn sample(&self, k: usize, n: usize, grid: SampleGrid) -> f64 {
        let span = self.max - self.min;
        match grid {
            SampleGrid::Midpoint => self.min + span * ((k as f64) + 0.5) / (n as f64),
            SampleGrid::Inclusive => {
                if k + 1 == n {
                    self.max
                } else {
                    self.min + span * (k as f64) / ((n - 1) as f64)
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
                // Twice the area and six times the first moment; the factors cancel below.
                let acc = self.pairwise_moments(contribs).unwrap_or_else(|| {
                    let mut acc = Moments::default();
                    self.sweep(contribs, buf, |x0, y0, x1, y1| acc.add(x0, y0, x1, y1));
                    acc
                });
                (acc.area > 0.0).then(|| (acc.moment / (3.0 * acc.area)).clamp(self.min, self.max))
            }
            Defuzzifier::SampledCentroid { resolution, grid } => {
                let (mut area, mut moment) = (0.0, 0.0);
                let n = resolution;
                for k in 0..n {
                    let y = self.sample(k, n, grid);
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
            Defuzzifier::SampledBisector {
                resolution: n,
                grid,
            } => {
                let total: f64 = (0..n)
                    .map(|i| self.degree(contribs, self.sample(i, n, grid)))
                    .sum();
                if total <= 0.0 {
                    return None;
                }
                if grid == SampleGrid::Inclusive {
                    // MATLAB: the first sample where the running area reaches half.
                    let mut cum = 0.0;
                    for i in 0..n {
                        let x = self.sample(i, n, grid);
                        cum += self.degree(contribs, x);
                        if cum >= 0.5 * total {
                            return Some(x);
                        }
                    }
                    return Some(self.max);
                }
                let (mut cum, mut best, mut sum_x, mut count) = (0.0, f64::INFINITY, 0.0, 0.0);
                for i in 0..n {
                    let x = self.sample(i, n, grid);
                    cum += self.degree(contribs, x);
                    let d = (cum / total - 0.5).abs();
                    if d < best {
                        (best, sum_x, count) = (d, x, 1.0);
                    } else if d == best {
                        sum_x += x;
                        count += 1.0;
                    }
                }
                Some(sum_x / count)
            }
            Defuzzifier::SampledSmallestOfMaximum {
                resolution: n,
                grid,
            }
            | Defuzzifier::SampledMeanOfMaximum {
                resolution: n,
                grid,
            }
            | Defuzzifier::SampledLargestOfMaximum {
                resolution: n,
                grid,
            } => {
                let (mut ymax, mut first, mut last, mut sum_x, mut count) =
                    (f64::NEG_INFINITY, 0.0, 0.0, 0.0, 0.0);
                // MATLAB picks the smallest / largest absolute value among the maxima.
                let (mut small_abs, mut large_abs) = (0.0_f64, 0.0_f64);
                for i in 0..n {
                    let x = self.sample(i, n, grid);
                    let y = self.degree(contribs, x);
                    if y > ymax {
                        (ymax, first, last, sum_x, count) = (y, x, x, x, 1.0);
                        (small_abs, large_abs) = (x, x);
                    } else if y == ymax {
                        last = x;
                        sum_x += x;
                        count += 1.0;
                        if x.abs() < small_abs.abs() {
                            small_abs = x;
                        }
                        if x.abs() > large_abs.abs() {
                            large_abs = x;
                        }
                    }
                }
                if ymax <= 0.0 {
                    return None;
                }
                let matlab = grid == SampleGrid::Inclusive;
                Some(match method {
                    Defuzzifier::SampledSmallestOfMaximum { .. } => {
                        if matlab {
                            small_abs
                        } else {
                            first
                        }
                    }
                    Defuzzifier::SampledLargestOfMaximum { .. } => {
                        if matlab {
                            large_abs
                        } else {
                            last
                        }
                    }
                    _ => sum_x / count,
                })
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

/// Twice the area and six times the first moment of a piecewise-linear function.
#[derive(Debug, Default, Clone, Copy)]
struct Moments {
    area: f64,
    moment: f64,
}

impl Moments {
    #[inline]
    fn add(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        let dx = x1 - x0;
        self.area += (y0 + y1) * dx;
        self.moment += dx * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1));
    }

    #[inline]
    fn sub(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        let dx = x1 - x0;
        self.area -= (y0 + y1) * dx;
        self.moment -= dx * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1));
    }
}

/// An implied piecewise-linear term as a trapezoid: 0 left of `a`, rising to `h` on `[a, b]`,
/// `h` on `[b, c]`, falling to 0 on `[c, d]`, 0 right of `d`. Ends may be infinite (ramps).
/// Every piecewise-linear shape, clipped or scaled by a rule strength, has this form.
#[derive(Debug, Clone, Copy)]
struct Trap {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    h: f64,
    /// Rising slope `h / (b - a)` and falling slope `h / (d - c)` (0 for vertical edges).
    rs: f64,
    fs: f64,
}

impl Trap {
    fn implied(unit: (f64, f64, f64, f64), w: f64, imp: Implication) -> Self {
        let (a, b, c, d) = unit;
        let (b, c) = match imp {
            // Clipping at w moves the shoulders to where the edges reach w.
            Implication::Minimum => (
                if b > a { a + w * (b - a) } else { b },
                if d > c { d - w * (d - c) } else { c },
            ),
            Implication::AlgebraicProduct => (b, c),
        };
        let rs = if b > a && a.is_finite() {
            w / (b - a)
        } else {
            0.0
        };
        let fs = if d > c && d.is_finite() {
            w / (d - c)
        } else {
            0.0
        };
        Self {
            a,
            b,
            c,
            d,
            h: w,
            rs,
            fs,
        }
    }

    /// The value at `x` of the piece that contains `m` (so jumps take the side of `m`).
    #[inline]
    fn on(&self, m: f64, x: f64) -> f64 {
        if m < self.a || m > self.d {
            0.0
        } else if m < self.b {
            self.rs * (x - self.a)
        } else if m <= self.c {
            self.h
        } else {
            self.fs * (self.d - x)
        }
    }

    /// Adds the moments of the trapezoid over `[lo, hi]`.
    #[inline]
    fn moments(&self, lo: f64, hi: f64, acc: &mut Moments) {
        let piece = |x0: f64, x1: f64, acc: &mut Moments| {
            let (x0, x1) = (x0.max(lo), x1.min(hi));
            if x1 > x0 {
                let m = 0.5 * (x0 + x1);
                acc.add(x0, self.on(m, x0), x1, self.on(m, x1));
            }
        };
        piece(self.a, self.b, acc);
        piece(self.b, self.c, acc);
        piece(self.c, self.d, acc);
    }
}

/// Subtracts the moments of `min(p, q)` over `[lo, hi]` (their overlap).
fn sub_min_moments(p: &Trap, q: &Trap, lo: f64, hi: f64, acc: &mut Moments) {
    let (lo, hi) = (lo.max(p.a).max(q.a), hi.min(p.d).min(q.d));
    if hi <= lo {
        return;
    }
    // Both are linear between consecutive shoulders: sort the interior ones.
    let mut cuts = [lo, hi, hi, hi, hi, hi];
    let mut n = 1;
    for x in [p.b, p.c, q.b, q.c] {
        if x > lo && x < hi {
            let mut k = n;
            while k > 0 && cuts[k - 1] > x {
                cuts[k] = cuts[k - 1];
                k -= 1;
            }
            cuts[k] = x;
            n += 1;
        }
    }
    cuts[n] = hi;
    for k in 0..n {
        let (x0, x1) = (cuts[k], cuts[k + 1]);
        if x1 <= x0 {
            continue;
        }
        let m = 0.5 * (x0 + x1);
        let (vp, ep, vq, eq) = (p.on(m, x0), p.on(m, x1), q.on(m, x0), q.on(m, x1));
        let (d0, d1) = (vp - vq, ep - eq);
        if d0 * d1 < 0.0 {
            // The lines cross inside: the lower one changes there.
            let t = x0 + (x1 - x0) * d0 / (d0 - d1);
            let vt = vp + (ep - vp) * (t - x0) / (x1 - x0);
            acc.sub(x0, vp.min(vq), t, vt);
            acc.sub(t, vt, x1, ep.min(eq));
        } else if d0 + d1 <= 0.0 {
            acc.sub(x0, vp, x1, ep);
        } else {
            acc.sub(x0, vq, x1, eq);
        }
    }
}

/// Most contributions the inclusion-exclusion shortcut handles on the stack.
const MAX_FAST: usize = 16;

impl OutputShape {
    /// Moments of the max-aggregated set by inclusion-exclusion, for piecewise-linear terms
    /// when no point of the range is covered by three contributions' supports:
    /// `∫max(f, g) = ∫f + ∫g - ∫min(f, g)`, so only the (few, narrow) pairwise overlaps need
    /// work, in closed form. `None` when the shortcut does not apply.
    fn pairwise_moments(&self, contribs: &[Contribution]) -> Option<Moments> {
        if self.aggregation != Aggregation::Maximum || contribs.len() > MAX_FAST {
            return None;
        }
        let (lo, hi) = (self.min, self.max);
        let mut traps = [Trap {
            a: 0.0,
            b: 0.0,
            c: 0.0,
            d: 0.0,
            h: 0.0,
            rs: 0.0,
            fs: 0.0,
        }; MAX_FAST];
        for (t, c) in traps.iter_mut().zip(contribs) {
            *t = Trap::implied(self.pl[c.term].trap?, c.w, c.imp);
        }
        let traps = &traps[..contribs.len()];
        let support = |t: &Trap| (t.a.max(lo), t.d.min(hi));
        // Coverage is greatest at some support's start: count the supports covering each.
        for t in traps {
            let (a, _) = support(t);
            let covering = traps
                .iter()
                .filter(|u| {
                    let (ua, ub) = support(u);
                    ua <= a && a < ub
                })
                .count();
            if covering >= 3 {
                return None;
            }
        }
        let mut acc = Moments::default();
        for (i, t) in traps.iter().enumerate() {
            t.moments(lo, hi, &mut acc);
            for u in &traps[i + 1..] {
                sub_min_moments(t, u, lo, hi, &mut acc);
            }
        }
        Some(acc)
    }
}

struct Maxima {
    smallest: f64,
    largest: f64,
    mean: f64,
}

/// Emits the upper envelope on `[xa, xb]` of `lines`, each `(value at xa, slope)`.
#[inline]
fn envelope(xa: f64, xb: f64, lines: &[(f64, f64)], emit: &mut impl FnMut(f64, f64, f64, f64)) {
    let at = |l: &(f64, f64), x: f64| l.0 + l.1 * (x - xa);
    let mut cur = 0;
    for (i, l) in lines.iter().enumerate().skip(1) {
        let c = &lines[cur];
        if l.0 > c.0 || (l.0 == c.0 && l.1 > c.1) {
            cur = i;
        }
    }
    let mut x = xa;
    loop {
        let c = lines[cur];
        let vc = at(&c, x);
        let mut next_t = xb;
        let mut next = usize::MAX;
        for (i, l) in lines.iter().enumerate() {
            if i == cur || l.1 <= c.1 {
                continue;
            }
            let d = vc - at(l, x);
            let t = x + d.max(0.0) / (l.1 - c.1);
            if t < next_t {
                next_t = t;
                next = i;
            }
        }
        let end = if next == usize::MAX { xb } else { next_t };
        if end > x {
            emit(x, vc, end, at(&c, end));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(terms: &[Membership], agg: Aggregation) -> OutputShape {
        OutputShape {
            min: 0.0,
            max: 1.0,
            shapes: terms.to_vec(),
            pl: terms.iter().map(|m| PlTerm::new(m, 0.0, 1.0, 64)).collect(),
            aggregation: agg,
        }
    }

    #[test]
    fn shortcut_agrees_with_the_sweep() {
        let tri = |a, b, c| Membership::Triangle { a, b, c };
        let terms = [
            tri(0.0, 0.0, 0.25),
            tri(0.0, 0.25, 0.5),
            tri(0.25, 0.5, 0.75),
            Membership::Trapezoid {
                a: 0.5,
                b: 0.6,
                c: 0.8,
                d: 1.0,
            },
            Membership::Ramp {
                start: 0.7,
                end: 1.0,
            },
            Membership::Rectangle {
                start: 0.05,
                end: 0.3,
            },
        ];
        let out = shape(&terms, Aggregation::Maximum);
        let mut buf = SweepBuf::default();
        let mut checked = 0;
        for (i, j) in [
            (0, 1),
            (1, 2),
            (2, 3),
            (3, 4),
            (0, 2),
            (1, 3),
            (2, 4),
            (0, 3),
            (5, 2),
        ] {
            for (wi, wj) in [(0.3, 0.8), (1.0, 0.5), (0.25, 0.25)] {
                for imp in [Implication::Minimum, Implication::AlgebraicProduct] {
                    let cs = [
                        Contribution {
                            term: i,
                            w: wi,
                            imp,
                        },
                        Contribution {
                            term: j,
                            w: wj,
                            imp,
                        },
                    ];
                    let fast = out
                        .pairwise_moments(&cs)
                        .expect("two terms never triple-overlap");
                    let mut slow = Moments::default();
                    out.sweep(&cs, &mut buf, |x0, y0, x1, y1| slow.add(x0, y0, x1, y1));
                    assert!(
                        (fast.area - slow.area).abs() < 1e-12,
                        "{i} {j}: {fast:?} {slow:?}"
                    );
                    assert!(
                        (fast.moment - slow.moment).abs() < 1e-12,
                        "{i} {j}: {fast:?} {slow:?}"
                    );
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 54);
        // Three overlapping supports: the shortcut declines.
        let cs = [0, 1, 5].map(|term| Contribution {
            term,
            w: 0.5,
            imp: Implication::Minimum,
        });
        assert!(out.pairwise_moments(&cs).is_none());
    }
}
