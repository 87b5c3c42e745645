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

use serde::{Deserialize, Serialize};

use crate::SimError;

/// The capability a completed task's reward is measured with (spec §7, Q6).
///
/// The default is one yardstick for every algorithm: reward sums are compared across
/// algorithms, and the fuzzy `C` of FRTA, FIA and IFIS and the linear `k` of SAL, LAL and FCFS
/// are different functions on different scales, so summing each algorithm's own capability
/// compares units, not decisions. The paper defines a robot's capability once (its Section 3,
/// the fuzzy combination of the distance to a task and the affinity used to complete it) and
/// takes "the reward of the robot ... as the capability factor with which a task is done".
/// Until 2026-12-16 the default was [`Reward::Own`]; a saved configuration without a `reward`
/// field now reads as [`Reward::Common`]. Priced by [`crate::reward::RewardMeter`].
///
/// In JSON and on the command line: `"common"` (also `"frta_capability"`, its earlier name)
/// and `"own"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Reward {
    /// One common capability for every algorithm (the default): the FRTA system
    /// (`frta_fuzzy::presets::frta`, whatever system the allocator itself uses), on the same
    /// normalised inputs (Eq. 9) at the time of the claim.
    #[default]
    #[serde(alias = "frta_capability")]
    Common,
    /// The allocator's own capability: the fuzzy `C` for FRTA, FIA and IFIS (each with its own
    /// system), the linear `k` for SAL, LAL and FCFS (the default until 2026-12-16).
    Own,
}

impl Reward {
    /// Its name on the command line and in JSON: `common` or `own`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Reward::Common => "common",
            Reward::Own => "own",
        }
    }
}

impl std::fmt::Display for Reward {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Reward {
    type Err = SimError;

    /// `common` or `own` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, SimError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "common" => Ok(Reward::Common),
            "own" => Ok(Reward::Own),
            _ => Err(SimError::InvalidParameter {
                name: "reward",
                reason: format!(
                    "'{}' is not a reward reading (expected common or own)",
                    crate::error::short(s)
                ),
            }),
        }
    }
}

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
    let eq9 = Normalised::new(cost, robot.affinity, candidates, (at, busy), |c| {
        earlier.iter().any(|p| p.task == c.id)
    })?;
    let (d_hat, q_hat) = eq9.inputs(cost, robot.affinity, task)?;
    let c = engine.eval_one(&[d_hat, q_hat])?;
    Ok(c.clamp(0.0, 1.0))
}

/// Eq. (9)'s normalisation for a robot whose next task starts at a point: the largest travel
/// distance and affinity over its candidates of non-zero affinity (those `skip` leaves), so
/// that each candidate's inputs `(d̂, q̂)` follow in constant time. The one home of the
/// yardstick's normalisation: the reward meter and the market protocols' valuations
/// ([`crate::market`]) read it.
#[derive(Debug, Clone, Copy)]
pub struct Normalised {
    at: Point,
    busy: bool,
    dmax: f64,
    qmax: f64,
}

impl Normalised {
    /// The normalisation over `candidates` (less those `skip` names) for a robot of
    /// `affinity` starting at `at`, `busy` adding the cost model's offset.
    pub(crate) fn new(
        cost: &CostModel,
        affinity: &[f64],
        candidates: &[TaskView],
        (at, busy): (Point, bool),
        skip: impl Fn(&TaskView) -> bool,
    ) -> Result<Self, AllocError> {
        // The travel distance grows with the Euclidean one (a square root, then rounding), so
        // the farthest candidate's is the largest: one distance computed, not one per candidate.
        let (mut far, mut qmax, mut any) = (0.0_f64, 0.0_f64, false);
        for c in candidates {
            let q = affinity_of(affinity, c)?;
            if q > 0.0 && !skip(c) {
                let (dx, dy) = (at.x - c.position.x, at.y - c.position.y);
                far = far.max(dx * dx + dy * dy);
                qmax = qmax.max(q);
                any = true;
            }
        }
        Ok(Self::from_extremes(
            at,
            busy,
            cost,
            any.then_some((far, qmax)),
        ))
    }

    /// The normalisation from `at` given the largest squared Euclidean distance and the
    /// largest affinity over the candidates (`None`: no candidate of non-zero affinity).
    pub(crate) fn from_extremes(
        at: Point,
        busy: bool,
        cost: &CostModel,
        extremes: Option<(f64, f64)>,
    ) -> Self {
        let (dmax, qmax) = match extremes {
            Some((far, qmax)) => (cost.distance_of(far.sqrt(), busy), qmax),
            None => (0.0, 0.0),
        };
        Normalised {
            at,
            busy,
            dmax,
            qmax,
        }
    }

    /// `(d̂, q̂)` of `task`, each clamped to `[0, 1]`.
    pub(crate) fn inputs(
        &self,
        cost: &CostModel,
        affinity: &[f64],
        task: &TaskView,
    ) -> Result<(f64, f64), AllocError> {
        let d = cost.distance(self.at, task.position, self.busy);
        let d_hat = if self.dmax > 0.0 { d / self.dmax } else { 0.0 };
        let q_hat = if self.qmax > 0.0 {
            affinity_of(affinity, task)? / self.qmax
        } else {
            0.0
        };
        Ok((d_hat.clamp(0.0, 1.0), q_hat.clamp(0.0, 1.0)))
    }
}

/// The affinity for `t`'s target type.
fn affinity_of(affinity: &[f64], t: &TaskView) -> Result<f64, AllocError> {
    // A match, not `ok_or`: the error (it owns no heap, but has drop glue) would be built and
    // dropped for every candidate.
    match affinity.get(t.target_type) {
        Some(&q) => Ok(q),
        None => Err(AllocError::UnknownTargetType {
            task: t.id,
            target_type: t.target_type,
            known: affinity.len(),
        }),
    }
}
