//! The base station's report: the run as it counted it, and the network's figures.

use std::collections::BTreeMap;

use frta_token::{RobotId, TaskId};

use super::BaseMachine;
use crate::mission::Clock;
use crate::msg::NodeStats;
use crate::report::{Counted, Latency, Leader, NetSection, Reissue, TeamReport};

/// The report's tallies: what the base station counts as the mission goes, read only by
/// the report ([`build`]).
#[derive(Clone, Default)]
pub(super) struct Tally {
    pub(super) stats: BTreeMap<RobotId, NodeStats>,
    pub(super) hops: Vec<f64>,
    /// The base station's own transmissions and refusals.
    pub(super) own_stats: NodeStats,
    pub(super) reissues: Vec<Reissue>,
    pub(super) recoveries: Vec<f64>,
    pub(super) counts: BTreeMap<TaskId, u32>,
    /// Every completion counted: by whom and when.
    pub(super) counted: Vec<Counted>,
    /// The stations that led, in order (a replicated base station's [`Input::Leader`]s).
    pub(super) leaders: Vec<Leader>,
    /// From each leader's last input to the next leader's first, ms.
    pub(super) failovers: Vec<f64>,
    pub(super) token_frame_bytes: usize,
}

/// The team's report at the machine's time.
pub(super) fn build(base: &BaseMachine<'_>) -> TeamReport {
    let wall = base
        .started
        .map_or(std::time::Duration::ZERO, |s| base.now.saturating_sub(s));
    let mut net = NetSection {
        transmissions: base.tally.own_stats.transmissions,
        retransmissions: base.tally.own_stats.retransmissions,
        dropped: 0,
        refused: base.tally.own_stats.refused.clone(),
        reissues: base.tally.reissues.clone(),
        detections: base.members.detections().to_vec(),
        hop_latency_ms: Latency::of(&base.tally.hops),
        recoveries_ms: base.tally.recoveries.clone(),
        hops: base.tally.hops.len(),
        token_frame_bytes: base.tally.token_frame_bytes,
        processes: 0,
        clock: match base.spec.clock {
            Clock::Lockstep => "lockstep".into(),
            Clock::FreeRunning { .. } => "free-running".into(),
        },
        wall_ms: wall.as_secs_f64() * 1e3,
        counted: base.tally.counted.clone(),
        partitions: Vec::new(),
        insecure: base.wire.key.is_none(),
        leaders: if base.tally.leaders.is_empty() {
            // One station: it leads from the start.
            vec![crate::report::Leader {
                tick: 0,
                station: 0,
                term: 0,
            }]
        } else {
            base.tally.leaders.clone()
        },
        failovers_ms: base.tally.failovers.clone(),
    };
    for s in base.tally.stats.values() {
        net.transmissions += s.transmissions;
        net.retransmissions += s.retransmissions;
        net.dropped += s.dropped;
        for (k, v) in &s.refused {
            *net.refused.entry(k.clone()).or_default() += v;
        }
    }
    let token = base.model.world().token().clone();
    let tasks: Vec<TaskId> = token.tasks().to_vec();
    TeamReport {
        run: base.model.report(),
        completions: TeamReport::completions_of(&tasks, &base.tally.counts),
        final_token: token,
        net,
    }
}

/// The first field in which two reports differ (run time aside).
pub(super) fn first_difference(
    net: &frta_sim::RunReport,
    sim: &frta_sim::RunReport,
) -> Option<String> {
    let a = serde_json::to_value(net.without_runtime()).ok()?;
    let b = serde_json::to_value(sim.without_runtime()).ok()?;
    let (a, b) = (a.as_object()?, b.as_object()?);
    a.iter().find(|(k, v)| b.get(*k) != Some(*v)).map(|(k, v)| {
        format!(
            "report field {k}: network {v}, simulator {}",
            b.get(k).unwrap_or(&serde_json::Value::Null)
        )
    })
}
