//! A uniform grid over the world for "points within range" queries: built by counting sort
//! (no dependency, two passes), queried by scanning the cells the range covers. With 10 000
//! robots it answers a hand-over's range query by looking at a few cells instead of every
//! robot.

use frta_alloc::Point;

/// The most cells a grid may have (the cell size grows to keep within it).
pub const MAX_GRID_CELLS: usize = 1 << 20;

/// Points bucketed by cell.
#[derive(Debug, Clone, Default)]
pub struct Grid {
    cell: f64,
    cols: usize,
    rows: usize,
    /// `start[c]..start[c + 1]` are cell `c`'s entries of `items`.
    start: Vec<u32>,
    /// Point indices, cell by cell.
    items: Vec<u32>,
    /// Each point's cell, from the last build.
    cell_of: Vec<u32>,
}

impl Grid {
    /// Rebuilds the grid over `points` (indices into it are what queries return), for a
    /// world of `width` x `height` and queries of radius about `radius`.
    pub fn build(&mut self, points: &[Point], width: f64, height: f64, radius: f64) {
        let side = width.max(height).max(1.0);
        let mut cell = radius.max(side / 1024.0).max(1e-9);
        while ((width / cell).ceil() as usize + 1)
            .saturating_mul((height / cell).ceil() as usize + 1)
            > MAX_GRID_CELLS
        {
            cell *= 2.0;
        }
        self.cell = cell;
        self.cols = (width / cell).ceil() as usize + 1;
        self.rows = (height / cell).ceil() as usize + 1;
        let cells = self.cols * self.rows;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.cell_of.clear();
        for p in points {
            let c = self.cell_index(*p);
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        self.items.clear();
        self.items.resize(points.len(), 0);
        let mut fill = self.start.clone();
        for (i, &c) in self.cell_of.iter().enumerate() {
            let at = &mut fill[c as usize];
            self.items[*at as usize] = i as u32;
            *at += 1;
        }
    }

    fn coords(&self, p: Point) -> (usize, usize) {
        let clamp = |v: f64, n: usize| ((v / self.cell).floor().max(0.0) as usize).min(n - 1);
        (clamp(p.x, self.cols), clamp(p.y, self.rows))
    }

    fn cell_index(&self, p: Point) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.cols + cx
    }

    /// Calls `f(i)` for every point `i` of the last build within `radius` of `at`.
    pub fn within(&self, points: &[Point], at: Point, radius: f64, mut f: impl FnMut(usize)) {
        if self.cols == 0 {
            return;
        }
        let lo = self.coords(Point::new(at.x - radius, at.y - radius));
        let hi = self.coords(Point::new(at.x + radius, at.y + radius));
        for cy in lo.1..=hi.1 {
            for cx in lo.0..=hi.0 {
                let c = cy * self.cols + cx;
                for &i in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                    if points[i as usize].distance(at) <= radius {
                        f(i as usize);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_points_in_range() {
        let pts: Vec<Point> = (0..500)
            .map(|k| {
                let x = f64::from((k * 37) % 100);
                let y = f64::from((k * 61) % 80);
                Point::new(x, y)
            })
            .collect();
        let mut g = Grid::default();
        for r in [0.0, 3.0, 10.0, 55.0, 500.0] {
            g.build(&pts, 100.0, 80.0, r);
            for at in [
                Point::new(0.0, 0.0),
                Point::new(50.0, 40.0),
                Point::new(99.0, 79.0),
            ] {
                let mut got = Vec::new();
                g.within(&pts, at, r, |i| got.push(i));
                got.sort_unstable();
                let want: Vec<usize> = (0..pts.len())
                    .filter(|&i| pts[i].distance(at) <= r)
                    .collect();
                assert_eq!(got, want, "radius {r} at {at:?}");
            }
        }
    }
}
