//! The state of one run and its tick, one method per phase (spec §1, §5).

use frta_alloc::{Allocator, Point, Selection, TaskView, Workspace};
use frta_token::{MissionToken, TaskId};

use crate::ledger::{Ledger, TaskStatus};
use crate::observer::{NoObserver, Observer, WorldView};
use crate::rng::Streams;
use crate::{RobotState, Scenario, SimConfig, SimError, TaskSpec};

/// What one [`World::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepOutcome {
    /// The tick just simulated (1 for the first).
    pub tick: u32,
    /// Robots that failed this tick.
    pub failures: usize,
    /// Whether a token visit took place.
    pub visit: bool,
    /// Tasks claimed in that visit.
    pub claimed: usize,
    /// Tasks completed this tick.
    pub completed: usize,
    /// Whether the run has ended (no further step is possible).
    pub done: bool,
}

/// The scratch buffers of the token visit, kept across ticks so that a visit allocates
/// nothing once warm.
#[derive(Debug, Default)]
pub(crate) struct VisitScratch {
    pub(crate) ws: Workspace,
    pub(crate) selection: Selection,
    /// The unallocated tasks in token order, kept in step with the token.
    pub(crate) candidates: Vec<TaskView>,
    /// Their token positions (the index's orders).
    pub(crate) positions: Vec<u32>,
    /// The same tasks in a grid, when the configuration uses one ([`crate::TaskIndexing`]).
    pub(crate) index: Option<frta_alloc::TaskIndex>,
    /// Whether `candidates` must be rebuilt from the token (after releases).
    pub(crate) stale: bool,
    pub(crate) ids: Vec<TaskId>,
    /// The rewards of the selection's picks ([`crate::reward::RewardMeter`]).
    pub(crate) rewards: Vec<f64>,
    /// Wall time inside the allocator, ns.
    pub(crate) runtime_ns: u128,
}

/// One simulation run, stepped tick by tick.
///
/// A tick has four phases, in the spec's order: failures ([`crate::FailureModel`] and the
/// scenario's scheduled ones, Algorithm 2 for each), at most one token visit (Algorithm 1),
/// motion, arrival and execution of every active robot, then the termination test (spec
/// §1.1). [`simulate`](crate::simulate) is the loop `while !world.is_done() { world.step()? }`;
/// a viewer, a co-simulation or a network node can drive the same phases and look at the
/// state between ticks.
///
/// ```
/// use frta_sim::{NoObserver, Scenario, SimConfig, World, simulate};
/// let scenario = Scenario::paper_instance(1)?;
/// let frta = frta_alloc::Frta::new();
/// let config = SimConfig::static_scenario();
/// let mut world = World::new(&scenario, &frta, &config, 7, 0)?;
/// while !world.is_done() {
///     let step = world.step()?;
///     assert_eq!(step.tick, world.tick());
/// }
/// let stepped = world.into_report();
/// let run = simulate(&scenario, &frta, &config, 7, 0, &mut NoObserver)?;
/// assert_eq!(stepped.without_runtime(), run.without_runtime());
/// # Ok::<(), frta_sim::SimError>(())
/// ```
pub struct World<'a> {
    pub(crate) scenario: &'a Scenario,
    pub(crate) allocator: &'a dyn Allocator,
    pub(crate) config: &'a SimConfig,
    pub(crate) seed: u64,
    pub(crate) run: u64,
    pub(crate) streams: Streams,
    pub(crate) robots: Vec<RobotState>,
    pub(crate) token: MissionToken,
    /// The scenario's tasks as the allocators see them, by index.
    pub(crate) tasks: Vec<TaskView>,
    /// `(task id, index)`, sorted by id: ids need not be `0..m`.
    pub(crate) index: Vec<(u32, usize)>,
    pub(crate) ledger: Ledger,
    pub(crate) visit: VisitScratch,
    pub(crate) failing: Vec<usize>,
    /// Robots to fail at the start of the next tick ([`World::fail_next_tick`]).
    pub(crate) injected: Vec<usize>,
    /// The team size the failure model divides by: this world's robots, or the whole
    /// team's when this world is one region of a scale-out run.
    pub(crate) team_size: usize,
    /// Arrivals and deadlines still to come; token positions to tasks.
    pub(crate) arrivals: crate::arrivals::Schedule,
    /// The radio's state and counts.
    pub(crate) radio: crate::radio::Radio,
    /// Prices the claims on the configuration's reward reading.
    pub(crate) reward: crate::reward::RewardMeter,
    pub(crate) tick: u32,
    pub(crate) done: bool,
}

impl std::fmt::Debug for World<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("scenario", &self.scenario.name)
            .field("algorithm", &self.allocator.name())
            .field("seed", &self.seed)
            .field("run", &self.run)
            .field("tick", &self.tick)
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

impl<'a> World<'a> {
    /// A run of `scenario` with `allocator` under `config`, its streams derived from
    /// `run_seed`; `run` is the run's index, recorded in the report.
    ///
    /// # Errors
    /// [`SimError::Invalid`] for a scenario that breaks the model (see [`Scenario::validate`]);
    /// [`SimError::InvalidParameter`] for an invalid configuration.
    pub fn new(
        scenario: &'a Scenario,
        allocator: &'a dyn Allocator,
        config: &'a SimConfig,
        run_seed: u64,
        run: u64,
    ) -> Result<Self, SimError> {
        scenario.validate()?;
        config.validate()?;
        let mut streams = Streams::new(run_seed);
        let m = scenario.tasks.len();
        let robots = scenario
            .robots
            .iter()
            .map(|r| {
                let affinity = scenario.affinity.robot_affinity(&r.as_combinations)?;
                Ok(RobotState::new(
                    r,
                    affinity,
                    scenario.mission_ticks,
                    &mut streams.wander,
                ))
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        let arrival = config.arrivals.ticks(scenario, run_seed);
        let arrivals = crate::arrivals::Schedule::new(&arrival, scenario);
        let token = MissionToken::new(
            robots.iter().map(|r| r.id),
            arrivals
                .token_task
                .iter()
                .map(|&k| TaskId(scenario.tasks[k].id)),
        )?;
        let mut ledger = Ledger::new(m);
        for (k, &a) in arrival.iter().enumerate() {
            if a > 0 {
                ledger.hold(k);
            }
        }
        let mut index: Vec<(u32, usize)> = scenario
            .tasks
            .iter()
            .enumerate()
            .map(|(k, t)| (t.id, k))
            .collect();
        index.sort_unstable();
        let mut visit = VisitScratch {
            candidates: Vec::with_capacity(m),
            stale: true,
            ids: Vec::with_capacity(16),
            ..VisitScratch::default()
        };
        visit.ws.reserve(m);
        if config.task_index.applies(m) {
            let w = scenario.world;
            visit.index = Some(frta_alloc::TaskIndex::new(w.width, w.height, m)?);
        }
        Ok(World {
            scenario,
            allocator,
            config,
            seed: run_seed,
            run,
            streams,
            robots,
            token,
            tasks: scenario.tasks.iter().map(TaskSpec::view).collect(),
            index,
            ledger,
            arrivals,
            visit,
            failing: Vec::new(),
            injected: Vec::new(),
            team_size: scenario.robots.len(),
            radio: crate::radio::Radio::default(),
            reward: crate::reward::RewardMeter::new(config.reward),
            tick: 0,
            done: false,
        })
    }

    /// Simulates the next tick.
    ///
    /// # Errors
    /// [`SimError::Finished`] once the run has ended; [`SimError::Alloc`] if the allocator
    /// fails; [`SimError::Token`] if it picks outside the candidates.
    pub fn step(&mut self) -> Result<StepOutcome, SimError> {
        self.step_observed(&mut NoObserver)
    }

    /// [`step`](Self::step), telling `observer` of each failure, visit and the tick's end.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn step_observed(&mut self, observer: &mut dyn Observer) -> Result<StepOutcome, SimError> {
        if self.done {
            return Err(SimError::Finished { tick: self.tick });
        }
        self.tick += 1;
        self.arrival_phase()?;
        let failures = self.failure_phase(observer)?;
        let (claimed, completed) = match self.config.pass_timing {
            crate::PassTiming::BeforeMotion => {
                let claimed = self.visit_phase(observer)?;
                (claimed, self.motion_phase()?)
            }
            crate::PassTiming::AfterMotion => {
                let completed = self.motion_phase()?;
                (self.visit_phase(observer)?, completed)
            }
        };
        self.deadline_phase()?;
        observer.on_tick(self.tick, &self.view());
        self.done = self.termination();
        Ok(StepOutcome {
            tick: self.tick,
            failures,
            visit: claimed.is_some(),
            claimed: claimed.unwrap_or(0),
            completed,
            done: self.done,
        })
    }

    /// Motion, arrival and execution: every active robot spends one tick; completions are
    /// recorded in the token and the ledger. Returns the number of completions.
    fn motion_phase(&mut self) -> Result<usize, SimError> {
        let mut completed = 0;
        for r in self.robots.iter_mut().filter(|r| r.active()) {
            let world = self.scenario.world;
            let Some(job) = r.work(
                &self.tasks,
                world,
                self.config.arrival,
                &mut self.streams.wander,
            ) else {
                continue;
            };
            self.token.mark_completed(self.tasks[job.task].id)?;
            self.ledger.complete(job.task, self.tick);
            completed += 1;
        }
        Ok(completed)
    }

    /// The termination test (spec §1.1): no active robot, every task completed, nothing
    /// left to visit and nothing under way, or one tick past the mission.
    pub(crate) fn termination(&self) -> bool {
        debug_assert_eq!(
            self.ledger.in_progress(),
            (0..self.tasks.len())
                .filter(|&k| matches!(self.ledger.status()[k], TaskStatus::Claimed { .. }))
                .count()
        );
        let any_active = self.robots.iter().any(RobotState::active);
        let all_done = self.ledger.completed() + self.ledger.missed() == self.tasks.len();
        let stuck = (self.token.unvisited().len() == 0)
            && self.ledger.in_progress() == 0
            && !self.arrivals.pending();
        !any_active
            || all_done
            || stuck
            || self.tick >= self.scenario.mission_ticks.saturating_add(1)
    }

    /// The index of the task with id `id`.
    pub(crate) fn index_of(&self, id: TaskId) -> Option<usize> {
        self.index
            .binary_search_by_key(&id.0, |e| e.0)
            .ok()
            .map(|k| self.index[k].1)
    }

    /// Fails robot `id` at the start of the next tick, as a scheduled failure would
    /// (Algorithm 2: its tasks released, the token re-issued if it holds it). A robot that
    /// has failed by then is left alone.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] if no robot has this id.
    pub fn fail_next_tick(&mut self, id: frta_token::RobotId) -> Result<(), SimError> {
        let i = self.robots.iter().position(|r| r.id == id).ok_or_else(|| {
            SimError::InvalidParameter {
                name: "robot",
                reason: format!("{id} is not in the scenario"),
            }
        })?;
        if !self.injected.contains(&i) {
            self.injected.push(i);
        }
        Ok(())
    }

    /// Whether the run has ended.
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The last tick simulated (0 before the first step).
    #[must_use]
    pub fn tick(&self) -> u32 {
        self.tick
    }

    /// The robots, in scenario order.
    #[must_use]
    pub fn robots(&self) -> &[RobotState] {
        &self.robots
    }

    /// The scenario's tasks, by index.
    #[must_use]
    pub fn tasks(&self) -> &[TaskSpec] {
        &self.scenario.tasks
    }

    /// Each task's state, by index.
    #[must_use]
    pub fn task_status(&self) -> &[TaskStatus] {
        self.ledger.status()
    }

    /// The mission token.
    #[must_use]
    pub fn token(&self) -> &MissionToken {
        &self.token
    }

    /// Where robot `index` will be after its last scheduled task.
    #[must_use]
    pub fn planned_position(&self, index: usize) -> Option<Point> {
        self.robots
            .get(index)
            .map(|r| r.planned_position(&self.tasks))
    }

    /// Robots, tasks and token at once, as observers see them.
    #[must_use]
    pub fn view(&self) -> WorldView<'_> {
        WorldView {
            robots: &self.robots,
            tasks: &self.scenario.tasks,
            token: &self.token,
            status: self.ledger.status(),
            messages: self.token.messages() + self.radio.extra,
        }
    }
}
