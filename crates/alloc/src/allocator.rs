//! The `Allocator` trait and the reusable buffers it works in.

use rand_core::Rng;

use crate::{AllocError, RobotView, Selection, TaskView};

/// Reusable buffers for [`Allocator::select_into`]: pass the same one to every call and a
/// visit performs no heap allocation once the buffers have grown to the largest candidate set.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    /// Candidate indices (`J_i`, then the walking order).
    pub(crate) idx: Vec<u32>,
    /// Per candidate: travel distance `D` from the evaluation position.
    pub(crate) dist: Vec<f64>,
    /// Per candidate: capability.
    pub(crate) cap: Vec<f64>,
    /// Per candidate: the sort key (tendency or capability).
    pub(crate) key: Vec<f64>,
    /// `(key, tie-break rank, candidate)` sorted for walking.
    pub(crate) order: Vec<(f64, u64, u32)>,
    /// Per candidate: already picked on this visit.
    pub(crate) taken: Vec<bool>,
    /// Capability evaluations performed with this workspace.
    pub(crate) evaluations: u64,
    /// Indexed visits: the tasks gathered within reach, in candidate order, and their orders.
    pub(crate) local: Vec<TaskView>,
    pub(crate) local_order: Vec<u32>,
    /// Indexed visits: per order, picked on this visit; the picked orders; per type, picked.
    pub(crate) taken_order: Vec<bool>,
    pub(crate) taken_list: Vec<u32>,
    pub(crate) taken_types: Vec<u32>,
}

impl Workspace {
    /// Empty buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes room for visits over up to `candidates` tasks, so that no later visit allocates.
    pub fn reserve(&mut self, candidates: usize) {
        fn up<T>(v: &mut Vec<T>, n: usize) {
            if v.capacity() < n {
                v.reserve(n - v.len());
            }
        }
        up(&mut self.idx, candidates);
        up(&mut self.dist, candidates);
        up(&mut self.cap, candidates);
        up(&mut self.key, candidates);
        up(&mut self.order, candidates);
        up(&mut self.taken, candidates);
    }

    /// How many capability evaluations the allocators have performed with this workspace
    /// (pruning shows here: unreachable tasks are never evaluated).
    #[must_use]
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

/// A task-allocation algorithm: "this robot holds the token; which of these unallocated tasks
/// does it take now, in which order, with what capability?"
///
/// An allocator owns no loop, no clock and no token bookkeeping: the caller (a simulator, or a
/// real robot's controller) applies the selection to the token and the robot's schedule.
/// Allocators are immutable configuration, `Send + Sync`, usable as `Box<dyn Allocator>`, and
/// take all their randomness from the RNG passed in.
///
/// # Contract
///
/// Every implementation must satisfy, for every valid input (the conformance suite in
/// `frta_alloc::testing`, feature `testing`, checks them):
///
/// * picks are a subset of the candidates, without duplicates;
/// * no task with zero affinity for the robot is picked (Eq. 5);
/// * the picks' total cost is within `robot.available` (Eq. 7), each cost computed from where
///   the robot will be when it starts that task;
/// * at most [`max_picks`](Self::max_picks) picks;
/// * the same RNG state gives the same selection;
/// * [`name`](Self::name) is non-empty.
///
/// # Example: a complete toy allocator
///
/// ```
/// use frta_alloc::{Allocator, AllocError, CostModel, Pick, RobotView, Selection, TaskView, Workspace};
/// use frta_alloc::rand_core::Rng;
///
/// /// Takes the nearest task the robot can do and afford.
/// struct Nearest(CostModel);
///
/// impl Allocator for Nearest {
///     fn name(&self) -> &str {
///         "nearest"
///     }
///     fn max_picks(&self) -> Option<usize> {
///         Some(1)
///     }
///     fn select_into(
///         &self,
///         robot: &RobotView<'_>,
///         candidates: &[TaskView],
///         _rng: &mut dyn Rng,
///         _ws: &mut Workspace,
///         out: &mut Selection,
///     ) -> Result<(), AllocError> {
///         frta_alloc::validate_views(robot, candidates)?;
///         out.clear();
///         let best = candidates
///             .iter()
///             .filter(|t| robot.affinity[t.target_type] > 0.0)
///             .map(|t| {
///                 let cost = self.0.cost(robot.planned, t.position, robot.busy, robot.speed, t.execution_ticks);
///                 (cost, t)
///             })
///             .filter(|(cost, _)| *cost <= robot.available)
///             .min_by_key(|(cost, t)| (*cost, t.id));
///         if let Some((cost, t)) = best {
///             out.picks.push(Pick { task: t.id, capability: robot.affinity[t.target_type], cost });
///         }
///         Ok(())
///     }
/// }
///
/// # use frta_alloc::Point;
/// # use frta_alloc::{RobotId, TaskId};
/// let affinity = [1.0, 0.0];
/// let robot = RobotView {
///     id: RobotId(0), position: Point::new(0.0, 0.0), planned: Point::new(0.0, 0.0),
///     available: 100, busy: false, speed: 1.0, affinity: &affinity,
/// };
/// let task = |id, x, target_type| TaskView {
///     id: TaskId(id), position: Point::new(x, 0.0), target_type, execution_ticks: 10, stimulus: 0.6,
/// };
/// let tasks = [task(0, 30.0, 0), task(1, 5.0, 1), task(2, 20.0, 0)];
/// let boxed: Box<dyn Allocator> = Box::new(Nearest(CostModel::default()));
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// # use rand_chacha::rand_core::SeedableRng;
/// let s = boxed.select(&robot, &tasks, &mut rng)?;
/// assert_eq!(s.tasks().collect::<Vec<_>>(), vec![TaskId(2)]); // task 1 has zero affinity
/// # #[cfg(feature = "testing")]
/// let conforms = frta_alloc::testing::check(boxed.as_ref(), 200, 7);
/// # #[cfg(feature = "testing")]
/// conforms.expect("the toy allocator conforms");
/// # Ok::<(), AllocError>(())
/// ```
pub trait Allocator: Send + Sync {
    /// A short name (`"FRTA"`, `"SAL"`, ...), non-empty.
    fn name(&self) -> &str;

    /// The most tasks one visit may take (`None`: no limit).
    fn max_picks(&self) -> Option<usize>;

    /// Decides the visit of `robot` among `candidates` (the token's unallocated tasks, in token
    /// order), writing the picks to `out` (cleared first) and using `ws` for scratch.
    ///
    /// # Errors
    /// [`AllocError`] for views that break the model (non-finite positions, unknown target
    /// types, ...) or a failing capability system. `out` is then unspecified.
    fn select_into(
        &self,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        rng: &mut dyn Rng,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError>;

    /// [`select_into`](Self::select_into) with a spatial index of the same candidates
    /// (`index` holds exactly the tasks of `candidates`, their orders increasing along it), so
    /// that a visit looks only at the tasks within reach. The selection must equal
    /// `select_into`'s for the same RNG state; the default ignores the index. The named
    /// allocators use it whenever their configuration bounds what a robot can reach (pruning
    /// on; for costs measured from the moving plan, a speed of 1).
    ///
    /// # Errors
    /// As [`select_into`](Self::select_into); [`AllocError::InvalidParameter`] if the index
    /// does not hold as many tasks as `candidates`.
    fn select_with_index(
        &self,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        index: &crate::TaskIndex,
        rng: &mut dyn Rng,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        let _ = index;
        self.select_into(robot, candidates, rng, ws, out)
    }

    /// [`select_into`](Self::select_into) with fresh buffers.
    ///
    /// # Errors
    /// As [`select_into`](Self::select_into).
    fn select(
        &self,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        rng: &mut dyn Rng,
    ) -> Result<Selection, AllocError> {
        let mut out = Selection::new();
        self.select_into(robot, candidates, rng, &mut Workspace::new(), &mut out)?;
        Ok(out)
    }
}
