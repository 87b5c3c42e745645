//! Output terms as the exact sweep sees them: sorted vertices plus constant tails.

use crate::Membership;

/// An output term as the exact sweep sees it: sorted vertices plus constant tails.
#[derive(Debug, Clone)]
pub(crate) struct PlTerm {
    pub(crate) pts: Vec<(f64, f64)>,
    /// Per vertex: the slope of the segment to the next vertex and its inverse (0 for the
    /// last vertex, for jumps and for flat segments), so evaluation needs no division.
    pub(super) slopes: Vec<(f64, f64)>,
    pub(crate) left: f64,
    pub(crate) right: f64,
    /// The term as a unit trapezoid `(a, b, c, d)` (see `Trap`), for piecewise-linear shapes.
    pub(super) trap: Option<(f64, f64, f64, f64)>,
    /// Whether the vertices are the shape itself (a piecewise-linear or discrete term), not
    /// an approximation of a smooth one by knots.
    pub(super) exact: bool,
}

impl PlTerm {
    pub(crate) fn new(m: &Membership, min: f64, max: f64, knots: usize) -> Self {
        if let Membership::Discrete { points } = m
            && let (Some(first), Some(last)) = (points.first(), points.last())
        {
            let mut t = Self::with_slopes(points.clone(), first.1, last.1);
            t.exact = true;
            return t;
        }
        if let Some(v) = m.vertices() {
            let mut t = Self::with_slopes(v.pts[..v.len].to_vec(), v.left, v.right);
            t.exact = true;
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
            exact: false,
        }
    }
}
