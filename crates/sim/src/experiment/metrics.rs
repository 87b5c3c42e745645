//! The metrics of a cell, each aggregated over its runs.

use serde::{Deserialize, Serialize};

use super::stats::{Accumulator, Stat};
use crate::RunReport;

/// The aggregated metrics of a cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Completed tasks, %.
    pub completed_pct: Stat,
    /// Normalised affinity.
    pub normalized_affinity: Stat,
    /// Reward sum.
    pub reward_sum: Stat,
    /// Resource utilisation.
    pub resource_utilization: Stat,
    /// Exchanged messages.
    pub messages: Stat,
    /// Allocation run time, ms (wall time).
    pub runtime_ms: Stat,
    /// Distance travelled, px.
    pub distance_travelled: Stat,
    /// Idle robot-ticks.
    pub idle_ticks: Stat,
    /// Failures.
    pub failures: Stat,
    /// Released tasks.
    pub released_tasks: Stat,
    /// Re-allocated tasks.
    pub reallocated_tasks: Stat,
    /// Tick of the last completion (runs without a completion count as 0).
    pub last_completion_tick: Stat,
    /// Retransmissions of the token.
    #[serde(default = "Stat::zero")]
    pub retransmissions: Stat,
    /// Ticks with the token in flight.
    #[serde(default = "Stat::zero")]
    pub ticks_in_flight: Stat,
    /// Ticks with the holder stalled.
    #[serde(default = "Stat::zero")]
    pub ticks_stalled: Stat,
    /// Tasks missed (deadlines).
    #[serde(default = "Stat::zero")]
    pub tasks_missed: Stat,
    /// Mean arrival-to-claim latency.
    #[serde(default = "Stat::zero")]
    pub claim_latency_mean: Stat,
    /// 95th percentile arrival-to-claim latency.
    #[serde(default = "Stat::zero")]
    pub claim_latency_p95: Stat,
    /// Mean arrival-to-completion latency.
    #[serde(default = "Stat::zero")]
    pub completion_latency_mean: Stat,
    /// 95th percentile arrival-to-completion latency.
    #[serde(default = "Stat::zero")]
    pub completion_latency_p95: Stat,
}

/// The values of a run report that [`Metrics`] aggregates, in [`Metrics::named`] order.
fn metric_values(r: &RunReport) -> [f64; METRICS] {
    [
        r.completed_pct,
        r.normalized_affinity,
        r.reward_sum,
        r.resource_utilization,
        r.messages as f64,
        r.runtime_ms,
        r.distance_travelled,
        r.idle_ticks as f64,
        f64::from(r.failures),
        f64::from(r.released_tasks),
        f64::from(r.reallocated_tasks),
        f64::from(r.last_completion_tick.unwrap_or(0)),
        r.retransmissions as f64,
        r.ticks_in_flight as f64,
        r.ticks_stalled as f64,
        f64::from(r.tasks_missed),
        r.claim_latency_mean,
        r.claim_latency_p95,
        r.completion_latency_mean,
        r.completion_latency_p95,
    ]
}

/// The number of aggregated metrics.
const METRICS: usize = 20;

/// [`Metrics`] of a stream of run reports, one at a time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MetricsAccumulator {
    acc: [Accumulator; METRICS],
}

impl MetricsAccumulator {
    /// Adds one run.
    pub fn add(&mut self, r: &RunReport) {
        for (a, x) in self.acc.iter_mut().zip(metric_values(r)) {
            a.add(x);
        }
    }

    /// Runs added.
    #[must_use]
    pub fn runs(&self) -> u64 {
        self.acc[0].count()
    }

    /// The aggregates so far.
    #[must_use]
    pub fn metrics(&self) -> Metrics {
        let s = |k: usize| self.acc[k].stat();
        Metrics {
            completed_pct: s(0),
            normalized_affinity: s(1),
            reward_sum: s(2),
            resource_utilization: s(3),
            messages: s(4),
            runtime_ms: s(5),
            distance_travelled: s(6),
            idle_ticks: s(7),
            failures: s(8),
            released_tasks: s(9),
            reallocated_tasks: s(10),
            last_completion_tick: s(11),
            retransmissions: s(12),
            ticks_in_flight: s(13),
            ticks_stalled: s(14),
            tasks_missed: s(15),
            claim_latency_mean: s(16),
            claim_latency_p95: s(17),
            completion_latency_mean: s(18),
            completion_latency_p95: s(19),
        }
    }
}

impl Metrics {
    /// Aggregates run reports, in order.
    #[must_use]
    pub fn of(reports: &[RunReport]) -> Metrics {
        let mut a = MetricsAccumulator::default();
        for r in reports {
            a.add(r);
        }
        a.metrics()
    }

    /// The metrics by name, in report order.
    #[must_use]
    pub fn named(&self) -> [(&'static str, Stat); METRICS] {
        [
            ("completed_pct", self.completed_pct),
            ("normalized_affinity", self.normalized_affinity),
            ("reward_sum", self.reward_sum),
            ("resource_utilization", self.resource_utilization),
            ("messages", self.messages),
            ("runtime_ms", self.runtime_ms),
            ("distance_travelled", self.distance_travelled),
            ("idle_ticks", self.idle_ticks),
            ("failures", self.failures),
            ("released_tasks", self.released_tasks),
            ("reallocated_tasks", self.reallocated_tasks),
            ("last_completion_tick", self.last_completion_tick),
            ("retransmissions", self.retransmissions),
            ("ticks_in_flight", self.ticks_in_flight),
            ("ticks_stalled", self.ticks_stalled),
            ("tasks_missed", self.tasks_missed),
            ("claim_latency_mean", self.claim_latency_mean),
            ("claim_latency_p95", self.claim_latency_p95),
            ("completion_latency_mean", self.completion_latency_mean),
            ("completion_latency_p95", self.completion_latency_p95),
        ]
    }
}
