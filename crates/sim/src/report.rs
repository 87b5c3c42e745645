//! What one run measures (spec §7, and more).

use serde::{Deserialize, Serialize};

/// Completion of one target type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TypeCompletion {
    /// The target type.
    pub target_type: usize,
    /// Tasks of this type completed.
    pub completed: u32,
    /// Tasks of this type.
    pub total: u32,
}

/// The metrics of one run.
///
/// Everything here is a deterministic function of the scenario, the allocator, the
/// configuration and the run seed, except `runtime_ms` (wall time).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The scenario's name.
    pub scenario: String,
    /// The allocator's name.
    pub algorithm: String,
    /// The run's index in its experiment.
    pub run: u64,
    /// The seed the run's streams were derived from.
    pub seed: u64,
    /// Tasks completed.
    pub completed: u32,
    /// Tasks in the scenario.
    pub tasks: u32,
    /// `completed / tasks x 100` (100 for a scenario without tasks).
    pub completed_pct: f64,
    /// Mean over completed tasks of the responsible robot's affinity (Eq. 2); 0 if none.
    pub normalized_affinity: f64,
    /// Sum over completed tasks of the capability with which each was allocated.
    pub reward_sum: f64,
    /// Ticks at termination / mission ticks (as in Schwarzrock et al.'s code).
    pub resource_utilization: f64,
    /// Exchanged messages: every transmission of the token (issues, passes, re-issues, and
    /// over a lossy radio the lost sends and the copies after a lost acknowledgement).
    pub messages: u64,
    /// Wall time spent inside the allocator, in milliseconds (hardware-dependent; 0 when not
    /// measured).
    pub runtime_ms: f64,
    /// Completion per target type.
    pub per_type: Vec<TypeCompletion>,
    /// Total distance travelled by all robots, in pixels (wandering included).
    pub distance_travelled: f64,
    /// Robot-ticks spent idle (wandering, no task).
    pub idle_ticks: u64,
    /// Robots that failed.
    pub failures: u32,
    /// Tasks released by failed robots (each release counted).
    pub released_tasks: u32,
    /// Released tasks claimed again afterwards.
    pub reallocated_tasks: u32,
    /// The tick of the last completion, if any.
    pub last_completion_tick: Option<u32>,
    /// Ticks until termination.
    pub ticks: u32,
    /// Capability evaluations the allocator performed (deterministic; shows pruning).
    #[serde(default)]
    pub evaluations: u64,
    /// Retransmissions of the token (sends after the first to one receiver; 0 on a perfect
    /// radio).
    #[serde(default)]
    pub retransmissions: u64,
    /// Ticks during which the token was in flight between two robots.
    #[serde(default)]
    pub ticks_in_flight: u64,
    /// Ticks during which the holder could not pass the token (nobody in range, or a receiver
    /// being given up).
    #[serde(default)]
    pub ticks_stalled: u64,
    /// Tasks whose deadline passed before they were completed.
    #[serde(default)]
    pub tasks_missed: u32,
    /// Mean ticks from a task's arrival (0 for those known at the start) to its first claim,
    /// over the claimed tasks.
    #[serde(default)]
    pub claim_latency_mean: f64,
    /// 95th percentile (nearest rank) of the same.
    #[serde(default)]
    pub claim_latency_p95: f64,
    /// Mean ticks from a task's arrival to its completion, over the completed tasks.
    #[serde(default)]
    pub completion_latency_mean: f64,
    /// 95th percentile (nearest rank) of the same.
    #[serde(default)]
    pub completion_latency_p95: f64,
}

/// `done / tasks x 100` (100 for no task), and the mean of `sum` over `done` (0 for none):
/// the report's completion and Eq. 2's normalised affinity.
pub(crate) fn completion(done: u32, tasks: usize, sum: f64) -> (f64, f64) {
    let pct = if tasks == 0 {
        100.0
    } else {
        100.0 * f64::from(done) / tasks as f64
    };
    let mean = if done == 0 {
        0.0
    } else {
        sum / f64::from(done)
    };
    (pct, mean)
}

/// Mean and 95th percentile (nearest rank) of `xs` (0 and 0 when empty).
pub(crate) fn mean_p95(mut xs: Vec<f64>) -> (f64, f64) {
    if xs.is_empty() {
        return (0.0, 0.0);
    }
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    xs.sort_by(f64::total_cmp);
    let rank = ((0.95 * xs.len() as f64).ceil() as usize).clamp(1, xs.len());
    (mean, xs[rank - 1])
}

impl RunReport {
    /// The report with `runtime_ms` zeroed, for comparisons that must ignore wall time.
    #[must_use]
    pub fn without_runtime(&self) -> RunReport {
        RunReport {
            runtime_ms: 0.0,
            ..self.clone()
        }
    }
}
