//! The robot's protocol as a state machine: the token received, acknowledged, visited and
//! handed over; the base station's clock (lockstep) or the robot's own (free-running); the
//! base station's epochs; fencing when the base station falls silent.
//!
//! Input: [`RobotMachine::handle_frame`] (a frame on a subscribed key) and
//! [`RobotMachine::handle_timeout`] (the time now); output: [`RobotMachine::poll_transmit`]
//! (frames to publish), [`RobotMachine::poll_timeout`] (when to call again) and
//! [`RobotMachine::end`]. The driver ([`crate::robot`]) only moves bytes between these and
//! its zenoh link.

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::Duration;

use frta_alloc::TaskView;
use frta_sim::rng::{Stream, stream};
use frta_token::wire::{Acceptor, Envelope, Key, MissionId, Refusal, Sender, decode, encode};
use frta_token::{RobotId, TaskId};
use rand_chacha::ChaCha8Rng;

use crate::ProtoError;
use crate::body::Body;
use crate::brain::{Brain, HeldToken};
use crate::channel::ControlChannel;
use crate::keys::{Keys, Kind};
use crate::mission::{CheckedMission, Clock};
use crate::msg::{Action, Message, Motion, MotionReport, NodeStats, VisitReport};
use crate::reliable::Outstanding;
use crate::timers::Timers;
use crate::{Broken, EPOCH_EVERY_MS, Transmit};

/// How long a robot waits for the base station's first word before it gives up, ms (added
/// to the lease); once heard, a silence of the lease and two heartbeats fences it. At least
/// as long as the base station waits for the whole team to announce itself
/// ([`START_TIMEOUT_MS`](crate::base::START_TIMEOUT_MS)) and 10 s more: a robot that
/// started first must not give up on a team that is still gathering (with 30 s, 410 of a
/// 1 000-robot team gave up while the last ones were connecting).
pub const BASE_SILENCE_MS: u64 = crate::base::START_TIMEOUT_MS + 10_000;

/// The purpose of the stream that drops transmissions on purpose (`--drop`), mixed with
/// the robot's id: a stream of its own, so dropping shifts no other draw.
const DROP_STREAM: u64 = 0xD00D;

/// The purpose of a free-running robot's own wander stream, mixed with its id.
const OWN_WANDER_STREAM: u64 = 0x000A_11DE;

/// How a robot ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RobotEnd {
    /// The base station ended the mission.
    MissionEnded,
    /// The base station declared it failed (it had been paused past its lease, say).
    DeclaredFailed,
    /// It heard nothing from the base station for longer than the lease and the epoch's
    /// repetition: it must have been declared failed, so it stops (it fences itself).
    CutOff,
}

/// What the robot holds of the token.
#[derive(Debug, Clone, PartialEq)]
pub enum Possession {
    /// Nothing.
    Empty,
    /// The token, its visit done or about to be.
    Holding(HeldToken),
    /// A hand-over sent and not yet acknowledged.
    Passing {
        /// The token as it was before the hand-over, taken back if the receiver is lost
        /// with the token never seen by the base station.
        before: HeldToken,
        /// The epoch the envelope was sent in.
        epoch: u32,
        /// The envelope, until its receiver acknowledges it.
        out: Outstanding<Duration>,
    },
}

/// The robot's contact with the base station.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Contact {
    /// Not heard yet, since the machine started.
    Awaiting,
    /// Last heard at this time.
    Heard(Duration),
    /// The machine has ended.
    Ended(RobotEnd),
}

/// The robot's timers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Timer {
    /// The hand-over's resend.
    Resend,
    /// Free-running: the robot's next tick.
    Tick,
    /// The base station's silence: its first word (before it) or the fence (after it).
    Silence,
}

/// The mission's frames: its keys, its key, its id, the envelopes' acceptor, the sealed
/// control channel.
#[derive(Clone)]
struct Frames {
    keys: Keys,
    key: Option<Key>,
    mission: MissionId,
    acceptor: Acceptor,
    channel: ControlChannel,
}

/// The mission's timings as this robot applies them.
#[derive(Clone)]
struct Timing {
    clock: Clock,
    ack_timeout: Duration,
    drop: f64,
    /// How long the robot waits for the base station's first word; the silence after
    /// which it fences itself.
    first_word: Duration,
    fence: Duration,
}

/// The robot's own random streams.
#[derive(Clone)]
struct Streams {
    drop_rng: ChaCha8Rng,
    wander_rng: ChaCha8Rng,
}

/// What the robot knows of the mission: its robots, its tasks, who failed.
#[derive(Clone)]
struct Known {
    /// The mission's robots, in the token's order: a token of other robots is refused.
    team: Vec<RobotId>,
    /// The mission's tasks, in the token's order.
    mission_tasks: Vec<TaskId>,
    /// The failed robots, in the order the base station declared them (Algorithm 2 draws
    /// in that order).
    failed: Vec<RobotId>,
    /// The tasks the failed robots completed (from the base station's epoch).
    failed_completed: Vec<TaskId>,
}

/// The token as this robot holds it: the epoch, the last re-issue, its possession, the
/// envelopes accepted.
#[derive(Clone)]
struct Custody {
    epoch: u32,
    /// The latest epoch that began with a re-issue: tokens of older epochs are superseded.
    last_reissue: u32,
    possession: Possession,
    /// `(epoch, seq)` of the last envelope accepted, to acknowledge its resends.
    last_accepted: Option<(u32, u64)>,
    /// Envelopes accepted.
    accepted: u64,
}

/// What the robot reports: its tick, its transmissions, and (free-running) every completion
/// and claim so far, a visit not yet reported, its last motion.
#[derive(Clone)]
struct Reports {
    tick: u32,
    stats: NodeStats,
    /// Free-running: every completion and every claim so far, and a visit not yet
    /// reported.
    completed: Vec<TaskId>,
    claims: Vec<crate::msg::Claim>,
    visit: Option<VisitReport>,
    last_motion: MotionReport,
}

/// A robot's protocol state. A clone is an independent copy (a model checker's), sharing
/// only the allocator.
#[derive(Clone)]
pub struct RobotMachine<B: Body> {
    id: RobotId,
    brain: Brain<B>,
    contact: Contact,
    timers: Timers<Timer>,
    now: Duration,
    outbox: VecDeque<Transmit>,
    broken: Broken,
    /// The mission's frames.
    wire: Frames,
    /// The mission's timings.
    timing: Timing,
    /// Its random streams.
    streams: Streams,
    /// What it knows of the mission.
    known: Known,
    /// The token as it holds it.
    custody: Custody,
    /// What it reports.
    reports: Reports,
}

impl<B: Body> std::fmt::Debug for RobotMachine<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotMachine")
            .field("id", &self.id)
            .field("epoch", &self.custody.epoch)
            .field("tick", &self.reports.tick)
            .field("contact", &self.contact)
            .finish_non_exhaustive()
    }
}

impl<B: Body> RobotMachine<B> {
    /// Robot `id` of the checked mission, driving `body` over the mission's `tasks` (by
    /// scenario index), started at `now`. Free-running, the first wander heading comes from
    /// the robot's own stream (lockstep: from the base station with tick 1).
    ///
    /// # Errors
    /// [`ProtoError::InvalidParameter`] for a robot not in the scenario; [`ProtoError::Sim`]
    /// for a world the task index refuses.
    pub fn new(
        checked: CheckedMission<'_>,
        id: RobotId,
        body: B,
        tasks: Arc<[TaskView]>,
        now: Duration,
    ) -> Result<Self, ProtoError> {
        let key = checked.key().cloned();
        let (spec, scenario, allocator) = checked.into_parts();
        if !scenario.robots.iter().any(|r| r.id == id.0) {
            return Err(ProtoError::InvalidParameter {
                name: "robot",
                reason: format!("{id} is not in the scenario"),
            });
        }
        let run_seed = spec.run_seed();
        let brain = Brain::new(
            id,
            body,
            allocator,
            &spec.config,
            scenario.world,
            tasks.clone(),
            run_seed,
        )?;
        let mix = |purpose: u64| {
            frta_rng::splitmix64(run_seed ^ frta_rng::splitmix64(purpose ^ u64::from(id.0) << 20))
        };
        let mut timers = Timers::default();
        let first_word = Duration::from_millis(BASE_SILENCE_MS + spec.lease_ms);
        timers.set(Timer::Silence, now + first_word);
        let mut machine = RobotMachine {
            id,
            brain,
            contact: Contact::Awaiting,
            timers,
            now,
            outbox: VecDeque::new(),
            broken: Broken::default(),
            wire: Frames {
                keys: Keys::new(spec.id),
                acceptor: Acceptor::new(spec.id, key.clone()),
                channel: ControlChannel::new(spec.id, key.clone()),
                key,
                mission: spec.id,
            },
            timing: Timing {
                clock: spec.clock,
                ack_timeout: Duration::from_millis(spec.ack_timeout_ms),
                drop: spec.drop,
                first_word,
                fence: Duration::from_millis(spec.lease_ms + 2 * EPOCH_EVERY_MS),
            },
            streams: Streams {
                drop_rng: stream(mix(DROP_STREAM), Stream::Comm),
                wander_rng: stream(mix(OWN_WANDER_STREAM), Stream::Wander),
            },
            known: Known {
                team: scenario.robots.iter().map(|r| RobotId(r.id)).collect(),
                mission_tasks: tasks.iter().map(|t| t.id).collect(),
                failed: Vec::new(),
                failed_completed: Vec::new(),
            },
            custody: Custody {
                epoch: 0,
                last_reissue: 0,
                possession: Possession::Empty,
                last_accepted: None,
                accepted: 0,
            },
            reports: Reports {
                tick: 0,
                stats: NodeStats::default(),
                completed: Vec::new(),
                claims: Vec::new(),
                visit: None,
                last_motion: MotionReport {
                    worked: false,
                    motion: Motion {
                        x: 0.0,
                        y: 0.0,
                        resource: 0,
                        travelled: 0.0,
                        idle_ticks: 0,
                        completed: None,
                        wants_heading: false,
                    },
                },
            },
        };
        if let Clock::FreeRunning { .. } = machine.timing.clock {
            let h = frta_sim::random_heading(&mut machine.streams.wander_rng);
            machine.brain.body().set_heading(h);
        }
        Ok(machine)
    }

    /// The keys the robot subscribes to: its token, every acknowledgement, the clock, the
    /// epoch.
    #[must_use]
    pub fn subscriptions(&self) -> [String; 4] {
        [
            self.wire.keys.token(self.id),
            self.wire.keys.all(Kind::Ack),
            self.wire.keys.tick(),
            self.wire.keys.epoch(),
        ]
    }

    /// The robot's id.
    #[must_use]
    pub fn id(&self) -> RobotId {
        self.id
    }

    /// The body.
    pub fn body(&mut self) -> &mut B {
        self.brain.body()
    }

    /// The epoch the robot is in.
    #[must_use]
    pub fn epoch(&self) -> u32 {
        self.custody.epoch
    }

    /// What it holds of the token.
    #[must_use]
    pub fn possession(&self) -> &Possession {
        &self.custody.possession
    }

    /// The robots it knows to have failed.
    #[must_use]
    pub fn failed(&self) -> &[RobotId] {
        &self.known.failed
    }

    /// Its contact with the base station.
    #[must_use]
    pub fn contact(&self) -> Contact {
        self.contact
    }

    /// How it ended, once it has.
    #[must_use]
    pub fn end(&self) -> Option<RobotEnd> {
        match self.contact {
            Contact::Ended(end) => Some(end),
            _ => None,
        }
    }

    /// Its counts.
    #[must_use]
    pub fn stats(&self) -> &NodeStats {
        &self.reports.stats
    }

    /// `(epoch, seq)` of the last envelope it accepted.
    #[must_use]
    pub fn last_accepted(&self) -> Option<(u32, u64)> {
        self.custody.last_accepted
    }

    /// The latest epoch it knows to have begun with a re-issue.
    #[must_use]
    pub fn last_reissue(&self) -> u32 {
        self.custody.last_reissue
    }

    /// How many envelopes it has accepted.
    #[must_use]
    pub fn accepted(&self) -> u64 {
        self.custody.accepted
    }

    /// A digest of the protocol's state (not of the counts): equal before and after a
    /// frame means the frame changed nothing.
    #[doc(hidden)]
    #[must_use]
    pub fn state_digest(&self) -> u64 {
        crate::digest(&(
            format!(
                "{:?}{:?}{:?}{:?}",
                self.wire.acceptor,
                self.custody.possession,
                self.timers,
                self.brain.body_ref().motion()
            ),
            (
                self.custody.epoch,
                self.custody.last_accepted,
                self.custody.accepted,
                self.reports.tick,
            ),
            (
                &self.known.failed,
                &self.known.failed_completed,
                self.contact,
                self.custody.last_reissue,
            ),
            (
                self.reports.completed.len(),
                self.reports.claims.len(),
                self.reports.visit.is_some(),
            ),
        ))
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

    /// When [`handle_timeout`](Self::handle_timeout) is next due (`None` once ended).
    #[must_use]
    pub fn poll_timeout(&self) -> Option<Duration> {
        if self.end().is_some() {
            return None;
        }
        self.timers.next()
    }

    /// The time is `now`: the fence, the base station's first word, a resend, the robot's
    /// own tick.
    ///
    /// # Errors
    /// [`ProtoError::Timeout`] when the base station's first word has not come within
    /// [`BASE_SILENCE_MS`] past the lease; [`ProtoError`] from the brain or a frame.
    pub fn handle_timeout(&mut self, now: Duration) -> Result<(), ProtoError> {
        if !self.advance(now)? {
            return Ok(());
        }
        if self.timers.take_due(Timer::Resend, now).is_some() {
            self.resend()?;
        }
        if let Some(due) = self.timers.take_due(Timer::Tick, now) {
            if let Clock::FreeRunning { tick_ms } = self.timing.clock {
                // From the deadline, not from now: a late tick is caught up.
                self.timers
                    .set(Timer::Tick, due + Duration::from_millis(tick_ms));
            }
            self.free_tick()?;
        }
        Ok(())
    }

    /// The time moves to `now`: the robot fences itself (checked before anything is
    /// handled: a robot back from a pause must not act on what it heard before it) or
    /// gives up on a base station never heard. Whether the robot goes on.
    fn advance(&mut self, now: Duration) -> Result<bool, ProtoError> {
        self.now = self.now.max(now);
        match self.contact {
            Contact::Ended(_) => Ok(false),
            Contact::Heard(last) if self.now >= last + self.timing.fence => {
                self.finish(RobotEnd::CutOff);
                Ok(false)
            }
            Contact::Awaiting if self.timers.is_due(Timer::Silence, self.now) => {
                self.timers.clear_all();
                Err(ProtoError::Timeout {
                    what: "the base station".into(),
                    ms: self.timing.first_word.as_millis() as u64,
                })
            }
            _ => Ok(true),
        }
    }

    fn finish(&mut self, end: RobotEnd) {
        self.contact = Contact::Ended(end);
        self.timers.clear_all();
        self.brain.body().stop();
    }

    /// A frame arrived on `key` at `now`.
    ///
    /// # Errors
    /// [`ProtoError`] from the brain or when a frame cannot be written; a refused frame is
    /// counted, never an error.
    pub fn handle_frame(
        &mut self,
        now: Duration,
        key: &str,
        frame: &[u8],
    ) -> Result<(), ProtoError> {
        if !self.advance(now)? {
            return Ok(());
        }
        if key == self.wire.keys.token(self.id) {
            return self.on_token(frame);
        }
        let control = match self.wire.channel.open(key, frame) {
            Ok(c) => c,
            Err(refused) => {
                self.refused(refused.reason());
                return Ok(());
            }
        };
        if let Message::Ack { robot, seq } = control.message {
            if self.wire.keys.robot_of(Kind::Ack, key) == Some(robot) {
                self.on_ack(robot, seq);
            }
            return Ok(());
        }
        if key != self.wire.keys.tick() && key != self.wire.keys.epoch() {
            return Ok(());
        }
        self.heard_base();
        if control.epoch < self.custody.epoch && matches!(control.message, Message::Epoch { .. }) {
            // An older epoch's announcement, reordered: what it says is already known.
            return Ok(());
        }
        self.raise_epoch(control.epoch);
        if let Some(end) = self.on_base(control.message)? {
            self.finish(end);
        }
        Ok(())
    }

    /// Only the base station publishes the clock and the epoch: it is heard now.
    fn heard_base(&mut self) {
        if self.contact == Contact::Awaiting
            && let Clock::FreeRunning { tick_ms } = self.timing.clock
        {
            // The robot's clock starts with the mission: the base station's first word.
            self.timers
                .set(Timer::Tick, self.now + Duration::from_millis(tick_ms));
        }
        self.contact = Contact::Heard(self.now);
        self.timers
            .set(Timer::Silence, self.now + self.timing.fence);
    }

    fn on_base(&mut self, message: Message) -> Result<Option<RobotEnd>, ProtoError> {
        match message {
            Message::End => Ok(Some(RobotEnd::MissionEnded)),
            Message::Epoch {
                failed,
                completed,
                // Whom a re-issue went to is for the record: the epochs decide.
                reissued_to: _,
                last_reissue,
                seen_seq,
            } => {
                for t in completed {
                    if !self.known.failed_completed.contains(&t) {
                        self.known.failed_completed.push(t);
                    }
                }
                if last_reissue > self.custody.last_reissue {
                    self.custody.last_reissue = last_reissue;
                    self.wire.acceptor.raise_epoch(last_reissue);
                }
                self.drop_superseded();
                self.forget_if_seen(&failed, seen_seq);
                self.on_failed(&failed)
            }
            Message::Tick {
                tick,
                completed,
                failed,
                headings,
                action,
            } => self.on_tick(tick, &completed, &failed, &headings, action),
            Message::Move { tick } => self.on_move(tick).map(|()| None),
            _ => Ok(None),
        }
    }

    /// Lockstep: tick `tick` begins: the heading drawn for this robot, the failures and the
    /// last tick's completions applied to the token it holds, the hand-over if it is told to.
    fn on_tick(
        &mut self,
        tick: u32,
        completed: &[TaskId],
        failed: &[RobotId],
        headings: &[(RobotId, f64)],
        action: Action,
    ) -> Result<Option<RobotEnd>, ProtoError> {
        self.reports.tick = tick;
        if let Some(&(_, h)) = headings.iter().find(|(r, _)| *r == self.id) {
            self.brain.body().set_heading(h);
        }
        if let Some(end) = self.on_failed(failed)? {
            return Ok(Some(end));
        }
        if let Possession::Holding(held) = &mut self.custody.possession {
            self.brain.record(held, completed, failed)?;
        }
        if action == Action::HandOver(self.id) {
            self.hand_over()?;
        }
        if action == Action::Visit(self.id) {
            // A token held with nothing to take, until a failure released tasks.
            self.visit_held()?;
        }
        Ok(None)
    }

    /// Lockstep: the body steps (a wander heading left to the base station) and reports.
    fn on_move(&mut self, tick: u32) -> Result<(), ProtoError> {
        self.reports.tick = tick;
        let step = self.brain.body().step(&mut || None);
        let motion = MotionReport {
            worked: step.worked,
            motion: Motion {
                completed: step.completed,
                wants_heading: step.wants_heading,
                ..self.brain.body().motion()
            },
        };
        let stats = self.take_stats();
        let key = self.wire.keys.tick_done(self.id);
        self.send_control(
            key,
            Message::Moved {
                robot: self.id,
                tick,
                motion,
                stats,
            },
        )
    }

    /// The failed set grows: stop if this robot is in it; in lockstep, forget a hand-over to
    /// a failed robot (the base station re-issues that token); apply Algorithm 2 to the token
    /// held.
    fn on_failed(&mut self, failed: &[RobotId]) -> Result<Option<RobotEnd>, ProtoError> {
        if failed.contains(&self.id) {
            return Ok(Some(RobotEnd::DeclaredFailed));
        }
        for &f in failed {
            if !self.known.failed.contains(&f) {
                self.known.failed.push(f);
            }
        }
        let all = self.known.failed.clone();
        let lockstep = self.timing.clock == Clock::Lockstep;
        match &mut self.custody.possession {
            // Lockstep, the base station saw the hand-over (it sees every frame before the
            // tick goes on) and re-issues the token; free-running, see `forget_if_seen`.
            Possession::Passing { out, .. } if lockstep && all.contains(&out.to()) => {
                self.set_possession(Possession::Empty);
            }
            Possession::Holding(held) => {
                self.brain
                    .record(held, &self.known.failed_completed, &all)?;
            }
            _ => {}
        }
        Ok(None)
    }

    /// A token of an epoch older than the latest re-issue is dropped: the re-issued one
    /// supersedes it, and carrying it into the new epoch would make two.
    fn drop_superseded(&mut self) {
        let epoch = match &self.custody.possession {
            Possession::Empty => return,
            Possession::Holding(held) => held.epoch,
            Possession::Passing { epoch, .. } => *epoch,
        };
        if epoch < self.custody.last_reissue {
            self.refused("superseded");
            self.set_possession(Possession::Empty);
        }
    }

    /// A hand-over whose receiver failed, seen by the base station (`seen_seq`): no longer
    /// this robot's to resend (the base station re-issues it if it is lost, or it went on
    /// from the receiver). One the base station has not seen is resent until it does: on its
    /// way to a robot it has declared failed, the base station re-issues it under a new
    /// epoch, which supersedes any copy the receiver passed on meanwhile. The sender never
    /// takes a token back on its own: an acknowledgement lost is not a hand-over lost.
    fn forget_if_seen(&mut self, failed: &[RobotId], seen_seq: u64) {
        if let Possession::Passing { out, .. } = &self.custody.possession
            && (failed.contains(&out.to()) || self.known.failed.contains(&out.to()))
            && seen_seq >= out.seq()
        {
            self.set_possession(Possession::Empty);
        }
    }

    /// The epoch heard. A token's envelope is refused only for an epoch older than the
    /// last re-issue (an epoch raised for a failure that lost no token leaves the tokens in
    /// flight valid), or as older than one accepted.
    fn raise_epoch(&mut self, epoch: u32) {
        self.custody.epoch = self.custody.epoch.max(epoch);
    }

    fn set_possession(&mut self, possession: Possession) {
        if !matches!(possession, Possession::Passing { .. }) {
            self.timers.clear(Timer::Resend);
        }
        self.custody.possession = possession;
    }

    fn on_token(&mut self, frame: &[u8]) -> Result<(), ProtoError> {
        let env = match decode(frame, self.wire.key.as_ref()) {
            Ok(env) => env,
            Err(e) => {
                self.refused(Refusal::Frame(e).reason());
                return Ok(());
            }
        };
        if env.mission == self.wire.mission
            && self.custody.last_accepted == Some((env.epoch, env.seq))
            && !self.broken.apply_duplicate_hand_over
        {
            // A resend after a lost acknowledgement: acknowledged again, not applied.
            self.refused("duplicate");
            return self.ack(env.epoch, env.seq);
        }
        // What the frame says is checked before the acceptor moves its epoch: a token for
        // another robot, of another team or breaking its invariants changes nothing.
        if env.mission == self.wire.mission && !self.fits_the_team(&env) {
            return Ok(());
        }
        // Decoded (and its tag checked) once, above: the acceptor checks the envelope.
        match self.wire.acceptor.check(&env) {
            Ok(()) => {}
            Err(Refusal::StaleEpoch { .. }) if self.broken.accept_older_epoch => {}
            Err(Refusal::Replay) if self.broken.apply_duplicate_hand_over => {}
            Err(r) => {
                self.refused(r.reason());
                return Ok(());
            }
        }
        self.accept(env)
    }

    /// Whether a token of this mission is for this robot and of its team; counted if not.
    fn fits_the_team(&mut self, env: &Envelope) -> bool {
        if env.token.holder() != Some(self.id) {
            self.refused("holder");
            return false;
        }
        if env.token.robots() != self.known.team.as_slice()
            || env.token.tasks() != self.known.mission_tasks.as_slice()
            || env.token.check_invariants().is_err()
        {
            self.refused("token");
            return false;
        }
        true
    }

    /// An accepted envelope: acknowledged, the base station's news applied, visited.
    fn accept(&mut self, env: Envelope) -> Result<(), ProtoError> {
        self.custody.last_accepted = Some((env.epoch, env.seq));
        self.custody.accepted += 1;
        self.raise_epoch(env.epoch);
        self.ack(env.epoch, env.seq)?;
        let Envelope {
            epoch,
            seq,
            token,
            draws,
            ..
        } = env;
        let mut held = HeldToken {
            token,
            epoch,
            seq,
            draws,
        };
        let failed = self.known.failed.clone();
        let applied = self
            .brain
            .record(&mut held, &self.known.failed_completed, &failed)
            .and_then(|()| {
                if visit_pending(&held) {
                    self.visit(&mut held)
                } else {
                    Ok(())
                }
            });
        match applied {
            // The newest token is here now: a hand-over still outstanding is superseded.
            Ok(()) => self.set_possession(Possession::Holding(held)),
            // A token of the mission's shape that its robot cannot act on: refused, the
            // node goes on.
            Err(ProtoError::Token(_) | ProtoError::Protocol(_)) => self.refused("token"),
            Err(e) => return Err(e),
        }
        Ok(())
    }

    fn visit(&mut self, held: &mut HeldToken) -> Result<(), ProtoError> {
        let v = self.brain.visit(held)?;
        self.reports.claims.extend(v.claims.iter().copied());
        let env = Envelope {
            mission: self.wire.mission,
            epoch: held.epoch,
            seq: held.seq,
            sender: Sender::Robot(self.id),
            token: held.token.clone(),
            draws: held.draws,
        };
        let report = VisitReport {
            frame: encode(&env, self.wire.key.as_ref())?,
            claims: v.claims,
            evaluations: v.evaluations,
            runtime_ns: v.runtime_ns,
        };
        match self.timing.clock {
            Clock::Lockstep => {
                let key = self.wire.keys.tick_done(self.id);
                self.send_control(
                    key,
                    Message::Visited {
                        robot: self.id,
                        tick: self.reports.tick,
                        visit: report,
                    },
                )
            }
            Clock::FreeRunning { .. } => {
                self.reports.visit = Some(report);
                self.report()
            }
        }
    }

    fn ack(&mut self, epoch: u32, seq: u64) -> Result<(), ProtoError> {
        let ack = Message::Ack {
            robot: self.id,
            seq,
        };
        let frame = self.wire.channel.seal(epoch, ack)?;
        self.outbox.push_back(Transmit {
            key: self.wire.keys.ack(self.id),
            frame,
        });
        Ok(())
    }

    fn on_ack(&mut self, robot: RobotId, seq: u64) {
        let Possession::Passing { out, .. } = &self.custody.possession else {
            return;
        };
        if out.acknowledged_by(robot, seq) {
            let ms = out.waited(self.now).as_secs_f64() * 1e3;
            self.reports.stats.hops_ms.push(ms);
            self.set_possession(Possession::Empty);
        } else if out.superseded_by(seq) {
            // A newer envelope was accepted: the token went on (its receiver had this
            // one); a resend would only be refused as a replay.
            self.set_possession(Possession::Empty);
        }
    }

    /// Algorithm 1's hand-over of the token this robot holds with its visit done.
    fn hand_over(&mut self) -> Result<(), ProtoError> {
        if !matches!(self.custody.possession, Possession::Holding(_)) {
            return Err(ProtoError::Protocol(format!(
                "{} was told to hand over a token it does not hold",
                self.id
            )));
        }
        let Possession::Holding(mut held) =
            std::mem::replace(&mut self.custody.possession, Possession::Empty)
        else {
            return Ok(());
        };
        let before = held.clone();
        let next = self.brain.hand_over(&mut held)?;
        let seq = held.seq + 1;
        let env = Envelope {
            mission: self.wire.mission,
            epoch: self.custody.epoch.max(held.epoch),
            seq,
            sender: Sender::Robot(self.id),
            token: held.token,
            draws: held.draws,
        };
        let epoch = env.epoch;
        let frame = encode(&env, self.wire.key.as_ref())?;
        self.transmit(next, &frame);
        self.timers
            .set(Timer::Resend, self.now + self.timing.ack_timeout);
        self.custody.possession = Possession::Passing {
            before,
            epoch,
            out: Outstanding::new(next, seq, frame, self.now),
        };
        Ok(())
    }

    fn transmit(&mut self, to: RobotId, frame: &[u8]) {
        self.reports.stats.transmissions += 1;
        if self.timing.drop > 0.0
            && frta_rng::uniform01(&mut self.streams.drop_rng) < self.timing.drop
        {
            self.reports.stats.dropped += 1;
            return;
        }
        self.outbox.push_back(Transmit {
            key: self.wire.keys.token(to),
            frame: frame.to_vec(),
        });
    }

    fn resend(&mut self) -> Result<(), ProtoError> {
        let Possession::Passing { out, .. } = &self.custody.possession else {
            return Ok(());
        };
        let (to, frame) = (out.to(), out.frame().to_vec());
        self.reports.stats.retransmissions += 1;
        self.transmit(to, &frame);
        if let Possession::Passing { out, .. } = &mut self.custody.possession {
            out.resent(self.now);
        }
        self.timers
            .set(Timer::Resend, self.now + self.timing.ack_timeout);
        Ok(())
    }

    /// The visit of the token held, when it is pending (the simulator's rule: a token with
    /// nothing unallocated is not visited).
    fn visit_held(&mut self) -> Result<(), ProtoError> {
        if !matches!(&self.custody.possession, Possession::Holding(held) if visit_pending(held)) {
            return Ok(());
        }
        let Possession::Holding(mut held) =
            std::mem::replace(&mut self.custody.possession, Possession::Empty)
        else {
            return Ok(());
        };
        let visited = self.visit(&mut held);
        self.custody.possession = Possession::Holding(held);
        visited
    }

    /// One tick of the robot's own clock: visit a token whose tasks a failure released,
    /// hand the token on when its visit is done, step the body (its own wander draws),
    /// report.
    fn free_tick(&mut self) -> Result<(), ProtoError> {
        self.reports.tick += 1;
        self.visit_held()?;
        let can_pass = match &self.custody.possession {
            Possession::Holding(h) => {
                h.token.visit_done()
                    && h.token.num_unallocated() > 0
                    && h.token.unvisited().len() > 0
            }
            _ => false,
        };
        if can_pass {
            self.hand_over()?;
        }
        let rng = &mut self.streams.wander_rng;
        let step = self
            .brain
            .body()
            .step(&mut || Some(frta_sim::random_heading(rng)));
        let motion = MotionReport {
            worked: step.worked,
            motion: Motion {
                completed: step.completed,
                ..self.brain.body().motion()
            },
        };
        self.reports.completed.extend(step.completed);
        let changed = motion != self.reports.last_motion;
        self.reports.last_motion = motion;
        if changed || self.reports.tick.is_multiple_of(10) {
            self.report()?;
        }
        Ok(())
    }

    fn report(&mut self) -> Result<(), ProtoError> {
        let message = Message::Report {
            robot: self.id,
            tick: self.reports.tick,
            completed: self.reports.completed.clone(),
            motion: self.reports.last_motion,
            visit: self.reports.visit.take(),
            claims: self.reports.claims.clone(),
            stats: self.take_stats(),
        };
        let key = self.wire.keys.report(self.id);
        self.send_control(key, message)
    }

    fn take_stats(&mut self) -> NodeStats {
        let hops = std::mem::take(&mut self.reports.stats.hops_ms);
        NodeStats {
            hops_ms: hops,
            ..self.reports.stats.clone()
        }
    }

    fn send_control(&mut self, key: String, message: Message) -> Result<(), ProtoError> {
        let frame = self.wire.channel.seal(self.custody.epoch, message)?;
        self.outbox.push_back(Transmit { key, frame });
        Ok(())
    }

    fn refused(&mut self, reason: &str) {
        self.reports.stats.refuse(reason);
    }
}

/// Whether the holder of `held` visits it now: its visit is open and something is left to
/// take (as the simulator's hand-over rule, `frta_sim`'s `handover::next`).
fn visit_pending(held: &HeldToken) -> bool {
    !held.token.visit_done() && held.token.num_unallocated() > 0
}
