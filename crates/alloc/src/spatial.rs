//! A uniform grid over the unallocated tasks, kept by the caller across visits, so that a
//! visit looks only at the tasks within the robot's reach instead of scanning all of them.

use crate::{AllocError, CostModel, Point, RobotView, TaskView};

/// The most tasks a [`TaskIndex`] holds (entries are addressed by a `u32` order).
pub const MAX_INDEXED_TASKS: usize = 1 << 28;

/// The most grid cells a [`TaskIndex`] has.
pub const MAX_INDEX_CELLS: usize = 1 << 22;

const NONE: u32 = u32::MAX;

/// The unallocated tasks of a world, in a uniform grid, each with its *order*: its place in
/// the candidate list (the token's order), which the allocators keep for ties and walks.
///
/// An allocator given an index ([`crate::Allocator::select_with_index`]) gathers only the
/// tasks within the robot's reach, and reads the normalisation of Eq. (9) (the farthest task
/// of `J_i`, the largest affinity) from the grid and its per-type counts, so a visit costs the
/// tasks in reach plus one pass over the cells, not one pass over the tasks. The selection is
/// the one the candidate list gives, draw for draw (the draws are keyed by task): the caller
/// keeps the index equal to the candidate list (same tasks, orders increasing along it).
///
/// ```
/// use frta_alloc::{Allocator, Frta, Point, RobotView, TaskId, TaskIndex, TaskView, Workspace, Selection};
/// use rand_chacha::{ChaCha8Rng, rand_core::SeedableRng};
///
/// let tasks: Vec<TaskView> = (0..200)
///     .map(|k| TaskView {
///         id: TaskId(k),
///         position: Point::new(f64::from(k % 20) * 37.0, f64::from(k / 20) * 71.0),
///         target_type: (k % 4) as usize,
///         execution_ticks: 10,
///         stimulus: 0.6,
///     })
///     .collect();
/// let mut index = TaskIndex::new(750.0, 750.0, tasks.len())?;
/// for (order, t) in tasks.iter().enumerate() {
///     index.insert(order as u32, *t)?;
/// }
/// let affinity = [1.0, 0.0, 0.3, 1.0];
/// let robot = RobotView {
///     id: frta_alloc::RobotId(1),
///     position: Point::new(300.0, 300.0),
///     planned: Point::new(300.0, 300.0),
///     busy: false,
///     available: 150,
///     affinity: &affinity,
///     speed: 1.0,
/// };
/// let frta = Frta::new();
/// let (mut ws, mut a, mut b) = (Workspace::new(), Selection::new(), Selection::new());
/// frta.select_into(&robot, &tasks, &mut ChaCha8Rng::seed_from_u64(3), &mut ws, &mut a)?;
/// frta.select_with_index(&robot, &tasks, &index, &mut ChaCha8Rng::seed_from_u64(3), &mut ws, &mut b)?;
/// assert_eq!(a, b); // the same picks, capabilities and costs
/// # Ok::<(), frta_alloc::AllocError>(())
/// ```
#[derive(Debug, Clone)]
pub struct TaskIndex {
    width: f64,
    height: f64,
    cell: f64,
    cols: usize,
    rows: usize,
    cells: Vec<Vec<(u32, TaskView)>>,
    /// Per order: the cell holding it, or `NONE`.
    slot: Vec<u32>,
    /// Per target type: tasks held.
    counts: Vec<u32>,
    len: usize,
}

impl TaskIndex {
    /// An empty index over the world `[0, width] x [0, height]`, its cells sized for about
    /// four of `expected` tasks each.
    ///
    /// # Errors
    /// [`AllocError::InvalidParameter`] for a non-finite or non-positive size.
    pub fn new(width: f64, height: f64, expected: usize) -> Result<Self, AllocError> {
        if !(width.is_finite() && height.is_finite() && width > 0.0 && height > 0.0) {
            return Err(AllocError::InvalidParameter {
                name: "world",
                reason: format!("the index's world must be finite and > 0, got {width} x {height}"),
            });
        }
        let cells = (expected / 4).clamp(1, MAX_INDEX_CELLS) as f64;
        let cell = (width * height / cells)
            .sqrt()
            .max(width.max(height) / 4096.0);
        let cols = ((width / cell).ceil() as usize).max(1);
        let rows = ((height / cell).ceil() as usize).max(1);
        Ok(TaskIndex {
            width,
            height,
            cell,
            cols,
            rows,
            cells: vec![Vec::new(); cols * rows],
            slot: Vec::new(),
            counts: Vec::new(),
            len: 0,
        })
    }

    fn cell_of(&self, p: Point) -> usize {
        let c = ((p.x / self.cell) as usize).min(self.cols - 1);
        let r = ((p.y / self.cell) as usize).min(self.rows - 1);
        r * self.cols + c
    }

    /// Adds task `task` with candidate order `order`.
    ///
    /// # Errors
    /// [`AllocError::InvalidParameter`] if `order` is already held or past
    /// [`MAX_INDEXED_TASKS`], or the task lies outside the world (or is not finite).
    pub fn insert(&mut self, order: u32, task: TaskView) -> Result<(), AllocError> {
        let bad = |reason: String| AllocError::InvalidParameter {
            name: "task index",
            reason,
        };
        let o = order as usize;
        if o >= MAX_INDEXED_TASKS {
            return Err(bad(format!("order {order} is past {MAX_INDEXED_TASKS}")));
        }
        let p = task.position;
        if !(p.is_finite()
            && (0.0..=self.width).contains(&p.x)
            && (0.0..=self.height).contains(&p.y))
        {
            return Err(bad(format!(
                "{} at ({}, {}) is outside the world",
                task.id, p.x, p.y
            )));
        }
        if self.slot.get(o).is_some_and(|s| *s != NONE) {
            return Err(bad(format!("order {order} is already held")));
        }
        if self.slot.len() <= o {
            self.slot.resize(o + 1, NONE);
        }
        if self.counts.len() <= task.target_type {
            self.counts.resize(task.target_type + 1, 0);
        }
        let c = self.cell_of(p);
        self.cells[c].push((order, task));
        self.slot[o] = c as u32;
        self.counts[task.target_type] += 1;
        self.len += 1;
        Ok(())
    }

    /// Removes the task with order `order`; returns it, or `None` if it was not held.
    pub fn remove(&mut self, order: u32) -> Option<TaskView> {
        let c = *self.slot.get(order as usize)?;
        if c == NONE {
            return None;
        }
        let cell = &mut self.cells[c as usize];
        let at = cell.iter().position(|e| e.0 == order)?;
        let (_, task) = cell.swap_remove(at);
        self.slot[order as usize] = NONE;
        self.counts[task.target_type] -= 1;
        self.len -= 1;
        Some(task)
    }

    /// Removes every task.
    pub fn clear(&mut self) {
        for c in &mut self.cells {
            c.clear();
        }
        self.slot.clear();
        self.counts.iter_mut().for_each(|n| *n = 0);
        self.len = 0;
    }

    /// Tasks held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no task is held.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Tasks held of target type `y`.
    #[must_use]
    pub fn count(&self, y: usize) -> u32 {
        self.counts.get(y).copied().unwrap_or(0)
    }

    /// One past the largest target type ever held.
    #[must_use]
    pub fn types(&self) -> usize {
        self.counts.len()
    }

    /// One past the largest order ever held (the size of a bitmap over orders).
    #[must_use]
    pub fn order_bound(&self) -> usize {
        self.slot.len()
    }

    /// The cells overlapping the disc of `radius` around `at`, as column and row ranges.
    fn span(&self, at: Point, radius: f64) -> (usize, usize, usize, usize) {
        let lo =
            |v: f64, n: usize| (((v - radius) / self.cell).floor().max(0.0) as usize).min(n - 1);
        let hi =
            |v: f64, n: usize| (((v + radius) / self.cell).floor().max(0.0) as usize).min(n - 1);
        (
            lo(at.x, self.cols),
            hi(at.x, self.cols),
            lo(at.y, self.rows),
            hi(at.y, self.rows),
        )
    }

    /// Calls `f` with every task within `radius` of `at` (Euclidean, [`Point::distance`]).
    pub fn within(&self, at: Point, radius: f64, mut f: impl FnMut(u32, &TaskView)) {
        if radius.is_nan() || radius < 0.0 {
            return;
        }
        let (c0, c1, r0, r1) = self.span(at, radius);
        for r in r0..=r1 {
            for c in c0..=c1 {
                for (order, t) in &self.cells[r * self.cols + c] {
                    if at.distance(t.position) <= radius {
                        f(*order, t);
                    }
                }
            }
        }
    }

    /// The largest [`Point::distance`] from `at` to a task that `accept` keeps, if any.
    pub fn farthest(&self, at: Point, accept: impl Fn(u32, &TaskView) -> bool) -> Option<f64> {
        let mut best: Option<f64> = None;
        // Cells whose farthest corner cannot beat the best so far are skipped; start with the
        // four corner cells, where the farthest task usually is.
        let corners = [
            0,
            self.cols - 1,
            (self.rows - 1) * self.cols,
            self.rows * self.cols - 1,
        ];
        let scan = |k: usize, best: &mut Option<f64>| {
            let (c, r) = (k % self.cols, k / self.cols);
            let (x0, y0) = (c as f64 * self.cell, r as f64 * self.cell);
            let dx = (at.x - x0).abs().max((at.x - x0 - self.cell).abs());
            let dy = (at.y - y0).abs().max((at.y - y0 - self.cell).abs());
            if best.is_some_and(|b| (dx * dx + dy * dy).sqrt() * (1.0 + 1e-12) < b) {
                return;
            }
            for (order, t) in &self.cells[k] {
                let d = at.distance(t.position);
                if best.is_none_or(|b| d > b) && accept(*order, t) {
                    *best = Some(d);
                }
            }
        };
        for k in corners {
            scan(k, &mut best);
        }
        for k in 0..self.cells.len() {
            if !corners.contains(&k) {
                scan(k, &mut best);
            }
        }
        best
    }

    /// [`CostModel::any_affordable`] over the held tasks: whether `robot` can still afford a
    /// task with non-zero affinity (looking only within its reach).
    #[must_use]
    pub fn any_affordable(&self, cost: &CostModel, robot: &RobotView<'_>) -> bool {
        let Some(radius) = reach(robot.available, robot.speed) else {
            return false;
        };
        let mut any = false;
        self.within(robot.planned, radius, |_, t| {
            any = any
                || (robot.affinity.get(t.target_type).copied().unwrap_or(0.0) > 0.0
                    && cost.cost(
                        robot.planned,
                        t.position,
                        robot.busy,
                        robot.speed,
                        t.execution_ticks,
                    ) < robot.available);
        });
        any
    }
}

/// The Euclidean distance beyond which a task costs more than `avail` ticks (plus two of
/// margin) at `speed`: its travel alone, `ceil((round(d) + offsets) / speed)`, exceeds it. `None`
/// for a speed that is not finite and positive.
pub(crate) fn reach(avail: u32, speed: f64) -> Option<f64> {
    (speed.is_finite() && speed > 0.0).then(|| (f64::from(avail) + 3.0) * speed + 1.0)
}
