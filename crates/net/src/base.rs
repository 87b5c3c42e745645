//! The base station's process: [`proto::base::BaseMachine`](crate::proto::base::BaseMachine)
//! driven over a zenoh link, its signals sent to the team's processes, its report written.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use frta_token::RobotId;

use crate::NetError;
use crate::plan::Plan;
pub use crate::proto::EPOCH_EVERY_MS;
use crate::proto::base::{BaseMachine, Signal};
pub use crate::proto::base::{PHASE_TIMEOUT_MS, START_TIMEOUT_MS};
use crate::report::TeamReport;
use crate::transport::{Event, Link};

/// The longest the loop waits for a frame before it looks at the machine's timers again, ms.
const MAX_WAIT_MS: u64 = 20;

/// The machine's report with what only the deployment knows (its robot processes).
pub(crate) fn report_of(base: &BaseMachine<'_>, plan: &Plan) -> TeamReport {
    let mut report = base.report();
    report.net.processes = plan.processes();
    report
}

/// Runs the base station of `plan`; `pids` are the robot processes (for the faults).
/// Returns the report it wrote to `plan.out`/`report.json`.
///
/// # Errors
/// [`NetError::Proto`] holding [`frta_proto::ProtoError::Differs`] when `compare_sim` finds a
/// difference (the report is written first; [`NetError::difference`]) or a
/// [`frta_proto::ProtoError::Timeout`] when robots do not show up or a lockstep phase stalls;
/// any other [`NetError`] from the session, the plan or the model.
pub fn run_base(plan: &Plan, pids: &BTreeMap<RobotId, u32>) -> Result<TeamReport, NetError> {
    let pids = Pids {
        robots: pids.clone(),
        ..Pids::default()
    };
    let checked = plan.check()?;
    let origin = Instant::now();
    let link = Link::open(
        &plan.base_endpoints(),
        crate::keys::Keys::new(plan.mission.id),
    )?;
    let key = checked.key().cloned();
    let mut base = BaseMachine::new(
        &plan.mission,
        checked.scenario(),
        checked.allocator(),
        key,
        Duration::ZERO,
    )?;
    for k in base.subscriptions() {
        link.subscribe(&k)?;
    }
    link.watch_alive()?;
    let driven = drive(
        &mut base,
        &link,
        &pids,
        origin,
        &plan.out.join(STARTED_FILE),
    );
    link.close();
    driven?;
    let result = base.take_result().unwrap_or(Ok(()));
    if !base.mission_started() {
        return Ok(result.map(|()| report_of(&base, plan))?);
    }
    let report = report_of(&base, plan);
    write_report(plan, &report)?;
    Ok(result.map(|()| report)?)
}

/// The file the base station writes in the plan's `out` when the mission starts: the
/// launcher times its partitions from it.
pub const STARTED_FILE: &str = "started";

/// The file the launcher writes the stations' process ids to (`K:PID,...`).
pub const STATION_PIDS_FILE: &str = "station.pids";

/// The file a station that takes the lead writes its index and term to (`K TERM`): the
/// launcher's partitions read it to cut off `base`.
pub const LEADER_FILE: &str = "leader";

/// The loop: frames and liveliness into the machine, its frames and signals out.
fn drive(
    base: &mut BaseMachine<'_>,
    link: &Link,
    pids: &Pids,
    origin: Instant,
    started_file: &std::path::Path,
) -> Result<(), NetError> {
    let mut marked = false;
    loop {
        if !marked && base.mission_started() {
            marked = true;
            std::fs::write(started_file, b"")
                .map_err(|e| NetError::io(format!("writing {}", started_file.display()), e))?;
        }
        while let Some(t) = base.poll_transmit() {
            link.put(&t.key, t.frame)?;
        }
        while let Some(s) = base.poll_signal() {
            signal(pids, s)?;
        }
        if base.is_done() {
            return Ok(());
        }
        let now = origin.elapsed();
        let wait = base
            .poll_timeout()
            .map_or(Duration::MAX, |at| at.saturating_sub(now))
            .min(Duration::from_millis(MAX_WAIT_MS));
        match link.recv_timeout(wait) {
            Some(Event::Data { key, payload, at }) => {
                base.handle_frame(at.saturating_duration_since(origin), &key, &payload)?;
            }
            Some(Event::Alive { robot, present, at }) => {
                base.handle_alive(at.saturating_duration_since(origin), robot, present)?;
            }
            None => {}
        }
        base.handle_timeout(origin.elapsed())?;
    }
}

fn write_report(plan: &Plan, report: &TeamReport) -> Result<(), NetError> {
    let path = plan.out.join("report.json");
    let text = serde_json::to_string_pretty(report)
        .map_err(|e| NetError::Protocol(format!("report: {e}")))?;
    std::fs::write(&path, text).map_err(|e| NetError::io(format!("writing {}", path.display()), e))
}

/// Where the machine's signals go: the robots' processes and the stations', by id.
#[derive(Debug, Clone, Default)]
pub struct Pids {
    /// Each robot's process.
    pub robots: BTreeMap<RobotId, u32>,
    /// Each station's process (station 0 is the base station).
    pub stations: BTreeMap<u32, u32>,
    /// The station this process is.
    pub own: u32,
    /// A file of the stations' process ids (`K:PID,...`), read when a station is signalled
    /// and `stations` does not have it (the launcher writes it once every station started).
    pub stations_file: Option<std::path::PathBuf>,
}

/// Sends the machine's signal to its process, by id (never by name: only the team's own
/// processes), with the system's `kill`. A SIGCONT is best effort. A station paused is let go
/// by a `sleep; kill -CONT` of its own, started before it stops.
pub(crate) fn signal(pids: &Pids, s: Signal) -> Result<(), NetError> {
    let station = |k: Option<u32>| {
        let k = k.unwrap_or(pids.own);
        if k == pids.own {
            return Ok(std::process::id());
        }
        let from_file = || {
            let text = std::fs::read_to_string(pids.stations_file.as_ref()?).ok()?;
            text.split(',').find_map(|p| {
                let (id, pid) = p.split_once(':')?;
                (id.trim().parse::<u32>().ok()? == k).then(|| pid.trim().parse().ok())?
            })
        };
        pids.stations
            .get(&k)
            .copied()
            .or_else(from_file)
            .ok_or_else(|| NetError::InvalidParameter {
                name: "pids",
                reason: format!("no process id for station {k}"),
            })
    };
    let (who, pid, sig) = match s {
        Signal::Kill(r) | Signal::Stop(r) | Signal::Continue(r) => {
            let Some(&pid) = pids.robots.get(&r) else {
                if matches!(s, Signal::Continue(_)) {
                    return Ok(());
                }
                return Err(NetError::InvalidParameter {
                    name: "pids",
                    reason: format!(
                        "no process id for {r}: faults by signal need the launcher's pids"
                    ),
                });
            };
            let sig = match s {
                Signal::Kill(_) => "KILL",
                Signal::Stop(_) => "STOP",
                _ => "CONT",
            };
            (r.to_string(), pid, sig)
        }
        Signal::KillStation(k) => ("a station".to_owned(), station(k)?, "KILL"),
        Signal::PauseStation(k, ms) => {
            let pid = station(k)?;
            let wake = format!("sleep {}.{:03}; kill -CONT {pid}", ms / 1000, ms % 1000);
            std::process::Command::new("sh")
                .args(["-c", &wake])
                .stdin(std::process::Stdio::null())
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .map_err(|e| NetError::io("starting a station's wake-up", e))?;
            ("a station".to_owned(), pid, "STOP")
        }
    };
    // In the base station's log, for a fault's reading afterwards (the holder kill's stop and
    // its verdict among them).
    eprintln!("base: SIG{sig} to {who} (pid {pid})");
    // Its exit status is not looked at: a process already gone is what the signal was for.
    let sent = std::process::Command::new("kill")
        .arg(format!("-{sig}"))
        .arg(pid.to_string())
        .stderr(std::process::Stdio::null())
        .status();
    match (sent, s) {
        (Ok(_), _) | (Err(_), Signal::Continue(_)) => Ok(()),
        (Err(e), _) => Err(NetError::io(
            format!("sending SIG{sig} to {who} (pid {pid}) with kill"),
            e,
        )),
    }
}
