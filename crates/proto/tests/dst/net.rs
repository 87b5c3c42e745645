//! The simulated team: the real state machines of a base station and its robots, over an
//! in-memory network and one clock, driven by a schedule. Every frame is delivered (or
//! dropped, duplicated, delayed) by a fate drawn from the schedule's seed; liveliness is
//! lost a lease after a robot becomes unreachable from the base station (at once when its
//! process ends); a paused process hears nothing and its timers stand still.

use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap};
use std::sync::Arc;
use std::time::Duration;

use frta_alloc::TaskView;
use frta_proto::base::{BaseMachine, Input, Signal, nanos};
use frta_proto::body::SimBody;
use frta_proto::channel::ControlChannel;
use frta_proto::mission::{CheckedMission, Clock, Mission};
use frta_proto::msg::Message;
use frta_proto::robot::{BASE_SILENCE_MS, Contact, RobotMachine};
use frta_proto::{Broken, Transmit};
use frta_token::RobotId;
use frta_token::wire::{Key, MissionId};

use crate::checks::{Checks, Seen};
use crate::schedule::{Fault, Node, Schedule, fate_draw};

/// The most events one schedule may take: a machine that keeps asking to be woken without
/// moving on is a failure, not a hang.
pub(crate) const MAX_EVENTS: u64 = 2_000_000;

/// How many frames each node remembers having been given (for replays).
const HISTORY: usize = 64;

/// A process's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Proc {
    Running,
    Paused {
        since: Duration,
    },
    /// Killed, or ended by itself.
    Gone,
}

#[derive(Debug)]
enum Ev {
    Deliver {
        from: Node,
        to: Node,
        key: String,
        frame: Vec<u8>,
    },
    /// The base station's view of a robot's liveliness may change.
    Liveliness {
        robot: usize,
        since: Duration,
    },
    AliveAgain {
        robot: usize,
    },
    Fault(Fault),
    Resume {
        robot: usize,
    },
    Heal {
        until: Duration,
    },
    /// A station takes the lead after the leader's crash.
    Elected,
}

struct Queued {
    at: Duration,
    seq: u64,
    ev: Ev,
}

impl PartialEq for Queued {
    fn eq(&self, o: &Self) -> bool {
        (self.at, self.seq) == (o.at, o.seq)
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Queued {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        (self.at, self.seq).cmp(&(o.at, o.seq))
    }
}

/// A robot of the simulated team.
pub(crate) struct Robot {
    pub(crate) machine: RobotMachine<SimBody>,
    pub(crate) proc: Proc,
    /// Whether the base station's last word on its liveliness was "present".
    pub(crate) seen_present: bool,
    /// Since when it is unreachable from the base station.
    pub(crate) unreachable_since: Option<Duration>,
    /// Frames held while it is paused.
    pub(crate) backlog: Vec<(Node, String, Vec<u8>)>,
    /// When its process was killed (a crash, a kill).
    pub(crate) crashed_at: Option<Duration>,
}

/// The simulated team.
pub(crate) struct Team<'a> {
    pub(crate) schedule: &'a Schedule,
    pub(crate) mission: &'a Mission,
    pub(crate) now: Duration,
    pub(crate) base: BaseMachine<'a>,
    pub(crate) robots: Vec<Robot>,
    queue: BinaryHeap<Reverse<Queued>>,
    seq: u64,
    frames: u64,
    /// Deliveries in flight (queued, or held by a paused process).
    pub(crate) in_flight: usize,
    cut: Option<(BTreeSet<Node>, Duration)>,
    history: Vec<Vec<(String, Vec<u8>)>>,
    pub(crate) checks: Checks,
    pub(crate) events: u64,
    pub(crate) error: Option<String>,
    /// Each node's subscriptions.
    subscriptions: Vec<(Node, Vec<String>)>,
    /// `FRTA_DST_TRACE`: every event printed.
    trace: bool,
    plan_prefix: String,
    key: Option<frta_token::wire::Key>,
    /// A replicated base station: the followers' copies of the machine, the committed
    /// inputs, and whether an election is under way (nobody leads, nobody hears).
    stations: Stations<'a>,
}

/// The replicated base station's model: the leader is `Team::base`; every input it handles
/// is committed at once (the stations are never cut from one another here) and applied by
/// every follower to its own copy, whose state must then be the leader's.
pub(crate) struct Stations<'a> {
    followers: Vec<BaseMachine<'a>>,
    committed: usize,
    electing: bool,
    term: u64,
    leader: u32,
}

/// The secret of every keyed simulated mission (held in memory: no file).
const SECRET: &[u8] = b"the simulated mission's secret";

/// The key of `mission` under [`SECRET`].
pub(crate) fn mission_key(mission: &Mission) -> Key {
    Key::for_mission(SECRET, mission.id).expect("a secret long enough")
}

/// The key of `mission` when schedule `s` is keyed.
pub(crate) fn key_of(s: &Schedule, mission: &Mission) -> Option<Key> {
    s.keyed.then(|| mission_key(mission))
}

/// A mission of the schedule's world (no endpoint, no file): the first robots and tasks
/// of the paper's instance 1, FRTA.
pub(crate) fn mission_of(s: &Schedule) -> Result<Mission, String> {
    let mut scenario = frta_sim::Scenario::paper_instance(1).map_err(|e| e.to_string())?;
    scenario.robots.truncate(s.robots);
    scenario.tasks.truncate(s.tasks);
    scenario.mission_ticks = s.mission_ticks;
    scenario.name = format!("dst-{}", s.seed);
    let config = if s.dynamic {
        frta_sim::SimConfig::dynamic_scenario()
    } else {
        frta_sim::SimConfig::static_scenario()
    };
    Ok(mission_for(s, &scenario, config, "FRTA"))
}

/// A mission of `scenario` under `config` with `algorithm`, the schedule's settings.
pub(crate) fn mission_for(
    s: &Schedule,
    scenario: &frta_sim::Scenario,
    config: frta_sim::SimConfig,
    algorithm: &str,
) -> Mission {
    // No wall clock inside the simulation: the allocator's run time is not measured.
    let config = frta_sim::SimConfig {
        measure_runtime: false,
        ..config
    };
    let mut id = [0u8; 16];
    id[..8].copy_from_slice(&s.seed.to_le_bytes());
    Mission {
        clock: if s.lockstep {
            Clock::Lockstep
        } else {
            Clock::FreeRunning { tick_ms: s.tick_ms }
        },
        ack_timeout_ms: s.ack_timeout_ms,
        lease_ms: s.lease_ms,
        faults: s
            .plan_kills
            .iter()
            .map(|&(robot, tick)| frta_proto::mission::Fault::Kill {
                target: match robot {
                    Some(i) => frta_proto::mission::Target::Robot(RobotId(scenario.robots[i].id)),
                    None => frta_proto::mission::Target::Holder,
                },
                tick,
            })
            .collect(),
        compare_sim: s.lockstep,
        ..Mission::new(scenario, config, algorithm, s.seed, 0, MissionId(id))
    }
}

/// The machines of a team of `mission` (checked as `checked`), all started at time zero,
/// with `broken` behaviour.
pub(crate) fn machines<'a>(
    mission: &'a Mission,
    checked: &'a CheckedMission<'a>,
    broken: Broken,
) -> Result<(BaseMachine<'a>, Vec<RobotMachine<SimBody>>), String> {
    let e = |e: frta_proto::ProtoError| e.to_string();
    let mut base = BaseMachine::new(
        mission,
        checked.scenario(),
        checked.allocator(),
        checked.key().cloned(),
        Duration::ZERO,
    )
    .map_err(e)?;
    base.break_on_purpose(broken);
    let tasks: Arc<[TaskView]> = checked.scenario().tasks.iter().map(|t| t.view()).collect();
    let mut robots = Vec::new();
    for (i, spec) in checked.scenario().robots.iter().enumerate() {
        let own = mission.check(checked.key().cloned()).map_err(e)?;
        let body = frta_proto::body::sim_body(&own, i).map_err(e)?;
        let mut machine =
            RobotMachine::new(own, RobotId(spec.id), body, tasks.clone(), Duration::ZERO)
                .map_err(e)?;
        machine.break_on_purpose(broken);
        robots.push(machine);
    }
    Ok((base, robots))
}

/// Each node's subscriptions.
pub(crate) fn subscriptions<'r>(
    base: &BaseMachine<'_>,
    robots: impl Iterator<Item = &'r RobotMachine<SimBody>>,
) -> Vec<(Node, Vec<String>)> {
    let mut out = vec![(Node::Base, base.subscriptions().to_vec())];
    for (i, r) in robots.enumerate() {
        out.push((Node::Robot(i), r.subscriptions().to_vec()));
    }
    out
}

impl<'a> Team<'a> {
    /// The team of `mission` (checked as `checked`) under `schedule`, with `broken`
    /// behaviour.
    pub(crate) fn new(
        schedule: &'a Schedule,
        mission: &'a Mission,
        checked: &'a CheckedMission<'a>,
        broken: Broken,
    ) -> Result<Self, String> {
        let (base, machines) = machines(mission, checked, broken)?;
        let robots: Vec<Robot> = machines
            .into_iter()
            .map(|machine| Robot {
                machine,
                proc: Proc::Running,
                seen_present: false,
                unreachable_since: None,
                backlog: Vec::new(),
                crashed_at: None,
            })
            .collect();
        let n = robots.len();
        let robot_machines = robots.iter().map(|r| &r.machine);
        let subscriptions = subscriptions(&base, robot_machines);
        let mut team = Team {
            subscriptions,
            schedule,
            mission,
            now: Duration::ZERO,
            base,
            robots,
            queue: BinaryHeap::new(),
            seq: 0,
            frames: 0,
            in_flight: 0,
            cut: None,
            history: vec![Vec::new(); n + 1],
            checks: Checks::new(
                n,
                !schedule.dynamic
                    && schedule.plan_kills.is_empty()
                    && schedule.faults.iter().all(|f| {
                        !matches!(
                            f.fault,
                            Fault::Crash { .. } | Fault::Pause { .. } | Fault::Cut { .. }
                        )
                    }),
            ),
            events: 0,
            error: None,
            trace: std::env::var_os("FRTA_DST_TRACE").is_some(),
            plan_prefix: frta_proto::keys::Keys::new(mission.id).prefix().to_owned(),
            key: checked.key().cloned(),
            stations: Stations {
                followers: Vec::new(),
                committed: 0,
                electing: false,
                term: 1,
                leader: 0,
            },
        };
        team.stations.followers = (1..schedule.stations).map(|_| team.base.clone()).collect();
        if schedule.stations > 1 {
            // The first leader's first input, as a station's (`frta_proto::replica`).
            let first = Input::Leader {
                at_ns: 0,
                station: 0,
                term: 1,
            };
            team.base_input(first).map_err(|e| e.to_string())?;
        }
        for r in 0..n {
            team.push(
                Duration::from_millis(1 + r as u64),
                Ev::AliveAgain { robot: r },
            );
        }
        for f in &schedule.faults {
            team.push(Duration::from_millis(f.at_ms), Ev::Fault(f.fault.clone()));
        }
        Ok(team)
    }

    fn push(&mut self, at: Duration, ev: Ev) {
        if matches!(ev, Ev::Deliver { .. }) {
            self.in_flight += 1;
        }
        self.seq += 1;
        self.queue.push(Reverse(Queued {
            at,
            seq: self.seq,
            ev,
        }));
    }

    /// Whether every process is done: the base station over, every robot gone.
    pub(crate) fn finished(&self) -> bool {
        self.base.is_done() && self.robots.iter().all(|r| r.proc == Proc::Gone)
    }

    /// The next thing to happen: a queued event, or a running machine's timer.
    fn next_wake(&self) -> Option<(Duration, Option<Node>)> {
        let mut best: Option<(Duration, Option<Node>)> = self.queue.peek().map(|q| (q.0.at, None));
        let mut consider = |at: Option<Duration>, node: Node| {
            if let Some(at) = at
                && best.is_none_or(|(b, _)| at < b)
            {
                best = Some((at, Some(node)));
            }
        };
        if !self.stations.electing {
            consider(self.base.poll_timeout(), Node::Base);
        }
        for (i, r) in self.robots.iter().enumerate() {
            if r.proc == Proc::Running {
                consider(r.machine.poll_timeout(), Node::Robot(i));
            }
        }
        best
    }

    /// Runs until every process is done, a check fails, or the bound passes.
    pub(crate) fn run(&mut self, bound: Duration) {
        while !self.finished() && self.checks.violation.is_none() && self.error.is_none() {
            self.events += 1;
            if self.events > MAX_EVENTS {
                self.error = Some(format!("no end after {MAX_EVENTS} events"));
                return;
            }
            let Some((at, node)) = self.next_wake() else {
                self.error = Some("nothing left to happen, and the mission is not over".into());
                return;
            };
            if at > self.bound_now(bound) {
                let waiting: Vec<String> = self
                    .robots
                    .iter()
                    .enumerate()
                    .filter(|(_, r)| r.proc != Proc::Gone)
                    .map(|(i, r)| format!("robot {i} {:?} {:?}", r.proc, r.machine.contact()))
                    .collect();
                self.checks.violation = Some(format!(
                    "the mission has not ended by {} ms (the bound): base {:?}, {}",
                    bound.as_millis(),
                    self.base.phase(),
                    waiting.join(", ")
                ));
                return;
            }
            self.now = self.now.max(at);
            match node {
                Some(n) => self.wake(n),
                None => {
                    let Some(Reverse(q)) = self.queue.pop() else {
                        return;
                    };
                    self.apply(q.ev);
                }
            }
            self.after_event();
        }
    }

    /// The bound, or, while a robot that never heard the base station still runs, the
    /// time it gives up waiting for its first word (its process then exits).
    fn bound_now(&self, bound: Duration) -> Duration {
        let first_word = Duration::from_millis(BASE_SILENCE_MS + self.mission.lease_ms);
        let awaiting = self
            .robots
            .iter()
            .any(|r| r.proc != Proc::Gone && r.machine.contact() == Contact::Awaiting);
        if awaiting {
            bound.max(first_word + Duration::from_secs(1))
        } else {
            bound
        }
    }

    fn wake(&mut self, node: Node) {
        let now = self.now;
        let r = match node {
            Node::Base => self.base_input(Input::Timeout { at_ns: nanos(now) }),
            Node::Robot(i) => self.robots[i].machine.handle_timeout(now),
        };
        match (r, node) {
            (Ok(()), _) => {}
            // A robot that never heard the base station gives up: its process exits.
            (Err(frta_proto::ProtoError::Timeout { .. }), Node::Robot(i))
                if self.robots[i].machine.contact() == Contact::Awaiting =>
            {
                self.robots[i].proc = Proc::Gone;
                self.reach();
            }
            (Err(e), _) => self.error = Some(format!("{node:?} failed: {e}")),
        }
        self.flush(node);
    }

    fn apply(&mut self, ev: Ev) {
        if self.trace {
            match &ev {
                Ev::Deliver {
                    from,
                    to,
                    key,
                    frame,
                } => {
                    let what = key
                        .rsplit_once(self.plan_prefix.as_str())
                        .map_or(key.as_str(), |(_, k)| k);
                    let msg = frta_proto::msg::Control::from_frame(frame, self.key.as_ref())
                        .map(|c| format!("{:?}", c.message))
                        .unwrap_or_else(|_| {
                            frta_token::wire::decode(frame, self.key.as_ref())
                                .map(|e| {
                                    format!(
                                        "envelope e{} s{} holder {:?}",
                                        e.epoch,
                                        e.seq,
                                        e.token.holder()
                                    )
                                })
                                .unwrap_or_default()
                        });
                    let msg: String = msg.chars().take(300).collect();
                    eprintln!(
                        "{:>6} {from:?} -> {to:?} {what} {msg}",
                        self.now.as_millis()
                    );
                }
                other => eprintln!("{:>6} {other:?}", self.now.as_millis()),
            }
        }
        match ev {
            Ev::Deliver {
                from,
                to,
                key,
                frame,
            } => {
                self.in_flight -= 1;
                self.deliver(from, to, key, frame);
            }
            Ev::Liveliness { robot, since } => {
                let r = &self.robots[robot];
                if r.unreachable_since == Some(since) && r.seen_present {
                    self.robots[robot].seen_present = false;
                    self.alive(robot, false);
                }
            }
            Ev::AliveAgain { robot } => {
                let r = &self.robots[robot];
                if r.unreachable_since.is_none() && !r.seen_present && r.proc == Proc::Running {
                    self.robots[robot].seen_present = true;
                    self.alive(robot, true);
                }
            }
            Ev::Fault(f) => self.fault(f),
            Ev::Resume { robot } => self.resume(robot),
            Ev::Elected => self.elected(),
            Ev::Heal { until } => {
                if self.cut.as_ref().is_some_and(|(_, u)| *u == until) {
                    self.cut = None;
                    self.reach();
                }
            }
        }
    }

    fn alive(&mut self, robot: usize, present: bool) {
        let id = self.robot_id(robot);
        let input = Input::Alive {
            at_ns: nanos(self.now),
            robot: id,
            present,
        };
        if let Err(e) = self.base_input(input) {
            self.error = Some(format!("the base station failed: {e}"));
        }
        self.flush(Node::Base);
    }

    pub(crate) fn robot_id(&self, robot: usize) -> RobotId {
        self.robots[robot].machine.id()
    }

    fn separated(&self, a: Node, b: Node) -> bool {
        self.cut
            .as_ref()
            .is_some_and(|(side, _)| side.contains(&a) != side.contains(&b))
    }

    fn deliver(&mut self, from: Node, to: Node, key: String, frame: Vec<u8>) {
        if self.separated(from, to) || (to == Node::Base && self.stations.electing) {
            return;
        }
        if let Node::Robot(i) = to {
            match self.robots[i].proc {
                Proc::Gone => return,
                Proc::Paused { .. } => {
                    self.in_flight += 1;
                    self.robots[i].backlog.push((from, key, frame));
                    return;
                }
                Proc::Running => {}
            }
        }
        self.give(to, &key, &frame);
    }

    /// A frame handed to a node's machine.
    fn give(&mut self, to: Node, key: &str, frame: &[u8]) {
        let now = self.now;
        let r = match to {
            Node::Base => self.base_input(Input::Frame {
                at_ns: nanos(now),
                key: key.to_owned(),
                frame: frame.to_vec(),
            }),
            Node::Robot(i) => self.robots[i].machine.handle_frame(now, key, frame),
        };
        if let Err(e) = r {
            self.error = Some(format!("{to:?} failed on a frame on {key}: {e}"));
        }
        let h = &mut self.history[slot(to)];
        if h.len() == HISTORY {
            h.remove(0);
        }
        h.push((key.to_owned(), frame.to_vec()));
        self.flush(to);
    }

    /// A node's output: frames to the network, the base station's signals to the
    /// processes; a robot that ended leaves.
    fn flush(&mut self, node: Node) {
        loop {
            let t = match node {
                Node::Base => self.base.poll_transmit(),
                Node::Robot(i) => self.robots[i].machine.poll_transmit(),
            };
            let Some(t) = t else { break };
            self.publish(node, t);
        }
        if node == Node::Base {
            while let Some(s) = self.base.poll_signal() {
                self.signal(s);
            }
        }
        if let Node::Robot(i) = node
            && self.robots[i].machine.end().is_some()
            && self.robots[i].proc == Proc::Running
        {
            self.robots[i].proc = Proc::Gone;
            self.reach();
        }
    }

    fn subscribers(&self, key: &str) -> Vec<Node> {
        self.subscriptions
            .iter()
            .filter(|(_, subs)| subs.iter().any(|s| key_matches(s, key)))
            .map(|(n, _)| *n)
            .collect()
    }

    fn publish(&mut self, from: Node, t: Transmit) {
        self.frames += 1;
        let s = self.schedule;
        for to in self.subscribers(&t.key) {
            let k = slot(to);
            let frame = self.frames;
            let fate = |what| fate_draw(s.seed, frame, k, what);
            if to == from {
                // A session's own subscribers: no network between.
                self.push(self.now, deliver(from, to, &t));
                continue;
            }
            if fate(1) < s.drop {
                continue;
            }
            let delay =
                |what| Duration::from_millis(1 + (fate(what) * s.max_delay_ms as f64) as u64);
            let first = self.now + delay(2);
            self.push(first, deliver(from, to, &t));
            if fate(3) < s.duplicate {
                let again = self.now + delay(4);
                self.push(again, deliver(from, to, &t));
            }
        }
    }

    fn signal(&mut self, s: Signal) {
        match s {
            Signal::Kill(r) => self.crash(self.index_of(r)),
            Signal::Stop(r) => self.pause(self.index_of(r), None),
            Signal::Continue(r) => self.resume(self.index_of(r)),
            // The schedules' plans strike robots only; a station's crash is the schedule's own.
            Signal::KillStation(_) | Signal::PauseStation(..) => {}
        }
    }

    fn index_of(&self, r: RobotId) -> usize {
        self.robots
            .iter()
            .position(|x| x.machine.id() == r)
            .unwrap_or(usize::MAX)
    }

    fn fault(&mut self, f: Fault) {
        match f {
            Fault::Crash { robot } => self.crash(robot),
            Fault::Pause { robot, ms } => self.pause(robot, Some(ms)),
            Fault::Cut {
                side,
                with_base,
                ms,
            } => {
                let mut nodes: BTreeSet<Node> = side.into_iter().map(Node::Robot).collect();
                if with_base {
                    nodes.insert(Node::Base);
                }
                let until = self.now + Duration::from_millis(ms);
                self.cut = Some((nodes, until));
                self.push(until, Ev::Heal { until });
                self.reach();
            }
            Fault::CrashLeader { elect_ms } => {
                if !self.stations.followers.is_empty() && !self.stations.electing {
                    self.stations.electing = true;
                    let at = self.now + Duration::from_millis(elect_ms);
                    self.push(at, Ev::Elected);
                }
            }
            other => self.intrude(other),
        }
    }

    /// An input of the base station: handled by the leader, committed, applied by every
    /// follower, whose copy must then be the leader's. Nothing while no one leads.
    fn base_input(&mut self, input: Input) -> Result<(), frta_proto::ProtoError> {
        if self.stations.electing {
            return Ok(());
        }
        self.base.apply(&input)?;
        if self.stations.followers.is_empty() {
            return Ok(());
        }
        self.stations.committed += 1;
        let digest = self.base.state_digest();
        for (k, f) in self.stations.followers.iter_mut().enumerate() {
            f.apply(&input)?;
            // A follower's frames and signals go nowhere.
            while f.poll_transmit().is_some() {}
            while f.poll_signal().is_some() {}
            if f.state_digest() != digest && self.error.is_none() {
                self.error = Some(format!(
                    "follower {k}'s copy differs from the leader's after input {}",
                    self.stations.committed
                ));
            }
        }
        Ok(())
    }

    /// The first follower takes the lead: the leader's crash is over for the team. Its first
    /// input names it; then it reconciles who is there (a loss during the election was
    /// heard by no one who could commit it).
    fn elected(&mut self) {
        if !self.stations.electing || self.stations.followers.is_empty() {
            return;
        }
        self.base = self.stations.followers.remove(0);
        self.stations.electing = false;
        self.stations.term += 1;
        self.stations.leader += 1;
        let at_ns = nanos(self.now);
        let mut inputs = vec![Input::Leader {
            at_ns,
            station: self.stations.leader,
            term: self.stations.term,
        }];
        let present: BTreeSet<RobotId> = (0..self.robots.len())
            .filter(|&i| {
                self.robots[i].proc != Proc::Gone && self.robots[i].unreachable_since.is_none()
            })
            .map(|i| self.robot_id(i))
            .collect();
        inputs.extend(self.base.reconcile(self.now, &present));
        for i in 0..self.robots.len() {
            let id = self.robot_id(i);
            if inputs
                .iter()
                .any(|x| matches!(x, Input::Alive { robot, .. } if *robot == id))
            {
                self.robots[i].seen_present = present.contains(&id);
            }
        }
        for input in inputs {
            if let Err(e) = self.base_input(input) {
                self.error = Some(format!("the new leader failed: {e}"));
            }
        }
        self.flush(Node::Base);
    }

    fn crash(&mut self, robot: usize) {
        let Some(r) = self.robots.get_mut(robot) else {
            return;
        };
        if r.proc != Proc::Gone {
            self.in_flight -= r.backlog.len();
            r.backlog.clear();
            r.proc = Proc::Gone;
            r.crashed_at = Some(self.now);
            self.reach();
        }
    }

    fn pause(&mut self, robot: usize, ms: Option<u64>) {
        let now = self.now;
        let Some(r) = self.robots.get_mut(robot) else {
            return;
        };
        if r.proc == Proc::Running {
            r.proc = Proc::Paused { since: now };
            if let Some(ms) = ms {
                self.push(now + Duration::from_millis(ms), Ev::Resume { robot });
            }
            self.reach();
        }
    }

    /// A paused process goes on: what it was sent meanwhile arrives, unless its links
    /// closed (paused past the lease), then its timers run.
    fn resume(&mut self, robot: usize) {
        let Some(r) = self.robots.get_mut(robot) else {
            return;
        };
        let Proc::Paused { since } = r.proc else {
            return;
        };
        r.proc = Proc::Running;
        let backlog = std::mem::take(&mut r.backlog);
        self.in_flight -= backlog.len();
        let closed = self.now.saturating_sub(since) >= Duration::from_millis(self.mission.lease_ms);
        // Its clock jumps first: a robot back from a pause looks at the time before it reads.
        self.wake(Node::Robot(robot));
        if !closed {
            for (from, key, frame) in backlog {
                if self.robots[robot].proc == Proc::Running {
                    self.deliver(from, Node::Robot(robot), key, frame);
                }
            }
        }
        self.reach();
    }

    /// Each robot's reachability from the base station, and its liveliness as the base
    /// station will see it.
    fn reach(&mut self) {
        let lease = Duration::from_millis(self.mission.lease_ms);
        for i in 0..self.robots.len() {
            let reachable =
                self.robots[i].proc == Proc::Running && !self.separated(Node::Base, Node::Robot(i));
            let r = &mut self.robots[i];
            match (reachable, r.unreachable_since) {
                (false, None) => {
                    r.unreachable_since = Some(self.now);
                    // A process that ended closes its links at once; a silent one is lost
                    // when its lease runs out.
                    let after = if r.proc == Proc::Gone {
                        Duration::from_millis(1)
                    } else {
                        lease
                    };
                    let since = self.now;
                    self.push(self.now + after, Ev::Liveliness { robot: i, since });
                }
                (true, Some(_)) => {
                    r.unreachable_since = None;
                    self.push(
                        self.now + Duration::from_millis(1),
                        Ev::AliveAgain { robot: i },
                    );
                }
                _ => {}
            }
        }
    }

    /// An intruder's frame: it must change nothing in its receiver.
    fn intrude(&mut self, f: Fault) {
        let node = match &f {
            Fault::Replay { node, .. }
            | Fault::Flip { node, .. }
            | Fault::Foreign { node }
            | Fault::Unsigned { node } => *node,
            _ => return,
        };
        if let Node::Robot(i) = node
            && self.robots[i].proc != Proc::Running
        {
            return;
        }
        let Some((key, frame)) = self.forge(&f, node) else {
            return;
        };
        // Its timers first, so that only the frame can change anything after.
        self.wake(node);
        if let Node::Robot(i) = node
            && self.robots[i].proc != Proc::Running
        {
            return;
        }
        let before = self.digest(node);
        self.give(node, &key, &frame);
        if self.digest(node) != before {
            self.checks.violation = Some(format!(
                "a frame from outside the mission ({f:?}, on {key}) changed {node:?}'s state"
            ));
        }
    }

    fn digest(&self, node: Node) -> u64 {
        match node {
            Node::Base => self.base.state_digest(),
            Node::Robot(i) => self.robots[i].machine.state_digest(),
        }
    }

    fn forge(&self, f: &Fault, node: Node) -> Option<(String, Vec<u8>)> {
        let keys = frta_proto::keys::Keys::new(self.mission.id);
        let key_for = |n: Node| match n {
            Node::Base => keys.ack(self.robot_id(0)),
            Node::Robot(_) => keys.tick(),
        };
        let seal = |mission, key: Option<&frta_token::wire::Key>| {
            let message = match node {
                Node::Base => Message::Ack {
                    robot: self.robot_id(0),
                    seq: u64::MAX,
                },
                Node::Robot(_) => Message::End,
            };
            ControlChannel::new(mission, key.cloned())
                .seal(u32::MAX, message)
                .ok()
        };
        let h = &self.history[slot(node)];
        match *f {
            Fault::Replay { pick, .. } if !h.is_empty() => Some(h[pick as usize % h.len()].clone()),
            // Without a key nothing tells a forged frame from a true one (the mission's
            // promise is for keyed missions); a replay is refused either way.
            Fault::Flip { pick, bit, .. } if !h.is_empty() && self.schedule.keyed => {
                let (key, mut frame) = h[pick as usize % h.len()].clone();
                let b = bit as usize % (frame.len() * 8);
                frame[b / 8] ^= 1 << (b % 8);
                Some((key, frame))
            }
            Fault::Foreign { .. } => {
                let other = MissionId([0xEE; 16]);
                let k =
                    frta_token::wire::Key::for_mission(b"another mission's secret", other).ok()?;
                Some((key_for(node), seal(other, Some(&k))?))
            }
            Fault::Unsigned { .. } if self.schedule.keyed => {
                Some((key_for(node), seal(self.mission.id, None)?))
            }
            _ => None,
        }
    }

    /// At the end: every robot whose process was killed a lease and a second before the
    /// mission ended was declared failed (detection is a promise too: a robot the base
    /// station still counts on holds its tasks forever).
    pub(crate) fn detection_held(&self) -> Result<(), String> {
        let grace = Duration::from_millis(self.mission.lease_ms + 1_000);
        for (i, r) in self.robots.iter().enumerate() {
            let Some(at) = r.crashed_at else { continue };
            let id = self.robot_id(i);
            if self.now > at + grace
                && self.base.membership(id) != Some(frta_proto::base::Membership::Failed)
            {
                return Err(format!(
                    "{id} was killed at {} ms and is {:?} at the end ({} ms)",
                    at.as_millis(),
                    self.base.membership(id),
                    self.now.as_millis()
                ));
            }
        }
        Ok(())
    }

    fn after_event(&mut self) {
        let seen: Vec<Seen<'_>> = self
            .robots
            .iter()
            .map(|r| Seen {
                machine: &r.machine,
                running: r.proc == Proc::Running,
            })
            .collect();
        self.checks.after_event(&self.base, &seen, self.in_flight);
    }
}

fn deliver(from: Node, to: Node, t: &Transmit) -> Ev {
    Ev::Deliver {
        from,
        to,
        key: t.key.clone(),
        frame: t.frame.clone(),
    }
}

fn slot(n: Node) -> usize {
    match n {
        Node::Base => 0,
        Node::Robot(i) => i + 1,
    }
}

/// Whether zenoh's key expression `sub` (a literal, or a prefix and `/*`) matches `key`.
pub(crate) fn key_matches(sub: &str, key: &str) -> bool {
    match sub.strip_suffix("/*") {
        Some(prefix) => key
            .strip_prefix(prefix)
            .and_then(|rest| rest.strip_prefix('/'))
            .is_some_and(|rest| !rest.is_empty() && !rest.contains('/')),
        None => sub == key,
    }
}
