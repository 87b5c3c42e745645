//! A station of a replicated base station (`--stations N`, N > 1): the base station's
//! machine replicated by its inputs. The leader turns what it hears (frames, liveliness,
//! the time) into [`Input`](crate::proto::base::Input)s and commits them in batches through the stations' consensus
//! ([`crate::consensus`]); every station applies every committed batch, in log order, to its
//! own copy of the machine, so every copy is the same machine. Only the station that
//! proposed a batch, while it leads, sends the frames and signals applying it produced: a
//! station that cannot commit (cut off from the majority, or deposed) sends nothing.
//!
//! The rules (who acts, proposes, sends; a new leader's reconciliation) are
//! [`StationMachine`]'s; this module is the loop that drives it with the Raft.
//!
//! A new leader's first input is [`Input::Leader`](crate::proto::base::Input::Leader) (its term, noted in the report; the epoch
//! announced at once), its clock continued from the newest input it applied.

use std::time::{Duration, Instant};

use crate::NetError;
use crate::base::{Pids, STARTED_FILE, signal};
use crate::consensus::Replica;
use crate::keys::Keys;
use crate::plan::Plan;
use crate::proto::base::BaseMachine;
use crate::proto::replica::StationMachine;
use crate::report::TeamReport;
use crate::transport::{Event, Link};

/// The longest a station's loop waits for a frame before it proposes what it has, ms (the
/// leader's time passes in steps of at most this).
const BATCH_MS: u64 = 10;

/// The longest a proposal may take to commit before the station stops acting, ms.
const COMMIT_BOUND_MS: u64 = 500;

/// How long a station that does not lead may go without a committed batch before it gives
/// up, ms: cut off from every other station (or they are gone), it cannot learn anything
/// more of the mission.
pub const STATION_SILENCE_MS: u64 = 10_000;

/// How long a station whose machine has ended goes on answering the others' consensus, ms
/// (so that the others can commit the end too).
const LINGER_MS: u64 = 1_000;

/// A clock that never runs behind the inputs applied: a follower's follows the leader's,
/// and goes on from there when it leads.
struct Continued {
    origin: Instant,
    offset: Duration,
}

impl Continued {
    fn now(&self) -> Duration {
        self.origin.elapsed() + self.offset
    }

    fn observe(&mut self, at: Duration) {
        let own = self.origin.elapsed();
        if at > own + self.offset {
            self.offset = at - own;
        }
    }
}

/// Runs station `k` of `plan` until the mission ends; every station writes the same report
/// (their machines are the same), atomically.
///
/// # Errors
/// As [`crate::base::run_base`]; [`NetError::Protocol`] when the consensus fails to start.
pub fn run_station(plan: &Plan, k: u32, pids: &Pids) -> Result<TeamReport, NetError> {
    let checked = plan.check()?;
    let origin = Instant::now();
    let keys = Keys::new(plan.mission.id);
    let link = Link::open(&plan.station_endpoints_of(k)?, keys.clone())?;
    let key = checked.key().cloned();
    let base = BaseMachine::new(
        &plan.mission,
        checked.scenario(),
        checked.allocator(),
        key.clone(),
        Duration::ZERO,
    )?;
    for s in base.subscriptions() {
        link.subscribe(&s)?;
    }
    link.watch_alive()?;
    let replica = Replica::start(
        link.session(),
        keys.prefix(),
        key,
        u64::from(k),
        plan.stations,
    )?;
    let mut clock = Continued {
        origin,
        offset: Duration::ZERO,
    };
    let mut station = StationMachine::new(base, k);
    let driven = drive(&mut station, &link, &replica, &mut clock, pids, plan);
    if driven.is_ok() {
        // The others may still need this station's vote to commit the end.
        std::thread::sleep(Duration::from_millis(LINGER_MS));
    }
    replica.shutdown();
    link.close();
    driven?;
    let base = station.base_mut();
    let result = base.take_result().unwrap_or(Ok(()));
    let report = crate::base::report_of(base, plan);
    if base.mission_started() {
        write_report_atomically(plan, k, &report)?;
    }
    Ok(result.map(|()| report)?)
}

/// The loop: the consensus's word on who leads handed to the machine, the leader's batches
/// proposed, every committed batch applied and what the machine says sent.
fn drive(
    station: &mut StationMachine<'_>,
    link: &Link,
    replica: &Replica,
    clock: &mut Continued,
    pids: &Pids,
    plan: &Plan,
) -> Result<(), NetError> {
    let mut marked = false;
    let mut heard = Instant::now();
    let started_file = plan.out.join(STARTED_FILE);
    while !station.base().is_done() {
        let l = replica.leadership();
        if station.handle_leadership(clock.now(), l.leading, l.term) {
            let present = link.alive_now(Duration::from_millis(ALIVE_QUERY_MS))?;
            station.handle_present(clock.now(), &present);
            mark_leader(plan, station.station(), l.term);
        }
        let next = station
            .poll_timeout()
            .map(|at| at.saturating_sub(clock.now()));
        gather(link, clock, next, station);
        if let Some(batch) = station.poll_batch(clock.now())?
            && replica
                .propose(batch, Duration::from_millis(COMMIT_BOUND_MS))
                .is_err()
        {
            // Not committed: deposed, or cut off from the majority. Nothing is sent.
            station.handle_not_committed();
        }
        if apply_committed(station, replica, clock)? {
            heard = Instant::now();
        } else if station.leading().is_none()
            && heard.elapsed() > Duration::from_millis(STATION_SILENCE_MS)
        {
            return Err(NetError::Timeout {
                what: "a batch from the leading station".into(),
                ms: STATION_SILENCE_MS,
            });
        }
        send(station, link, pids)?;
        if !marked && station.base().mission_started() && station.leading().is_some() {
            marked = true;
            std::fs::write(&started_file, b"")
                .map_err(|e| NetError::io(format!("writing {}", started_file.display()), e))?;
        }
    }
    Ok(())
}

/// How long a new leader waits for the liveliness tokens there are, ms.
const ALIVE_QUERY_MS: u64 = 100;

/// The leader's file, for the launcher's partitions of `base`: written whole, then renamed.
fn mark_leader(plan: &Plan, k: u32, term: u64) {
    let path = plan.out.join(crate::base::LEADER_FILE);
    let own = plan.out.join(format!("{}.{k}", crate::base::LEADER_FILE));
    if std::fs::write(&own, format!("{k} {term}")).is_ok() {
        let _ = std::fs::rename(&own, &path);
    }
}

/// What arrives within [`BATCH_MS`] (or until the machine's next deadline, `next` from
/// now, if sooner), handed to the machine (which keeps it only when it leads).
fn gather(
    link: &Link,
    clock: &Continued,
    next: Option<Duration>,
    station: &mut StationMachine<'_>,
) {
    let batch = Duration::from_millis(BATCH_MS);
    let until = Instant::now() + next.map_or(batch, |n| n.min(batch));
    loop {
        let left = until.saturating_duration_since(Instant::now());
        let Some(event) = link.recv_timeout(left) else {
            return;
        };
        match event {
            Event::Data { key, payload, .. } => station.handle_frame(clock.now(), key, payload),
            Event::Alive { robot, present, .. } => {
                station.handle_alive(clock.now(), robot, present);
            }
        }
    }
}

/// Every batch committed since the last call handed to the machine, the clock moved to its
/// newest input. Whether there was one.
fn apply_committed(
    station: &mut StationMachine<'_>,
    replica: &Replica,
    clock: &mut Continued,
) -> Result<bool, NetError> {
    let applied = replica.take_applied();
    let any = !applied.is_empty();
    for (_, p) in applied {
        station.handle_committed(p.from, &p.bytes)?;
        if let Some(at) = station.applied_at() {
            clock.observe(at);
        }
    }
    Ok(any)
}

/// What the machine says to send: its frames published, its signals sent.
fn send(station: &mut StationMachine<'_>, link: &Link, pids: &Pids) -> Result<(), NetError> {
    while let Some(t) = station.poll_transmit() {
        link.put(&t.key, t.frame)?;
    }
    while let Some(s) = station.poll_signal() {
        signal(pids, s)?;
    }
    Ok(())
}

/// Writes `report.json` through a file of station `k`'s own and a rename: every station
/// writes the same report, none half of it.
fn write_report_atomically(plan: &Plan, k: u32, report: &TeamReport) -> Result<(), NetError> {
    let path = plan.out.join("report.json");
    let own = plan.out.join(format!("report.station-{k}.json"));
    let text = serde_json::to_string_pretty(report)
        .map_err(|e| NetError::Protocol(format!("report: {e}")))?;
    std::fs::write(&own, text)
        .map_err(|e| NetError::io(format!("writing {}", own.display()), e))?;
    std::fs::rename(&own, &path).map_err(|e| NetError::io(format!("writing {}", path.display()), e))
}
