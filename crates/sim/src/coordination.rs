//! How the robots coordinate ([`Coordination`]) and how the protocols value a task
//! ([`Valuation`]): the choices a configuration names, kept apart from the protocols that
//! run them ([`crate::market`]) so the configuration needs none of the protocols' code.

use serde::{Deserialize, Serialize};

use crate::SimError;

/// The most protocol rounds a tick may hold.
pub const MAX_ROUNDS_PER_TICK: u32 = 1_000;

/// The largest CBBA bundle.
pub const MAX_BUNDLE: usize = 16;

/// How the robots coordinate.
///
/// In JSON: `{"protocol": "token"}` (the default, and what an absent field means),
/// `{"protocol": "auction", "rounds_per_tick": 1}`, `{"protocol": "cbba", ...}` or
/// `{"protocol": "assignment"}`; the fields left out take their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "protocol", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum Coordination {
    /// The paper's: the token passed among the robots, an allocator deciding each visit.
    #[default]
    Token,
    /// A sequential single-item auction (Koenig et al., AAAI 2006; Lagoudakis et al., RSS
    /// 2005). Each round the base station announces the open tasks; every robot that hears
    /// it bids on the task it values most from where its plan leaves it (the tasks it has
    /// won so far included); the best bid overall wins its task (ties to the lower robot
    /// index, then the earlier task); the award is sent to the winner. One task a round.
    /// A failed robot's tasks go back to the open tasks (Algorithm 2's release), so to
    /// auction.
    Auction {
        /// Rounds a tick (the token: one visit a tick).
        #[serde(default = "one")]
        rounds_per_tick: u32,
    },
    /// The consensus-based bundle algorithm (Choi, Brunet and How, IEEE T-RO 2009; see
    /// [`cbba`](crate::market::cbba)). Each round every robot builds its bundle (up to `bundle` tasks, by marginal
    /// score along its path, bids warped to keep the marginal gains diminishing) over the
    /// open tasks, broadcasts its winning bids, winners and timestamps, and applies the
    /// consensus table to what it hears. A robot commits to its path (takes its tasks into
    /// its schedule) once its bundle has stayed the same for `agree_rounds` rounds; a commit
    /// the world has already given to another (two robots that could not hear each other)
    /// is refused and the robot learns who holds it. A winner not heard of for `stale_after`
    /// consensus rounds is forgotten: a lost robot's bids age out and its tasks are bid on again.
    Cbba {
        /// Consensus rounds a tick.
        #[serde(default = "one")]
        rounds_per_tick: u32,
        /// The most tasks in a bundle (the paper's two picks a decision).
        #[serde(default = "two")]
        bundle: usize,
        /// Rounds a bundle must stay the same before its robot commits to it.
        #[serde(default = "three")]
        agree_rounds: u32,
        /// Consensus rounds after which a silent winner is forgotten.
        #[serde(default = "ten")]
        stale_after: u32,
    },
    /// A central planner: the one-task-each assignment of largest total value over the idle
    /// robots, every tick (ST-SR-IA, Kuhn-Munkres; the `market` module's planner). It knows the robots only from
    /// their reports to the base station (each robot's state, each tick it has changed, sent
    /// through the radio and counted) and the tasks from its own book of awards; it sends
    /// each its award. Not an optimum of the mission: it plans one task per robot and tick,
    /// greedily in time (`frta_lab::study::optimum` solves small missions exactly).
    Assignment,
}

fn one() -> u32 {
    1
}
fn two() -> usize {
    2
}
fn three() -> u32 {
    3
}
fn ten() -> u32 {
    10
}

impl Coordination {
    /// CBBA with its defaults (one round a tick, bundles of two, three rounds to agree, ten
    /// ticks before a silent winner is forgotten).
    #[must_use]
    pub fn cbba() -> Self {
        Coordination::Cbba {
            rounds_per_tick: 1,
            bundle: 2,
            agree_rounds: 3,
            stale_after: 10,
        }
    }

    /// The auction with one round a tick.
    #[must_use]
    pub fn auction() -> Self {
        Coordination::Auction { rounds_per_tick: 1 }
    }

    /// Whether it is the token (the paper's).
    #[must_use]
    pub fn is_token(&self) -> bool {
        *self == Coordination::Token
    }

    /// Its name in reports: `"token"`, `"auction"`, `"cbba"` or `"assignment"`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Coordination::Token => "token",
            Coordination::Auction { .. } => "auction",
            Coordination::Cbba { .. } => "cbba",
            Coordination::Assignment => "assignment",
        }
    }

    /// Checks the counts.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] (`coordination`) for zero or too many rounds a tick
    /// ([`MAX_ROUNDS_PER_TICK`]), a bundle of 0 or above [`MAX_BUNDLE`], zero `agree_rounds`.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |reason: String| {
            Err(SimError::InvalidParameter {
                name: "coordination",
                reason,
            })
        };
        let rounds = match *self {
            Coordination::Auction { rounds_per_tick } => rounds_per_tick,
            Coordination::Cbba {
                rounds_per_tick,
                bundle,
                agree_rounds,
                ..
            } => {
                if bundle == 0 || bundle > MAX_BUNDLE {
                    return bad(format!(
                        "bundle must be from 1 to {MAX_BUNDLE}, got {bundle}"
                    ));
                }
                if agree_rounds == 0 {
                    return bad("agree_rounds must be at least 1".into());
                }
                rounds_per_tick
            }
            Coordination::Token | Coordination::Assignment => 1,
        };
        if rounds == 0 || rounds > MAX_ROUNDS_PER_TICK {
            return bad(format!(
                "rounds_per_tick must be from 1 to {MAX_ROUNDS_PER_TICK}, got {rounds}"
            ));
        }
        Ok(())
    }
}

/// How the protocols value a task for a robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Valuation {
    /// The FRTA system's capability `C` (`frta_fuzzy::presets::frta`) on Eq. (9)'s
    /// normalised distance and affinity: FRTA's own valuation, and the reward's yardstick.
    #[default]
    Common,
    /// SAL and LAL's linear capability `0.6 (1 - d) + 0.4 q` on the same inputs.
    Linear,
}

impl Valuation {
    /// Its name in reports: `"C"` or `"linear"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Valuation::Common => "C",
            Valuation::Linear => "linear",
        }
    }
}
