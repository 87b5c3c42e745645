//! The state of one run and its tick: [`World`], and one module per phase, in the spec's
//! order (§1.1, §5).
//!
//! | phase | module | what it does |
//! |---|---|---|
//! | arrivals | [`arrivals`] | tasks that become known join the token (off in the paper) |
//! | failures | [`failures`] | the model's draws and the scheduled failures; Algorithm 2 for each |
//! | the visit | [`visit`], [`handover`], [`radio`] | who holds the token; at most one visit (Algorithm 1) |
//! | motion | [`motion`] | every active robot moves, arrives, executes or wanders |
//! | deadlines, termination | [`deadlines`] | due tasks expire; the end test |
//!
//! The token and the cache of its unallocated tasks change together in [`board`]; the
//! read-only views of the state between ticks are in [`views`].

mod arrivals;
mod board;
mod deadlines;
mod decision;
mod failures;
pub(crate) mod handover;
pub(crate) mod market;
pub(crate) mod motion;
mod radio;
mod views;
mod visit;

use frta_alloc::{Allocator, TaskView};

pub use decision::{Advance, PendingVisit};
use decision::{TickProgress, Waiting};

use crate::ledger::Ledger;
use crate::observer::{NoObserver, Observer};
use crate::rng::Streams;
use crate::visit::{Candidates, TaskIds, Visitor};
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

/// One simulation run, stepped tick by tick.
///
/// A tick's phases, in the spec's order: arrivals (none in the paper), failures
/// ([`crate::FailureModel`] and the scenario's scheduled ones, Algorithm 2 for each), at most
/// one token visit (Algorithm 1), motion, arrival and execution of every active robot,
/// deadlines (none in the paper), then the termination test (spec §1.1).
/// [`simulate`](crate::simulate) is the loop `while !world.is_done() { world.step()? }`; a
/// viewer, a co-simulation or a network node can drive the same phases and look at the state
/// between ticks through the read-only views ([`robots`](Self::robots),
/// [`task_status`](Self::task_status), [`token`](Self::token), [`tick`](Self::tick), ...).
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
#[derive(Clone)]
pub struct World<'a> {
    scenario: &'a Scenario,
    allocator: &'a dyn Allocator,
    config: &'a SimConfig,
    seed: u64,
    run: u64,
    streams: Streams,
    robots: Vec<RobotState>,
    /// The token and its candidates.
    board: board::Board,
    /// The scenario's tasks as the allocators see them, by index.
    tasks: Vec<TaskView>,
    ids: TaskIds,
    ledger: Ledger,
    visitor: Visitor,
    /// Scratch: the robots failing this tick.
    failing: Vec<usize>,
    /// Robots to fail at the start of the next tick ([`World::fail_next_tick`]).
    injected: Vec<usize>,
    /// The team size the failure model divides by: this world's robots, or the whole
    /// team's when this world is one region of a scale-out run.
    team_size: usize,
    /// This world's place among the regions of a scale-out run (its index, their count),
    /// for its share of the claims budget.
    region: Option<(usize, usize)>,
    /// Arrivals and deadlines still to come.
    schedule: arrivals::Schedule,
    /// The radio's state and counts.
    radio: radio::Radio,
    /// The open visit a tick stopped at, waiting for [`World::decide`].
    waiting: Option<Waiting>,
    /// The market protocol's state ([`crate::market`]; `None` for the token's).
    market: Option<Box<market::Market>>,
    tick: u32,
    done: bool,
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
        let (schedule, known) = arrivals::Schedule::new(&arrival, scenario);
        let tasks: Vec<TaskView> = scenario.tasks.iter().map(TaskSpec::view).collect();
        let candidates = Candidates::new(config, scenario.world, known)?;
        let board = board::Board::new(&robots, &tasks, candidates)?;
        let mut ledger = Ledger::new(tasks.len());
        for (k, &a) in arrival.iter().enumerate() {
            if a > 0 {
                ledger.hold(k);
            }
        }
        let mut visitor = Visitor::new(config);
        visitor.reserve(tasks.len());
        Ok(World {
            scenario,
            allocator,
            config,
            seed: run_seed,
            run,
            streams,
            team_size: robots.len(),
            region: None,
            robots,
            board,
            ids: TaskIds::new(&tasks),
            tasks,
            ledger,
            visitor,
            failing: Vec::new(),
            injected: Vec::new(),
            schedule,
            radio: radio::Radio::default(),
            waiting: None,
            market: market::Market::new(config, scenario.robots.len(), scenario.tasks.len()),
            tick: 0,
            done: false,
        })
    }

    /// This world as one region of a scale-out run of `team_size` robots: the failure model
    /// divides by the whole team's size.
    pub(crate) fn in_team_of(mut self, team_size: usize) -> Self {
        self.team_size = team_size;
        self
    }

    /// This world as region `k` of `n` of a scale-out run: its share of the claims budget.
    pub(crate) fn in_region(mut self, k: usize, n: usize) -> Self {
        self.region = Some((k, n));
        self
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
        self.not_waiting()?;
        let failures = self.begin_tick(observer)?;
        let mut p = TickProgress {
            failures,
            ..TickProgress::default()
        };
        self.rest_of_tick(&mut p, false, observer)?
            .ok_or_else(|| SimError::InvalidParameter {
                name: "decision",
                reason: "a visit decided inline stopped the tick".into(),
            })
    }

    /// The tick from where `p` stands on: motion and the visits in the configured order
    /// ([`crate::PassTiming`]), then deadlines and the end test. `None` when a visit stopped
    /// it to wait for a decision from outside (`outside`; see [`World::advance`]).
    fn rest_of_tick(
        &mut self,
        p: &mut TickProgress,
        outside: bool,
        observer: &mut dyn Observer,
    ) -> Result<Option<StepOutcome>, SimError> {
        if self.config.pass_timing == crate::PassTiming::AfterMotion && p.completed.is_none() {
            p.completed = Some(self.motion_phase()?);
        }
        if self.config.coordination.is_token() {
            if self.visits(p, outside, observer)? {
                return Ok(None);
            }
        } else {
            let n = self.market_phase()?;
            if n > 0 {
                *p.claimed.get_or_insert(0) += n;
            }
        }
        let completed = match p.completed {
            Some(c) => c,
            None => self.motion_phase()?,
        };
        self.end_tick(observer)?;
        Ok(Some(StepOutcome {
            tick: self.tick,
            failures: p.failures,
            visit: p.claimed.is_some(),
            claimed: p.claimed.unwrap_or(0),
            completed,
            done: self.done,
        }))
    }

    /// The phases before the visit: the tick counted, arrivals, failures. Returns the number
    /// of robots that failed.
    pub(crate) fn begin_tick(&mut self, observer: &mut dyn Observer) -> Result<usize, SimError> {
        if self.done {
            return Err(SimError::Finished { tick: self.tick });
        }
        self.tick += 1;
        self.arrival_phase()?;
        self.failure_phase(observer)
    }

    /// The phases after motion: deadlines, the observer told, the termination test.
    pub(crate) fn end_tick(&mut self, observer: &mut dyn Observer) -> Result<(), SimError> {
        self.deadline_phase()?;
        observer.on_tick(self.tick, &self.view());
        self.done = self.termination();
        Ok(())
    }

    /// Fails robot `id` at the start of the next tick, as a scheduled failure would
    /// (Algorithm 2: its tasks released, the token re-issued if it holds it). A robot that
    /// has failed by then is left alone.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] if no robot has this id.
    pub fn fail_next_tick(&mut self, id: frta_token::RobotId) -> Result<(), SimError> {
        let i = self.robot_index(id)?;
        if !self.injected.contains(&i) {
            self.injected.push(i);
        }
        Ok(())
    }

    /// Its ledger is kept from robots' reports, which may come late (a base station's).
    pub(crate) fn ledger_from_reports(&mut self) {
        self.ledger.lenient();
    }

    /// The index of task `id`.
    pub(crate) fn task_index(&self, id: frta_token::TaskId) -> Result<usize, SimError> {
        self.ids.index(id)
    }

    /// The index of robot `id`.
    pub(crate) fn robot_index(&self, id: frta_token::RobotId) -> Result<usize, SimError> {
        self.robots
            .iter()
            .position(|r| r.id == id)
            .ok_or_else(|| SimError::InvalidParameter {
                name: "robot",
                reason: format!("{id} is not in the scenario"),
            })
    }
}
