//! The base station's report: the run as it counted it, and the network's figures.

use frta_token::TaskId;

use super::BaseMachine;
use crate::mission::Clock;
use crate::report::{Latency, NetSection, TeamReport};

/// The team's report at the machine's time.
pub(super) fn build(base: &BaseMachine<'_>) -> TeamReport {
    let wall = base
        .started
        .map_or(std::time::Duration::ZERO, |s| base.now.saturating_sub(s));
    let mut net = NetSection {
        transmissions: base.own_stats.transmissions,
        retransmissions: base.own_stats.retransmissions,
        dropped: 0,
        refused: base.own_stats.refused.clone(),
        reissues: base.reissues.clone(),
        detections: base.members.detections().to_vec(),
        hop_latency_ms: Latency::of(&base.hops),
        recoveries_ms: base.recoveries.clone(),
        hops: base.hops.len(),
        token_frame_bytes: base.token_frame_bytes,
        processes: 0,
        clock: match base.spec.clock {
            Clock::Lockstep => "lockstep".into(),
            Clock::FreeRunning { .. } => "free-running".into(),
        },
        wall_ms: wall.as_secs_f64() * 1e3,
        counted: base.counted.clone(),
        partitions: Vec::new(),
        insecure: base.key.is_none(),
        leaders: if base.leaders.is_empty() {
            // One station: it leads from the start.
            vec![crate::report::Leader {
                tick: 0,
                station: 0,
                term: 0,
            }]
        } else {
            base.leaders.clone()
        },
        failovers_ms: base.failovers.clone(),
    };
    for s in base.stats.values() {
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
        completions: TeamReport::completions_of(&tasks, &base.counts),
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
