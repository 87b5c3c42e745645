//! The launcher: one process per robot and one for the base station, all on loopback (or
//! wherever the plan's endpoints say), every child killed and reaped by its own process id
//! when the launcher is done with it, on every path out, panics included.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use frta_token::RobotId;

use crate::NetError;
use crate::plan::{Clock, Plan};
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
    pub fn wait_for(
        &mut self,
        name: &str,
        limit: Duration,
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
            if Instant::now() > deadline {
                return Ok(None);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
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
///
/// # Errors
/// [`NetError::Differs`] when the base station reports a difference from the simulator;
/// [`NetError::Timeout`] past the mission's bound; [`NetError::Protocol`] when the base
/// station fails (with the end of its log); [`NetError::Io`] for files and processes.
pub fn launch(plan: &Plan, exe: &Path) -> Result<Outcome, NetError> {
    let scenario = plan.validate()?;
    std::fs::create_dir_all(&plan.out)
        .map_err(|e| NetError::io(format!("creating {}", plan.out.display()), e))?;
    let _ = std::fs::remove_file(plan.out.join("report.json"));
    let plan_path = plan.out.join("plan.json");
    plan.save(&plan_path)?;
    let mut guard = Guard::default();
    let mut pids = Vec::new();
    for r in &scenario.robots {
        let name = format!("robot-{}", r.id);
        let child = spawn(
            exe,
            &plan.out,
            &name,
            &[
                "--role",
                "robot",
                "--plan",
                &path_arg(&plan_path),
                "--robot",
                &r.id.to_string(),
            ],
        )?;
        pids.push(format!("{}:{}", r.id, child.id()));
        guard.push(name, child);
    }
    let base = spawn(
        exe,
        &plan.out,
        "base",
        &[
            "--role",
            "base",
            "--plan",
            &path_arg(&plan_path),
            "--pids",
            &pids.join(","),
        ],
    )?;
    guard.push("base", base);
    if plan.intruder_every_ms.is_some() {
        let intruder = spawn(
            exe,
            &plan.out,
            "intruder",
            &["--role", "intruder", "--plan", &path_arg(&plan_path)],
        )?;
        guard.push("intruder", intruder);
    }
    let limit = match plan.clock {
        Clock::Lockstep => Duration::from_millis(LOCKSTEP_LIMIT_MS),
        Clock::FreeRunning { tick_ms } => Duration::from_millis(
            tick_ms.saturating_mul(u64::from(scenario.mission_ticks) + 2) + 120_000,
        ),
    };
    let status = guard.wait_for("base", limit)?;
    let mut killed_at_end = 0;
    for r in &scenario.robots {
        let name = format!("robot-{}", r.id);
        if guard
            .wait_for(&name, Duration::from_millis(EXIT_GRACE_MS))?
            .is_none()
        {
            killed_at_end += 1;
        }
    }
    guard.reap();
    let Some(status) = status else {
        return Err(NetError::Timeout {
            what: "the base station to end the mission".into(),
            ms: limit.as_millis() as u64,
        });
    };
    let log = tail(&plan.out.join("base.log"));
    if status.code() == Some(EXIT_DIFFERS) {
        return Err(NetError::Differs(log));
    }
    if !status.success() {
        return Err(NetError::Protocol(format!(
            "the base station failed ({status}): {log}"
        )));
    }
    let path = plan.out.join("report.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| NetError::io(format!("reading {}", path.display()), e))?;
    let report = serde_json::from_str(&text)
        .map_err(|e| NetError::Protocol(format!("{}: {e}", path.display())))?;
    Ok(Outcome {
        report,
        killed_at_end,
    })
}

fn path_arg(p: &Path) -> String {
    p.display().to_string()
}

fn spawn(exe: &Path, dir: &Path, name: &str, args: &[&str]) -> Result<Child, NetError> {
    let log_path = dir.join(format!("{name}.log"));
    let log = File::create(&log_path)
        .map_err(|e| NetError::io(format!("creating {}", log_path.display()), e))?;
    let err = log
        .try_clone()
        .map_err(|e| NetError::io("duplicating a log", e))?;
    Command::new(exe)
        .args(args)
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(err)
        .spawn()
        .map_err(|e| NetError::io(format!("starting {} as {name}", exe.display()), e))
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
            let id = value("--robot")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| NetError::InvalidParameter {
                    name: "robot",
                    reason: "the robot role needs --robot ID".into(),
                })?;
            let end = crate::robot::run_sim_robot(&plan, RobotId(id))?;
            Ok(format!("robot {id}: {end:?}"))
        }
        Some("base") => {
            let pids = parse_pids(&value("--pids").unwrap_or_default())?;
            let r = crate::base::run_base(&plan, &pids)?;
            Ok(format!(
                "base: {} of {} tasks completed in {} ticks",
                r.run.completed, r.run.tasks, r.run.ticks
            ))
        }
        Some("intruder") => {
            let every = Duration::from_millis(plan.intruder_every_ms.unwrap_or(20));
            let attacks = crate::intruder::run_intruder(&plan, every)?;
            Ok(format!("intruder: {attacks:?}"))
        }
        other => Err(NetError::InvalidParameter {
            name: "role",
            reason: format!("{other:?} is not base, robot or intruder"),
        }),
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
            Err(NetError::Differs(d)) => {
                eprintln!("team: {d}");
                EXIT_DIFFERS
            }
            Err(e) => {
                eprintln!("team: {e}");
                2
            }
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
