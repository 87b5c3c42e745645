//! A token visit (Algorithm 1 lines 5-19), written once for every robot that makes one: the
//! simulator's [`World`](crate::World) and a robot process (`frta-net`'s brain).
//!
//! The holder's allocator chooses among the token's unallocated tasks ([`Candidates`], kept in
//! step with the token), the token records the claims, the [`RewardMeter`] prices them, the
//! robot takes them ([`Claimant`]), and the visit ends with Algorithm 1 line 15's test: can
//! the robot, with its new schedule, still afford any unallocated task?
//!
//! ```
//! use frta_alloc::{Pick, RobotView, TaskView};
//! use frta_sim::visit::{Candidates, Claimant, TaskIds, Visitor};
//! use frta_sim::{Job, RobotState, Scenario, SimConfig};
//! use frta_token::{MissionToken, RobotId, TaskId};
//!
//! /// A robot that keeps its own tasks (a real robot would queue navigation goals).
//! struct Mine<'a> {
//!     state: RobotState,
//!     tasks: &'a [TaskView],
//!     ids: &'a TaskIds,
//! }
//! impl Claimant for Mine<'_> {
//!     fn view(&self) -> RobotView<'_> {
//!         self.state.view(self.tasks)
//!     }
//!     fn take(&mut self, pick: &Pick, reward: f64) -> Result<(), frta_sim::SimError> {
//!         let task = self.ids.index(pick.task)?;
//!         self.state.take(Job { task, capability: reward, cost: pick.cost });
//!         Ok(())
//!     }
//! }
//!
//! let scenario = Scenario::paper_instance(1)?;
//! let tasks: Vec<TaskView> = scenario.tasks.iter().map(|t| t.view()).collect();
//! let ids = TaskIds::new(&tasks);
//! let spec = &scenario.robots[0];
//! let affinity = scenario.affinity.robot_affinity(&spec.as_combinations)?;
//! let state = RobotState::starting(spec, affinity, scenario.mission_ticks, 0.0);
//! let mut robot = Mine { state, tasks: &tasks, ids: &ids };
//!
//! let config = SimConfig::default();
//! let mut token = MissionToken::new(
//!     scenario.robots.iter().map(|r| RobotId(r.id)),
//!     tasks.iter().map(|t| t.id),
//! )?;
//! token.issue(RobotId(spec.id))?;
//! let mut candidates = Candidates::new(&config, scenario.world, (0..tasks.len()).collect())?;
//! let mut visitor = Visitor::new(&config);
//! let mut rng = frta_sim::rng::stream(7, frta_sim::rng::Stream::Allocation);
//! let frta = frta_alloc::Frta::new();
//! let available = visitor.visit(&frta, &mut token, &mut candidates, &tasks, &mut robot, &mut rng)?;
//! assert!(!visitor.selection().is_empty());
//! assert!(token.visit_done());
//! assert_eq!(candidates.views().len(), token.num_unallocated());
//! assert_eq!(robot.state.schedule.len(), visitor.selection().len());
//! # let _ = available;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::time::Instant;

use frta_alloc::{
    Allocator, CostModel, Pick, RobotView, Selection, TaskIndex, TaskView, Workspace,
};
use frta_token::{MissionToken, RobotId, TaskId};
use rand_chacha::ChaCha8Rng;

use crate::ids::IdIndex;
use crate::reward::RewardMeter;
use crate::{SimConfig, SimError, WorldSize};

/// The robot that visits, as the visit needs it: its view (before and after its claims), and
/// the claims it takes on.
pub trait Claimant {
    /// The robot as its allocator sees it.
    fn view(&self) -> RobotView<'_>;

    /// Takes `pick` on, with its `reward` (the visit's pricing of it): it goes there and
    /// executes it, and the pick's cost is committed.
    ///
    /// # Errors
    /// Whatever the robot's side refuses, typically a task it does not know.
    fn take(&mut self, pick: &Pick, reward: f64) -> Result<(), SimError>;
}

/// The index of each task id among a mission's tasks (ids need not be `0..m`).
#[derive(Debug, Clone, Default)]
pub struct TaskIds {
    ids: IdIndex,
}

impl TaskIds {
    /// The index of `tasks`, by their position in the slice.
    #[must_use]
    pub fn new(tasks: &[TaskView]) -> Self {
        TaskIds {
            ids: IdIndex::new(tasks.iter().map(|t| t.id.0)),
        }
    }

    /// The index of task `id`, if it is one of the mission's.
    #[must_use]
    pub fn get(&self, id: TaskId) -> Option<usize> {
        self.ids.get(id.0)
    }

    /// The index of task `id`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a task that is not the mission's.
    pub fn index(&self, id: TaskId) -> Result<usize, SimError> {
        self.get(id).ok_or_else(|| SimError::InvalidParameter {
            name: "task",
            reason: format!("{id} is not in the scenario"),
        })
    }
}

/// The token's unallocated tasks, in token order, as allocators see them, with a spatial
/// index when the configuration asks for one ([`crate::TaskIndexing`]).
///
/// This is the one home of the candidate list and of its staleness: a visit keeps it in step
/// with the claims it makes; anything else that changes the token's unallocated tasks
/// (releases, arrivals, expiries, a token received from elsewhere) calls
/// [`invalidate`](Self::invalidate), and the next visit rebuilds it from the token.
#[derive(Debug, Clone)]
pub struct Candidates {
    views: Vec<TaskView>,
    /// Their token positions (the index's orders).
    positions: Vec<u32>,
    /// The task (index into the mission's tasks) at each token position.
    of_position: Vec<usize>,
    index: Option<TaskIndex>,
    stale: bool,
}

impl Candidates {
    /// The candidates of a world of `world`'s size under `config`, whose token holds at
    /// position `p` the task of index `of_position[p]` (more join with
    /// [`push_position`](Self::push_position)). Stale until the first visit.
    ///
    /// # Errors
    /// [`SimError::Alloc`] for a world the spatial index refuses.
    pub fn new(
        config: &SimConfig,
        world: WorldSize,
        of_position: Vec<usize>,
    ) -> Result<Self, SimError> {
        let m = of_position.len();
        let index = if config.task_index.applies(m) {
            Some(TaskIndex::new(world.width, world.height, m)?)
        } else {
            None
        };
        Ok(Candidates {
            views: Vec::with_capacity(m),
            positions: Vec::with_capacity(m),
            of_position,
            index,
            stale: true,
        })
    }

    /// The token's unallocated tasks may have changed otherwise than by a visit: rebuild
    /// before the next.
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// A task joined the token at the next position: the task of index `task`.
    pub fn push_position(&mut self, task: usize) {
        self.of_position.push(task);
        self.stale = true;
    }

    /// The task at each token position.
    #[must_use]
    pub fn of_position(&self) -> &[usize] {
        &self.of_position
    }

    /// The candidates as of the last visit (stale ones included).
    #[must_use]
    pub fn views(&self) -> &[TaskView] {
        &self.views
    }

    /// Rebuilt from `token` if stale; `tasks` are the mission's, by index.
    fn refresh(&mut self, token: &MissionToken, tasks: &[TaskView]) -> Result<(), SimError> {
        if !self.stale {
            return Ok(());
        }
        self.views.clear();
        self.positions.clear();
        for p in token.unallocated_positions() {
            let view = self
                .of_position
                .get(p)
                .and_then(|&k| tasks.get(k))
                .filter(|v| v.id == token.tasks()[p])
                .ok_or_else(|| SimError::InvalidParameter {
                    name: "token",
                    reason: format!("its task at position {p} is not the mission's"),
                })?;
            self.views.push(*view);
            self.positions.push(p as u32);
        }
        if let Some(index) = &mut self.index {
            index.clear();
            for (&p, t) in self.positions.iter().zip(&self.views) {
                index.insert(p, *t)?;
            }
        }
        self.stale = false;
        Ok(())
    }

    /// The allocator's choice for `robot` over the candidates, into `selection`.
    fn select(
        &self,
        allocator: &dyn Allocator,
        robot: &RobotView<'_>,
        rng: &mut ChaCha8Rng,
        ws: &mut Workspace,
        selection: &mut Selection,
    ) -> Result<(), SimError> {
        match &self.index {
            Some(index) => {
                allocator.select_with_index(robot, &self.views, index, rng, ws, selection)?;
            }
            None => allocator.select_into(robot, &self.views, rng, ws, selection)?,
        }
        Ok(())
    }

    /// Drops the selection's picks (just claimed), keeping the others' order. A visit picks
    /// few tasks (at most two in the paper), so each is found and removed on its own: a
    /// search and a move of the tail, cheaper than filtering the whole list.
    fn drop_claimed(&mut self, selection: &Selection) {
        for pick in &selection.picks {
            let Some(at) = self.views.iter().position(|v| v.id == pick.task) else {
                continue;
            };
            self.views.remove(at);
            let p = self.positions.remove(at);
            if let Some(index) = &mut self.index {
                index.remove(p);
            }
        }
    }

    /// Whether `robot` can afford any candidate (Algorithm 1 line 15).
    fn any_affordable(&self, cost: &CostModel, robot: &RobotView<'_>) -> bool {
        match &self.index {
            Some(index) => index.any_affordable(cost, robot),
            None => cost.any_affordable(robot, &self.views),
        }
    }
}

/// What a visit needs besides the token and the robot: the cost model, the reward meter, the
/// allocator's scratch (kept across visits, so that a warm visit allocates nothing), and the
/// allocator's counts.
#[derive(Debug, Clone)]
pub struct Visitor {
    cost: CostModel,
    meter: RewardMeter,
    measure_runtime: bool,
    ws: Workspace,
    selection: Selection,
    ids: Vec<TaskId>,
    rewards: Vec<f64>,
    runtime_ns: u128,
    pick_limit: Option<usize>,
}

impl Visitor {
    /// The visitor of `config`: its cost model, reward reading and runtime measurement.
    #[must_use]
    pub fn new(config: &SimConfig) -> Self {
        Visitor {
            cost: config.cost,
            meter: RewardMeter::new(config.reward),
            measure_runtime: config.measure_runtime,
            ws: Workspace::default(),
            selection: Selection::new(),
            ids: Vec::with_capacity(16),
            rewards: Vec::with_capacity(16),
            runtime_ns: 0,
            pick_limit: None,
        }
    }

    /// Room for visits over up to `candidates` tasks.
    pub fn reserve(&mut self, candidates: usize) {
        self.ws.reserve(candidates);
    }

    /// The visit of `robot`, which holds `token` with its visit open: `allocator` chooses over
    /// `candidates` (rebuilt from the token if stale; `tasks` are the mission's by index) with
    /// `rng`; the token claims the picks for the holder; each pick is priced and taken by
    /// `robot`; the candidates drop the picks; the visit is finished, the robot marked
    /// unavailable when it can afford nothing more. Returns whether it can still afford a
    /// task. The picks and their rewards stay readable until the next visit.
    ///
    /// # Errors
    /// [`SimError::Token`] unless the robot holds the token with its visit open, or for a pick
    /// outside the candidates; [`SimError::Alloc`] if the allocator fails;
    /// [`SimError::InvalidParameter`] for a token whose tasks are not the mission's; the
    /// robot's own refusals ([`Claimant::take`]).
    pub fn visit(
        &mut self,
        allocator: &dyn Allocator,
        token: &mut MissionToken,
        candidates: &mut Candidates,
        tasks: &[TaskView],
        robot: &mut dyn Claimant,
        rng: &mut ChaCha8Rng,
    ) -> Result<bool, SimError> {
        Self::open(token, candidates, tasks, robot.view().id)?;
        self.choose(allocator, candidates, &robot.view(), rng)?;
        self.apply(token, candidates, robot)
    }

    /// The first part of a [`visit`](Self::visit): checks that `holder` holds `token` with
    /// its visit open and brings `candidates` up to date. A visit decided from outside
    /// ([`crate::World::decide`]) stops here until its decision comes.
    ///
    /// # Errors
    /// As [`visit`](Self::visit).
    pub fn open(
        token: &MissionToken,
        candidates: &mut Candidates,
        tasks: &[TaskView],
        holder: RobotId,
    ) -> Result<(), SimError> {
        open_visit(token, holder)?;
        candidates.refresh(token, tasks)
    }

    /// The allocator's choice for `robot` over the open visit's `candidates`, drawn from
    /// `rng`, as the visit's selection (timed when the configuration measures runtime).
    ///
    /// # Errors
    /// [`SimError::Alloc`] if the allocator fails.
    pub fn choose(
        &mut self,
        allocator: &dyn Allocator,
        candidates: &Candidates,
        robot: &RobotView<'_>,
        rng: &mut ChaCha8Rng,
    ) -> Result<(), SimError> {
        let started = self.measure_runtime.then(Instant::now);
        candidates.select(allocator, robot, rng, &mut self.ws, &mut self.selection)?;
        if let Some(s) = started {
            self.runtime_ns += s.elapsed().as_nanos();
        }
        if let Some(max) = self.pick_limit {
            self.selection.picks.truncate(max);
        }
        Ok(())
    }

    /// At most `max` picks in the visits to come (`None`: the allocator's own; a claims
    /// budget, [`crate::SimConfig::claims_per_tick`], sets it): picks beyond it are not made.
    pub fn limit_picks(&mut self, max: Option<usize>) {
        self.pick_limit = max;
    }

    /// The selection a visit decided from outside applies: `decision`, once it obeys every
    /// rule of [`Selection::check`] for `robot` over `candidates` (with at most `max_picks`).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] (`decision`) naming the rule it breaks.
    pub fn set_decision(
        &mut self,
        decision: &Selection,
        candidates: &Candidates,
        robot: &RobotView<'_>,
        max_picks: Option<usize>,
    ) -> Result<(), SimError> {
        decision
            .check(&self.cost, robot, &candidates.views, max_picks)
            .map_err(|f| SimError::InvalidParameter {
                name: "decision",
                reason: f.to_string(),
            })?;
        self.selection.clone_from(decision);
        Ok(())
    }

    /// The last part of a [`visit`](Self::visit), with the selection
    /// [`choose`](Self::choose) or [`set_decision`](Self::set_decision) made: the token
    /// claims the picks for the holder; each pick is priced and taken by `robot`; the
    /// candidates drop the picks; the visit is finished, the robot marked unavailable when it
    /// can afford nothing more. Returns whether it can still afford a task.
    ///
    /// # Errors
    /// As [`visit`](Self::visit).
    pub fn apply(
        &mut self,
        token: &mut MissionToken,
        candidates: &mut Candidates,
        robot: &mut dyn Claimant,
    ) -> Result<bool, SimError> {
        let holder = robot.view().id;
        self.ids.clear();
        self.ids.extend(self.selection.tasks());
        token.claim_all(holder, &self.ids)?;
        self.meter.rewards(
            &self.cost,
            &robot.view(),
            &candidates.views,
            &self.selection,
            &mut self.rewards,
        )?;
        for (pick, &reward) in self.selection.picks.iter().zip(&self.rewards) {
            robot.take(pick, reward)?;
        }
        candidates.drop_claimed(&self.selection);
        debug_assert!(
            candidates
                .views
                .iter()
                .map(|c| c.id)
                .eq(token.unallocated())
        );
        let available = candidates.any_affordable(&self.cost, &robot.view());
        token.finish_visit(holder, available)?;
        Ok(available)
    }

    /// The rewards of `selection`'s picks for `robot` over `candidates`, on the run's reward
    /// reading (what a visit's claims are priced at): for claims made outside a visit (the
    /// market protocols' awards).
    ///
    /// # Errors
    /// [`SimError::Alloc`] for a pick that is not a candidate, or a failing yardstick.
    pub fn price(
        &mut self,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        selection: &Selection,
    ) -> Result<&[f64], SimError> {
        self.meter
            .rewards(&self.cost, robot, candidates, selection, &mut self.rewards)?;
        Ok(&self.rewards)
    }

    /// The last visit's picks.
    #[must_use]
    pub fn selection(&self) -> &Selection {
        &self.selection
    }

    /// The rewards of the last visit's picks, in their order.
    #[must_use]
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// Capability evaluations of every visit so far.
    #[must_use]
    pub fn evaluations(&self) -> u64 {
        self.ws.evaluations()
    }

    /// Wall time inside the allocator over every visit so far, ns (0 when not measured).
    #[must_use]
    pub fn runtime_ns(&self) -> u128 {
        self.runtime_ns
    }
}

/// Checks that `holder` holds `token` with its visit open.
fn open_visit(token: &MissionToken, holder: RobotId) -> Result<(), SimError> {
    if token.holder() != Some(holder) || token.visit_done() {
        return Err(SimError::InvalidParameter {
            name: "holder",
            reason: format!("{holder} does not hold the token with its visit open"),
        });
    }
    Ok(())
}
