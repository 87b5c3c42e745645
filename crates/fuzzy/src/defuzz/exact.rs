//! The exact defuzzifiers: closed-form integrals over the sweep's linear segments.

use super::{Contribution, Maxima, OutputShape, SweepBuf};
use crate::{Aggregation, Implication};

impl OutputShape {
    /// The exact centroid: closed-form moments, pairwise for few contributions, else over the
    /// sweep's segments.
    pub(super) fn centroid(&self, contribs: &[Contribution], buf: &mut SweepBuf) -> Option<f64> {
        // Twice the area and six times the first moment; the factors cancel below.
        let acc = self.pairwise_moments(contribs).unwrap_or_else(|| {
            let mut acc = Moments::default();
            self.sweep(contribs, buf, |x0, y0, x1, y1| acc.add(x0, y0, x1, y1));
            acc
        });
        (acc.area > 0.0).then(|| (acc.moment / (3.0 * acc.area)).clamp(self.min, self.max))
    }

    /// The exact bisector: the point that halves the area, solved on its segment.
    pub(super) fn bisector(&self, contribs: &[Contribution], buf: &mut SweepBuf) -> Option<f64> {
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

    /// The exact maxima (plateaus and peaks within 1e-12 of the height).
    pub(super) fn maxima(&self, contribs: &[Contribution], buf: &mut SweepBuf) -> Option<Maxima> {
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
            // Other implications are refused for the exact defuzzifiers at build.
            Implication::AlgebraicProduct | Implication::Other(_) => (b, c),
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
#[inline]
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Membership;
    use crate::defuzz::PlTerm;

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
