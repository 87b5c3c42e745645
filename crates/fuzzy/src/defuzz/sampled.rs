//! The sampled defuzzifiers, in fuzzylite's (midpoint grid) and MATLAB's (inclusive grid)
//! conventions.

use super::{Contribution, Maxima, OutputShape, SampleGrid};
use crate::Aggregation;

impl OutputShape {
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
            // As fuzzylite: the s-norm folded from 0 (`None` is refused for Mamdani outputs
            // at build).
            agg => contribs.iter().fold(0.0, |acc: f64, c| {
                agg.combine(acc, c.imp.apply(c.w, self.shapes[c.term].degree(y)))
            }),
        }
    }

    /// The centroid of `n` samples.
    pub(super) fn sampled_centroid(
        &self,
        contribs: &[Contribution],
        n: usize,
        grid: SampleGrid,
    ) -> Option<f64> {
        let (mut area, mut moment) = (0.0, 0.0);
        for k in 0..n {
            let y = self.sample(k, n, grid);
            let mu = self.degree(contribs, y);
            area += mu;
            moment += mu * y;
        }
        (area > 0.0).then(|| (moment / area).clamp(self.min, self.max))
    }

    /// The bisector of `n` samples: MATLAB's first sample where the running area reaches
    /// half (inclusive grid), or fuzzylite's mean of the samples closest to half (midpoint).
    pub(super) fn sampled_bisector(
        &self,
        contribs: &[Contribution],
        n: usize,
        grid: SampleGrid,
    ) -> Option<f64> {
        let total: f64 = (0..n)
            .map(|i| self.degree(contribs, self.sample(i, n, grid)))
            .sum();
        if total <= 0.0 {
            return None;
        }
        if grid == SampleGrid::Inclusive {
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

    /// The maxima of `n` samples. MATLAB (inclusive grid) picks the smallest and largest
    /// absolute value among the maxima; fuzzylite the first and last.
    pub(super) fn sampled_maxima(
        &self,
        contribs: &[Contribution],
        n: usize,
        grid: SampleGrid,
    ) -> Option<Maxima> {
        let (mut ymax, mut first, mut last, mut sum_x, mut count) =
            (f64::NEG_INFINITY, 0.0, 0.0, 0.0, 0.0);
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
        Some(Maxima {
            smallest: if matlab { small_abs } else { first },
            largest: if matlab { large_abs } else { last },
            mean: sum_x / count,
        })
    }
}
