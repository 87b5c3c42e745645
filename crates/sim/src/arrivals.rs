//! Tasks that arrive while the team works, and deadlines: when each task becomes known, the
//! base station adding it to the token; a task not completed by its deadline expiring.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::rng::{Stream, stream};
use crate::{Scenario, SimError, World};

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

/// The arrivals and deadlines still to come, and which task each token position holds.
#[derive(Debug, Clone, Default)]
pub(crate) struct Schedule {
    /// Scenario index of each token position.
    pub(crate) token_task: Vec<usize>,
    /// `(arrival tick, task)` of the tasks not known yet, soonest first, and the next one.
    arrivals: Vec<(u32, usize)>,
    next_arrival: usize,
    /// `(deadline tick, task)`, soonest first, and the next one.
    deadlines: Vec<(u32, usize)>,
    next_deadline: usize,
}

impl Schedule {
    /// The schedule of a run: `arrival[k]` for every task; the tasks known at the start (in
    /// file order) go into the token first.
    pub(crate) fn new(arrival: &[u32], s: &Scenario) -> Self {
        let token_task = (0..arrival.len()).filter(|&k| arrival[k] == 0).collect();
        let mut arrivals: Vec<(u32, usize)> = (0..arrival.len())
            .filter(|&k| arrival[k] > 0 && arrival[k] != u32::MAX)
            .map(|k| (arrival[k], k))
            .collect();
        arrivals.sort_unstable();
        let mut deadlines: Vec<(u32, usize)> = s
            .tasks
            .iter()
            .enumerate()
            .filter_map(|(k, t)| t.deadline_tick.map(|d| (d, k)))
            .collect();
        deadlines.sort_unstable();
        Schedule {
            token_task,
            arrivals,
            next_arrival: 0,
            deadlines,
            next_deadline: 0,
        }
    }

    /// Whether tasks are still to arrive.
    pub(crate) fn pending(&self) -> bool {
        self.next_arrival < self.arrivals.len()
    }
}

impl World<'_> {
    /// Arrivals, at the start of a tick: the base station adds the tasks that become known to
    /// the token; the robots judged unavailable are visited again (they were judged on the
    /// tasks known then). Returns the number that arrived.
    pub(crate) fn arrival_phase(&mut self) -> Result<usize, SimError> {
        let mut n = 0;
        while let Some(&(t, k)) = self.arrivals.arrivals.get(self.arrivals.next_arrival) {
            if t > self.tick {
                break;
            }
            self.arrivals.next_arrival += 1;
            if matches!(self.ledger.status()[k], crate::TaskStatus::Missed { .. }) {
                // Its deadline passed before it arrived (Poisson arrivals ignore deadlines).
                continue;
            }
            self.token.add_task(self.tasks[k].id)?;
            self.arrivals.token_task.push(k);
            self.ledger.arrive(k, self.tick);
            self.visit.stale = true;
            n += 1;
        }
        if n > 0 {
            self.token.reset_round();
        }
        Ok(n)
    }

    /// Deadlines, at the end of a tick: a task due by now and not completed expires (it leaves
    /// the token; its claimant drops it and gets its resource back). Returns the number.
    pub(crate) fn deadline_phase(&mut self) -> Result<usize, SimError> {
        let mut n = 0;
        while let Some(&(d, k)) = self.arrivals.deadlines.get(self.arrivals.next_deadline) {
            if d > self.tick {
                break;
            }
            self.arrivals.next_deadline += 1;
            if matches!(
                self.ledger.status()[k],
                crate::TaskStatus::Completed { .. } | crate::TaskStatus::Missed { .. }
            ) {
                continue;
            }
            if !matches!(self.ledger.status()[k], crate::TaskStatus::Pending) {
                self.token.expire_task(self.tasks[k].id)?;
                self.visit.stale = true;
            }
            for r in &mut self.robots {
                r.drop_task(k);
            }
            self.ledger.miss(k, d);
            n += 1;
        }
        Ok(n)
    }
}
