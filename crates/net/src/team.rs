//! The launcher: one process per robot and one for the base station, all on loopback (or
//! wherever the plan's endpoints say), every child killed and reaped by its own process id
//! when the launcher is done with it, on every path out, panics included.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use frta_token::RobotId;

use crate::NetError;
use crate::base::{LEADER_FILE, STATION_PIDS_FILE};
use crate::nemesis::AppliedPartition;
use crate::netns::Namespaces;
use crate::plan::{Clock, Member, Plan, Topology};
use crate::report::TeamReport;

/// How long the launcher lets a lockstep mission run, ms.
pub const LOCKSTEP_LIMIT_MS: u64 = 600_000;

/// How long robots get to exit after the base station, ms.
pub const EXIT_GRACE_MS: u64 = 10_000;

/// The exit code of a base station whose run differs from the simulator's.
pub const EXIT_DIFFERS: i32 = 1;

/// Child processes, killed (SIGKILL by their own pid) and reaped when dropped.
#[derive(Debug, Default)]
pub struct Guard {
    children: Vec<(String, Child)>,
}

impl Guard {
    /// Takes `child`, named `name`.
    pub fn push(&mut self, name: impl Into<String>, child: Child) {
        self.children.push((name.into(), child));
    }

    /// The process ids, by name.
    #[must_use]
    pub fn pids(&self) -> Vec<(String, u32)> {
        self.children
            .iter()
            .map(|(n, c)| (n.clone(), c.id()))
            .collect()
    }

    /// Waits for child `name` to exit, at most `limit`; `None` if it is still running.
    ///
    /// # Errors
    /// [`NetError::Io`] if waiting fails.
    /// Returns early, `None`, once `stop` is set.
    pub fn wait_for(
        &mut self,
        name: &str,
        limit: Duration,
        stop: &AtomicBool,
    ) -> Result<Option<ExitStatus>, NetError> {
        let deadline = Instant::now() + limit;
        let Some((_, child)) = self.children.iter_mut().find(|(n, _)| n == name) else {
            return Ok(None);
        };
        loop {
            if let Some(status) = child
                .try_wait()
                .map_err(|e| NetError::io(format!("waiting for {name}"), e))?
            {
                return Ok(Some(status));
            }
            if Instant::now() > deadline || stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Child `name`'s exit status if it has exited, without waiting.
    ///
    /// # Errors
    /// [`NetError::Io`] if asking fails.
    pub fn try_status(&mut self, name: &str) -> Result<Option<ExitStatus>, NetError> {
        let Some((_, child)) = self.children.iter_mut().find(|(n, _)| n == name) else {
            return Ok(None);
        };
        child
            .try_wait()
            .map_err(|e| NetError::io(format!("waiting for {name}"), e))
    }

    /// Kills and reaps every child still running; returns how many had to be killed.
    pub fn reap(&mut self) -> usize {
        let mut killed = 0;
        for (_, child) in &mut self.children {
            if matches!(child.try_wait(), Ok(None)) {
                // `Child::kill` signals this child's own pid (SIGKILL), stopped or not.
                let _ = child.kill();
                killed += 1;
            }
            let _ = child.wait();
        }
        self.children.clear();
        killed
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        self.reap();
    }
}

/// What a team's run ended with.
#[derive(Debug)]
pub struct Outcome {
    /// The base station's report.
    pub report: TeamReport,
    /// Robot processes that did not exit by themselves and were killed at the end.
    pub killed_at_end: usize,
}

pub use crate::transport::free_ports;

/// Runs a team: the plan saved in `plan.out`, one process of `exe` per robot
/// (`--role robot --plan FILE --robot ID`) and one for the base station (`--role base
/// --plan FILE --pids ID:PID,...`), their output in `robot-<id>.log` and `base.log`.
/// With partitions in the plan, every process runs in a network namespace of its own
/// ([`crate::netns`]; the plan's endpoints become the namespaces' addresses) and the
/// partitions are carried out ([`crate::nemesis`]); every namespace is removed on the way
/// out. SIGINT and SIGTERM end the run the same way ([`NetError::Interrupted`]).
///
/// # Errors
/// [`NetError::Differs`] when the base station reports a difference from the simulator;
/// [`NetError::Timeout`] past the mission's bound; [`NetError::Protocol`] when the base
/// station fails (with the end of its log); [`NetError::Unavailable`] when namespaces
/// cannot be made; [`NetError::Io`] for files and processes.
pub fn launch(plan: &Plan, exe: &Path) -> Result<Outcome, NetError> {
    let scenario = plan.validate()?;
    std::fs::create_dir_all(&plan.out)
        .map_err(|e| NetError::io(format!("creating {}", plan.out.display()), e))?;
    for stale in [
        "report.json",
        crate::base::STARTED_FILE,
        LEADER_FILE,
        STATION_PIDS_FILE,
    ] {
        let _ = std::fs::remove_file(plan.out.join(stale));
    }
    let stop = interrupt_flag()?;
    let members = plan.processes() + 3 + plan.stations as usize - 1;
    // Declared before the guard: the processes are reaped before their namespaces go.
    let ns = if plan.partitions.is_empty() {
        None
    } else {
        Some(Namespaces::create(members)?)
    };
    let plan = match &ns {
        Some(_) => placed(plan),
        None => plan.clone(),
    };
    let plan = keyed(plan)?;
    let plan_path = plan.out.join("plan.json");
    plan.save(&plan_path)?;
    let spawner = Spawner {
        exe,
        dir: &plan.out,
        ns: ns.as_ref(),
    };
    let mut guard = Guard::default();
    start_team(&plan, &scenario, &plan_path, &spawner, &mut guard)?;
    let limit = Duration::from_millis(mission_limit_ms(
        plan.mission.clock,
        u64::from(scenario.mission_ticks),
    ));
    let (status, applied) = std::thread::scope(|scope| {
        let nemesis = ns.as_ref().map(|ns| {
            let (p, stop) = (&plan, &stop);
            scope.spawn(move || partitions(ns, p, stop))
        });
        let status = wait_stations(&plan, &mut guard, limit, &stop);
        let stopped = stop.swap(true, Ordering::Relaxed);
        let applied = nemesis.map(|h| h.join());
        // The flag was the nemesis's stop; an interrupt is the run's.
        (
            status.and_then(|s| {
                if stopped {
                    Err(NetError::Interrupted)
                } else {
                    Ok(s)
                }
            }),
            applied,
        )
    });
    let status = status?;
    let applied = match applied {
        Some(Ok(r)) => r?,
        Some(Err(_)) => return Err(NetError::Protocol("the partitions' thread panicked".into())),
        None => Vec::new(),
    };
    let killed_at_end = reap_robots(&plan, &scenario, &mut guard)?;
    guard.reap();
    finish(&plan, status, limit, applied, killed_at_end)
}

/// The router (with one), the robot processes, the base station and the intruder, started.
/// Namespace members: 0 the base station, 1 + p robot process p, then the intruder, then
/// the router.
fn start_team(
    plan: &Plan,
    scenario: &frta_sim::Scenario,
    plan_path: &Path,
    spawner: &Spawner<'_>,
    guard: &mut Guard,
) -> Result<(), NetError> {
    let plan_arg = path_arg(plan_path);
    let processes = plan.processes();
    if plan.router_endpoints().is_some() {
        let args = ["--role", "router", "--plan", &plan_arg];
        guard.push("router", spawner.spawn("router", processes + 2, &args)?);
    }
    let mut pids = Vec::new();
    for p in 0..processes {
        let robots: Vec<u32> = (0..scenario.robots.len())
            .filter(|&i| plan.process_of(i) == p)
            .map(|i| scenario.robots[i].id)
            .collect();
        let name = process_name(plan, p, &robots);
        let (id, index) = (
            robots.first().copied().unwrap_or(0).to_string(),
            p.to_string(),
        );
        let args: Vec<&str> = if plan.robots_per_process == 1 {
            vec!["--role", "robot", "--plan", &plan_arg, "--robot", &id]
        } else {
            vec!["--role", "robots", "--plan", &plan_arg, "--process", &index]
        };
        let child = spawner.spawn(&name, 1 + p, &args)?;
        pids.extend(robots.iter().map(|r| format!("{r}:{}", child.id())));
        guard.push(name, child);
    }
    let pids = pids.join(",");
    let mut stations = Vec::new();
    for k in 0..plan.stations {
        let name = station_name(plan, k);
        let index = k.to_string();
        let args: Vec<&str> = if plan.stations == 1 {
            vec!["--role", "base", "--plan", &plan_arg, "--pids", &pids]
        } else {
            vec![
                "--role",
                "station",
                "--plan",
                &plan_arg,
                "--station",
                &index,
                "--pids",
                &pids,
            ]
        };
        let child = spawner.spawn(&name, station_member(plan, k), &args)?;
        stations.push(format!("{k}:{}", child.id()));
        guard.push(name, child);
    }
    // Read by a station when it signals another (`--kill station:K`).
    let path = plan.out.join(STATION_PIDS_FILE);
    std::fs::write(&path, stations.join(","))
        .map_err(|e| NetError::io(format!("writing {}", path.display()), e))?;
    if plan.intruder_every_ms.is_some() {
        let args = ["--role", "intruder", "--plan", &plan_arg];
        guard.push("intruder", spawner.spawn("intruder", processes + 1, &args)?);
    }
    Ok(())
}

/// A station's process name (and its log's): `base` when it is the only one.
fn station_name(plan: &Plan, k: u32) -> String {
    if plan.stations == 1 {
        "base".to_owned()
    } else {
        format!("station-{k}")
    }
}

/// Station `k`'s namespace member: 0 for station 0, after the router for the others.
fn station_member(plan: &Plan, k: u32) -> usize {
    match k {
        0 => 0,
        k => plan.processes() + 2 + k as usize,
    }
}

/// A robot process's name (and its log's): `robot-<id>` with one robot, `robots-<p>` with
/// more.
fn process_name(plan: &Plan, p: usize, robots: &[u32]) -> String {
    match (plan.robots_per_process, robots.first()) {
        (1, Some(id)) => format!("robot-{id}"),
        _ => format!("robots-{p}"),
    }
}

/// Every station's exit, within `limit` in all: the best of them (a success, else a
/// difference from the simulator, else the first failure), `None` if none ended. Once one
/// station has ended the mission, the others get [`EXIT_GRACE_MS`] to end too (a station cut
/// off when the others finished cannot learn the end from them); the guard kills the rest.
fn wait_stations(
    plan: &Plan,
    guard: &mut Guard,
    limit: Duration,
    stop: &AtomicBool,
) -> Result<Option<(ExitStatus, String)>, NetError> {
    let deadline = Instant::now() + limit;
    let names: Vec<String> = (0..plan.stations).map(|k| station_name(plan, k)).collect();
    let mut ends: Vec<Option<ExitStatus>> = vec![None; names.len()];
    let mut first_success: Option<Instant> = None;
    loop {
        for (end, name) in ends.iter_mut().zip(&names) {
            if end.is_none() {
                *end = guard.try_status(name)?;
            }
        }
        if first_success.is_none() && ends.iter().flatten().any(ExitStatus::success) {
            first_success = Some(Instant::now());
        }
        let grace_over =
            first_success.is_some_and(|t| t.elapsed() > Duration::from_millis(EXIT_GRACE_MS));
        let all = ends.iter().all(Option::is_some);
        if all || grace_over || Instant::now() > deadline || stop.load(Ordering::Relaxed) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let ended: Vec<(ExitStatus, String)> = ends
        .into_iter()
        .zip(names)
        .filter_map(|(e, n)| e.map(|e| (e, n)))
        .collect();
    let best = ended
        .iter()
        .position(|(s, _)| s.success())
        .or_else(|| {
            ended
                .iter()
                .position(|(s, _)| s.code() == Some(EXIT_DIFFERS))
        })
        .unwrap_or(0);
    Ok(ended.into_iter().nth(best))
}

/// The robots' exits after the base station's: how many had to be killed.
fn reap_robots(
    plan: &Plan,
    scenario: &frta_sim::Scenario,
    guard: &mut Guard,
) -> Result<usize, NetError> {
    let never = AtomicBool::new(false);
    let mut killed = 0;
    for p in 0..plan.processes() {
        let robots: Vec<u32> = (0..scenario.robots.len())
            .filter(|&i| plan.process_of(i) == p)
            .map(|i| scenario.robots[i].id)
            .collect();
        let name = process_name(plan, p, &robots);
        let grace = Duration::from_millis(EXIT_GRACE_MS);
        if guard.wait_for(&name, grace, &never)?.is_none() {
            killed += 1;
        }
    }
    Ok(killed)
}

/// The base station's end read: its status, its report (with the partitions carried out).
fn finish(
    plan: &Plan,
    status: Option<(ExitStatus, String)>,
    limit: Duration,
    applied: Vec<AppliedPartition>,
    killed_at_end: usize,
) -> Result<Outcome, NetError> {
    let Some((status, name)) = status else {
        return Err(NetError::Timeout {
            what: "the base station to end the mission".into(),
            ms: limit.as_millis() as u64,
        });
    };
    let log = tail(&plan.out.join(format!("{name}.log")));
    if status.code() == Some(EXIT_DIFFERS) {
        return Err(NetError::Differs(log));
    }
    if status.code().is_none() {
        // Killed by a signal (`--kill base@TICK`), with no other station to go on.
        return Err(NetError::Protocol(format!(
            "the mission stopped: {name} was killed ({status}) and no other station took over"
        )));
    }
    if !status.success() {
        return Err(NetError::Protocol(format!(
            "{name} failed ({status}): {log}"
        )));
    }
    let path = plan.out.join("report.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| NetError::io(format!("reading {}", path.display()), e))?;
    let mut report: TeamReport = serde_json::from_str(&text)
        .map_err(|e| NetError::Protocol(format!("{}: {e}", path.display())))?;
    if !applied.is_empty() {
        report.net.partitions = applied;
        let text = serde_json::to_string_pretty(&report)
            .map_err(|e| NetError::Protocol(format!("report: {e}")))?;
        std::fs::write(&path, text)
            .map_err(|e| NetError::io(format!("writing {}", path.display()), e))?;
    }
    Ok(Outcome {
        report,
        killed_at_end,
    })
}

/// The name of the key file the launcher makes in the plan's `out`.
pub const KEY_FILE: &str = "mission.key";

/// The length of the secret the launcher makes, bytes.
pub const KEY_BYTES: usize = 32;

/// The plan with a key: its own, or a fresh random one in `DIR/mission.key` (mode 0600),
/// unless it is `insecure` (then a warning on stderr; the report says so too).
fn keyed(plan: Plan) -> Result<Plan, NetError> {
    if plan.key_file.is_some() {
        return Ok(plan);
    }
    if plan.insecure {
        eprintln!(
            "team: WARNING: --insecure: no mission key, frames are not authenticated; anyone \
             on the network who knows the mission id can speak for it"
        );
        return Ok(plan);
    }
    let mut secret = [0u8; KEY_BYTES];
    getrandom::getrandom(&mut secret)
        .map_err(|e| NetError::Unavailable(format!("the system's random numbers: {e}")))?;
    let path = plan.out.join(KEY_FILE);
    write_secret(&path, &secret)?;
    Ok(Plan {
        key_file: Some(path),
        ..plan
    })
}

/// Writes `secret` to `path`, readable by its owner only.
fn write_secret(path: &Path, secret: &[u8]) -> Result<(), NetError> {
    use std::io::Write;
    let what = || format!("writing {}", path.display());
    let _ = std::fs::remove_file(path);
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
    let mut file = options.open(path).map_err(|e| NetError::io(what(), e))?;
    file.write_all(secret).map_err(|e| NetError::io(what(), e))
}

/// The plan with every process on its namespace's address ([`crate::netns::address`];
/// the members of [`start_team`]); the robots of one process on ports one apart.
fn placed(plan: &Plan) -> Plan {
    let at = |member: usize, offset: usize| {
        let port = crate::netns::PORT + offset as u16;
        format!("tcp/{}:{port}", crate::netns::address(member))
    };
    let k = plan.robots_per_process.max(1) as usize;
    let topology = match plan.topology {
        Topology::Mesh => Topology::Mesh,
        Topology::Router { .. } => Topology::Router {
            endpoint: at(plan.processes() + 2, 0),
        },
    };
    Plan {
        base_endpoint: at(0, 0),
        robot_endpoints: (0..plan.robot_endpoints.len())
            .map(|i| at(1 + plan.process_of(i), i % k))
            .collect(),
        station_endpoints: (1..plan.stations)
            .map(|s| at(station_member(plan, s), 0))
            .collect(),
        topology,
        ..plan.clone()
    }
}

/// The plan's partitions carried out over `ns` (free-running only: the plan says so).
fn partitions(
    ns: &Namespaces,
    plan: &Plan,
    stop: &AtomicBool,
) -> Result<Vec<AppliedPartition>, NetError> {
    let Clock::FreeRunning { tick_ms } = plan.mission.clock else {
        return Ok(Vec::new());
    };
    let scenario = plan.scenario()?;
    let member_of = |m: Member| -> Vec<usize> {
        match m {
            Member::Station(k) => vec![station_member(plan, k)],
            Member::Base => vec![station_member(plan, leader(plan))],
            Member::Robot(r) => scenario
                .robots
                .iter()
                .position(|x| x.id == r.0)
                .map(|i| vec![1 + plan.process_of(i)])
                .unwrap_or_default(),
        }
    };
    let started = plan.out.join(crate::base::STARTED_FILE);
    crate::nemesis::run(ns, &plan.partitions, &member_of, tick_ms, &started, stop)
}

/// The station that leads, as the last one to take over wrote ([`LEADER_FILE`]); station 0
/// when none has.
fn leader(plan: &Plan) -> u32 {
    std::fs::read_to_string(plan.out.join(LEADER_FILE))
        .ok()
        .and_then(|t| t.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// A flag SIGINT and SIGTERM set (registered once per process), cleared for this run.
fn interrupt_flag() -> Result<Arc<AtomicBool>, NetError> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    if let Some(f) = FLAG.get() {
        f.store(false, Ordering::Relaxed);
        return Ok(Arc::clone(f));
    }
    let f = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&f))
            .map_err(|e| NetError::io("registering for SIGINT and SIGTERM", e))?;
    }
    Ok(Arc::clone(FLAG.get_or_init(|| f)))
}

/// Starts the team's processes: in their namespaces when there are namespaces.
struct Spawner<'a> {
    exe: &'a Path,
    dir: &'a Path,
    ns: Option<&'a Namespaces>,
}

impl Spawner<'_> {
    fn spawn(&self, name: &str, member: usize, args: &[&str]) -> Result<Child, NetError> {
        let log_path = self.dir.join(format!("{name}.log"));
        let log = File::create(&log_path)
            .map_err(|e| NetError::io(format!("creating {}", log_path.display()), e))?;
        let err = log
            .try_clone()
            .map_err(|e| NetError::io("duplicating a log", e))?;
        let mut command = match self.ns {
            Some(ns) => ns.command(member, self.exe),
            None => Command::new(self.exe),
        };
        command
            .args(args)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err)
            .spawn()
            .map_err(|e| NetError::io(format!("starting {} as {name}", self.exe.display()), e))
    }
}

fn path_arg(p: &Path) -> String {
    p.display().to_string()
}

/// The last line of a log (what a failed process said).
fn tail(path: &PathBuf) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| {
            t.lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .map(str::to_owned)
        })
        .unwrap_or_default()
}

/// Runs this process in the role its arguments give, when they give one: `--role robot
/// --plan FILE --robot ID`, `--role base --plan FILE --pids ID:PID,...` or `--role intruder
/// --plan FILE` (what [`launch`] starts). `None` when `args` (without the program name) do
/// not begin with `--role`, so that a program can be the launcher and its own team.
#[must_use]
pub fn run_role(args: &[String]) -> Option<Result<String, NetError>> {
    if args.first().map(String::as_str) != Some("--role") {
        return None;
    }
    Some(role(args))
}

/// The role `args` give, run.
fn role(args: &[String]) -> Result<String, NetError> {
    let value = |name: &str| args.windows(2).find(|w| w[0] == name).map(|w| w[1].clone());
    let plan_path = value("--plan").ok_or_else(|| NetError::InvalidParameter {
        name: "plan",
        reason: "a role needs --plan FILE".into(),
    })?;
    let plan = Plan::load(Path::new(&plan_path))?;
    match value("--role").as_deref() {
        Some("robot") => {
            let id: u32 = flag_number(args, "--robot", "robot")?;
            let end = crate::robot::run_sim_robot(&plan, RobotId(id))?;
            Ok(format!("robot {id}: {end:?}"))
        }
        Some("base") => {
            let pids = parse_pids(&value("--pids").unwrap_or_default())?;
            Ok(summary("base", &crate::base::run_base(&plan, &pids)?))
        }
        Some("station") => {
            let k: u32 = flag_number(args, "--station", "station")?;
            let pids = crate::base::Pids {
                robots: parse_pids(&value("--pids").unwrap_or_default())?,
                stations: Default::default(),
                own: k,
                stations_file: Some(plan.out.join(STATION_PIDS_FILE)),
            };
            let r = crate::replica::run_station(&plan, k, &pids)?;
            Ok(summary(&format!("station {k}"), &r))
        }
        Some("robots") => run_robots(&plan, flag_number(args, "--process", "process")?),
        Some("router") => {
            let endpoints = plan
                .router_endpoints()
                .ok_or_else(|| NetError::InvalidParameter {
                    name: "topology",
                    reason: "the plan has no router".into(),
                })?;
            crate::transport::run_router(&endpoints, router_bound(&plan)?)?;
            Ok("router: done".into())
        }
        Some("intruder") => {
            let every = Duration::from_millis(plan.intruder_every_ms.unwrap_or(20));
            let attacks = crate::intruder::run_intruder(&plan, every)?;
            Ok(format!("intruder: {attacks:?}"))
        }
        other => Err(NetError::InvalidParameter {
            name: "role",
            reason: format!("{other:?} is not base, station, robot, robots, router or intruder"),
        }),
    }
}

/// The number after `flag` in `args` (a role's `--robot ID`, `--station K`, `--process P`).
fn flag_number<T: std::str::FromStr>(
    args: &[String],
    flag: &str,
    name: &'static str,
) -> Result<T, NetError> {
    args.windows(2)
        .find(|w| w[0] == flag)
        .and_then(|w| w[1].parse().ok())
        .ok_or_else(|| NetError::InvalidParameter {
            name,
            reason: format!("the role needs {flag} and a number"),
        })
}

/// A station's last line: what its report says.
fn summary(who: &str, r: &TeamReport) -> String {
    format!(
        "{who}: {} of {} tasks completed in {} ticks",
        r.run.completed, r.run.tasks, r.run.ticks
    )
}

/// The robots of robot process `p`, each on a thread of its own with its own session; one
/// line per robot, in scenario order.
fn run_robots(plan: &Plan, p: usize) -> Result<String, NetError> {
    let scenario = plan.scenario()?;
    let ids: Vec<RobotId> = (0..scenario.robots.len())
        .filter(|&i| plan.process_of(i) == p)
        .map(|i| RobotId(scenario.robots[i].id))
        .collect();
    if ids.is_empty() {
        return Err(NetError::InvalidParameter {
            name: "process",
            reason: format!(
                "{p} is not one of the plan's {} robot processes",
                plan.processes()
            ),
        });
    }
    let ends = std::thread::scope(|scope| {
        let handles: Vec<_> = ids
            .iter()
            .map(|&id| scope.spawn(move || crate::robot::run_sim_robot(plan, id)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(NetError::Protocol("a robot's thread panicked".into())))
            })
            .collect::<Vec<_>>()
    });
    // Every robot's end, failures included: one robot's error must not hide another's.
    let (mut lines, mut failed) = (Vec::new(), 0);
    for (id, end) in ids.iter().zip(ends) {
        match end {
            Ok(end) => lines.push(format!("robot {}: {end:?}", id.0)),
            Err(e) => {
                failed += 1;
                lines.push(format!("robot {}: error: {e}", id.0));
            }
        }
    }
    if failed > 0 {
        return Err(NetError::Protocol(format!(
            "{failed} of {} robots failed:\n{}",
            ids.len(),
            lines.join("\n")
        )));
    }
    Ok(lines.join("\n"))
}

/// How long a router runs at most: the mission's bound and the robots' grace.
fn router_bound(plan: &Plan) -> Result<Duration, NetError> {
    let ticks = u64::from(plan.scenario()?.mission_ticks);
    Ok(Duration::from_millis(
        mission_limit_ms(plan.mission.clock, ticks) + EXIT_GRACE_MS,
    ))
}

/// How long the launcher lets a mission run, ms.
fn mission_limit_ms(clock: Clock, mission_ticks: u64) -> u64 {
    match clock {
        Clock::Lockstep => LOCKSTEP_LIMIT_MS,
        Clock::FreeRunning { tick_ms } => tick_ms.saturating_mul(mission_ticks + 2) + 120_000,
    }
}

/// [`run_role`] as a program's start: runs the role and exits (0, 1 for a difference from
/// the simulator, 2 for any other error) when the arguments give one; returns otherwise.
pub fn exit_if_role() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(result) = run_role(&args) {
        let code = match result {
            Ok(line) => {
                println!("{line}");
                0
            }
            Err(e) => match e.difference() {
                Some(d) => {
                    eprintln!("team: {d}");
                    EXIT_DIFFERS
                }
                None => {
                    eprintln!("team: {e}");
                    2
                }
            },
        };
        std::process::exit(code);
    }
}

/// Parses `ID:PID,ID:PID`.
///
/// # Errors
/// [`NetError::InvalidParameter`] for anything else.
pub fn parse_pids(text: &str) -> Result<BTreeMap<RobotId, u32>, NetError> {
    let bad = || NetError::InvalidParameter {
        name: "pids",
        reason: format!("{text:?} is not ID:PID,..."),
    };
    text.split(',')
        .filter(|s| !s.is_empty())
        .map(|p| {
            let (id, pid) = p.split_once(':').ok_or_else(bad)?;
            Ok((
                RobotId(id.parse().map_err(|_| bad())?),
                pid.parse().map_err(|_| bad())?,
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use frta_token::RobotId;

    #[test]
    fn pids_parse_or_are_refused() {
        let pids = super::parse_pids("0:10,3:42").expect("parses");
        assert_eq!(pids.get(&RobotId(3)), Some(&42));
        assert!(super::parse_pids("").expect("empty").is_empty());
        for bad in ["3", "a:1", "1:b", "1:2:3"] {
            assert!(super::parse_pids(bad).is_err(), "{bad}");
        }
    }
}
