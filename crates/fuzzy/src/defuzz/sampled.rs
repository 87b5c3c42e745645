//! The sampled defuzzifiers, in fuzzylite's (midpoint grid) and MATLAB's (inclusive grid)
//! conventions.

use super::{Contribution, Maxima, OutputShape, SampleGrid, SweepBuf};
use crate::{Aggregation, Implication};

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

    /// The centroid of `n` samples: in closed form over the linear segments of the set when
    /// it is exactly piecewise linear (fuzzylite's midpoint grid), else sample by sample.
    pub(super) fn sampled_centroid(
        &self,
        contribs: &[Contribution],
        n: usize,
        grid: SampleGrid,
        buf: &mut SweepBuf,
    ) -> Option<f64> {
        if grid == SampleGrid::Midpoint && self.exactly_linear(contribs) {
            return self.sampled_centroid_linear(contribs, n, buf);
        }
        self.sampled_centroid_direct(contribs, n, grid)
    }

    /// Whether the aggregated set of `contribs` is exactly the sweep's polyline: maximum of
    /// clipped or scaled terms that are piecewise linear themselves.
    fn exactly_linear(&self, contribs: &[Contribution]) -> bool {
        self.aggregation == Aggregation::Maximum
            && contribs.iter().all(|c| {
                matches!(c.imp, Implication::Minimum | Implication::AlgebraicProduct)
                    && self.pl[c.term].exact
            })
    }

    /// The centroid of `n` samples, sample by sample.
    pub(super) fn sampled_centroid_direct(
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

    /// The smallest sample index `k` (of `n`, midpoint grid) with `sample(k) >= x`; `n` when
    /// there is none. Estimated, then settled with the very expression `sample` computes, so
    /// that the boundaries agree with it.
    fn first_sample(&self, x: f64, n: usize) -> usize {
        let h = (self.max - self.min) / n as f64;
        let past = |k: usize| self.sample(k, n, SampleGrid::Midpoint) >= x;
        let guess = ((x - self.min) / h - 0.5).ceil();
        let mut k = if guess.is_finite() {
            guess.clamp(0.0, n as f64) as usize
        } else {
            0
        };
        while k > 0 && past(k - 1) {
            k -= 1;
        }
        while k < n && !past(k) {
            k += 1;
        }
        k
    }

    /// [`sampled_centroid`](Self::sampled_centroid) on the midpoint grid for an exactly
    /// piecewise-linear set: the samples strictly inside each linear segment of the sweep are
    /// summed in closed form (`sum mu`, `sum y mu` of a linear `mu` over an arithmetic run of
    /// `y`), a sample on a vertex is evaluated as it is, and samples outside every segment
    /// weigh 0. The same sums as sampling, but for rounding: O(segments), not O(n).
    fn sampled_centroid_linear(
        &self,
        contribs: &[Contribution],
        n: usize,
        buf: &mut SweepBuf,
    ) -> Option<f64> {
        let h = (self.max - self.min) / n as f64;
        let (mut area, mut moment) = (0.0_f64, 0.0_f64);
        // The first sample not yet counted; samples are distinct, so at most one lies on `x`,
        // and `at` is the first with `sample >= x`.
        let mut next = 0usize;
        let on_vertex = |x: f64, at: usize, next: &mut usize, sums: (&mut f64, &mut f64)| {
            if at < n && at >= *next {
                let y = self.sample(at, n, SampleGrid::Midpoint);
                if y == x {
                    let mu = self.degree(contribs, y);
                    *sums.0 += mu;
                    *sums.1 += mu * y;
                    *next = at + 1;
                    return;
                }
            }
            *next = (*next).max(at);
        };
        let (mut last_end, mut last_at) = (f64::NEG_INFINITY, 0usize);
        self.sweep(contribs, buf, |x0, y0, x1, y1| {
            if x0 != last_end {
                on_vertex(last_end, last_at, &mut next, (&mut area, &mut moment));
                on_vertex(
                    x0,
                    self.first_sample(x0, n),
                    &mut next,
                    (&mut area, &mut moment),
                );
            } else {
                on_vertex(x0, last_at, &mut next, (&mut area, &mut moment));
            }
            let (ka, kb) = (next, self.first_sample(x1, n));
            (last_end, last_at) = (x1, kb);
            if x1 <= x0 || kb <= ka {
                return;
            }
            next = kb;
            let count = (kb - ka) as f64;
            // u_k = y_k - x0 = c + h k over k in [ka, kb).
            let c = self.min - x0 + 0.5 * h;
            let sum_k = count * (ka + kb - 1) as f64 / 2.0;
            let squares = |m: usize| {
                let m = m as u128;
                m * (m + 1) * (2 * m + 1) / 6
            };
            let sum_k2 = (squares(kb - 1) - if ka == 0 { 0 } else { squares(ka - 1) }) as f64;
            let sum_u = count * c + h * sum_k;
            let sum_u2 = count * c * c + 2.0 * c * h * sum_k + h * h * sum_k2;
            let slope = (y1 - y0) / (x1 - x0);
            area += count * y0 + slope * sum_u;
            moment += count * y0 * x0 + (y0 + slope * x0) * sum_u + slope * sum_u2;
        });
        on_vertex(last_end, last_at, &mut next, (&mut area, &mut moment));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Membership;
    use crate::defuzz::PlTerm;

    fn shape(terms: &[Membership], min: f64, max: f64) -> OutputShape {
        OutputShape {
            min,
            max,
            shapes: terms.to_vec(),
            pl: terms.iter().map(|m| PlTerm::new(m, min, max, 64)).collect(),
            aggregation: Aggregation::Maximum,
        }
    }

    /// The closed form equals sampling, whatever the terms, strengths, resolution and range,
    /// samples on vertices and jumps included.
    #[test]
    fn closed_form_sums_equal_sampling() {
        let mut state = 7_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut checked = 0;
        for case in 0..400 {
            let (min, max) = if case % 3 == 0 {
                (0.0, 1.0)
            } else {
                (-5.0, 10.0)
            };
            let span = max - min;
            // Vertices on round numbers half the time, so that samples land on them.
            let mut at = |round: bool| {
                let x = min + next() * span;
                if round { (x * 4.0).round() / 4.0 } else { x }
            };
            let round = case % 2 == 0;
            let mut terms = Vec::new();
            for t in 0..4 {
                let mut v = [at(round), at(round), at(round), at(round)];
                v.sort_by(f64::total_cmp);
                terms.push(match (case + t) % 4 {
                    0 => Membership::Triangle {
                        a: v[0],
                        b: v[1],
                        c: v[2],
                    },
                    1 => Membership::Trapezoid {
                        a: v[0],
                        b: v[1],
                        c: v[2],
                        d: v[3],
                    },
                    2 => Membership::Rectangle {
                        start: v[0],
                        end: v[2],
                    },
                    _ => Membership::Triangle {
                        a: v[1],
                        b: v[1],
                        c: v[3],
                    },
                });
            }
            let out = shape(&terms, min, max);
            let imp = if case % 5 == 0 {
                Implication::AlgebraicProduct
            } else {
                Implication::Minimum
            };
            let cs: Vec<Contribution> = (0..terms.len())
                .filter(|t| (case >> t) & 1 == 1 || *t == 0)
                .map(|term| Contribution {
                    term,
                    w: 0.1 + 0.9 * next(),
                    imp,
                })
                .collect();
            let n = [7, 100, 200, 1000, 1001][case % 5];
            let direct = out.sampled_centroid_direct(&cs, n, SampleGrid::Midpoint);
            let mut buf = SweepBuf::default();
            let fast = out.sampled_centroid(&cs, n, SampleGrid::Midpoint, &mut buf);
            match (direct, fast) {
                (Some(a), Some(b)) => {
                    assert!(
                        (a - b).abs() <= 1e-9 * span,
                        "case {case}: sampled {a}, closed form {b}, {terms:?}"
                    );
                    checked += 1;
                }
                (None, None) => {}
                other => panic!("case {case}: {other:?}"),
            }
        }
        assert!(checked > 300, "{checked}");
    }
}
