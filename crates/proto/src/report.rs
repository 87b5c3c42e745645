//! The team's report: the simulator's `RunReport` fields at the top level, the final token,
//! the completions counted per task, and what the network did.

use std::collections::BTreeMap;

use frta_sim::RunReport;
use frta_token::{MissionToken, TaskId};
use serde::{Deserialize, Serialize};

use crate::mission::Member;

/// A re-issue of the token by the base station.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reissue {
    /// The base station's tick.
    pub tick: u32,
    /// The epoch it raised to.
    pub epoch: u32,
}

/// How long the base station took to see a robot lost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// The robot.
    pub robot: u32,
    /// From the signal (SIGKILL or SIGSTOP) to its liveliness loss, ms.
    pub ms: f64,
}

/// Hand-over latency (publish to acknowledgement), ms.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Latency {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
}

impl Latency {
    /// The median and 99th percentile of `ms` (nearest rank); zeros when empty.
    #[must_use]
    pub fn of(ms: &[f64]) -> Self {
        if ms.is_empty() {
            return Latency::default();
        }
        let mut v = ms.to_vec();
        v.sort_by(f64::total_cmp);
        let rank = |p: f64| v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        Latency {
            p50: rank(0.50),
            p99: rank(0.99),
        }
    }
}

/// What the network did.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NetSection {
    /// Token envelopes published (hand-overs, issues, re-issues, resends).
    pub transmissions: u64,
    /// Resends after a missing acknowledgement.
    pub retransmissions: u64,
    /// Transmissions dropped on purpose at the sender (`--drop`).
    pub dropped: u64,
    /// Frames and reports refused, by reason.
    pub refused: BTreeMap<String, u64>,
    /// The base station's re-issues.
    pub reissues: Vec<Reissue>,
    /// Detection times of lost robots.
    pub detections: Vec<Detection>,
    /// Hand-over latency.
    pub hop_latency_ms: Latency,
    /// From each fault to the token moving again (its re-issue acknowledged, or the next
    /// hand-over), ms.
    pub recoveries_ms: Vec<f64>,
    /// Hand-overs measured.
    pub hops: usize,
    /// Bytes of the first token frame on the wire.
    pub token_frame_bytes: usize,
    /// Robot processes (the launcher's count, which it writes in; 0 where no launcher ran,
    /// as in a simulation of the protocol).
    pub processes: usize,
    /// "lockstep" or "free-running".
    pub clock: String,
    /// Wall time of the mission, ms.
    pub wall_ms: f64,
    /// Every completion the base station counted, in the order it counted them.
    #[serde(default)]
    pub counted: Vec<Counted>,
    /// Whether the mission ran without a key (`--insecure`): then anyone on the network who
    /// knows the mission id could speak for it.
    #[serde(default)]
    pub insecure: bool,
    /// The stations that led, one entry per leader, in order: the tick of the mission when it
    /// took over (the leader's own mission clock), its index and its Raft term (0 with one
    /// station, which leads from tick 0).
    #[serde(default)]
    pub leaders: Vec<Leader>,
    /// From each leader's loss (its last input) to the next leader's first heartbeat, ms.
    #[serde(default)]
    pub failovers_ms: Vec<f64>,
    /// The partitions the launcher carried out (it adds them after the run).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub partitions: Vec<AppliedPartition>,
}

/// A partition as it was carried out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AppliedPartition {
    /// The group cut off.
    pub group: Vec<Member>,
    /// When its links went down, ms after the mission started (as the launcher saw it).
    pub from_ms: f64,
    /// When they came back, ms after the mission started; `None` if the run ended first.
    pub to_ms: Option<f64>,
}

/// A station that led the mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Leader {
    /// The mission's tick when it took over.
    pub tick: u32,
    /// The station's index.
    pub station: u32,
    /// Its Raft term.
    pub term: u64,
}

/// A completion the base station counted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Counted {
    /// The task.
    pub task: u32,
    /// The robot whose report it came in.
    pub robot: u32,
    /// When, ms after the mission started on the base station's clock.
    pub ms: f64,
}

/// One task's completions as the base station counted them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Completion {
    /// The task.
    pub task: u32,
    /// How many times it was counted completed.
    pub count: u32,
}

/// `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamReport {
    /// The simulator's report fields.
    #[serde(flatten)]
    pub run: RunReport,
    /// The token at the end (its serde JSON).
    pub final_token: MissionToken,
    /// Per task, in task order.
    pub completions: Vec<Completion>,
    /// The network.
    pub net: NetSection,
}

impl TeamReport {
    /// The completions of `counts` for every task of `tasks`, in that order.
    #[must_use]
    pub fn completions_of(tasks: &[TaskId], counts: &BTreeMap<TaskId, u32>) -> Vec<Completion> {
        tasks
            .iter()
            .map(|t| Completion {
                task: t.0,
                count: counts.get(t).copied().unwrap_or(0),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let l = Latency::of(&v);
        assert_eq!((l.p50, l.p99), (50.0, 99.0));
        assert_eq!(Latency::of(&[]), Latency::default());
        assert_eq!(Latency::of(&[3.0]).p99, 3.0);
    }
}
