//! The launcher's partitions, carried out: from the mission's start (the base station's
//! [`STARTED_FILE`](crate::base::STARTED_FILE)), each [`Partition`] of the plan takes its
//! group's links down at its tick (the free-running clock's `tick_ms`) and brings them back
//! `ms` later, in the [`Namespaces`] the launcher made.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::NetError;
use crate::netns::Namespaces;
use crate::plan::{Member, Partition};
pub use frta_proto::report::AppliedPartition;

/// How often the nemesis looks at the clock and the stop flag, ms.
const POLL_MS: u64 = 2;

/// One link change at a time after the start.
struct Change {
    at: Duration,
    partition: usize,
    up: bool,
}

/// Carries out `partitions` over `ns`, `member_of` naming each group member's namespace
/// index, until every partition has healed or `stop` is set. Waits for `started` (the file the
/// base station writes when the mission starts) first.
///
/// # Errors
/// [`NetError::Unavailable`] when a link cannot be changed.
pub fn run(
    ns: &Namespaces,
    partitions: &[Partition],
    member_of: &dyn Fn(Member) -> Vec<usize>,
    tick_ms: u64,
    started: &Path,
    stop: &AtomicBool,
) -> Result<Vec<AppliedPartition>, NetError> {
    let mut applied: Vec<AppliedPartition> = partitions
        .iter()
        .map(|p| AppliedPartition {
            group: p.group.clone(),
            from_ms: f64::NAN,
            to_ms: None,
        })
        .collect();
    let mut changes: Vec<Change> = partitions
        .iter()
        .enumerate()
        .flat_map(|(i, p)| {
            let down = Duration::from_millis(u64::from(p.tick).saturating_mul(tick_ms));
            [
                Change {
                    at: down,
                    partition: i,
                    up: false,
                },
                Change {
                    at: down + Duration::from_millis(p.ms),
                    partition: i,
                    up: true,
                },
            ]
        })
        .collect();
    changes.sort_by_key(|c| (c.at, c.up));
    let Some(start) = wait_for_start(started, stop) else {
        return Ok(done(applied));
    };
    for c in changes {
        while start.elapsed() < c.at {
            if stop.load(Ordering::Relaxed) {
                return Ok(done(applied));
            }
            std::thread::sleep(Duration::from_millis(POLL_MS));
        }
        let members: Vec<usize> = partitions[c.partition]
            .group
            .iter()
            .flat_map(|m| member_of(*m))
            .collect();
        for m in members {
            ns.set_link(m, c.up)?;
        }
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let a = &mut applied[c.partition];
        if c.up {
            a.to_ms = Some(ms);
        } else {
            a.from_ms = ms;
        }
    }
    Ok(done(applied))
}

fn done(applied: Vec<AppliedPartition>) -> Vec<AppliedPartition> {
    applied
        .into_iter()
        .filter(|a| !a.from_ms.is_nan())
        .collect()
}

fn wait_for_start(started: &Path, stop: &AtomicBool) -> Option<Instant> {
    loop {
        if started.exists() {
            return Some(Instant::now());
        }
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        std::thread::sleep(Duration::from_millis(POLL_MS));
    }
}
