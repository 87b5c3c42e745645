//! The base station's protocol as a state machine: it gathers the team, issues the token,
//! watches the robots' liveliness, turns a lost robot into Algorithm 2 and a lost token into
//! a re-issue with the epoch raised, counts the completions, drives the ticks in lockstep
//! mode, injects the mission's faults (as requests to signal a process) and ends the mission
//! with its report.
//!
//! Input: [`BaseMachine::handle_frame`], [`BaseMachine::handle_alive`],
//! [`BaseMachine::handle_timeout`]; output: [`BaseMachine::poll_transmit`],
//! [`BaseMachine::poll_signal`], [`BaseMachine::poll_timeout`], and once
//! [`BaseMachine::is_done`], [`BaseMachine::take_result`] and [`BaseMachine::report`].
//!
//! The machine's state is grouped by purpose, each part a file a reader can take alone:
//! the token's custody (epoch, sequence numbers, a re-issue under way) and the phases here;
//! who is there (`members.rs`); the lockstep tick (`lockstep.rs`) and the free-running one
//! (`free_running.rs`); the inputs a replicated base station commits (`input.rs`); the fault
//! injector, its state and its rules (`injector.rs`: kills, pauses, `holder` strikes); the
//! report's tallies and the report (`report.rs`).

mod free_running;
mod injector;
mod input;
mod lockstep;
mod members;
mod report;

use std::collections::{BTreeMap, VecDeque};
use std::time::Duration;

use frta_sim::remote::{RemoteWorld, TickStart};
use frta_sim::{Scenario, World};
use frta_token::wire::{Envelope, Key, MissionId, Sender, decode, encode};
use frta_token::{RobotId, TaskId};

use self::injector::Injector;
pub use self::input::{Input, nanos};
use self::members::Members;
pub use self::members::Membership;
use self::report::Tally;
use crate::ProtoError;
use crate::channel::ControlChannel;
use crate::keys::{Keys, Kind, Topic};
use crate::mission::{Clock, Mission};
use crate::msg::{Action, Message, MotionReport, NodeStats, VisitReport};
use crate::reliable::Outstanding;
use crate::report::{Counted, Reissue, TeamReport};
use crate::timers::Timers;
use crate::{Broken, EPOCH_EVERY_MS, Transmit};

/// How long the base station waits for every robot to announce itself, ms.
pub const START_TIMEOUT_MS: u64 = 60_000;

/// How long a lockstep phase may take, ms (added to twice the lease).
pub const PHASE_TIMEOUT_MS: u64 = 15_000;

/// How long the base station lets the team's subscriptions settle once every robot has
/// announced itself, ms (each declares them before its liveliness token; a moment more lets
/// them reach every peer of the mesh).
pub const SETTLE_MS: u64 = 300;

/// How long a robot stopped to be killed as the holder is watched for a hand-over it made
/// before it stopped (frames in flight), ms.
pub const STRIKE_GRACE_MS: u64 = 50;

/// How many times the end of the mission is announced, and how far apart, ms.
const END_REPEATS: u8 = 3;
const END_EVERY_MS: u64 = 30;

/// A process signal the base station asks for: a fault injected, or a paused robot let go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// Kill the robot's process (a planned failure).
    Kill(RobotId),
    /// Stop it (a pause).
    Stop(RobotId),
    /// Let a stopped one go on; best effort (it may have exited).
    Continue(RobotId),
    /// Kill a station's process: `None` the one that leads (the station acting on this
    /// signal, itself), `Some(k)` station k.
    KillStation(Option<u32>),
    /// Stop a station's process for `ms` ms, then let it go on (`None`: the leader).
    PauseStation(Option<u32>, u64),
}

/// A mission's failure kept until it is reported. Its clone (a model checker's copy of
/// the machine) is exact for every failure a machine keeps ([`ProtoError`]'s copy).
#[derive(Debug)]
struct Kept(ProtoError);

impl Clone for Kept {
    fn clone(&self) -> Self {
        Kept(self.0.copy())
    }
}

/// Where the mission stands.
#[derive(Debug, Clone, PartialEq)]
pub enum Phase {
    /// Waiting for every robot to announce itself, until the deadline.
    Gathering,
    /// Every robot is there; their subscriptions settle.
    Settling,
    /// Lockstep: tick `tick` has begun; the processes of the robots it failed are killed,
    /// and their loss awaited.
    Losses {
        /// The tick.
        tick: u32,
        /// The tick's start (failures, the token's action).
        start: TickStart,
        /// The completions of the tick before.
        completed: Vec<TaskId>,
        /// The wander headings drawn at the end of the tick before.
        headings: Vec<(RobotId, f64)>,
    },
    /// Lockstep: the token's visit of tick `tick` awaited.
    Visit {
        /// The tick.
        tick: u32,
        /// What the token does.
        action: Action,
    },
    /// Lockstep: every alive robot's motion of tick `tick` awaited.
    Motion {
        /// The tick.
        tick: u32,
        /// The robots that step.
        alive: Vec<RobotId>,
    },
    /// Free-running: tick `tick` runs until `until`.
    Running {
        /// The tick.
        tick: u32,
        /// When it ends.
        until: Duration,
    },
    /// The end announced, `left` more times to go.
    Ending {
        /// Announcements left.
        left: u8,
    },
    /// Over.
    Done,
}

/// The base station's timers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Timer {
    /// The phase's deadline: a bound on a wait, the end of a free-running tick, the next
    /// announcement of the end.
    Phase,
    /// The epoch's next announcement.
    Heartbeat,
    /// The re-issued token's resend.
    Resend,
    /// A free-running `holder` kill with no acknowledgement to strike.
    HolderKill,
    /// A paused robot's SIGCONT.
    Resume(RobotId),
    /// A robot stopped to be killed as the holder: killed now, or let go.
    Strike(RobotId),
}

/// The mission's frames: its keys, its key, its id, the sealed control channel.
#[derive(Clone)]
struct Wire {
    keys: Keys,
    key: Option<Key>,
    mission: MissionId,
    channel: ControlChannel,
}

/// The token as the base station keeps it: the epoch and sequence number it issues under,
/// its copy's version, a re-issue under way and whom it went to, who sent what.
#[derive(Clone, Default)]
struct Custody {
    epoch: u32,
    seq: u64,
    /// `(epoch, seq)` of the base station's copy of the token.
    copy_version: (u32, u64),
    /// Per robot, the highest sequence number of the envelopes it sent.
    sent_by: BTreeMap<RobotId, u64>,
    /// The re-issued token, until its receiver acknowledges it or holds something newer.
    reissue: Option<Outstanding<Duration>>,
    /// Whom the token was re-issued to when the current epoch began, and the latest epoch
    /// that began with a re-issue.
    reissued_to: Option<RobotId>,
    last_reissue: u32,
}

/// What the robots reported in the lockstep tick under way.
#[derive(Clone, Default)]
struct TickReports {
    /// The lockstep visit reported this tick: its robot, the visit.
    visited: Option<(RobotId, VisitReport)>,
    moved: BTreeMap<RobotId, MotionReport>,
    reports: Vec<(RobotId, Message)>,
}

/// The base station's protocol state. A clone is an independent copy (a model checker's).
#[derive(Clone)]
pub struct BaseMachine<'a> {
    /// The mission it runs.
    spec: &'a Mission,
    scenario: &'a Scenario,
    model: RemoteWorld<'a>,
    sim: Option<World<'a>>,
    members: Members,
    /// When the last input other than a leader's arrival was handled ([`Self::apply`]).
    last_input: Option<Duration>,
    phase: Phase,
    phase_timeout: Duration,
    /// When the mission started (`None` while the team gathers).
    started: Option<Duration>,
    timers: Timers<Timer>,
    now: Duration,
    outbox: VecDeque<Transmit>,
    /// A failure that ends the mission early (reported when it is over).
    failure: Option<Kept>,
    result: Option<Result<(), Kept>>,
    broken: Broken,
    /// The mission's frames: keys, key, id, control channel.
    wire: Wire,
    /// The token as the base station keeps it.
    custody: Custody,
    /// The lockstep tick's reports.
    this_tick: TickReports,
    /// The report's tallies.
    tally: Tally,
    /// The fault injector's state.
    injector: Injector,
}

impl std::fmt::Debug for BaseMachine<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BaseMachine")
            .field("epoch", &self.custody.epoch)
            .field("phase", &self.phase)
            .finish_non_exhaustive()
    }
}

impl<'a> BaseMachine<'a> {
    /// The base station of `spec` over its checked `scenario` and `allocator`, with the
    /// mission's `key`, started at `now`: it waits for the team.
    ///
    /// # Errors
    /// [`ProtoError::InvalidParameter`] for `compare_sim` with a free-running clock;
    /// [`ProtoError::Sim`] from the model.
    pub fn new(
        spec: &'a Mission,
        scenario: &'a Scenario,
        allocator: &'a dyn frta_alloc::Allocator,
        key: Option<Key>,
        now: Duration,
    ) -> Result<Self, ProtoError> {
        let seed = spec.run_seed();
        let model = RemoteWorld::new(scenario, allocator, &spec.config, seed, spec.run)?;
        let sim = match (spec.compare_sim, spec.clock) {
            (true, Clock::Lockstep) => Some(World::new(
                scenario,
                allocator,
                &spec.config,
                seed,
                spec.run,
            )?),
            (true, Clock::FreeRunning { .. }) => {
                return Err(ProtoError::InvalidParameter {
                    name: "compare_sim",
                    reason: "only a lockstep run is the simulator's computation".into(),
                });
            }
            _ => None,
        };
        let mut timers = Timers::default();
        timers.set(Timer::Phase, now + Duration::from_millis(START_TIMEOUT_MS));
        let team = scenario.robots.iter().map(|r| RobotId(r.id));
        Ok(BaseMachine {
            spec,
            scenario,
            wire: Wire {
                keys: Keys::new(spec.id),
                channel: ControlChannel::new(spec.id, key.clone()),
                key,
                mission: spec.id,
            },
            model,
            sim,
            members: Members::new(team),
            custody: Custody::default(),
            this_tick: TickReports::default(),
            tally: Tally::default(),
            injector: Injector::default(),
            last_input: None,
            phase: Phase::Gathering,
            phase_timeout: Duration::from_millis(PHASE_TIMEOUT_MS + 2 * spec.lease_ms),
            started: None,
            timers,
            now,
            outbox: VecDeque::new(),
            failure: None,
            result: None,
            broken: Broken::default(),
        })
    }

    /// The keys the base station subscribes to (it also watches the robots' liveliness,
    /// [`Keys::alive`]).
    #[must_use]
    pub fn subscriptions(&self) -> [String; 4] {
        [Kind::TickDone, Kind::Report, Kind::Ack, Kind::Token].map(|k| self.wire.keys.all(k))
    }

    /// Switches on deliberately broken behaviour (for the simulation test's teeth).
    #[doc(hidden)]
    pub fn break_on_purpose(&mut self, broken: Broken) {
        self.broken = broken;
    }

    /// The next frame to publish.
    pub fn poll_transmit(&mut self) -> Option<Transmit> {
        self.outbox.pop_front()
    }

    /// The next process signal to send.
    pub fn poll_signal(&mut self) -> Option<Signal> {
        self.injector.signals.pop_front()
    }

    /// When [`handle_timeout`](Self::handle_timeout) is next due (`None` once done).
    #[must_use]
    pub fn poll_timeout(&self) -> Option<Duration> {
        self.timers.next()
    }

    /// Whether the mission's end is being announced or is over.
    fn is_over(&self) -> bool {
        matches!(self.phase, Phase::Ending { .. } | Phase::Done)
    }

    /// Whether the mission is over ([`take_result`](Self::take_result) then says how).
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    /// How the mission ended, once it is over: `Ok`, or the failure that ended it
    /// ([`ProtoError::Timeout`], [`ProtoError::Differs`], ...). Taken once.
    pub fn take_result(&mut self) -> Option<Result<(), ProtoError>> {
        self.result.take().map(|r| r.map_err(|k| k.0))
    }

    /// Whether the mission started (the team gathered): only then is there a report.
    #[must_use]
    pub fn mission_started(&self) -> bool {
        self.started.is_some()
    }

    /// The team's robots, in scenario order.
    #[must_use]
    pub fn team(&self) -> Vec<RobotId> {
        self.scenario.robots.iter().map(|r| RobotId(r.id)).collect()
    }

    /// Where the mission stands.
    #[must_use]
    pub fn phase(&self) -> &Phase {
        &self.phase
    }

    /// The current epoch.
    #[must_use]
    pub fn epoch(&self) -> u32 {
        self.custody.epoch
    }

    /// Each robot's membership.
    #[must_use]
    pub fn membership(&self, robot: RobotId) -> Option<Membership> {
        self.members.get(robot)
    }

    /// Whether a token the base station issued or re-issued is still unacknowledged.
    #[must_use]
    pub fn issuing(&self) -> bool {
        self.custody.reissue.is_some()
    }

    /// The completions counted, by task.
    #[must_use]
    pub fn counts(&self) -> &BTreeMap<TaskId, u32> {
        &self.tally.counts
    }

    /// The base station's model of the mission (its copy of the token, the robots, the
    /// tasks).
    #[must_use]
    pub fn model(&self) -> &RemoteWorld<'a> {
        &self.model
    }

    /// A digest of the protocol's state (not of the counts): equal before and after a
    /// frame means the frame changed nothing.
    #[doc(hidden)]
    #[must_use]
    pub fn state_digest(&self) -> u64 {
        crate::digest(&(
            format!(
                "{:?}{:?}{:?}{:?}{:?}{:?}{:?}",
                self.members,
                self.phase,
                self.custody.reissue,
                self.this_tick.visited,
                self.model.world().token(),
                self.timers,
                self.model.world().tick(),
            ),
            (
                self.custody.epoch,
                self.custody.seq,
                self.custody.copy_version,
                self.custody.reissued_to,
                self.custody.last_reissue,
            ),
            (
                &self.tally.counts,
                self.this_tick.moved.len(),
                self.this_tick.reports.len(),
            ),
            (
                self.injector.holder_kill_armed,
                &self.injector.strikes,
                self.injector.fault_at,
                self.tally.recoveries.len(),
            ),
        ))
    }

    /// The time is `now`: the phase's deadline, the heartbeat, resumes, the holder kill, a
    /// resend.
    ///
    /// # Errors
    /// [`ProtoError`] only for what the machine cannot go on from (a frame that cannot be
    /// written, the model refusing its own state); a timeout of the mission ends it with
    /// its report instead ([`take_result`](Self::take_result)).
    pub fn handle_timeout(&mut self, now: Duration) -> Result<(), ProtoError> {
        self.now = self.now.max(now);
        for timer in self.timers.due(self.now) {
            self.timers.clear(timer);
            match timer {
                Timer::Phase => self.phase_timer()?,
                Timer::Heartbeat => self.announce_epoch()?,
                Timer::Resend => self.resend_reissue(),
                Timer::HolderKill => self.holder_kill_fallback(),
                Timer::Strike(r) => self.strike_holder(r),
                Timer::Resume(r) => {
                    if self.members.resumed(r) {
                        self.injector.signals.push_back(Signal::Continue(r));
                    }
                }
            }
        }
        self.progress()
    }

    /// Robot `robot`'s liveliness appeared (`present`) or was lost, at `now`.
    ///
    /// # Errors
    /// As [`handle_timeout`](Self::handle_timeout).
    pub fn handle_alive(
        &mut self,
        now: Duration,
        robot: RobotId,
        present: bool,
    ) -> Result<(), ProtoError> {
        self.now = self.now.max(now);
        if self.is_over() {
            return Ok(());
        }
        if present {
            self.members.appeared(robot);
        } else {
            self.members.lost(robot, self.now);
        }
        self.progress()
    }

    /// A frame arrived on `key` at `now`.
    ///
    /// # Errors
    /// As [`handle_timeout`](Self::handle_timeout); a refused frame is counted, never an
    /// error.
    pub fn handle_frame(
        &mut self,
        now: Duration,
        key: &str,
        frame: &[u8],
    ) -> Result<(), ProtoError> {
        self.now = self.now.max(now);
        if self.is_over() {
            // The mission has ended: nothing is applied, re-issued or announced any more.
            return Ok(());
        }
        let (what, r) = match self.wire.keys.parse(key) {
            Some(Topic::Robot(Kind::Token, r)) => {
                self.observe_token(r, frame)?;
                return self.progress();
            }
            Some(Topic::Robot(kind @ (Kind::TickDone | Kind::Report | Kind::Ack), r)) => (kind, r),
            _ => return Ok(()),
        };
        let control = match self.wire.channel.open(key, frame) {
            Ok(c) => c,
            Err(refused) => {
                self.refused(refused.reason());
                return Ok(());
            }
        };
        let reports_completion = matches!(control.message, Message::Report { .. });
        if self.members.get(r) == Some(Membership::Failed)
            && !(self.broken.count_failed_completion && reports_completion)
        {
            // A robot declared failed speaks again (it was paused): not applied.
            self.refused("failed");
            return Ok(());
        }
        self.on_control(what, r, control.message)?;
        self.progress()
    }

    /// The phase moves on as far as what has arrived allows.
    fn progress(&mut self) -> Result<(), ProtoError> {
        let outcome = match self.phase {
            Phase::Gathering if self.members.all_present() => {
                self.phase = Phase::Settling;
                self.timers
                    .set(Timer::Phase, self.now + Duration::from_millis(SETTLE_MS));
                Ok(())
            }
            Phase::Losses { .. } | Phase::Visit { .. } | Phase::Motion { .. } => {
                self.lockstep_progress()
            }
            _ => Ok(()),
        };
        self.end_on_failure(outcome)
    }

    /// A failure ends the mission, with its report: a phase that timed out, a difference
    /// from the simulator, the model refusing what a robot reported.
    fn end_on_failure(&mut self, outcome: Result<(), ProtoError>) -> Result<(), ProtoError> {
        match outcome {
            // (`Done` without a result is a phase being left, not the end.)
            Err(e) if !matches!(self.phase, Phase::Ending { .. }) && self.result.is_none() => {
                self.failure = Some(Kept(e));
                self.begin_ending()
            }
            other => other,
        }
    }

    fn phase_timer(&mut self) -> Result<(), ProtoError> {
        let outcome = match self.phase.clone() {
            Phase::Gathering => {
                let missing: Vec<String> = self.members.absent().map(|r| r.to_string()).collect();
                self.result = Some(Err(Kept(ProtoError::Timeout {
                    what: format!("robots {} to announce themselves", missing.join(", ")),
                    ms: START_TIMEOUT_MS,
                })));
                self.phase = Phase::Done;
                self.timers.clear_all();
                return Ok(());
            }
            Phase::Settling => self.start_mission(),
            Phase::Losses { tick, .. } | Phase::Visit { tick, .. } | Phase::Motion { tick, .. } => {
                Err(ProtoError::Timeout {
                    what: format!("{} of tick {tick}", self.phase_name()),
                    ms: self.phase_timeout.as_millis() as u64,
                })
            }
            Phase::Running { until, .. } => self.end_free_tick(until),
            Phase::Ending { left } => self.announce_end(left),
            Phase::Done => Ok(()),
        };
        self.end_on_failure(outcome)
    }

    fn phase_name(&self) -> &'static str {
        match self.phase {
            Phase::Losses { .. } => "the losses",
            Phase::Visit { .. } => "the visit",
            _ => "the motion",
        }
    }

    /// The team has gathered and settled: the heartbeat starts, the first tick begins.
    fn start_mission(&mut self) -> Result<(), ProtoError> {
        self.started = Some(self.now);
        self.announce_epoch()?;
        match self.spec.clock {
            Clock::Lockstep => self.start_lockstep_tick(Vec::new(), self.initial_headings()),
            Clock::FreeRunning { .. } => self.start_free_tick(self.now),
        }
    }

    fn initial_headings(&self) -> Vec<(RobotId, f64)> {
        self.members
            .team()
            .iter()
            .copied()
            .zip(self.model.initial_headings())
            .collect()
    }

    fn on_control(&mut self, what: Kind, r: RobotId, m: Message) -> Result<(), ProtoError> {
        match (what, m) {
            (Kind::Ack, Message::Ack { robot, seq }) if robot == r => self.on_ack(robot, seq),
            (Kind::TickDone, Message::Visited { robot, visit, .. }) if robot == r => {
                self.this_tick.visited = Some((robot, visit));
            }
            (
                Kind::TickDone,
                Message::Moved {
                    robot,
                    motion,
                    stats,
                    ..
                },
            ) if robot == r => {
                self.take_stats(robot, stats);
                self.this_tick.moved.insert(robot, motion);
            }
            (Kind::Report, m @ Message::Report { robot, .. }) if robot == r => {
                self.this_tick.reports.push((robot, m));
            }
            _ => self.refused("message"),
        }
        Ok(())
    }

    fn on_ack(&mut self, robot: RobotId, seq: u64) {
        if self
            .custody
            .reissue
            .as_ref()
            .is_some_and(|p| p.acknowledged_by(robot, seq))
        {
            self.stop_resending();
        }
        if let Some(t) = self.injector.fault_at.take() {
            self.tally
                .recoveries
                .push(self.now.saturating_sub(t).as_secs_f64() * 1e3);
        }
        self.strike_if_holder(robot, seq);
    }

    /// A token envelope seen on its way: its sequence number noted; in free-running mode a
    /// newer one becomes the base station's copy (so a token lost with its receiver can be
    /// re-issued).
    fn observe_token(&mut self, to: RobotId, frame: &[u8]) -> Result<(), ProtoError> {
        let Ok(env) = decode(frame, self.wire.key.as_ref()) else {
            return Ok(());
        };
        // Of any epoch: one older than the current may still be the live token (an epoch
        // raised for a failure that lost no token); one older than the last re-issue is not.
        if env.mission != self.wire.mission
            || env.token.holder() != Some(to)
            || env.epoch < self.custody.last_reissue
        {
            return Ok(());
        }
        if self.tally.token_frame_bytes == 0 {
            self.tally.token_frame_bytes = frame.len();
        }
        self.custody.seq = self.custody.seq.max(env.seq);
        if let Sender::Robot(from) = env.sender {
            let sent = self.custody.sent_by.entry(from).or_default();
            *sent = (*sent).max(env.seq);
        }
        if self
            .custody
            .reissue
            .as_ref()
            .is_some_and(|r| r.superseded_by(env.seq))
        {
            // The re-issued token went on from its receiver: no more resends.
            self.stop_resending();
        }
        let newer = (env.epoch, env.seq) > self.custody.copy_version;
        let free = matches!(self.spec.clock, Clock::FreeRunning { .. });
        if !newer || !free {
            return Ok(());
        }
        let version = (env.epoch, env.seq);
        if self.is_failed(to) {
            return self.reissue_lost(env, version);
        }
        if self.model.observe_token(env.token, env.draws).is_ok() {
            self.custody.copy_version = version;
        }
        Ok(())
    }

    /// A token on its way to a robot already declared failed, newer than the copy: the
    /// hand-over was missed when the robot failed, so the token may have died with it. It
    /// is re-issued from this envelope under a new epoch, which supersedes any copy the
    /// receiver passed on meanwhile.
    fn reissue_lost(&mut self, env: Envelope, version: (u32, u64)) -> Result<(), ProtoError> {
        let Ok(Some(_)) = self.model.reissue_lost(env.token, env.draws) else {
            self.refused("token");
            return Ok(());
        };
        self.custody.copy_version = version;
        self.custody.epoch += 1;
        self.custody.last_reissue = self.custody.epoch;
        self.custody.reissued_to = self.model.world().token().holder();
        self.tally.reissues.push(Reissue {
            tick: self.model.world().tick(),
            epoch: self.custody.epoch,
        });
        self.announce_epoch()?;
        self.send_token()
    }

    fn stop_resending(&mut self) {
        self.custody.reissue = None;
        self.timers.clear(Timer::Resend);
    }

    fn resend_reissue(&mut self) {
        let Some(r) = self.custody.reissue.as_mut() else {
            return;
        };
        self.tally.own_stats.transmissions += 1;
        self.tally.own_stats.retransmissions += 1;
        self.outbox.push_back(Transmit {
            key: self.wire.keys.token(r.to()),
            frame: r.frame().to_vec(),
        });
        r.resent(self.now);
        self.timers
            .set(Timer::Resend, self.now + self.ack_timeout());
    }

    fn ack_timeout(&self) -> Duration {
        Duration::from_millis(self.spec.ack_timeout_ms)
    }

    fn take_stats(&mut self, robot: RobotId, mut stats: NodeStats) {
        self.tally.hops.append(&mut stats.hops_ms);
        self.tally.stats.insert(robot, stats);
    }

    /// Counts a completion of `task` reported by `robot`, now.
    fn count(&mut self, task: TaskId, robot: RobotId) {
        *self.tally.counts.entry(task).or_default() += 1;
        let since = self
            .started
            .map_or(Duration::ZERO, |s| self.now.saturating_sub(s));
        self.tally.counted.push(Counted {
            task: task.0,
            robot: robot.0,
            ms: since.as_secs_f64() * 1e3,
        });
    }

    fn refused(&mut self, reason: &str) {
        self.tally.own_stats.refuse(reason);
    }

    fn send_control(&mut self, key: String, message: Message) -> Result<(), ProtoError> {
        let frame = self.wire.channel.seal(self.custody.epoch, message)?;
        self.outbox.push_back(Transmit { key, frame });
        Ok(())
    }

    fn announce_epoch(&mut self) -> Result<(), ProtoError> {
        let failed = self.members.failed().collect();
        let world = self.model.world();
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
        self.timers.set(
            Timer::Heartbeat,
            self.now + Duration::from_millis(EPOCH_EVERY_MS),
        );
        let (reissued_to, last_reissue, seen_seq) = (
            self.custody.reissued_to,
            self.custody.last_reissue,
            self.custody.seq,
        );
        self.send_control(
            self.wire.keys.epoch(),
            Message::Epoch {
                failed,
                completed,
                reissued_to,
                last_reissue,
                seen_seq,
            },
        )
    }

    /// Sends the base station's token to its holder (an issue or a re-issue).
    fn send_token(&mut self) -> Result<(), ProtoError> {
        let token = self.model.world().token().clone();
        let Some(to) = token.holder() else {
            return Ok(());
        };
        self.custody.seq += 1;
        let env = Envelope {
            mission: self.wire.mission,
            epoch: self.custody.epoch,
            seq: self.custody.seq,
            sender: Sender::BaseStation,
            token,
            draws: self.model.draws(),
        };
        let frame = encode(&env, self.wire.key.as_ref())?;
        self.custody.copy_version = (self.custody.epoch, self.custody.seq);
        self.tally.own_stats.transmissions += 1;
        self.outbox.push_back(Transmit {
            key: self.wire.keys.token(to),
            frame: frame.clone(),
        });
        self.custody.reissue = Some(Outstanding::new(to, self.custody.seq, frame, self.now));
        self.timers
            .set(Timer::Resend, self.now + self.ack_timeout());
        Ok(())
    }

    /// What a tick's start did, carried out on the network: the epoch raised and
    /// announced for the robots Algorithm 2 failed. Returns the failed robots, and whether
    /// the token is to be sent (it was issued or re-issued).
    fn after_failures(
        &mut self,
        t: u32,
        start: &TickStart,
    ) -> Result<(Vec<RobotId>, bool), ProtoError> {
        let failed: Vec<RobotId> = start.failures.iter().map(|f| f.robot).collect();
        let reissued = start.failures.iter().any(|f| f.reissued_to.is_some());
        for &r in &failed {
            // The failure model's draws and the mission's kills become real signals.
            self.kill(r);
        }
        if !failed.is_empty() {
            self.custody.reissued_to = self.model.world().token().holder().filter(|_| reissued);
            for &r in &failed {
                self.members.declare_failed(r);
            }
            self.custody.epoch += 1;
            if reissued {
                self.custody.last_reissue = self.custody.epoch;
            }
            self.announce_epoch()?;
        }
        if reissued {
            self.tally.reissues.push(Reissue {
                tick: t,
                epoch: self.custody.epoch,
            });
        }
        Ok((failed, start.issued || reissued))
    }

    fn is_failed(&self, r: RobotId) -> bool {
        self.members.get(r) == Some(Membership::Failed)
    }

    fn tick_ms(&self) -> u64 {
        match self.spec.clock {
            Clock::FreeRunning { tick_ms } => tick_ms,
            Clock::Lockstep => 0,
        }
    }

    /// The mission is over: the end announced (a few times), paused robots let go.
    fn begin_ending(&mut self) -> Result<(), ProtoError> {
        self.timers.clear_all();
        self.announce_end(END_REPEATS)
    }

    fn announce_end(&mut self, left: u8) -> Result<(), ProtoError> {
        if left == 0 {
            return self.finish();
        }
        // Best effort: a frame that cannot be written is not worth more than the end.
        let _ = self.send_control(self.wire.keys.tick(), Message::End);
        self.phase = Phase::Ending { left: left - 1 };
        self.timers
            .set(Timer::Phase, self.now + Duration::from_millis(END_EVERY_MS));
        Ok(())
    }

    fn finish(&mut self) -> Result<(), ProtoError> {
        // A robot still stopped is let go, so that it can read the end and exit.
        for r in std::mem::take(&mut self.injector.strikes).into_keys() {
            self.injector.signals.push_back(Signal::Continue(r));
        }
        for r in self.members.still_paused() {
            self.members.resumed(r);
            self.injector.signals.push_back(Signal::Continue(r));
        }
        self.timers.clear_all();
        self.phase = Phase::Done;
        let result = match self.failure.take() {
            Some(e) => Err(e),
            None => match &self.sim {
                Some(sim) => match report::first_difference(&self.model.report(), &sim.report()) {
                    Some(d) => Err(Kept(ProtoError::Differs(d))),
                    None => Ok(()),
                },
                None => Ok(()),
            },
        };
        self.result = Some(result);
        Ok(())
    }

    /// The team's report: the run as the base station counted it and the network's figures.
    #[must_use]
    pub fn report(&self) -> TeamReport {
        report::build(self)
    }
}
