//! The settings of a run beyond the scenario and the allocator.

use frta_alloc::CostModel;
use serde::{Deserialize, Serialize};

use std::str::FromStr;

use crate::coordination::{Coordination, Valuation};
use crate::reward::Reward;
use crate::{Arrival, Arrivals, Comm, FailureModel, FailureScope, SimError};

/// When the token visit happens in a tick (spec Q11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum PassTiming {
    /// After the failures, before motion (\[48\]'s order; the default).
    #[default]
    BeforeMotion,
    /// After motion, arrival and execution.
    AfterMotion,
}

/// What becomes of a task a robot was executing when it failed (spec Q5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum PartialWork {
    /// Lost: the next robot executes the task in full (the default).
    #[default]
    Lost,
    /// Kept: the next robot executes only the ticks left.
    Resumed,
}

/// What Algorithm 2 releases when a robot fails (spec Q9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Release {
    /// The failed robot's uncompleted tasks (the default).
    #[default]
    FailedRobot,
    /// A full reshuffle: also every task another robot has claimed but not started.
    FullReshuffle,
}

/// How resource utilisation is read (spec Q7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Utilization {
    /// Ticks at termination / mission ticks (\[48\]; the default).
    #[default]
    Ticks,
    /// Resource spent by all robots / (robots x mission ticks).
    ResourceSpent,
}

/// Whether the token visit keeps the unallocated tasks in a grid ([`frta_alloc::TaskIndex`]),
/// so that a visit looks only at the tasks within the robot's reach. Exact: the run is the
/// same either way (a property test); only its speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum TaskIndexing {
    /// For scenarios of at least [`INDEX_MIN_TASKS`] tasks (the default).
    #[default]
    Auto,
    /// Always.
    On,
    /// Never: every visit scans the candidate list.
    Off,
}

/// The scenario size from which [`TaskIndexing::Auto`] uses the grid: below it a scan of
/// the candidates is as fast as keeping the grid (docs/benchmarks.md).
pub const INDEX_MIN_TASKS: usize = 4_096;

impl TaskIndexing {
    /// Whether a scenario of `tasks` tasks uses the grid.
    #[must_use]
    pub fn applies(self, tasks: usize) -> bool {
        match self {
            TaskIndexing::Auto => tasks >= INDEX_MIN_TASKS,
            TaskIndexing::On => true,
            TaskIndexing::Off => false,
        }
    }
}

impl FromStr for TaskIndexing {
    type Err = SimError;

    /// `auto`, `on` or `off`, as on command lines.
    fn from_str(s: &str) -> Result<Self, SimError> {
        match s.trim() {
            "auto" => Ok(TaskIndexing::Auto),
            "on" => Ok(TaskIndexing::On),
            "off" => Ok(TaskIndexing::Off),
            other => Err(SimError::InvalidParameter {
                name: "task_index",
                reason: format!(
                    "'{}' is not one of auto, on, off",
                    crate::error::short(other)
                ),
            }),
        }
    }
}

/// Settings of a run beyond the scenario and the allocator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Random failures (the dynamic scenario); scheduled failures of the scenario always apply.
    pub failures: FailureModel,
    /// The arrival rule.
    pub arrival: Arrival,
    /// The cost model used for Algorithm 1's line 15 (who becomes unavailable); the paper's
    /// default, the same as the allocators'.
    pub cost: CostModel,
    /// Whether to measure the wall time spent in the allocator.
    pub measure_runtime: bool,
    /// When the token visit happens in a tick.
    #[serde(default)]
    pub pass_timing: PassTiming,
    /// Which robots may still fail.
    #[serde(default)]
    pub failure_scope: FailureScope,
    /// What becomes of a failed robot's task under way.
    #[serde(default)]
    pub partial_work: PartialWork,
    /// What a failure releases.
    #[serde(default)]
    pub release: Release,
    /// The capability of the reward.
    #[serde(default)]
    pub reward: Reward,
    /// The reading of resource utilisation.
    #[serde(default)]
    pub utilization: Utilization,
    /// The radio (the paper's: perfect).
    #[serde(default)]
    pub comm: Comm,
    /// When the tasks become known (the paper's: all at the start).
    #[serde(default)]
    pub arrivals: Arrivals,
    /// How many mission tokens the team has (the paper's: one). More is the scale-out mode:
    /// one token per region of the world ([`crate::Partition`]).
    #[serde(default)]
    pub tokens: Tokens,
    /// Whether visits use a grid of the unallocated tasks (exact; a matter of speed).
    #[serde(default)]
    pub task_index: TaskIndexing,
    /// How the robots coordinate (the paper's: the token; [`crate::market`] for the others).
    #[serde(default)]
    pub coordination: Coordination,
    /// How the market protocols value a task (the token's allocators have their own).
    #[serde(default)]
    pub valuation: Valuation,
    /// Whether every message's size is measured, into the report's `bytes` (the size of its
    /// frame in `frta_token::wire`'s format, authenticated). Off by default: measuring costs
    /// a serialisation per message, and a report then says 0.
    #[serde(default)]
    pub count_bytes: bool,
    /// The most tasks the team may claim in one tick, whatever its protocol (`None`, the
    /// default: no limit beyond each protocol's own: the token's hops a tick and picks a
    /// visit, a market protocol's rounds a tick). The same budget for every contender is
    /// what makes a comparison of their allocation speed fair; the paper's token claims at
    /// most 2 a tick (one visit, two picks). Under a budget, the picks of a visit beyond it
    /// are not made, an auction holds no further round, the planner awards its most valued
    /// assignments first, and a CBBA robot whose commit does not fit waits for the next tick
    /// (robots in index order). At most [`MAX_CLAIMS_PER_TICK`].
    #[serde(default)]
    pub claims_per_tick: Option<u32>,
}

/// The largest [`SimConfig::claims_per_tick`].
pub const MAX_CLAIMS_PER_TICK: u32 = 1_000_000;

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            failures: FailureModel::None,
            arrival: Arrival::Land,
            cost: CostModel::default(),
            measure_runtime: true,
            pass_timing: PassTiming::default(),
            failure_scope: FailureScope::default(),
            partial_work: PartialWork::default(),
            release: Release::default(),
            reward: Reward::default(),
            utilization: Utilization::default(),
            comm: Comm::default(),
            arrivals: Arrivals::default(),
            tokens: Tokens::default(),
            task_index: TaskIndexing::default(),
            coordination: Coordination::default(),
            valuation: Valuation::default(),
            count_bytes: false,
            claims_per_tick: None,
        }
    }
}

impl SimConfig {
    /// The paper's static scenario.
    #[must_use]
    pub fn static_scenario() -> Self {
        Self::default()
    }

    /// The paper's dynamic scenario: per-robot failures with `h = 150 000`.
    #[must_use]
    pub fn dynamic_scenario() -> Self {
        Self {
            failures: FailureModel::paper_dynamic(),
            ..Self::default()
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for an invalid failure model.
    pub fn validate(&self) -> Result<(), SimError> {
        self.failures.validate()?;
        self.comm.validate()?;
        self.tokens.validate()?;
        self.coordination.validate()?;
        if let Some(b) = self.claims_per_tick
            && !(1..=MAX_CLAIMS_PER_TICK).contains(&b)
        {
            return Err(SimError::InvalidParameter {
                name: "claims_per_tick",
                reason: format!("must be from 1 to {MAX_CLAIMS_PER_TICK}, got {b}"),
            });
        }
        if !self.coordination.is_token() && self.comm.latency > 0 {
            return Err(SimError::InvalidParameter {
                name: "comm.latency",
                reason: format!(
                    "the {} protocol's rounds complete within a tick: latency must be 0 \
                     (retries still take their ack_timeout)",
                    self.coordination.name()
                ),
            });
        }
        if !self.coordination.is_token() && self.tokens != Tokens::One {
            return Err(SimError::InvalidParameter {
                name: "coordination",
                reason: format!(
                    "the {} protocol runs one world: tokens must be one",
                    self.coordination.name()
                ),
            });
        }
        self.arrivals.validate()
    }
}

/// The most tokens (regions) a run may have.
pub const MAX_TOKENS: u32 = 1 << 16;

/// The robots per token that [`Tokens::Auto`] aims at. Measured (docs/benchmarks.md,
/// "Scale-out"): at instance 4's density a token with about 50 robots allocates all its tasks
/// well within 1 000 ticks, while larger regions pay for longer candidate lists and smaller
/// ones for more imbalance between regions.
pub const AUTO_ROBOTS_PER_TOKEN: u32 = 50;

/// How many mission tokens a run has.
///
/// The default is the paper's: one token for the whole team. With more, the world is cut into
/// regions, each with its own token ([`crate::Partition`]).
///
/// In JSON: `"one"`, `"auto"` or `{"count": 16}`; on command lines ([`FromStr`]): `1`,
/// `auto` or a count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Tokens {
    /// One token (the paper's model; the default).
    #[default]
    One,
    /// About this many regions, each with its own token (a grid of cells; cells without
    /// robots or without tasks are merged into their nearest neighbour, so there may be
    /// fewer).
    Count(u32),
    /// One region per [`AUTO_ROBOTS_PER_TOKEN`] robots.
    Auto,
}

impl Tokens {
    /// The number of grid cells asked for a team of `robots`.
    #[must_use]
    pub fn cells(self, robots: usize) -> u32 {
        match self {
            Tokens::One => 1,
            Tokens::Count(k) => k.clamp(1, MAX_TOKENS),
            Tokens::Auto => {
                let k = robots.div_ceil(AUTO_ROBOTS_PER_TOKEN as usize);
                u32::try_from(k).unwrap_or(MAX_TOKENS).clamp(1, MAX_TOKENS)
            }
        }
    }

    /// Checks the count.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a count of 0 or above [`MAX_TOKENS`].
    pub fn validate(self) -> Result<(), SimError> {
        match self {
            Tokens::Count(k) if k == 0 || k > MAX_TOKENS => Err(SimError::InvalidParameter {
                name: "tokens",
                reason: format!("must be from 1 to {MAX_TOKENS} (frta_sim::MAX_TOKENS), got {k}"),
            }),
            _ => Ok(()),
        }
    }
}

impl FromStr for Tokens {
    type Err = SimError;

    fn from_str(s: &str) -> Result<Self, SimError> {
        let t = match s.trim() {
            "auto" => Tokens::Auto,
            "1" | "one" => Tokens::One,
            n => Tokens::Count(n.parse().map_err(|_| SimError::InvalidParameter {
                name: "tokens",
                reason: format!("'{}' is neither 'auto' nor a count", crate::error::short(n)),
            })?),
        };
        t.validate()?;
        Ok(t)
    }
}
