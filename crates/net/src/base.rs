//! The base station process: issues the token, watches the robots' liveliness, turns a lost
//! robot into Algorithm 2 and a lost token into a re-issue with the epoch raised, counts the
//! completions, drives the ticks in lockstep mode, injects the plan's faults, writes the
//! report.

use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};

use frta_sim::station::{Action, Motion, Station};
use frta_sim::{Scenario, World};
use frta_token::wire::{Envelope, Key, MissionId, Sender, decode, encode};
use frta_token::{RobotId, TaskId};

use crate::NetError;
use crate::keys::Keys;
use crate::msg::{Act, Message, NodeStats, VisitReport, WireMotion};
use crate::plan::{Clock, Fault, Plan, Target};
use crate::proto::channel::ControlChannel;
use crate::proto::reliable::Outstanding;
use crate::report::{Detection, Latency, NetSection, Reissue, TeamReport};
use crate::transport::{Event, Link};

/// How long the base station waits for every robot to announce itself, ms.
pub const START_TIMEOUT_MS: u64 = 60_000;

/// How long a lockstep phase may take, ms (added to twice the lease).
pub const PHASE_TIMEOUT_MS: u64 = 15_000;

pub use crate::proto::EPOCH_EVERY_MS;

/// The base station.
struct Base<'a> {
    plan: &'a Plan,
    scenario: &'a Scenario,
    link: Link,
    keys: Keys,
    key: Option<Key>,
    mission: MissionId,
    station: Station<'a>,
    sim: Option<World<'a>>,
    pids: BTreeMap<RobotId, u32>,
    present: BTreeSet<RobotId>,
    lost: BTreeSet<RobotId>,
    signalled: BTreeMap<RobotId, Instant>,
    resume: Vec<(RobotId, Instant)>,
    epoch: u32,
    seq: u64,
    /// `(epoch, seq)` of the base station's copy of the token.
    copy_version: (u32, u64),
    failed: BTreeSet<RobotId>,
    stats: BTreeMap<RobotId, NodeStats>,
    hops: Vec<f64>,
    /// The base station's own transmissions and refusals.
    own_stats: NodeStats,
    reissues: Vec<Reissue>,
    detections: Vec<Detection>,
    recoveries: Vec<f64>,
    fault_at: Option<Instant>,
    /// Free-running: a `holder` kill whose tick has come, to strike the next robot that
    /// acknowledges a token (it holds it then: the base station's own view of the holder lags
    /// the hand-overs), or, when none does by this deadline (the token at rest), the holder
    /// the base station then sees.
    holder_kill_armed: Option<Instant>,
    counts: BTreeMap<TaskId, u32>,
    visited: Option<(RobotId, VisitReport)>,
    moved: BTreeMap<RobotId, WireMotion>,
    reports: Vec<(RobotId, Message)>,
    /// The re-issued token, until its receiver acknowledges it.
    reissue: Option<Outstanding<Instant>>,
    token_frame_bytes: usize,
    /// Sealed and opened control messages.
    channel: ControlChannel,
    /// Whom the token was re-issued to when the current epoch began.
    reissued_to: Option<RobotId>,
    phase_timeout: Duration,
    started: Instant,
    /// Whether the heartbeat runs (from the mission's start) and when it last beat.
    beating: bool,
    last_beat: Instant,
}

/// Runs the base station of `plan`; `pids` are the robot processes (for the faults).
/// Returns the report it wrote to `plan.out`/`report.json`.
///
/// # Errors
/// [`NetError::Differs`] when `compare_sim` finds a difference (the report is written
/// first); [`NetError::Timeout`] when robots do not show up or a lockstep phase stalls;
/// any other [`NetError`] from the session, the plan or the model.
pub fn run_base(plan: &Plan, pids: &BTreeMap<RobotId, u32>) -> Result<TeamReport, NetError> {
    let checked = plan.check()?;
    let mut base = Base::new(plan, checked.scenario(), checked.allocator(), pids)?;
    base.wait_for_team()?;
    let outcome = match plan.clock {
        Clock::Lockstep => base.lockstep(),
        Clock::FreeRunning { tick_ms } => base.free_running(Duration::from_millis(tick_ms)),
    };
    base.finish();
    let report = base.report();
    write_report(plan, &report)?;
    let final_diff = match (&outcome, &base.sim) {
        (Ok(()), Some(sim)) => first_report_difference(&report.run, &sim.report()),
        _ => None,
    };
    base.link.close();
    outcome?;
    match final_diff {
        Some(d) => Err(NetError::Differs(d)),
        None => Ok(report),
    }
}

fn write_report(plan: &Plan, report: &TeamReport) -> Result<(), NetError> {
    let path = plan.out.join("report.json");
    let text = serde_json::to_string_pretty(report)
        .map_err(|e| NetError::Protocol(format!("report: {e}")))?;
    std::fs::write(&path, text).map_err(|e| NetError::io(format!("writing {}", path.display()), e))
}

/// The first field in which two reports differ (run time aside).
fn first_report_difference(net: &frta_sim::RunReport, sim: &frta_sim::RunReport) -> Option<String> {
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

impl<'a> Base<'a> {
    fn new(
        plan: &'a Plan,
        scenario: &'a Scenario,
        allocator: &'a dyn frta_alloc::Allocator,
        pids: &BTreeMap<RobotId, u32>,
    ) -> Result<Self, NetError> {
        let keys = Keys::new(plan.mission);
        let link = Link::open(&plan.base_endpoints(), keys.clone())?;
        link.subscribe(&keys.all("tick-done"))?;
        link.subscribe(&keys.all("report"))?;
        link.subscribe(&keys.all("ack"))?;
        link.subscribe(&keys.all("token"))?;
        link.watch_alive()?;
        let seed = plan.run_seed();
        let station = Station::new(scenario, allocator, &plan.config, seed, plan.run)?;
        let sim = match (plan.compare_sim, plan.clock) {
            (true, Clock::Lockstep) => Some(World::new(
                scenario,
                allocator,
                &plan.config,
                seed,
                plan.run,
            )?),
            (true, Clock::FreeRunning { .. }) => {
                return Err(NetError::InvalidParameter {
                    name: "compare_sim",
                    reason: "only a lockstep run is the simulator's computation".into(),
                });
            }
            _ => None,
        };
        let key = plan.key()?;
        Ok(Base {
            plan,
            scenario,
            link,
            keys,
            channel: ControlChannel::new(plan.mission, key.clone()),
            key,
            mission: plan.mission,
            station,
            sim,
            pids: pids.clone(),
            present: BTreeSet::new(),
            lost: BTreeSet::new(),
            signalled: BTreeMap::new(),
            resume: Vec::new(),
            epoch: 0,
            seq: 0,
            copy_version: (0, 0),
            failed: BTreeSet::new(),
            stats: BTreeMap::new(),
            hops: Vec::new(),
            own_stats: NodeStats::default(),
            reissues: Vec::new(),
            detections: Vec::new(),
            recoveries: Vec::new(),
            fault_at: None,
            holder_kill_armed: None,
            counts: BTreeMap::new(),
            visited: None,
            moved: BTreeMap::new(),
            reports: Vec::new(),
            reissue: None,
            token_frame_bytes: 0,
            reissued_to: None,
            phase_timeout: Duration::from_millis(PHASE_TIMEOUT_MS + 2 * plan.lease_ms),
            started: Instant::now(),
            beating: false,
            last_beat: Instant::now(),
        })
    }

    fn robot_ids(&self) -> Vec<RobotId> {
        self.scenario.robots.iter().map(|r| RobotId(r.id)).collect()
    }

    fn wait_for_team(&mut self) -> Result<(), NetError> {
        let team: BTreeSet<RobotId> = self.robot_ids().into_iter().collect();
        let deadline = Instant::now() + Duration::from_millis(START_TIMEOUT_MS);
        while !team.is_subset(&self.present) {
            if Instant::now() > deadline {
                let missing: Vec<String> = team
                    .difference(&self.present)
                    .map(ToString::to_string)
                    .collect();
                return Err(NetError::Timeout {
                    what: format!("robots {} to announce themselves", missing.join(", ")),
                    ms: START_TIMEOUT_MS,
                });
            }
            self.pump(Duration::from_millis(50))?;
        }
        // Every robot's subscriptions are declared before its liveliness token; a moment
        // more lets them propagate to every peer of the mesh.
        let settle = Instant::now() + Duration::from_millis(300);
        while Instant::now() < settle {
            self.pump(Duration::from_millis(20))?;
        }
        self.started = Instant::now();
        self.beating = true;
        self.announce_epoch()
    }

    /// Handles events for at most `wait`, resumes paused robots when due, resends an
    /// unacknowledged re-issue.
    fn pump(&mut self, wait: Duration) -> Result<(), NetError> {
        if let Some(ev) = self.link.recv_timeout(wait) {
            self.on_event(ev)?;
        }
        if self.beating && self.last_beat.elapsed() >= Duration::from_millis(EPOCH_EVERY_MS) {
            self.announce_epoch()?;
        }
        let now = Instant::now();
        let due: Vec<RobotId> = self
            .resume
            .iter()
            .filter(|(_, at)| *at <= now)
            .map(|(r, _)| *r)
            .collect();
        self.resume.retain(|(_, at)| *at > now);
        for r in due {
            // Best effort: a robot that has exited meanwhile needs no SIGCONT.
            let _ = self.signal(r, "CONT");
        }
        let ack_timeout = Duration::from_millis(self.plan.ack_timeout_ms);
        let now = Instant::now();
        if self
            .holder_kill_armed
            .is_some_and(|deadline| now >= deadline)
        {
            self.holder_kill_armed = None;
            if let Some(r) = self
                .resolve(Target::Holder)
                .filter(|r| !self.failed.contains(r))
            {
                self.kill(r)?;
            }
        }
        if let Some(r) = self.reissue.as_mut()
            && let Some((to, frame)) = r.due(now, ack_timeout)
        {
            self.own_stats.transmissions += 1;
            self.own_stats.retransmissions += 1;
            self.link.put(&self.keys.token(to), frame.to_vec())?;
            r.resent(now);
        }
        Ok(())
    }

    fn on_event(&mut self, ev: Event) -> Result<(), NetError> {
        match ev {
            Event::Alive { robot, present, at } => {
                if present {
                    self.present.insert(robot);
                } else if self.present.remove(&robot) || !self.lost.contains(&robot) {
                    // A loss (a repeated one, of a robot not seen back, changes nothing).
                    self.lost.insert(robot);
                    if let Some(t) = self.signalled.get(&robot) {
                        self.detections.push(Detection {
                            robot: robot.0,
                            ms: at.saturating_duration_since(*t).as_secs_f64() * 1e3,
                        });
                    }
                }
                Ok(())
            }
            Event::Data { key, payload, at } => {
                if let Some(r) = self.keys.robot_of("token", &key) {
                    return self.observe_token(r, &payload);
                }
                let Some((what, r)) = ["tick-done", "report", "ack"]
                    .iter()
                    .find_map(|w| self.keys.robot_of(w, &key).map(|r| (*w, r)))
                else {
                    return Ok(());
                };
                let control = match self.channel.open(&key, &payload) {
                    Ok(c) => c,
                    Err(refused) => {
                        self.refused(refused.reason());
                        return Ok(());
                    }
                };
                if self.failed.contains(&r) {
                    // A robot declared failed speaks again (it was paused): not applied.
                    self.refused("failed");
                    return Ok(());
                }
                self.on_control(what, r, control.message, at)
            }
        }
    }

    fn on_control(
        &mut self,
        what: &str,
        r: RobotId,
        m: Message,
        at: Instant,
    ) -> Result<(), NetError> {
        match (what, m) {
            ("ack", Message::Ack { robot, seq }) if robot == r => {
                if self
                    .reissue
                    .as_ref()
                    .is_some_and(|p| p.acknowledged_by(robot, seq))
                {
                    self.reissue = None;
                }
                if let Some(t) = self.fault_at.take() {
                    self.recoveries
                        .push(at.saturating_duration_since(t).as_secs_f64() * 1e3);
                }
                if self.holder_kill_armed.is_some() && !self.failed.contains(&robot) {
                    // This robot has just taken the token: it is the holder now.
                    self.holder_kill_armed = None;
                    self.kill(robot)?;
                }
            }
            ("tick-done", Message::Visited { robot, visit, .. }) if robot == r => {
                self.visited = Some((robot, visit));
            }
            (
                "tick-done",
                Message::Moved {
                    robot,
                    motion,
                    stats,
                    ..
                },
            ) if robot == r => {
                self.take_stats(robot, stats);
                self.moved.insert(robot, motion);
            }
            ("report", m @ Message::Report { robot, .. }) if robot == r => {
                self.reports.push((robot, m));
            }
            _ => self.refused("message"),
        }
        Ok(())
    }

    /// A token envelope seen on its way: its sequence number noted; in free-running mode a
    /// newer one becomes the base station's copy (so a token lost with its receiver can be
    /// re-issued).
    fn observe_token(&mut self, to: RobotId, frame: &[u8]) -> Result<(), NetError> {
        let Ok(env) = decode(frame, self.key.as_ref()) else {
            return Ok(());
        };
        if env.mission != self.mission || env.epoch < self.epoch || env.token.holder() != Some(to) {
            return Ok(());
        }
        if self.token_frame_bytes == 0 {
            self.token_frame_bytes = frame.len();
        }
        self.seq = self.seq.max(env.seq);
        if self
            .reissue
            .as_ref()
            .is_some_and(|r| r.superseded_by(env.seq))
        {
            // The re-issued token went on from its receiver: no more resends.
            self.reissue = None;
        }
        let newer = (env.epoch, env.seq) > self.copy_version;
        if newer
            && !self.failed.contains(&to)
            && matches!(self.plan.clock, Clock::FreeRunning { .. })
            && self.station.observe_token(env.token, env.draws).is_ok()
        {
            self.copy_version = (env.epoch, env.seq);
        }
        Ok(())
    }

    fn take_stats(&mut self, robot: RobotId, mut stats: NodeStats) {
        self.hops.append(&mut stats.hops_ms);
        self.stats.insert(robot, stats);
    }

    fn refused(&mut self, reason: &str) {
        *self.own_stats.refused.entry(reason.to_owned()).or_default() += 1;
    }

    /// Sends `SIG<sig>` to robot `r`'s process, by its id (never by name: only the team's
    /// own processes), with the system's `kill`.
    fn signal(&mut self, r: RobotId, sig: &str) -> Result<(), NetError> {
        let pid = *self
            .pids
            .get(&r)
            .ok_or_else(|| NetError::InvalidParameter {
                name: "pids",
                reason: format!("no process id for {r}: faults by signal need the launcher's pids"),
            })?;
        // Its exit status is not looked at: a process already gone is what the signal was for.
        std::process::Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(pid.to_string())
            .stderr(std::process::Stdio::null())
            .status()
            .map(drop)
            .map_err(|e| NetError::io(format!("sending SIG{sig} to {r} (pid {pid}) with kill"), e))
    }

    fn send_control(&mut self, key: &str, message: Message) -> Result<(), NetError> {
        let frame = self.channel.seal(self.epoch, message)?;
        self.link.put(key, frame)
    }

    fn announce_epoch(&mut self) -> Result<(), NetError> {
        let failed = self.failed.iter().copied().collect();
        let key = self.keys.epoch();
        let reissued_to = self.reissued_to;
        let world = self.station.world();
        let completed = world
            .task_status()
            .iter()
            .zip(world.tasks())
            .filter_map(|(s, t)| match *s {
                frta_sim::TaskStatus::Completed { robot, .. } if !world.robots()[robot].alive => {
                    Some(TaskId(t.id))
                }
                _ => None,
            })
            .collect();
        self.last_beat = Instant::now();
        self.send_control(
            &key,
            Message::Epoch {
                failed,
                completed,
                reissued_to,
            },
        )
    }

    /// Sends the base station's token to its holder (an issue or a re-issue).
    fn send_token(&mut self) -> Result<(), NetError> {
        let token = self.station.world().token().clone();
        let Some(to) = token.holder() else {
            return Ok(());
        };
        self.seq += 1;
        let d = self.station.draws();
        let env = Envelope {
            mission: self.mission,
            epoch: self.epoch,
            seq: self.seq,
            sender: Sender::BaseStation,
            token,
            draws: d,
        };
        let frame = encode(&env, self.key.as_ref())?;
        self.copy_version = (self.epoch, self.seq);
        self.own_stats.transmissions += 1;
        self.link.put(&self.keys.token(to), frame.clone())?;
        self.reissue = Some(Outstanding::new(to, self.seq, frame, Instant::now()));
        Ok(())
    }

    /// The robot a fault's target names now.
    fn resolve(&self, target: Target) -> Option<RobotId> {
        match target {
            Target::Robot(r) => Some(r),
            Target::Holder => self.station.world().token().holder(),
        }
    }

    /// The plan's faults of tick `t`: kills become failures at this tick's start (the
    /// simulator's scheduled failures, when it runs alongside); pauses are signalled now.
    /// Free-running, a kill of the `holder` strikes the first robot that acknowledges a token
    /// at or after the tick.
    fn inject(&mut self, t: u32) -> Result<(), NetError> {
        let faults: Vec<Fault> = self
            .plan
            .faults
            .iter()
            .copied()
            .filter(|f| f.tick() == t)
            .collect();
        let free_tick_ms = match self.plan.clock {
            Clock::FreeRunning { tick_ms } => Some(tick_ms),
            Clock::Lockstep => None,
        };
        for f in faults {
            match (f, free_tick_ms) {
                (
                    Fault::Kill {
                        target: Target::Holder,
                        ..
                    },
                    Some(tick_ms),
                ) => {
                    let wait = Duration::from_millis(self.plan.ack_timeout_ms + 2 * tick_ms);
                    self.holder_kill_armed = Some(Instant::now() + wait);
                }
                (Fault::Kill { target, .. }, _) => {
                    let Some(r) = self.resolve(target) else {
                        continue;
                    };
                    if self.failed.contains(&r) {
                        continue;
                    }
                    match self.plan.clock {
                        Clock::Lockstep => {
                            self.station.fail_next_tick(r)?;
                            if let Some(sim) = self.sim.as_mut() {
                                sim.fail_next_tick(r)?;
                            }
                        }
                        Clock::FreeRunning { .. } => self.kill(r)?,
                    }
                }
                (Fault::Pause { target, ms, .. }, _) => {
                    let Some(r) = self.resolve(target) else {
                        continue;
                    };
                    if self.failed.contains(&r) {
                        continue;
                    }
                    self.signal(r, "STOP")?;
                    self.signalled.insert(r, Instant::now());
                    self.fault_at.get_or_insert_with(Instant::now);
                    self.resume
                        .push((r, Instant::now() + Duration::from_millis(ms)));
                }
            }
        }
        Ok(())
    }

    fn kill(&mut self, r: RobotId) -> Result<(), NetError> {
        if !self.lost.contains(&r) && !self.signalled.contains_key(&r) {
            self.signal(r, "KILL")?;
            self.signalled.insert(r, Instant::now());
            self.fault_at.get_or_insert_with(Instant::now);
        }
        Ok(())
    }

    /// Waits until `done` holds, handling events.
    fn wait(&mut self, what: &str, done: impl Fn(&Self) -> bool) -> Result<(), NetError> {
        let deadline = Instant::now() + self.phase_timeout;
        while !done(self) {
            if Instant::now() > deadline {
                return Err(NetError::Timeout {
                    what: what.to_owned(),
                    ms: self.phase_timeout.as_millis() as u64,
                });
            }
            self.pump(Duration::from_millis(20))?;
        }
        Ok(())
    }

    fn lockstep(&mut self) -> Result<(), NetError> {
        let ids = self.robot_ids();
        let mut headings: Vec<(RobotId, f64)> = ids
            .iter()
            .copied()
            .zip(self.station.initial_headings())
            .collect();
        let mut completed_before: Vec<TaskId> = Vec::new();
        loop {
            let t = self.station.world().tick() + 1;
            let completed = std::mem::take(&mut completed_before);
            let action = self.start_tick(t, completed, std::mem::take(&mut headings))?;
            self.visit_phase(action, t)?;
            completed_before = self.motion_phase(t)?;
            let wants: Vec<RobotId> = ids
                .iter()
                .copied()
                .filter(|r| self.moved.get(r).is_some_and(|m| m.motion.wants_heading))
                .collect();
            self.moved.clear();
            self.fail_the_lost()?;
            let (done, hs) = self.station.end_tick(&wants)?;
            headings = hs;
            self.compare(t)?;
            if done {
                return Ok(());
            }
        }
    }

    /// Lockstep: the faults of tick `t`, its failures (processes killed, the epoch raised),
    /// the token issued or re-issued, and the tick announced with what the holder must
    /// know. Returns the token's action.
    fn start_tick(
        &mut self,
        t: u32,
        completed: Vec<TaskId>,
        headings: Vec<(RobotId, f64)>,
    ) -> Result<Act, NetError> {
        self.inject(t)?;
        let start = self.station.begin_tick()?;
        let failed = self.after_failures(t, &start, true)?;
        let action = match start.action {
            Action::None => Act::None,
            Action::Visit(r) => Act::Visit(r),
            Action::HandOver(r) => Act::HandOver(r),
        };
        let tick_key = self.keys.tick();
        self.send_control(
            &tick_key,
            Message::Tick {
                tick: t,
                completed,
                failed,
                headings,
                action,
            },
        )?;
        Ok(action)
    }

    /// What a tick's start did, carried out on the network: each robot Algorithm 2 failed
    /// is killed if its process runs (the failure model's draws and the plan's kills become
    /// real signals) and, in lockstep (`wait_for_loss`), seen gone; the epoch raised and
    /// announced; the token sent when it was issued or re-issued. Returns the failed robots.
    fn after_failures(
        &mut self,
        t: u32,
        start: &frta_sim::station::TickStart,
        wait_for_loss: bool,
    ) -> Result<Vec<RobotId>, NetError> {
        let failed: Vec<RobotId> = start.failures.iter().map(|f| f.robot).collect();
        let reissued = start.failures.iter().any(|f| f.reissued_to.is_some());
        for &r in &failed {
            self.kill(r)?;
            if wait_for_loss {
                let what = format!("the loss of robot {r} at tick {t}");
                self.wait(&what, |b| b.lost.contains(&r))?;
            }
        }
        if !failed.is_empty() {
            self.reissued_to = self.station.world().token().holder().filter(|_| reissued);
            self.failed.extend(failed.iter().copied());
            self.epoch += 1;
            self.announce_epoch()?;
        }
        if reissued {
            self.reissues.push(Reissue {
                tick: t,
                epoch: self.epoch,
            });
        }
        if start.issued || reissued {
            self.send_token()?;
        }
        Ok(failed)
    }

    fn visit_phase(&mut self, action: Act, t: u32) -> Result<(), NetError> {
        let (expect, from) = match action {
            Act::None => return Ok(()),
            Act::Visit(r) => (Some(r), r),
            Act::HandOver(h) => (None, h),
        };
        // After a hand-over the receiver visits: any robot, the holder itself included
        // when a new round has just begun. A visitor (or holder) lost meanwhile ends the
        // wait: its failure is applied at the next tick's start, the token re-issued then.
        self.wait(&format!("the visit of tick {t}"), |b| {
            b.lost.contains(&from)
                || b.visited
                    .as_ref()
                    .is_some_and(|(r, _)| expect.is_none_or(|e| e == *r))
        })?;
        let Some((robot, visit)) = self.visited.take() else {
            return Ok(());
        };
        self.reissue = None;
        let env = decode(&visit.frame, self.key.as_ref())?;
        self.copy_version = (env.epoch, env.seq);
        let claims = &visit.claims;
        let draws = env.draws;
        self.station.apply_visit(
            robot,
            env.token,
            draws,
            claims,
            visit.evaluations,
            u128::from(visit.runtime_ns),
        )?;
        Ok(())
    }

    /// Every alive robot steps; their motions applied in robot order. Returns the tick's
    /// completions.
    fn motion_phase(&mut self, t: u32) -> Result<Vec<TaskId>, NetError> {
        let tick_key = self.keys.tick();
        self.send_control(&tick_key, Message::Move { tick: t })?;
        let alive: Vec<RobotId> = self
            .station
            .world()
            .robots()
            .iter()
            .filter(|r| r.alive)
            .map(|r| r.id)
            .collect();
        self.wait(&format!("the motion of tick {t}"), |b| {
            alive
                .iter()
                .all(|r| b.moved.contains_key(r) || b.lost.contains(r))
        })?;
        let mut completed = Vec::new();
        for r in alive {
            let Some(m) = self.moved.get(&r).copied() else {
                continue;
            };
            if !m.worked {
                continue;
            }
            self.station.apply_motion(r, &m.motion)?;
            if let Some(task) = m.motion.completed {
                *self.counts.entry(task).or_default() += 1;
                completed.push(task);
            }
        }
        Ok(completed)
    }

    /// Lockstep: robots lost without a planned failure (paused past their lease, cut off)
    /// fail at the next tick's start, here and in the simulator alongside.
    fn fail_the_lost(&mut self) -> Result<(), NetError> {
        let lost: Vec<RobotId> = self
            .lost
            .iter()
            .copied()
            .filter(|r| !self.failed.contains(r))
            .collect();
        for r in lost {
            self.station.fail_next_tick(r)?;
            if let Some(sim) = self.sim.as_mut() {
                sim.fail_next_tick(r)?;
            }
        }
        Ok(())
    }

    /// With the simulator alongside: the same tick there, and the first difference.
    fn compare(&mut self, t: u32) -> Result<(), NetError> {
        let Some(sim) = self.sim.as_mut() else {
            return Ok(());
        };
        sim.step()?;
        let net = self.station.world();
        for (k, (a, b)) in net.task_status().iter().zip(sim.task_status()).enumerate() {
            if a != b {
                let id = self.scenario.tasks[k].id;
                return Err(NetError::Differs(format!(
                    "tick {t}: task {id} is {a:?} in the network, {b:?} in the simulator"
                )));
            }
        }
        let (a, b) = (net.view().messages, sim.view().messages);
        if a != b {
            return Err(NetError::Differs(format!(
                "tick {t}: {a} messages in the network, {b} in the simulator"
            )));
        }
        if net.is_done() != sim.is_done() {
            return Err(NetError::Differs(format!(
                "tick {t}: the run has ended in one and not the other"
            )));
        }
        Ok(())
    }

    fn free_running(&mut self, tick: Duration) -> Result<(), NetError> {
        let limit = tick * (self.scenario.mission_ticks + 2) + Duration::from_secs(30);
        let mut next = Instant::now();
        loop {
            let t = self.station.world().tick() + 1;
            self.inject(t)?;
            let newly_lost: Vec<RobotId> = self
                .lost
                .iter()
                .copied()
                .filter(|r| !self.failed.contains(r))
                .collect();
            for &r in &newly_lost {
                self.station.fail_next_tick(r)?;
            }
            let start = self.station.begin_tick()?;
            self.after_failures(t, &start, false)?;
            next += tick;
            while Instant::now() < next {
                self.pump(
                    next.saturating_duration_since(Instant::now())
                        .min(Duration::from_millis(10)),
                )?;
            }
            self.apply_reports()?;
            let (done, _) = self.station.end_tick(&[])?;
            if done {
                return Ok(());
            }
            if self.started.elapsed() > limit {
                return Err(NetError::Timeout {
                    what: "the free-running mission to end".into(),
                    ms: limit.as_millis() as u64,
                });
            }
        }
    }

    /// The free-running robots' reports: visits (claims, the token adopted if newer),
    /// completions (counted when the reporter holds the claim), bodies.
    fn apply_reports(&mut self) -> Result<(), NetError> {
        for (robot, m) in std::mem::take(&mut self.reports) {
            let Message::Report {
                completed,
                motion,
                visit,
                stats,
                ..
            } = m
            else {
                continue;
            };
            self.take_stats(robot, stats);
            if let Some(v) = visit
                && self.apply_free_visit(robot, &v).is_err()
            {
                self.refused("visit");
            }
            if self.apply_free_motion(robot, completed, &motion).is_err() {
                self.refused("report");
            }
        }
        Ok(())
    }

    /// A free-running robot's completions (counted when it holds the claim) and body.
    fn apply_free_motion(
        &mut self,
        robot: RobotId,
        completed: Vec<TaskId>,
        motion: &WireMotion,
    ) -> Result<(), NetError> {
        for task in completed {
            let token = self.station.world().token();
            let holds = token.claimant(task).ok().flatten() == Some(robot)
                && !token.is_completed(task).unwrap_or(true);
            if !holds {
                self.refused("completion");
                continue;
            }
            self.station
                .apply_motion(robot, &motion_of(motion, Some(task)))?;
            *self.counts.entry(task).or_default() += 1;
        }
        self.station.apply_motion(robot, &motion_of(motion, None))?;
        Ok(())
    }

    fn apply_free_visit(&mut self, robot: RobotId, v: &VisitReport) -> Result<(), NetError> {
        let env = decode(&v.frame, self.key.as_ref())?;
        if env.mission != self.mission || env.sender != Sender::Robot(robot) {
            return Err(NetError::Protocol("a visit in another's name".into()));
        }
        let claims = &v.claims;
        let draws = env.draws;
        let at = (env.epoch, env.seq);
        let keep = (at < self.copy_version)
            .then(|| (self.station.world().token().clone(), self.station.draws()));
        self.station.apply_visit(
            robot,
            env.token,
            draws,
            claims,
            v.evaluations,
            u128::from(v.runtime_ns),
        )?;
        match keep {
            // An older visit: its claims recorded, the newer copy kept.
            Some((token, d)) => self.station.observe_token(token, d)?,
            None => self.copy_version = at,
        }
        Ok(())
    }

    fn finish(&mut self) {
        let end = self.keys.tick();
        for _ in 0..3 {
            let _ = self.send_control(&end, Message::End);
            let _ = self.pump(Duration::from_millis(30));
        }
        // A robot still stopped is let go, so that it can read the end and exit.
        for (r, _) in std::mem::take(&mut self.resume) {
            let _ = self.signal(r, "CONT");
        }
    }

    fn report(&self) -> TeamReport {
        let mut net = NetSection {
            transmissions: self.own_stats.transmissions,
            retransmissions: self.own_stats.retransmissions,
            dropped: 0,
            refused: self.own_stats.refused.clone(),
            reissues: self.reissues.clone(),
            detections: self.detections.clone(),
            hop_latency_ms: Latency::of(&self.hops),
            recoveries_ms: self.recoveries.clone(),
            hops: self.hops.len(),
            token_frame_bytes: self.token_frame_bytes,
            processes: self.scenario.robots.len(),
            clock: match self.plan.clock {
                Clock::Lockstep => "lockstep".into(),
                Clock::FreeRunning { .. } => "free-running".into(),
            },
            wall_ms: self.started.elapsed().as_secs_f64() * 1e3,
        };
        for s in self.stats.values() {
            net.transmissions += s.transmissions;
            net.retransmissions += s.retransmissions;
            net.dropped += s.dropped;
            for (k, v) in &s.refused {
                *net.refused.entry(k.clone()).or_default() += v;
            }
        }
        let token = self.station.world().token().clone();
        let tasks: Vec<TaskId> = token.tasks().to_vec();
        TeamReport {
            run: self.station.report(),
            completions: TeamReport::completions_of(&tasks, &self.counts),
            final_token: token,
            net,
        }
    }
}

fn motion_of(m: &WireMotion, completed: Option<TaskId>) -> Motion {
    Motion {
        completed,
        ..m.motion
    }
}
