//! What one run measures (spec §7, and more).

use serde::{Deserialize, Serialize};

use crate::ledger::{Ledger, TaskStatus};
use crate::{RobotState, Scenario, Utilization};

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
    /// The allocator's name (under a market protocol, the valuation's).
    pub algorithm: String,
    /// How the robots coordinated: `"token"` (the paper's), `"auction"`, `"cbba"` or
    /// `"assignment"` ([`crate::Coordination`]).
    #[serde(default = "token_protocol")]
    pub protocol: String,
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
    /// The bytes of those messages' frames, when [`crate::SimConfig::count_bytes`] (else 0).
    #[serde(default)]
    pub bytes: u64,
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
    /// The tick by which 90 % of the tasks had been claimed at least once (`None`: never).
    #[serde(default)]
    pub ticks_to_90_allocated: Option<u32>,
    /// Under a market protocol, the distance robots travelled towards tasks another robot
    /// did (two robots that went for one task: the first to get there does it); 0 for the
    /// token, whose claims never clash.
    #[serde(default)]
    pub wasted_travel: f64,
    /// The times a robot left a task it had taken because another did it (the clashes
    /// behind `wasted_travel`).
    #[serde(default)]
    pub conflicts: u64,
}

fn token_protocol() -> String {
    "token".into()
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

/// What a run's report is of: the whole scenario, its allocator, its reading of resource use,
/// its seed and index.
pub(crate) struct Of<'r> {
    pub(crate) scenario: &'r Scenario,
    pub(crate) algorithm: &'r str,
    pub(crate) protocol: &'r str,
    pub(crate) utilization: Utilization,
    pub(crate) seed: u64,
    pub(crate) run: u64,
}

/// One world's share of a run (the whole run's, or one region's): its scenario, robots and
/// ledger, and its counts.
pub(crate) struct Part<'w> {
    pub(crate) scenario: &'w Scenario,
    pub(crate) robots: &'w [RobotState],
    pub(crate) ledger: &'w Ledger,
    pub(crate) tick: u32,
    pub(crate) messages: u64,
    pub(crate) bytes: u64,
    pub(crate) retransmissions: u64,
    pub(crate) ticks_in_flight: u64,
    pub(crate) ticks_stalled: u64,
    pub(crate) evaluations: u64,
    pub(crate) runtime_ns: u128,
    pub(crate) wasted_travel: f64,
    pub(crate) conflicts: u64,
}

/// A part's sums over its completed tasks.
struct Sums {
    reward: f64,
    affinity: f64,
}

/// Completion per target type of `parts` into `per_type`, and each part's sums.
fn completions(parts: &[Part<'_>], per_type: &mut [TypeCompletion]) -> Vec<Sums> {
    let mut sums = Vec::with_capacity(parts.len());
    for p in parts {
        let (mut reward, mut affinity) = (0.0, 0.0);
        for (task, status) in p.scenario.tasks.iter().zip(p.ledger.status()) {
            let Some(t) = per_type.get_mut(task.target_type) else {
                continue;
            };
            t.total += 1;
            if let TaskStatus::Completed {
                robot, capability, ..
            } = *status
            {
                t.completed += 1;
                reward += capability;
                affinity += p.robots[robot].affinity[task.target_type];
            }
        }
        sums.push(Sums { reward, affinity });
    }
    sums
}

/// The report of a run made of `parts`: counts and sums added (each part's sum first, so
/// that a run of one part and each region's share add up as they are), latencies over all
/// tasks, ticks the longest part's.
pub(crate) fn build(of: &Of<'_>, parts: &[Part<'_>]) -> RunReport {
    let scenario = of.scenario;
    let mut per_type: Vec<TypeCompletion> = (0..scenario.affinity.target_types())
        .map(|y| TypeCompletion {
            target_type: y,
            completed: 0,
            total: 0,
        })
        .collect();
    let sums = completions(parts, &mut per_type);
    let (mut claim, mut complete) = (Vec::new(), Vec::new());
    for p in parts {
        let (c, d) = p.ledger.latencies();
        claim.extend(c);
        complete.extend(d);
    }
    let (claim_mean, claim_p95) = mean_p95(claim);
    let (done_mean, done_p95) = mean_p95(complete);
    let sum_u64 = |f: fn(&Part<'_>) -> u64| parts.iter().map(f).sum::<u64>();
    let done = parts
        .iter()
        .map(|p| p.ledger.completed() as u32)
        .sum::<u32>();
    let m = scenario.tasks.len();
    let ticks = parts.iter().map(|p| p.tick).max().unwrap_or(0);
    let affinity_sum: f64 = sums.iter().map(|s| s.affinity).sum();
    let robots = || parts.iter().flat_map(|p| p.robots);
    let (completed_pct, normalized_affinity) = completion(done, m, affinity_sum);
    RunReport {
        scenario: scenario.name.clone(),
        algorithm: of.algorithm.to_owned(),
        protocol: of.protocol.to_owned(),
        run: of.run,
        seed: of.seed,
        completed: done,
        tasks: m as u32,
        completed_pct,
        normalized_affinity,
        reward_sum: sums.iter().map(|s| s.reward).sum(),
        resource_utilization: utilization(of, ticks, robots()),
        messages: sum_u64(|p| p.messages),
        bytes: sum_u64(|p| p.bytes),
        runtime_ms: parts.iter().map(|p| p.runtime_ns as f64 / 1e6).sum(),
        per_type,
        distance_travelled: parts
            .iter()
            .map(|p| p.robots.iter().map(|r| r.travelled).sum::<f64>())
            .sum(),
        idle_ticks: robots().map(|r| r.idle_ticks).sum(),
        failures: robots().filter(|r| !r.alive).count() as u32,
        released_tasks: parts.iter().map(|p| p.ledger.released()).sum(),
        reallocated_tasks: parts.iter().map(|p| p.ledger.reallocated()).sum(),
        last_completion_tick: parts
            .iter()
            .filter_map(|p| p.ledger.last_completion())
            .max(),
        ticks,
        evaluations: sum_u64(|p| p.evaluations),
        retransmissions: sum_u64(|p| p.retransmissions),
        ticks_in_flight: sum_u64(|p| p.ticks_in_flight),
        ticks_stalled: sum_u64(|p| p.ticks_stalled),
        tasks_missed: parts.iter().map(|p| p.ledger.missed() as u32).sum(),
        claim_latency_mean: claim_mean,
        claim_latency_p95: claim_p95,
        completion_latency_mean: done_mean,
        completion_latency_p95: done_p95,
        ticks_to_90_allocated: allocated_share_tick(parts, m, 0.9),
        wasted_travel: parts.iter().map(|p| p.wasted_travel).sum(),
        conflicts: sum_u64(|p| p.conflicts),
    }
}

/// The tick by which `share` of the `tasks` had been claimed at least once (`None`: never).
fn allocated_share_tick(parts: &[Part<'_>], tasks: usize, share: f64) -> Option<u32> {
    let need = (share * tasks as f64).ceil() as usize;
    if need == 0 {
        return None;
    }
    let mut ticks: Vec<u32> = parts.iter().flat_map(|p| p.ledger.first_claims()).collect();
    if ticks.len() < need {
        return None;
    }
    ticks.sort_unstable();
    Some(ticks[need - 1])
}

/// Resource use on the run's reading: ticks at termination over mission ticks, or resource
/// spent over resource given.
fn utilization<'a>(of: &Of<'_>, ticks: u32, robots: impl Iterator<Item = &'a RobotState>) -> f64 {
    let mission = f64::from(of.scenario.mission_ticks);
    match of.utilization {
        Utilization::Ticks => f64::from(ticks) / mission,
        Utilization::ResourceSpent => {
            let spent: f64 = robots
                .map(|r| f64::from(of.scenario.mission_ticks - r.resource))
                .sum();
            spent / (of.scenario.robots.len() as f64 * mission)
        }
    }
}
