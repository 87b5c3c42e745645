//! The problem model: positions, the affinity table, robot and task views, the cost model.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

use frta_token::{RobotId, TaskId};

use crate::AllocError;

/// A point of the 2-D world, in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
}

impl Point {
    /// The point `(x, y)`.
    #[must_use]
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean distance.
    #[inline]
    #[must_use]
    pub fn distance(self, other: Point) -> f64 {
        // Not `hypot`: its overflow care costs several times a square root, and world
        // coordinates are far from overflowing.
        let (dx, dy) = (self.x - other.x, self.y - other.y);
        (dx * dx + dy * dy).sqrt()
    }

    /// Whether both coordinates are finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

/// Affinity `Q[a][y]` of AS combination `a` for target type `y` (Table 2 of the paper; spec
/// §1.3, FOUND in Schwarzrock et al.'s NetLogo model).
///
/// ```
/// use frta_alloc::AffinityTable;
/// let t = AffinityTable::paper();
/// // A robot carrying combinations 0 and 2 (spec §1.3, derived row {0,2}).
/// assert_eq!(t.robot_affinity(&[0, 2])?, vec![1.0, 0.0, 0.3, 1.0]);
/// # Ok::<(), frta_alloc::AllocError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct AffinityTable {
    rows: Vec<Vec<f64>>,
}

impl AffinityTable {
    /// Table 2 of the paper: rows a0..a3, columns y0..y3.
    #[must_use]
    pub fn paper() -> Self {
        Self {
            rows: vec![
                vec![1.0, 0.0, 0.3, 0.5],
                vec![0.0, 0.0, 1.0, 0.0],
                vec![0.2, 0.0, 0.0, 1.0],
                vec![0.0, 1.0, 0.0, 0.3],
            ],
        }
    }

    /// A validated table: at least one row and one column, rows of equal length, every entry
    /// in `[0, 1]`.
    ///
    /// # Errors
    /// [`AllocError::InvalidAffinityTable`] or [`AllocError::AffinityOutOfRange`].
    pub fn new(rows: Vec<Vec<f64>>) -> Result<Self, AllocError> {
        let cols = rows.first().map_or(0, Vec::len);
        if rows.is_empty() || cols == 0 {
            return Err(AllocError::InvalidAffinityTable(
                "it needs at least one AS combination and one target type".into(),
            ));
        }
        for (r, row) in rows.iter().enumerate() {
            if row.len() != cols {
                return Err(AllocError::InvalidAffinityTable(format!(
                    "row {r} has {} entries, row 0 has {cols}",
                    row.len()
                )));
            }
            for (c, &v) in row.iter().enumerate() {
                if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                    return Err(AllocError::AffinityOutOfRange {
                        row: r,
                        col: c,
                        value: v,
                    });
                }
            }
        }
        Ok(Self { rows })
    }

    /// Number of AS combinations (rows).
    #[must_use]
    pub fn combinations(&self) -> usize {
        self.rows.len()
    }

    /// Number of target types (columns).
    #[must_use]
    pub fn target_types(&self) -> usize {
        self.rows[0].len()
    }

    /// `Q[a][y]`, if both exist.
    #[must_use]
    pub fn get(&self, a: usize, y: usize) -> Option<f64> {
        self.rows.get(a).and_then(|r| r.get(y)).copied()
    }

    /// The rows.
    #[must_use]
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// A robot's affinity per target type: `q_y = max over its combinations a of Q[a][y]`
    /// (Eq. 2).
    ///
    /// # Errors
    /// [`AllocError::NoCombination`], [`AllocError::UnknownCombination`].
    pub fn robot_affinity(&self, combinations: &[usize]) -> Result<Vec<f64>, AllocError> {
        if combinations.is_empty() {
            return Err(AllocError::NoCombination);
        }
        let mut q = vec![0.0_f64; self.target_types()];
        for &a in combinations {
            let row = self.rows.get(a).ok_or(AllocError::UnknownCombination(a))?;
            for (qy, &v) in q.iter_mut().zip(row) {
                *qy = qy.max(v);
            }
        }
        Ok(q)
    }
}

#[cfg(feature = "nalgebra")]
impl From<nalgebra::Point2<f64>> for Point {
    fn from(p: nalgebra::Point2<f64>) -> Self {
        Point::new(p.x, p.y)
    }
}

#[cfg(feature = "nalgebra")]
impl From<Point> for nalgebra::Point2<f64> {
    fn from(p: Point) -> Self {
        nalgebra::Point2::new(p.x, p.y)
    }
}

/// The robot holding the token, as an allocator sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotView<'a> {
    /// Its id.
    pub id: RobotId,
    /// Where it is now.
    pub position: Point,
    /// Where it will be after its last scheduled task (its position if it has none).
    pub planned: Point,
    /// Resource it can still commit: resource minus committed resource, in ticks.
    pub available: u32,
    /// Whether it has a current or scheduled task (adds the busy offset of the cost model).
    pub busy: bool,
    /// Its speed `v` in pixels per tick (1 for every robot of the paper): travel takes
    /// `ceil(D / v)` ticks of its resource.
    pub speed: f64,
    /// Its affinity per target type (Eq. 2), e.g. from [`AffinityTable::robot_affinity`].
    pub affinity: &'a [f64],
}

/// An unallocated task, as an allocator sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct TaskView {
    /// Its id.
    pub id: TaskId,
    /// Where it is.
    pub position: Point,
    /// Its target type (column of the affinity table).
    pub target_type: usize,
    /// Execution time `E_j`, in ticks.
    pub execution_ticks: u32,
    /// Stimulus `s_j` of the response threshold model.
    pub stimulus: f64,
}

/// The resource-cost model of Eq. (4): `r = D / v + E`, with the travel distance `D` measured
/// from the robot's planned position and `v` the robot's own speed ([`RobotView::speed`]).
///
/// Following Schwarzrock et al.'s code (spec §2(4), FOUND), `D = round_half_up(distance)` plus a
/// turn tick, plus one more tick when the robot already has a current or scheduled task; these
/// offsets are on by default for every algorithm, for fairness.
///
/// ```
/// use frta_alloc::{CostModel, Point};
/// let c = CostModel::default();
/// // 3-4-5 triangle: D = 5 + 1 (turn) + 1 (busy) = 7; r = 7 + 10 at speed 1.
/// assert_eq!(c.travel(Point::new(0.0, 0.0), Point::new(3.0, 4.0), true, 1.0), 7);
/// assert_eq!(c.cost(Point::new(0.0, 0.0), Point::new(3.0, 4.0), true, 1.0, 10), 17);
/// // A robot twice as fast: ceil(7 / 2) = 4 ticks of travel.
/// assert_eq!(c.cost(Point::new(0.0, 0.0), Point::new(3.0, 4.0), true, 2.0, 10), 14);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct CostModel {
    /// Ticks added for turning towards a task (1 in \[48\]; 0 turns the offset off).
    pub turn_ticks: u32,
    /// Ticks added when the robot already has a current or scheduled task (1 in \[48\]).
    pub busy_ticks: u32,
}

impl Default for CostModel {
    fn default() -> Self {
        Self {
            turn_ticks: 1,
            busy_ticks: 1,
        }
    }
}

impl CostModel {
    /// The model without the \[48\] offsets: `D = round_half_up(distance)`.
    #[must_use]
    pub fn without_offsets() -> Self {
        Self {
            turn_ticks: 0,
            busy_ticks: 0,
        }
    }

    /// The travel distance `D` in pixels, offsets included.
    #[inline]
    #[must_use]
    pub fn distance(&self, from: Point, to: Point, busy: bool) -> f64 {
        self.distance_of(from.distance(to), busy)
    }

    /// [`distance`](Self::distance) for a Euclidean distance `e` already computed.
    #[inline]
    #[must_use]
    pub fn distance_of(&self, e: f64, busy: bool) -> f64 {
        // Round half up; distances are finite and non-negative, so truncation is floor (and
        // avoids a libm call on baseline x86-64).
        ((e + 0.5) as u64) as f64
            + f64::from(self.turn_ticks)
            + if busy {
                f64::from(self.busy_ticks)
            } else {
                0.0
            }
    }

    /// Travel ticks `ceil(D / v)` at speed `v` (pixels per tick, finite and > 0).
    #[inline]
    #[must_use]
    pub fn travel(&self, from: Point, to: Point, busy: bool, speed: f64) -> u32 {
        ticks(self.distance(from, to, busy) / speed)
    }

    /// `ceil(D / v) + E` for a travel distance `D` already computed by
    /// [`distance`](Self::distance).
    #[inline]
    #[must_use]
    pub fn cost_from_distance(&self, d: f64, speed: f64, execution_ticks: u32) -> u32 {
        ticks(d / speed).saturating_add(execution_ticks)
    }

    /// The resource needed `r = ceil(D / v) + E` (Eq. 4), in ticks.
    #[inline]
    #[must_use]
    pub fn cost(
        &self,
        from: Point,
        to: Point,
        busy: bool,
        speed: f64,
        execution_ticks: u32,
    ) -> u32 {
        self.travel(from, to, busy, speed)
            .saturating_add(execution_ticks)
    }

    /// Algorithm 1 line 15: whether the robot can still afford some candidate with non-zero
    /// affinity, `D + E < available` (strict, as in \[48\]). A robot for which this is false is
    /// marked unavailable in the token.
    #[must_use]
    pub fn any_affordable(&self, robot: &RobotView<'_>, candidates: &[TaskView]) -> bool {
        candidates.iter().any(|t| {
            robot.affinity.get(t.target_type).copied().unwrap_or(0.0) > 0.0
                && self.cost(
                    robot.planned,
                    t.position,
                    robot.busy,
                    robot.speed,
                    t.execution_ticks,
                ) < robot.available
        })
    }
}

#[inline]
fn ticks(x: f64) -> u32 {
    // Distances are finite and non-negative here; saturate rather than wrap on absurd worlds.
    if x >= f64::from(u32::MAX) {
        return u32::MAX;
    }
    if x <= 0.0 {
        return 0;
    }
    // Ceiling without a libm call (baseline x86-64 has no rounding instruction).
    let t = x as u32;
    if f64::from(t) < x { t + 1 } else { t }
}

/// Checks that the views respect the model; run by every allocator before deciding.
///
/// # Errors
/// [`AllocError::NonFinitePosition`], [`AllocError::RobotAffinityOutOfRange`] (a robot affinity
/// outside `[0, 1]`, reported with `row: usize::MAX`), [`AllocError::UnknownTargetType`],
/// [`AllocError::InvalidStimulus`], [`AllocError::DuplicateCandidate`] (the latter only checked
/// for up to 16 candidates, where it is cheap; larger sets come from the token, which cannot
/// hold duplicates and refuses a claim that repeats a task).
pub fn validate_views(robot: &RobotView<'_>, candidates: &[TaskView]) -> Result<(), AllocError> {
    for (what, p) in [
        ("robot", robot.position),
        ("robot's planned", robot.planned),
    ] {
        if !p.is_finite() {
            return Err(AllocError::NonFinitePosition {
                what: what.into(),
                x: p.x,
                y: p.y,
            });
        }
    }
    if !(robot.speed.is_finite() && robot.speed > 0.0) {
        return Err(AllocError::InvalidParameter {
            name: "speed",
            reason: format!(
                "the robot's speed must be finite and > 0, got {}",
                robot.speed
            ),
        });
    }
    for (y, &q) in robot.affinity.iter().enumerate() {
        if !(q.is_finite() && (0.0..=1.0).contains(&q)) {
            return Err(AllocError::RobotAffinityOutOfRange {
                target_type: y,
                value: q,
            });
        }
    }
    for t in candidates {
        if !t.position.is_finite() {
            return Err(AllocError::NonFinitePosition {
                what: t.id.to_string(),
                x: t.position.x,
                y: t.position.y,
            });
        }
        if t.target_type >= robot.affinity.len() {
            return Err(AllocError::UnknownTargetType {
                task: t.id,
                target_type: t.target_type,
                known: robot.affinity.len(),
            });
        }
        if !(t.stimulus.is_finite() && t.stimulus >= 0.0) {
            return Err(AllocError::InvalidStimulus {
                task: t.id,
                value: t.stimulus,
            });
        }
    }
    if candidates.len() <= 16 {
        for (k, t) in candidates.iter().enumerate() {
            if candidates[..k].iter().any(|u| u.id == t.id) {
                return Err(AllocError::DuplicateCandidate(t.id));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_round_half_up_and_add_offsets() {
        let c = CostModel::default();
        let o = Point::new(0.0, 0.0);
        assert_eq!(c.distance(o, Point::new(2.5, 0.0), false), 4.0); // round(2.5) = 3, + turn
        assert_eq!(c.distance(o, Point::new(2.49, 0.0), false), 3.0);
        assert_eq!(c.distance(o, o, false), 1.0);
        assert_eq!(
            CostModel::without_offsets().distance(o, Point::new(2.5, 0.0), true),
            3.0
        );
        assert_eq!(c.travel(o, Point::new(4.0, 0.0), false, 2.0), 3); // ceil(5 / 2)
    }

    #[test]
    fn paper_table_rows_combine_by_max() {
        let t = AffinityTable::paper();
        assert_eq!(
            t.robot_affinity(&[1, 3]).expect("known"),
            vec![0.0, 1.0, 1.0, 0.3]
        );
        assert_eq!(
            t.robot_affinity(&[2, 3]).expect("known"),
            vec![0.2, 1.0, 0.0, 1.0]
        );
        assert_eq!((t.combinations(), t.target_types()), (4, 4));
    }
}
