//! The exact piecewise-linear sweep over an aggregated output set.

use super::{Contribution, OutputShape};
use crate::{Aggregation, Implication};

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
                // Other implications are refused for the exact defuzzifiers at build.
                Implication::AlgebraicProduct | Implication::Other(_) => {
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
                    // `None` is refused for Mamdani outputs at build.
                    Aggregation::BoundedSum | Aggregation::None | Aggregation::Other(_) => {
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
