//! When tasks become known: the model of arrivals (the phase that adds them to the token is
//! the tick's, in `tick/arrivals.rs`).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::rng::{Stream, stream};
use crate::{Scenario, SimError};

/// When the scenario's tasks become known.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Arrivals {
    /// As the scenario says: each task at its `arrival_tick`, at the start if it has none (the
    /// paper: every task at the start).
    #[default]
    Scenario,
    /// A Poisson process: the tasks, in file order, arrive with exponential gaps of mean
    /// `1 / rate` ticks from tick 0 (drawn per run from its own stream), ignoring their
    /// `arrival_tick`; those that would arrive after the mission never do. Deadlines stay
    /// absolute: a task due before it arrives is missed.
    Poisson {
        /// Tasks per tick, finite and > 0.
        rate: f64,
    },
}

impl Arrivals {
    /// Checks the rate.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] unless the rate is finite and > 0.
    pub fn validate(&self) -> Result<(), SimError> {
        match *self {
            Arrivals::Poisson { rate } if !(rate.is_finite() && rate > 0.0) => {
                Err(SimError::InvalidParameter {
                    name: "arrivals.rate",
                    reason: format!("must be finite and > 0, got {rate}"),
                })
            }
            _ => Ok(()),
        }
    }

    /// Each task's arrival tick (0: known at the start; `u32::MAX`: never, past the mission).
    pub(crate) fn ticks(&self, s: &Scenario, run_seed: u64) -> Vec<u32> {
        match *self {
            Arrivals::Scenario => s
                .tasks
                .iter()
                .map(|t| t.arrival_tick.unwrap_or(0))
                .collect(),
            Arrivals::Poisson { rate } => {
                let mut rng: ChaCha8Rng = stream(run_seed, Stream::Arrivals);
                let mut t = 0.0_f64;
                s.tasks
                    .iter()
                    .map(|_| {
                        t += -(1.0 - frta_rng::uniform01(&mut rng)).ln() / rate;
                        let tick = t.ceil();
                        if tick > f64::from(s.mission_ticks) {
                            u32::MAX
                        } else {
                            tick as u32
                        }
                    })
                    .collect()
            }
        }
    }
}
