//! Robot failures of the dynamic scenario: Eq. (8), scheduled failures, and their draws.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::Rng;
use serde::{Deserialize, Serialize};

use crate::{RobotState, SimError};

/// Which robots may still fail (spec Q5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum FailureScope {
    /// Every alive robot, for the whole run (the default).
    #[default]
    WholeRun,
    /// Only robots whose mission is not over: a robot that has spent its resource no longer
    /// fails (so the tasks it holds are not released).
    UntilResourceSpent,
}

/// The default rate parameter of Eq. (8) (spec §2: calibrated on one of the paper's claims).
pub const DEFAULT_H: f64 = 150_000.0;

/// How robots fail. Failures are drawn at the start of each tick `t >= 1`, before the token
/// pass (spec §2 Eq. 8, RECONSTRUCTED; the paper gives only the shape: very unlikely early,
/// growing as the mission proceeds, with `p` robots and an integer `h`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
#[non_exhaustive]
pub enum FailureModel {
    /// No random failures (the static scenario); scheduled failures still apply.
    #[default]
    None,
    /// Each alive robot fails at tick `t` with probability `t / h` (the default form):
    /// expected team failures per tick `p_alive t / h`; by the end of a mission of `T` ticks
    /// about `1 - exp(-T^2 / 2h)` of the robots have failed.
    PerRobot {
        /// The rate parameter.
        h: f64,
    },
    /// Each alive robot fails at tick `t` with probability `t / (h p)`, `p` the team size.
    PDivided {
        /// The rate parameter.
        h: f64,
    },
    /// At tick `t`, with probability `t / (h p)`, one uniformly random alive robot fails.
    Event {
        /// The rate parameter.
        h: f64,
    },
}

impl FailureModel {
    /// The paper's dynamic scenario: per-robot failures with `h = 150 000`.
    #[must_use]
    pub fn paper_dynamic() -> Self {
        FailureModel::PerRobot { h: DEFAULT_H }
    }

    /// Checks the rate parameter.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] unless `h` is finite and positive.
    pub fn validate(&self) -> Result<(), SimError> {
        match *self {
            FailureModel::None => Ok(()),
            FailureModel::PerRobot { h }
            | FailureModel::PDivided { h }
            | FailureModel::Event { h } => {
                if h.is_finite() && h > 0.0 {
                    Ok(())
                } else {
                    Err(SimError::InvalidParameter {
                        name: "h",
                        reason: format!(
                            "the failure rate parameter must be finite and > 0, got {h}"
                        ),
                    })
                }
            }
        }
    }
}

impl FailureModel {
    /// Pushes onto `out` the indices of the robots that fail at tick `t`, in increasing order:
    /// the model's random failures drawn from `rng` (the run's failure stream), then the
    /// scenario's failures scheduled for `t`.
    ///
    /// The draws depend only on the tick and on which robots are alive, so the failure stream
    /// is consumed the same way whatever the allocator does.
    pub(crate) fn draw(
        &self,
        t: u32,
        robots: &[RobotState],
        scope: FailureScope,
        team: usize,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<usize>,
    ) {
        out.clear();
        // Who may fail: every alive robot, or (scope) those whose mission is not over.
        let may = |r: &RobotState| r.alive && (scope == FailureScope::WholeRun || r.resource > 0);
        let tf = f64::from(t);
        let p = team as f64;
        match *self {
            FailureModel::None => {}
            FailureModel::PerRobot { h } | FailureModel::PDivided { h } => {
                let prob = match self {
                    FailureModel::PerRobot { .. } => tf / h,
                    _ => tf / (h * p),
                };
                for (i, r) in robots.iter().enumerate() {
                    if may(r) && frta_rng::uniform01(rng) < prob {
                        out.push(i);
                    }
                }
            }
            FailureModel::Event { h } => {
                let alive = robots.iter().filter(|r| may(r)).count();
                if alive > 0 && frta_rng::uniform01(rng) < tf / (h * p) {
                    let k = frta_rng::index_from_bits(rng.next_u64(), alive as u64) as usize;
                    if let Some((i, _)) = robots.iter().enumerate().filter(|(_, r)| may(r)).nth(k) {
                        out.push(i);
                    }
                }
            }
        }
        for (i, r) in robots.iter().enumerate() {
            if may(r) && r.fail_at == Some(t) && !out.contains(&i) {
                out.push(i);
            }
        }
        out.sort_unstable();
    }
}
