//! The reward of a claimed task (spec §7, Q6): what a completed task adds to the run's reward
//! sum, on the reading [`Reward`] names.
//!
//! By default every algorithm's claims are measured on one yardstick, the FRTA system's
//! capability `C` ([`frta_fuzzy::presets::frta`]) on Eq. (9)'s normalised inputs at the time
//! of the claim, so that reward sums compare decisions rather than the units of each
//! algorithm's own capability. [`Reward::Own`] keeps each allocator's own capability (the
//! fuzzy `C` for FRTA, FIA and IFIS, the linear `k` for SAL, LAL and FCFS).
//!
//! The simulator's visit and a networked robot's visit both price their claims here, so the
//! two compute the same rewards bit for bit.
//!
//! ```
//! use frta_alloc::{CostModel, Pick, Point, RobotId, RobotView, Selection, TaskId, TaskView};
//! use frta_sim::{Reward, reward::RewardMeter};
//!
//! let affinity = [0.9, 0.3];
//! let robot = RobotView {
//!     id: RobotId(0),
//!     position: Point::new(0.0, 0.0),
//!     planned: Point::new(0.0, 0.0),
//!     available: 1_000,
//!     busy: false,
//!     speed: 1.0,
//!     affinity: &affinity,
//! };
//! let task = |id, x, target_type| TaskView {
//!     id: TaskId(id),
//!     position: Point::new(x, 0.0),
//!     target_type,
//!     execution_ticks: 10,
//!     stimulus: 0.8,
//! };
//! let candidates = [task(1, 30.0, 0), task(2, 60.0, 1)];
//! let mut selection = Selection::new();
//! selection.picks.push(Pick { task: TaskId(2), capability: 0.1, cost: 70 });
//!
//! let mut rewards = Vec::new();
//! RewardMeter::new(Reward::Own).rewards(&CostModel::default(), &robot, &candidates, &selection, &mut rewards)?;
//! assert_eq!(rewards, [0.1]);
//! RewardMeter::new(Reward::Common).rewards(&CostModel::default(), &robot, &candidates, &selection, &mut rewards)?;
//! assert!(rewards[0] > 0.0 && rewards[0] <= 1.0 && rewards[0] != 0.1);
//! # Ok::<(), frta_alloc::AllocError>(())
//! ```

use frta_alloc::{AllocError, CostModel, Point, RobotView, Selection, TaskView};
use frta_fuzzy::Engine;

use crate::Reward;

/// Prices a visit's claims on the reading of a [`Reward`].
#[derive(Debug, Clone)]
pub struct RewardMeter {
    /// The yardstick of [`Reward::Common`]; `None` for [`Reward::Own`].
    yardstick: Option<Engine>,
}

impl RewardMeter {
    /// The meter of `reading`: for [`Reward::Common`] it holds the FRTA system
    /// ([`frta_fuzzy::presets::frta`]), the one yardstick whatever system an allocator uses.
    #[must_use]
    pub fn new(reading: Reward) -> Self {
        RewardMeter {
            yardstick: (reading == Reward::Common).then(frta_fuzzy::presets::frta),
        }
    }

    /// The rewards of `selection`'s picks, in its order, into `out` (cleared first): each
    /// pick's own capability, or the yardstick's `C` of the pick for `robot` (as it stood
    /// before the visit's claims) from where it will start the pick (the previous pick's task,
    /// busy, after the first), over the `candidates` of the visit it could still take then.
    ///
    /// # Errors
    /// [`AllocError::InvalidParameter`] for a pick that is not among `candidates`;
    /// [`AllocError::Fuzzy`] if the yardstick fails to evaluate.
    pub fn rewards(
        &self,
        cost: &CostModel,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        selection: &Selection,
        out: &mut Vec<f64>,
    ) -> Result<(), AllocError> {
        out.clear();
        let Some(engine) = &self.yardstick else {
            out.extend(selection.picks.iter().map(|p| p.capability));
            return Ok(());
        };
        let mut start = (robot.planned, robot.busy);
        for (i, pick) in selection.picks.iter().enumerate() {
            let task = candidates
                .iter()
                .find(|c| c.id == pick.task)
                .ok_or_else(|| AllocError::InvalidParameter {
                    name: "selection",
                    reason: format!("{} is not among the visit's candidates", pick.task),
                })?;
            let earlier = &selection.picks[..i];
            out.push(common_capability(
                engine, cost, robot, candidates, earlier, task, start,
            )?);
            start = (task.position, true);
        }
        Ok(())
    }
}

/// The yardstick's `C` of `task` for `robot` starting at `at` (`busy` adding the cost
/// model's offset), on Eq. (9)'s normalisation over the candidates with non-zero affinity
/// that are not among the `earlier` picks of the visit.
fn common_capability(
    engine: &Engine,
    cost: &CostModel,
    robot: &RobotView<'_>,
    candidates: &[TaskView],
    earlier: &[frta_alloc::Pick],
    task: &TaskView,
    (at, busy): (Point, bool),
) -> Result<f64, AllocError> {
    // A match, not `ok_or`: the error (it owns no heap, but has drop glue) would be built and
    // dropped for every candidate.
    let affinity = |t: &TaskView| match robot.affinity.get(t.target_type) {
        Some(&q) => Ok(q),
        None => Err(AllocError::UnknownTargetType {
            task: t.id,
            target_type: t.target_type,
            known: robot.affinity.len(),
        }),
    };
    // The travel distance grows with the Euclidean one (a square root, then rounding), so
    // the farthest candidate's is the largest: one distance computed, not one per candidate.
    let (mut far, mut qmax, mut any) = (0.0_f64, 0.0_f64, false);
    for c in candidates {
        let q = affinity(c)?;
        if q > 0.0 && !earlier.iter().any(|p| p.task == c.id) {
            let (dx, dy) = (at.x - c.position.x, at.y - c.position.y);
            far = far.max(dx * dx + dy * dy);
            qmax = qmax.max(q);
            any = true;
        }
    }
    let dmax = if any {
        cost.distance_of(far.sqrt(), busy)
    } else {
        0.0
    };
    let d = cost.distance(at, task.position, busy);
    let d_hat = if dmax > 0.0 { d / dmax } else { 0.0 };
    let q_hat = if qmax > 0.0 {
        affinity(task)? / qmax
    } else {
        0.0
    };
    let c = engine.eval_one(&[d_hat.clamp(0.0, 1.0), q_hat.clamp(0.0, 1.0)])?;
    Ok(c.clamp(0.0, 1.0))
}
