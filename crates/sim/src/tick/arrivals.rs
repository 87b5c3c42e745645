//! Arrivals, at the start of a tick: the base station adds the tasks that become known to the
//! token (none in the paper: every task is known at the start).

use crate::{Scenario, SimError, TaskStatus, World};

/// The arrivals and deadlines still to come.
#[derive(Debug, Clone, Default)]
pub(super) struct Schedule {
    /// `(arrival tick, task)` of the tasks not known yet, soonest first, and the next one.
    arrivals: Vec<(u32, usize)>,
    next_arrival: usize,
    /// `(deadline tick, task)`, soonest first, and the next one.
    pub(super) deadlines: Vec<(u32, usize)>,
    pub(super) next_deadline: usize,
}

impl Schedule {
    /// The schedule of a run, `arrival[k]` for every task, and the tasks known at the start
    /// (in file order: the token's first positions).
    pub(super) fn new(arrival: &[u32], s: &Scenario) -> (Self, Vec<usize>) {
        let known = (0..arrival.len()).filter(|&k| arrival[k] == 0).collect();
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
        let schedule = Schedule {
            arrivals,
            next_arrival: 0,
            deadlines,
            next_deadline: 0,
        };
        (schedule, known)
    }

    /// Whether tasks are still to arrive.
    pub(super) fn pending(&self) -> bool {
        self.next_arrival < self.arrivals.len()
    }
}

impl World<'_> {
    /// The tasks that become known join the token; the robots judged unavailable are visited
    /// again (they were judged on the tasks known then). Returns the number that arrived.
    pub(super) fn arrival_phase(&mut self) -> Result<usize, SimError> {
        let mut n = 0;
        while let Some(&(t, k)) = self.schedule.arrivals.get(self.schedule.next_arrival) {
            if t > self.tick {
                break;
            }
            self.schedule.next_arrival += 1;
            if matches!(self.ledger.status()[k], TaskStatus::Missed { .. }) {
                // Its deadline passed before it arrived (Poisson arrivals ignore deadlines).
                continue;
            }
            self.board.add_task(self.tasks[k].id, k)?;
            self.ledger.arrive(k, self.tick);
            n += 1;
        }
        if n > 0 {
            self.board.token_keeping_tasks().reset_round();
        }
        Ok(n)
    }
}
