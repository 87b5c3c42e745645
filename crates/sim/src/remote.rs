//! The base station's side of a run whose robots are elsewhere (other processes, other
//! machines): the simulator's tick with the token visit and the robots' motion done by the
//! robots and reported back.
//!
//! A [`RemoteWorld`] is a [`World`] that owns the failure stream, the wander stream, the
//! ledger and the base station's copy of the token, and leaves two phases to the robots: the
//! visit (the robot that holds the token runs its allocator on its own view) and motion (each
//! robot steps its body). What the robots report is applied in the simulator's order, so a
//! team that computes its phases as [`RobotState`](crate::RobotState) and the allocators do computes exactly
//! [`simulate`](crate::simulate)'s run: `frta-net`'s lockstep mode is built on this.
//!
//! The random streams keep their draw order: failures (Eq. 8) and the idle robots' wander
//! headings are drawn here, in robot order; the token stream (the next holder, re-issues) and
//! the allocation stream travel with the token as ChaCha word positions
//! ([`RemoteWorld::draws`]), so whoever holds the token seeks to them.

use frta_alloc::{Allocator, Pick};
use frta_token::{MissionToken, RobotId, TaskId};

use crate::observer::Observer;
use crate::tick::handover::Next;
use crate::{PartialWork, Release, Scenario, SimConfig, SimError, World};

pub use crate::tick::motion::Motion;
pub use frta_token::Draws;

/// A robot that failed at the start of a tick, and what Algorithm 2 did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    /// The failed robot.
    pub robot: RobotId,
    /// Its uncompleted tasks, released.
    pub released: Vec<TaskId>,
    /// Whom the token was re-issued to, if the robot held it.
    pub reissued_to: Option<RobotId>,
}

/// What the token does in a tick's visit phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Action {
    /// Nothing: no task unallocated, or no robot left to visit.
    None,
    /// `robot` holds the token with its visit pending (the base station issued or re-issued
    /// it): it visits.
    Visit(RobotId),
    /// `holder` hands the token over to a robot it draws (Algorithm 1), which visits.
    HandOver(RobotId),
}

/// The first half of a tick: its failures and the token's action.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TickStart {
    /// The tick (1 for the first).
    pub tick: u32,
    /// The robots that failed, in the order Algorithm 2 was applied.
    pub failures: Vec<Failure>,
    /// What the token does.
    pub action: Action,
    /// Whether the base station issued the token this tick (it has no holder before).
    pub issued: bool,
}

/// A robot's claim in a visit: the task, and its reward and committed cost.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Claim {
    /// The task.
    pub task: TaskId,
    /// Its reward (the capability it was allocated with).
    pub capability: f64,
    /// The resource committed to it.
    pub cost: u32,
}

/// The failures of a tick, as the failure phase tells them.
#[derive(Default)]
struct Failures(Vec<Failure>);

impl Observer for Failures {
    fn on_failure(
        &mut self,
        _: u32,
        robot: RobotId,
        released: &[TaskId],
        reissued_to: Option<RobotId>,
    ) {
        self.0.push(Failure {
            robot,
            released: released.to_vec(),
            reissued_to,
        });
    }
}

/// The base station of a run whose robots visit and move elsewhere.
///
/// A tick is [`begin_tick`](Self::begin_tick) (failures, and the token's action), then the
/// visit's result ([`apply_visit`](Self::apply_visit)), each active robot's motion
/// ([`apply_motion`](Self::apply_motion), in robot order), and
/// [`end_tick`](Self::end_tick) (the termination test, the wander headings drawn).
///
/// ```
/// use frta_sim::remote::{Action, RemoteWorld};
/// use frta_sim::{Scenario, SimConfig};
/// let scenario = Scenario::paper_instance(1)?;
/// let frta = frta_alloc::Frta::new();
/// let config = SimConfig::static_scenario();
/// let mut station = RemoteWorld::new(&scenario, &frta, &config, 7, 0)?;
/// let start = station.begin_tick()?;
/// // Tick 1: the base station issues the token to a random robot, which visits.
/// assert!(start.issued && matches!(start.action, Action::Visit(_)));
/// # Ok::<(), frta_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct RemoteWorld<'a> {
    world: World<'a>,
    /// Allocator evaluations and wall time reported by the robots.
    evaluations: u64,
    runtime_ns: u128,
}

impl<'a> RemoteWorld<'a> {
    /// The base station of a run of `scenario` under `config`, its streams derived from
    /// `run_seed`, as [`World::new`]; `allocator` names the run in its report.
    ///
    /// # Errors
    /// As [`World::new`]; [`SimError::InvalidParameter`] for a setting only the simulator
    /// can run (see [`RemoteWorld::supports`]).
    pub fn new(
        scenario: &'a Scenario,
        allocator: &'a dyn Allocator,
        config: &'a SimConfig,
        run_seed: u64,
        run: u64,
    ) -> Result<Self, SimError> {
        Self::supports(config)?;
        let mut world = World::new(scenario, allocator, config, run_seed, run)?;
        world.ledger_from_reports();
        Ok(RemoteWorld {
            world,
            evaluations: 0,
            runtime_ns: 0,
        })
    }

    /// Whether a team of robot processes can run `config`: the perfect radio (the network
    /// is the radio), one token, one hop a tick, the visit before motion, known tasks, the
    /// failed robot's tasks released and its partial work lost. Either reward reading: the
    /// robots price their claims with [`crate::reward::RewardMeter`] as the simulator does.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the first setting that is not so.
    pub fn supports(config: &SimConfig) -> Result<(), SimError> {
        let refuse = |name: &'static str, what: &str| {
            Err(SimError::InvalidParameter {
                name,
                reason: format!("{what} runs in the simulator only, not over a network"),
            })
        };
        if config.comm.hops_per_tick != 1 {
            return refuse("hops_per_tick", "more than one hop a tick");
        }
        if config.comm != crate::Comm::default() {
            return refuse("comm", "a simulated radio");
        }
        if config.tokens != crate::Tokens::One {
            return refuse("tokens", "more than one token");
        }
        if config.pass_timing != crate::PassTiming::BeforeMotion {
            return refuse("pass_timing", "the visit after motion");
        }
        if config.arrivals != crate::Arrivals::default() {
            return refuse("arrivals", "tasks that arrive");
        }
        if config.release != Release::FailedRobot {
            return refuse("release", "the full reshuffle");
        }
        if config.partial_work != PartialWork::Lost {
            return refuse("partial_work", "resumed partial work");
        }
        Ok(())
    }

    /// The world as the base station knows it: its token, the ledger, its copy of each
    /// robot (as last reported).
    #[must_use]
    pub fn world(&self) -> &World<'a> {
        &self.world
    }

    /// Each robot's first heading, drawn from the wander stream at the start (robot order).
    #[must_use]
    pub fn initial_headings(&self) -> Vec<f64> {
        self.world.robots().iter().map(|r| r.heading).collect()
    }

    /// The streams' positions that travel with the token.
    #[must_use]
    pub fn draws(&self) -> Draws {
        self.world.draws()
    }

    /// Fails robot `id` at the start of the next tick ([`World::fail_next_tick`]).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] if no robot has this id.
    pub fn fail_next_tick(&mut self, id: RobotId) -> Result<(), SimError> {
        self.world.fail_next_tick(id)
    }

    /// Starts the next tick: failures (the model's draws, the schedule, the injected ones;
    /// Algorithm 2 for each on the base station's token), then what the token does. When
    /// the token has no holder the base station issues it here (the token stream's draw).
    ///
    /// # Errors
    /// [`SimError::Finished`] once the run has ended; [`SimError::Token`] from the token.
    pub fn begin_tick(&mut self) -> Result<TickStart, SimError> {
        let mut failures = Failures::default();
        self.world.begin_tick(&mut failures)?;
        let (action, issued) = match self.world.next_move() {
            Next::Nothing => (Action::None, false),
            Next::Visit(h) => (Action::Visit(h), false),
            Next::Issue => (Action::Visit(self.world.issue_random()?), true),
            Next::HandOver(h) => (Action::HandOver(h), false),
        };
        Ok(TickStart {
            tick: self.world.tick(),
            failures: failures.0,
            action,
            issued,
        })
    }

    /// The visit of `robot`: the token it holds after the visit (its claims made and its
    /// visit finished), the streams' positions after it, its claims, and the allocator's
    /// evaluations and wall time.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a robot or task not in the scenario, or a claim the
    /// token does not hold; [`SimError::Token`] for a token that breaks its invariants.
    pub fn apply_visit(
        &mut self,
        robot: RobotId,
        token: MissionToken,
        draws: Draws,
        claims: &[Claim],
        evaluations: u64,
        runtime_ns: u128,
    ) -> Result<(), SimError> {
        let index = self.world.robot_index(robot)?;
        let token = self.world.brought_up_to_date(token)?;
        for c in claims {
            if token.claimant(c.task)? != Some(robot) {
                return Err(SimError::InvalidParameter {
                    name: "claim",
                    reason: format!("{robot} reports {} but the token does not hold it", c.task),
                });
            }
        }
        for c in claims {
            if !self.is_open(c.task)? {
                // A visit reported late (a report the network delayed past what it claimed
                // was recorded from a later report, or completed): what was recorded stands.
                continue;
            }
            self.take_claim(index, c)?;
        }
        self.world.replace_token(token, &draws);
        self.evaluations += evaluations;
        self.runtime_ns += runtime_ns;
        Ok(())
    }

    /// A token seen on its way (a hand-over in flight, say), newer than the base station's
    /// copy: it becomes the copy, with the completions and failures the base station knows
    /// merged in, so that a holder lost with it can be handled (Algorithm 2 re-issues it).
    ///
    /// # Errors
    /// [`SimError::Token`] for a token that breaks its invariants.
    pub fn observe_token(&mut self, token: MissionToken, draws: Draws) -> Result<(), SimError> {
        let token = self.world.brought_up_to_date(token)?;
        self.world.replace_token(token, &draws);
        Ok(())
    }

    /// A claim `robot` reports having made (its visit's report lost on the way), recorded
    /// when the base station's copy of the token shows it and the model has it open.
    /// Returns whether it was recorded.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a robot or task not in the scenario.
    pub fn record_claim(&mut self, robot: RobotId, claim: &Claim) -> Result<bool, SimError> {
        let index = self.world.robot_index(robot)?;
        if !self.is_open(claim.task)? || self.world.token().claimant(claim.task)? != Some(robot) {
            return Ok(false);
        }
        self.take_claim(index, claim)?;
        Ok(true)
    }

    /// A reported claim taken by the robot at `index`, priced as it reports.
    fn take_claim(&mut self, index: usize, c: &Claim) -> Result<(), SimError> {
        let pick = Pick {
            task: c.task,
            capability: c.capability,
            cost: c.cost,
        };
        self.world.take_reported(index, &pick, c.capability)
    }

    fn is_open(&self, task: TaskId) -> Result<bool, SimError> {
        let k = self.world.task_index(task)?;
        Ok(self.world.task_status()[k] == crate::TaskStatus::Open)
    }

    /// A token seen on its way to a robot already failed, newer than the base station's copy
    /// (it missed the hand-over, so it did not re-issue the token when the robot failed): it
    /// becomes the copy, and Algorithm 2 on its holder re-issues it. Returns whom to.
    ///
    /// # Errors
    /// [`SimError::Token`] for a token that breaks its invariants.
    pub fn reissue_lost(
        &mut self,
        token: MissionToken,
        draws: Draws,
    ) -> Result<Option<RobotId>, SimError> {
        self.world.reissue_lost(token, &draws)
    }

    /// Robot `robot`'s motion this tick (an active robot: alive with resource left).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a robot or task not in the scenario;
    /// [`SimError::Token`] for a completion the token does not allow.
    pub fn apply_motion(&mut self, robot: RobotId, motion: &Motion) -> Result<(), SimError> {
        let index = self.world.robot_index(robot)?;
        self.world.apply_motion(index, motion)
    }

    /// Ends the tick: deadlines, the termination test, and the new headings of the robots
    /// that `wants_heading` names (robot order, one wander draw each). Returns whether the
    /// run has ended and the headings as `(robot, heading)`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a robot not in the scenario.
    pub fn end_tick(
        &mut self,
        wants_heading: &[RobotId],
    ) -> Result<(bool, Vec<(RobotId, f64)>), SimError> {
        let mut wanting = Vec::with_capacity(wants_heading.len());
        for &id in wants_heading {
            wanting.push(self.world.robot_index(id)?);
        }
        // Robot order, as the simulator's motion phase draws them.
        wanting.sort_unstable();
        wanting.dedup();
        self.world.end_tick(&mut crate::NoObserver)?;
        let headings = wanting
            .into_iter()
            .map(|i| (self.world.robots()[i].id, self.world.draw_heading(i)))
            .collect();
        Ok((self.world.is_done(), headings))
    }

    /// Whether the run has ended.
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.world.is_done()
    }

    /// The run's report, with the robots' allocator evaluations and wall time.
    #[must_use]
    pub fn report(&self) -> crate::RunReport {
        let mut r = self.world.report();
        r.evaluations += self.evaluations;
        r.runtime_ms = self.runtime_ns as f64 / 1e6;
        r
    }
}
