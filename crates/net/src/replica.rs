//! A station of a replicated base station (`--stations N`, N > 1): the base station's
//! machine replicated by its inputs. The leader turns what it hears (frames, liveliness,
//! the time) into [`Input`]s and commits them in batches through the stations' consensus
//! ([`crate::consensus`]); every station applies every committed batch, in log order, to its
//! own copy of the machine, so every copy is the same machine. Only the station that
//! proposed a batch, while it leads, sends the frames and signals applying it produced: a
//! station that cannot commit (cut off from the majority, or deposed) sends nothing.
//!
//! A new leader's first input is [`Input::Leader`] (its term, noted in the report; the epoch
//! announced at once), its clock continued from the newest input it applied.

use std::time::{Duration, Instant};

use crate::NetError;
use crate::base::{Pids, STARTED_FILE, signal};
use crate::consensus::Replica;
use crate::keys::Keys;
use crate::plan::Plan;
use crate::proto::base::{BaseMachine, Input, nanos};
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
    let mut base = BaseMachine::new(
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
    let driven = drive(&mut base, &link, &replica, &mut clock, pids, plan, k);
    if driven.is_ok() {
        // The others may still need this station's vote to commit the end.
        std::thread::sleep(Duration::from_millis(LINGER_MS));
    }
    replica.shutdown();
    link.close();
    driven?;
    let result = base.take_result().unwrap_or(Ok(()));
    let report = crate::base::report_of(&base, plan);
    if base.mission_started() {
        write_report_atomically(plan, k, &report)?;
    }
    Ok(result.map(|()| report)?)
}

/// The loop: the leader's inputs proposed, every committed batch applied.
fn drive(
    base: &mut BaseMachine<'_>,
    link: &Link,
    replica: &Replica,
    clock: &mut Continued,
    pids: &Pids,
    plan: &Plan,
    k: u32,
) -> Result<(), NetError> {
    let mut term: Option<u64> = None;
    let mut marked = false;
    let mut heard = Instant::now();
    let started_file = plan.out.join(STARTED_FILE);
    while !base.is_done() {
        let l = replica.leadership();
        let mut inputs = Vec::new();
        match (l.leading, term) {
            (true, Some(t)) if t == l.term => {}
            (true, _) => {
                term = Some(l.term);
                inputs.push(Input::Leader {
                    at_ns: nanos(clock.now()),
                    station: k,
                    term: l.term,
                });
                reconcile(base, link, clock, &mut inputs)?;
                let path = plan.out.join(crate::base::LEADER_FILE);
                let own = plan.out.join(format!("{}.{k}", crate::base::LEADER_FILE));
                // For the launcher's partitions of `base`; written whole, then renamed.
                if std::fs::write(&own, format!("{k} {}", l.term)).is_ok() {
                    let _ = std::fs::rename(&own, &path);
                }
            }
            (false, _) => term = None,
        }
        let next = base.poll_timeout().map(|at| at.saturating_sub(clock.now()));
        gather(link, clock, term.is_some(), next, &mut inputs);
        if term.is_some() {
            inputs.push(Input::Timeout {
                at_ns: nanos(clock.now()),
            });
            let batch = postcard::to_allocvec(&inputs)
                .map_err(|e| NetError::Protocol(format!("a batch of inputs: {e}")))?;
            if replica
                .propose(batch, Duration::from_millis(COMMIT_BOUND_MS))
                .is_err()
            {
                // Not committed: deposed, or cut off from the majority. Nothing is sent.
                term = None;
            }
        }
        if apply_committed(base, link, replica, clock, pids, k, term.is_some())? {
            heard = Instant::now();
        } else if term.is_none() && heard.elapsed() > Duration::from_millis(STATION_SILENCE_MS) {
            return Err(NetError::Timeout {
                what: "a batch from the leading station".into(),
                ms: STATION_SILENCE_MS,
            });
        }
        if !marked && base.mission_started() && term.is_some() {
            marked = true;
            std::fs::write(&started_file, b"")
                .map_err(|e| NetError::io(format!("writing {}", started_file.display()), e))?;
        }
    }
    Ok(())
}

/// How long a new leader waits for the liveliness tokens there are, ms.
const ALIVE_QUERY_MS: u64 = 100;

/// A new leader's view of who is there, as inputs ([`BaseMachine::reconcile`], from a
/// liveliness query).
fn reconcile(
    base: &BaseMachine<'_>,
    link: &Link,
    clock: &Continued,
    inputs: &mut Vec<Input>,
) -> Result<(), NetError> {
    let present = link.alive_now(Duration::from_millis(ALIVE_QUERY_MS))?;
    inputs.extend(base.reconcile(clock.now(), &present));
    Ok(())
}

/// What arrives within [`BATCH_MS`] (or until the machine's next deadline, `next` from
/// now, if sooner), as inputs when this station leads (a follower's ears are the leader's:
/// it drops what it hears).
fn gather(
    link: &Link,
    clock: &Continued,
    leading: bool,
    next: Option<Duration>,
    inputs: &mut Vec<Input>,
) {
    let batch = Duration::from_millis(BATCH_MS);
    let until = Instant::now() + next.map_or(batch, |n| n.min(batch));
    loop {
        let left = until.saturating_duration_since(Instant::now());
        let Some(event) = link.recv_timeout(left) else {
            return;
        };
        if !leading {
            continue;
        }
        let at_ns = nanos(clock.now());
        inputs.push(match event {
            Event::Data { key, payload, .. } => Input::Frame {
                at_ns,
                key,
                frame: payload,
            },
            Event::Alive { robot, present, .. } => Input::Alive {
                at_ns,
                robot,
                present,
            },
        });
    }
}

/// Every batch committed since the last call applied to the machine; its frames and signals
/// sent when this station proposed it and still leads. Whether there was one.
fn apply_committed(
    base: &mut BaseMachine<'_>,
    link: &Link,
    replica: &Replica,
    clock: &mut Continued,
    pids: &Pids,
    k: u32,
    leading: bool,
) -> Result<bool, NetError> {
    let applied = replica.take_applied();
    let any = !applied.is_empty();
    for (_, p) in applied {
        let inputs: Vec<Input> = postcard::from_bytes(&p.bytes)
            .map_err(|e| NetError::Protocol(format!("a committed batch: {e}")))?;
        let mine = leading && p.from == u64::from(k);
        for input in &inputs {
            clock.observe(input.at());
            base.apply(input)?;
            while let Some(t) = base.poll_transmit() {
                if mine {
                    link.put(&t.key, t.frame)?;
                }
            }
            while let Some(s) = base.poll_signal() {
                if mine {
                    signal(pids, s)?;
                }
            }
        }
    }
    Ok(any)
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
