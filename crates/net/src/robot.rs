//! A robot process: its body, its brain, its zenoh link; the token received, acknowledged,
//! visited and handed over; the base station's clock (lockstep) or its own (free-running).

use std::collections::BTreeSet;
use std::sync::Arc;
use std::time::{Duration, Instant};

use frta_alloc::TaskView;
use frta_sim::rng::{Stream, stream};
use frta_token::wire::{Acceptor, Envelope, Key, Sender, decode, encode};
use frta_token::{RobotId, TaskId};
use rand_chacha::ChaCha8Rng;

use crate::NetError;
use crate::body::{Body, SimBody};
use crate::brain::{Brain, Held};
use crate::keys::Keys;
use crate::msg::{Act, Message, Motion, NodeStats, VisitReport, WireMotion};
use crate::plan::{CheckedPlan, Clock, Plan};
use crate::proto::EPOCH_EVERY_MS;
use crate::proto::channel::ControlChannel;
use crate::proto::reliable::Outstanding;
use crate::transport::{Event, Link};

/// How long a robot waits for the base station's first word before it gives up, ms (added
/// to the lease); once heard, a silence of the lease and two heartbeats fences it.
pub const BASE_SILENCE_MS: u64 = 30_000;

/// The purpose of the stream that drops transmissions on purpose (`--drop`), mixed with
/// the robot's id: a stream of its own, so dropping shifts no other draw.
const DROP_STREAM: u64 = 0xD00D;

/// The purpose of a free-running robot's own wander stream, mixed with its id.
const OWN_WANDER_STREAM: u64 = 0x000A_11DE;

/// How a robot process ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotEnd {
    /// The base station ended the mission.
    MissionEnded,
    /// The base station declared it failed (it had been paused past its lease, say).
    DeclaredFailed,
    /// It heard nothing from the base station for longer than the lease and the epoch's
    /// repetition: it must have been declared failed, so it stops (it fences itself).
    CutOff,
}

/// A hand-over sent and not yet acknowledged.
#[derive(Debug)]
struct Pending {
    /// The token as it was before the hand-over, taken back if the receiver is lost with
    /// the token never seen by the base station.
    before: Held,
    /// The envelope, until its receiver acknowledges it.
    out: Outstanding<Instant>,
}

/// A robot node.
pub struct RobotNode<B: Body> {
    id: RobotId,
    brain: Brain<B>,
    link: Link,
    keys: Keys,
    key: Option<Key>,
    mission: frta_token::wire::MissionId,
    acceptor: Acceptor,
    clock: Clock,
    ack_timeout: Duration,
    drop: f64,
    drop_rng: ChaCha8Rng,
    wander_rng: ChaCha8Rng,
    epoch: u32,
    /// The mission's robots, in the token's order: a token of other robots is refused.
    team: Vec<RobotId>,
    /// The mission's tasks, in the token's order.
    mission_tasks: Vec<TaskId>,
    failed: BTreeSet<RobotId>,
    /// The tasks the failed robots completed (from the base station's epoch).
    failed_completed: Vec<TaskId>,
    held: Option<Held>,
    /// `(epoch, seq)` of the last envelope accepted, to acknowledge its resends.
    last_accepted: Option<(u32, u64)>,
    pending: Option<Pending>,
    tick: u32,
    stats: NodeStats,
    /// This node's count of control messages sent, and the last taken per key.
    /// Sealed and opened control messages.
    channel: ControlChannel,
    completed: Vec<TaskId>,
    visit: Option<VisitReport>,
    last_motion: WireMotion,
    /// When the node started, and how long it waits for the base station's first word.
    started: Instant,
    silence: Duration,
    /// When the base station was last heard (`None` before its first word).
    base_seen: Option<Instant>,
    /// The silence after which a robot fences itself.
    fence: Duration,
}

impl<B: Body> std::fmt::Debug for RobotNode<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotNode")
            .field("id", &self.id)
            .field("epoch", &self.epoch)
            .field("tick", &self.tick)
            .finish_non_exhaustive()
    }
}

/// Runs robot `id` of `plan` with the simulator's body until the mission ends or it is
/// declared failed.
///
/// # Errors
/// [`NetError`] when the plan is invalid, the session cannot open, or the base station
/// is not heard within [`BASE_SILENCE_MS`] past the lease.
pub fn run_sim_robot(plan: &Plan, id: RobotId) -> Result<RobotEnd, NetError> {
    let checked = plan.check()?;
    let scenario = checked.scenario();
    let index = scenario
        .robots
        .iter()
        .position(|r| r.id == id.0)
        .ok_or_else(|| NetError::InvalidParameter {
            name: "robot",
            reason: format!("{id} is not in the scenario"),
        })?;
    let spec = &scenario.robots[index];
    let affinity = scenario.affinity.robot_affinity(&spec.as_combinations)?;
    let tasks: Arc<[TaskView]> = scenario.tasks.iter().map(|t| t.view()).collect();
    // The first heading comes from the base station with tick 1 (lockstep) or from the
    // robot's own stream (free-running).
    let state = frta_sim::RobotState::starting(spec, affinity, scenario.mission_ticks, 0.0);
    let body = SimBody::new(state, tasks.clone(), scenario.world, plan.config.arrival);
    let mut node = RobotNode::new(checked, id, index, body, tasks)?;
    if let Clock::FreeRunning { .. } = plan.clock {
        let h = frta_sim::random_heading(&mut node.wander_rng);
        node.brain.body().set_heading(h);
    }
    node.run()
}

impl<B: Body> RobotNode<B> {
    /// Robot `id` (at `index` in the scenario) of `plan`, driving `body`, its session open
    /// and its liveliness announced.
    ///
    /// # Errors
    /// As [`run_sim_robot`].
    pub fn new(
        checked: CheckedPlan<'_>,
        id: RobotId,
        index: usize,
        body: B,
        tasks: Arc<[TaskView]>,
    ) -> Result<Self, NetError> {
        let (plan, scenario, allocator) = checked.into_parts();
        let run_seed = plan.run_seed();
        let team = scenario.robots.iter().map(|r| RobotId(r.id)).collect();
        let mission_tasks = tasks.iter().map(|t| t.id).collect();
        let brain = Brain::new(
            id,
            body,
            allocator,
            &plan.config,
            scenario.world,
            tasks,
            run_seed,
        )?;
        let keys = Keys::new(plan.mission);
        let key = plan.key()?;
        let mut link = Link::open(&plan.robot_endpoints(index)?, keys.clone())?;
        link.subscribe(&keys.token(id))?;
        link.subscribe(&keys.all("ack"))?;
        link.subscribe(&keys.tick())?;
        link.subscribe(&keys.epoch())?;
        link.announce(id)?;
        let mix = |purpose: u64| {
            frta_rng::splitmix64(run_seed ^ frta_rng::splitmix64(purpose ^ u64::from(id.0) << 20))
        };
        Ok(RobotNode {
            id,
            brain,
            link,
            keys,
            acceptor: Acceptor::new(plan.mission, key.clone()),
            channel: ControlChannel::new(plan.mission, key.clone()),
            key,
            mission: plan.mission,
            clock: plan.clock,
            ack_timeout: Duration::from_millis(plan.ack_timeout_ms),
            drop: plan.drop,
            drop_rng: stream(mix(DROP_STREAM), Stream::Comm),
            wander_rng: stream(mix(OWN_WANDER_STREAM), Stream::Wander),
            epoch: 0,
            team,
            mission_tasks,
            failed: BTreeSet::new(),
            failed_completed: Vec::new(),
            held: None,
            last_accepted: None,
            pending: None,
            tick: 0,
            stats: NodeStats::default(),
            completed: Vec::new(),
            visit: None,
            last_motion: WireMotion {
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
            started: Instant::now(),
            silence: Duration::from_millis(BASE_SILENCE_MS + plan.lease_ms),
            base_seen: None,
            fence: Duration::from_millis(plan.lease_ms + 2 * EPOCH_EVERY_MS),
        })
    }

    /// The event loop, until the mission ends or the robot is declared failed.
    ///
    /// # Errors
    /// As [`run_sim_robot`].
    pub fn run(mut self) -> Result<RobotEnd, NetError> {
        let tick_every = match self.clock {
            Clock::Lockstep => None,
            Clock::FreeRunning { tick_ms } => Some(Duration::from_millis(tick_ms)),
        };
        let mut next_tick = Instant::now() + tick_every.unwrap_or_default();
        let end = loop {
            // Checked before anything queued is handled: a robot back from a pause must not
            // act on what it heard before it.
            if let Some(last) = self.base_seen
                && last.elapsed() > self.fence
            {
                break RobotEnd::CutOff;
            }
            let now = Instant::now();
            let mut wait = self.ack_timeout.min(Duration::from_millis(50));
            if tick_every.is_some() {
                wait = wait.min(next_tick.saturating_duration_since(now));
            }
            if let Some(event) = self.link.recv_timeout(wait)
                && let Some(end) = self.on_event(event)?
            {
                break end;
            }
            self.resend_if_due()?;
            if let Some(every) = tick_every {
                if self.base_seen.is_none() {
                    // The robot's clock starts with the mission: the base station's first word.
                    next_tick = Instant::now() + every;
                } else if Instant::now() >= next_tick {
                    next_tick += every;
                    self.free_tick()?;
                }
            }
            if self.base_seen.is_none() && self.started.elapsed() > self.silence {
                return Err(NetError::Timeout {
                    what: "the base station".into(),
                    ms: self.silence.as_millis() as u64,
                });
            }
        };
        self.brain.body().stop();
        self.link.close();
        Ok(end)
    }

    fn on_event(&mut self, event: Event) -> Result<Option<RobotEnd>, NetError> {
        let Event::Data { key, payload, at } = event else {
            return Ok(None);
        };
        if key == self.keys.token(self.id) {
            self.on_token(&payload)?;
            return Ok(None);
        }
        let control = match self.channel.open(&key, &payload) {
            Ok(c) => c,
            Err(refused) => {
                self.refused(refused.reason());
                return Ok(None);
            }
        };
        if let Message::Ack { robot, seq } = control.message {
            if self.keys.robot_of("ack", &key) == Some(robot) {
                self.on_ack(robot, seq, at);
            }
            return Ok(None);
        }
        if key != self.keys.tick() && key != self.keys.epoch() {
            return Ok(None);
        }
        // Only the base station publishes the clock and the epoch.
        self.base_seen = Some(Instant::now());
        self.raise_epoch(control.epoch);
        match control.message {
            Message::End => Ok(Some(RobotEnd::MissionEnded)),
            Message::Epoch {
                failed,
                completed,
                reissued_to,
            } => {
                self.failed_completed = completed;
                self.take_back(&failed, reissued_to)?;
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
        action: Act,
    ) -> Result<Option<RobotEnd>, NetError> {
        self.tick = tick;
        if let Some(&(_, h)) = headings.iter().find(|(r, _)| *r == self.id) {
            self.brain.body().set_heading(h);
        }
        if let Some(end) = self.on_failed(failed)? {
            return Ok(Some(end));
        }
        if let Some(held) = self.held.as_mut() {
            self.brain.record(held, completed, failed)?;
        }
        if action == Act::HandOver(self.id) {
            self.hand_over()?;
        }
        Ok(None)
    }

    /// Lockstep: the body steps (a wander heading left to the base station) and reports.
    fn on_move(&mut self, tick: u32) -> Result<(), NetError> {
        self.tick = tick;
        let step = self.brain.body().step(&mut || None);
        let motion = WireMotion {
            worked: step.worked,
            motion: Motion {
                completed: step.completed,
                wants_heading: step.wants_heading,
                ..self.brain.body().motion()
            },
        };
        let stats = self.take_stats();
        self.send_control(
            &self.keys.tick_done(self.id),
            Message::Moved {
                robot: self.id,
                tick,
                motion,
                stats,
            },
        )
    }

    /// The failed set grows: stop if this robot is in it; forget a hand-over to a failed
    /// robot (the base station re-issues that token); apply Algorithm 2 to the token held.
    fn on_failed(&mut self, failed: &[RobotId]) -> Result<Option<RobotEnd>, NetError> {
        if failed.contains(&self.id) {
            return Ok(Some(RobotEnd::DeclaredFailed));
        }
        self.failed.extend(failed.iter().copied());
        if self
            .pending
            .as_ref()
            .is_some_and(|p| self.failed.contains(&p.out.to()))
        {
            self.pending = None;
        }
        if let Some(held) = self.held.as_mut() {
            let all: Vec<RobotId> = self.failed.iter().copied().collect();
            self.brain.record(held, &self.failed_completed, &all)?;
        }
        Ok(None)
    }

    /// A hand-over whose receiver failed: if the base station re-issued the token, it is
    /// its copy that circulates; if not (it never saw this hand-over: the transmission was
    /// lost), this robot takes its token back and chooses again.
    fn take_back(
        &mut self,
        failed: &[RobotId],
        reissued_to: Option<RobotId>,
    ) -> Result<(), NetError> {
        let Some(p) = self.pending.as_ref() else {
            return Ok(());
        };
        if !failed.contains(&p.out.to()) || self.held.is_some() {
            return Ok(());
        }
        let Some(p) = self.pending.take() else {
            return Ok(());
        };
        if reissued_to.is_none() {
            let mut held = p.before;
            held.epoch = held.epoch.max(self.epoch);
            held.seq = held.seq.max(p.out.seq());
            self.brain
                .record(&mut held, &self.failed_completed, failed)?;
            self.held = Some(held);
        }
        Ok(())
    }

    fn raise_epoch(&mut self, epoch: u32) {
        if epoch > self.epoch {
            self.epoch = epoch;
            self.acceptor.raise_epoch(epoch);
        }
    }

    fn on_token(&mut self, frame: &[u8]) -> Result<(), NetError> {
        let env = match decode(frame, self.key.as_ref()) {
            Ok(env) => env,
            Err(e) => {
                self.refused(frta_token::wire::Refusal::Frame(e).reason());
                return Ok(());
            }
        };
        if self.last_accepted == Some((env.epoch, env.seq)) && env.mission == self.mission {
            // A resend after a lost acknowledgement: acknowledged again, not applied.
            self.refused("duplicate");
            return self.ack(env.epoch, env.seq);
        }
        // What the frame says is checked before the acceptor moves its epoch: a token for
        // another robot, of another team or breaking its invariants changes nothing.
        if env.mission == self.mission {
            if env.token.holder() != Some(self.id) {
                self.refused("holder");
                return Ok(());
            }
            if env.token.robots() != self.team.as_slice()
                || env.token.tasks() != self.mission_tasks.as_slice()
                || env.token.check_invariants().is_err()
            {
                self.refused("token");
                return Ok(());
            }
        }
        let env = match self.acceptor.accept(frame) {
            Ok(env) => env,
            Err(r) => {
                self.refused(r.reason());
                return Ok(());
            }
        };
        self.last_accepted = Some((env.epoch, env.seq));
        self.raise_epoch(env.epoch);
        self.ack(env.epoch, env.seq)?;
        let Envelope {
            epoch,
            seq,
            token,
            draws,
            ..
        } = env;
        let mut held = Held {
            token,
            epoch,
            seq,
            draws,
        };
        let failed: Vec<RobotId> = self.failed.iter().copied().collect();
        let applied = self
            .brain
            .record(&mut held, &self.failed_completed, &failed)
            .and_then(|()| {
                if held.token.visit_done() {
                    Ok(())
                } else {
                    self.visit(&mut held)
                }
            });
        match applied {
            Ok(()) => self.held = Some(held),
            // A token of the mission's shape that its robot cannot act on: refused, the
            // node goes on.
            Err(NetError::Token(_) | NetError::Protocol(_)) => self.refused("token"),
            Err(e) => return Err(e),
        }
        Ok(())
    }

    fn visit(&mut self, held: &mut Held) -> Result<(), NetError> {
        let v = self.brain.visit(held)?;
        let env = Envelope {
            mission: self.mission,
            epoch: held.epoch,
            seq: held.seq,
            sender: Sender::Robot(self.id),
            token: held.token.clone(),
            draws: held.draws,
        };
        let report = VisitReport {
            frame: encode(&env, self.key.as_ref())?,
            claims: v.claims,
            evaluations: v.evaluations,
            runtime_ns: v.runtime_ns,
        };
        match self.clock {
            Clock::Lockstep => self.send_control(
                &self.keys.tick_done(self.id),
                Message::Visited {
                    robot: self.id,
                    tick: self.tick,
                    visit: report,
                },
            ),
            Clock::FreeRunning { .. } => {
                self.visit = Some(report);
                self.report()
            }
        }
    }

    fn ack(&mut self, epoch: u32, seq: u64) -> Result<(), NetError> {
        let ack = Message::Ack {
            robot: self.id,
            seq,
        };
        let frame = self.channel.seal(epoch, ack)?;
        self.link.put(&self.keys.ack(self.id), frame)
    }

    fn on_ack(&mut self, robot: RobotId, seq: u64, at: Instant) {
        if let Some(p) = &self.pending {
            if p.out.acknowledged_by(robot, seq) {
                let ms = p.out.waited(at).as_secs_f64() * 1e3;
                self.stats.hops_ms.push(ms);
                self.pending = None;
            } else if p.out.superseded_by(seq) {
                // A newer envelope was accepted: the token went on (its receiver had this
                // one); a resend would only be refused as a replay.
                self.pending = None;
            }
        }
    }

    /// Algorithm 1's hand-over of the token this robot holds with its visit done.
    fn hand_over(&mut self) -> Result<(), NetError> {
        let Some(mut held) = self.held.take() else {
            return Err(NetError::Protocol(format!(
                "{} was told to hand over a token it does not hold",
                self.id
            )));
        };
        let before = held.clone();
        let next = self.brain.hand_over(&mut held)?;
        let seq = held.seq + 1;
        let env = Envelope {
            mission: self.mission,
            epoch: self.epoch.max(held.epoch),
            seq,
            sender: Sender::Robot(self.id),
            token: held.token,
            draws: held.draws,
        };
        let frame = encode(&env, self.key.as_ref())?;
        let now = Instant::now();
        self.transmit(next, &frame)?;
        self.pending = Some(Pending {
            before,
            out: Outstanding::new(next, seq, frame, now),
        });
        Ok(())
    }

    fn transmit(&mut self, to: RobotId, frame: &[u8]) -> Result<(), NetError> {
        self.stats.transmissions += 1;
        if self.drop > 0.0 && frta_rng::uniform01(&mut self.drop_rng) < self.drop {
            self.stats.dropped += 1;
            return Ok(());
        }
        self.link.put(&self.keys.token(to), frame.to_vec())
    }

    fn resend_if_due(&mut self) -> Result<(), NetError> {
        let now = Instant::now();
        let Some((to, frame)) = self
            .pending
            .as_ref()
            .and_then(|p| p.out.due(now, self.ack_timeout))
            .map(|(to, frame)| (to, frame.to_vec()))
        else {
            return Ok(());
        };
        self.stats.retransmissions += 1;
        self.transmit(to, &frame)?;
        if let Some(p) = self.pending.as_mut() {
            p.out.resent(now);
        }
        Ok(())
    }

    /// One tick of the robot's own clock: hand the token on when its visit is done, step
    /// the body (its own wander draws), report.
    fn free_tick(&mut self) -> Result<(), NetError> {
        self.tick += 1;
        let can_pass = self.held.as_ref().is_some_and(|h| {
            h.token.visit_done() && h.token.num_unallocated() > 0 && h.token.unvisited().len() > 0
        });
        if can_pass && self.pending.is_none() {
            self.hand_over()?;
        }
        let rng = &mut self.wander_rng;
        let step = self
            .brain
            .body()
            .step(&mut || Some(frta_sim::random_heading(rng)));
        let motion = WireMotion {
            worked: step.worked,
            motion: Motion {
                completed: step.completed,
                ..self.brain.body().motion()
            },
        };
        self.completed.extend(step.completed);
        let changed = motion != self.last_motion;
        self.last_motion = motion;
        if changed || self.tick.is_multiple_of(10) {
            self.report()?;
        }
        Ok(())
    }

    fn report(&mut self) -> Result<(), NetError> {
        let message = Message::Report {
            robot: self.id,
            tick: self.tick,
            completed: std::mem::take(&mut self.completed),
            motion: self.last_motion,
            visit: self.visit.take(),
            stats: self.take_stats(),
        };
        self.send_control(&self.keys.report(self.id), message)
    }

    fn take_stats(&mut self) -> NodeStats {
        let hops = std::mem::take(&mut self.stats.hops_ms);
        NodeStats {
            hops_ms: hops,
            ..self.stats.clone()
        }
    }

    fn send_control(&mut self, key: &str, message: Message) -> Result<(), NetError> {
        let frame = self.channel.seal(self.epoch, message)?;
        self.link.put(key, frame)
    }

    fn refused(&mut self, reason: &str) {
        *self.stats.refused.entry(reason.to_owned()).or_default() += 1;
    }
}
