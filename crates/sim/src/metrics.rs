//! The run's metrics (spec §7, and more), read off a [`World`].

use crate::ledger::TaskStatus;
use crate::{RunReport, TypeCompletion, Utilization, World};

impl World<'_> {
    /// The report of the run so far (of the whole run once [`is_done`](Self::is_done)).
    #[must_use]
    pub fn report(&self) -> RunReport {
        let scenario = self.scenario;
        let m = scenario.tasks.len();
        let mut per_type: Vec<TypeCompletion> = (0..scenario.affinity.target_types())
            .map(|y| TypeCompletion {
                target_type: y,
                completed: 0,
                total: 0,
            })
            .collect();
        let (mut affinity_sum, mut reward_sum) = (0.0, 0.0);
        for (task, status) in scenario.tasks.iter().zip(self.ledger.status()) {
            per_type[task.target_type].total += 1;
            if let TaskStatus::Completed {
                robot, capability, ..
            } = *status
            {
                per_type[task.target_type].completed += 1;
                reward_sum += capability;
                affinity_sum += self.robots[robot].affinity[task.target_type];
            }
        }
        let done = self.ledger.completed() as u32;
        let (claim, complete) = self.ledger.latencies();
        let (claim_mean, claim_p95) = crate::report::mean_p95(claim);
        let (done_mean, done_p95) = crate::report::mean_p95(complete);
        RunReport {
            scenario: scenario.name.clone(),
            algorithm: self.allocator.name().to_owned(),
            run: self.run,
            seed: self.seed,
            completed: done,
            tasks: m as u32,
            completed_pct: crate::report::completion(done, m, affinity_sum).0,
            normalized_affinity: crate::report::completion(done, m, affinity_sum).1,
            reward_sum,
            resource_utilization: match self.config.utilization {
                Utilization::Ticks => f64::from(self.tick) / f64::from(scenario.mission_ticks),
                Utilization::ResourceSpent => {
                    let spent: f64 = self
                        .robots
                        .iter()
                        .map(|r| f64::from(scenario.mission_ticks - r.resource))
                        .sum();
                    spent / (self.robots.len() as f64 * f64::from(scenario.mission_ticks))
                }
            },
            messages: self.token.messages() + self.radio.extra,
            runtime_ms: self.visit.runtime_ns as f64 / 1e6,
            per_type,
            distance_travelled: self.robots.iter().map(|r| r.travelled).sum(),
            idle_ticks: self.robots.iter().map(|r| r.idle_ticks).sum(),
            failures: self.robots.iter().filter(|r| !r.alive).count() as u32,
            released_tasks: self.ledger.released(),
            reallocated_tasks: self.ledger.reallocated(),
            last_completion_tick: self.ledger.last_completion(),
            ticks: self.tick,
            evaluations: self.visit.ws.evaluations(),
            retransmissions: self.radio.retransmissions,
            ticks_in_flight: self.radio.ticks_in_flight,
            ticks_stalled: self.radio.ticks_stalled,
            tasks_missed: self.ledger.missed() as u32,
            claim_latency_mean: claim_mean,
            claim_latency_p95: claim_p95,
            completion_latency_mean: done_mean,
            completion_latency_p95: done_p95,
        }
    }

    /// Sum over completed tasks of the responsible robot's affinity (Eq. 2's numerator).
    pub(crate) fn affinity_sum(&self) -> f64 {
        self.scenario
            .tasks
            .iter()
            .zip(self.ledger.status())
            .filter_map(|(task, status)| match *status {
                TaskStatus::Completed { robot, .. } => {
                    Some(self.robots[robot].affinity[task.target_type])
                }
                _ => None,
            })
            .sum()
    }

    /// The report of the finished run.
    #[must_use]
    pub fn into_report(self) -> RunReport {
        self.report()
    }
}
