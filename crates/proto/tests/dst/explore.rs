//! An exhaustive check of a small team: two robots, one base station, three tasks, the real
//! state machines, free-running. Every reachable state within the bounds is visited (a
//! depth-first search over copies of the whole system, states merged by their digest), and
//! the simulation test's checks hold in each.
//!
//! The model: one clock; the nodes' timers fire in time order (the clock moves only when no
//! frame is in flight: every frame is delivered, lost or duplicated before the next timer);
//! between timers, the frames in flight are delivered in every order; any frame may be lost
//! ([`Bounds::drops`] in all) or duplicated ([`Bounds::dups`]); a robot may crash
//! ([`Bounds::crashes`]), its loss then seen by the base station at any later point. A
//! resend needs a lost frame, so there are at most [`Bounds::drops`] resends of any frame; a
//! crash is the only failure, so there are at most two epochs with one.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::Duration;

use frta_proto::Broken;
use frta_proto::base::BaseMachine;
use frta_proto::body::SimBody;
use frta_proto::mission::{CheckedMission, Mission};
use frta_proto::robot::RobotMachine;

use crate::checks::{Checks, Seen};
use crate::schedule::Node;

/// The search's bounds.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    /// Frames lost, in all.
    pub(crate) drops: u8,
    /// Frames duplicated, in all.
    pub(crate) dups: u8,
    /// Robots crashed, in all.
    pub(crate) crashes: u8,
}
/// The mission's length, ticks.
pub(crate) const MISSION_TICKS: u32 = 6;
/// A search that visits more states than this has bounds too loose for a test.
pub(crate) const MAX_STATES: usize = 3_000_000;

/// Something on its way.
#[derive(Clone, Debug, Hash, PartialEq, Eq, PartialOrd, Ord)]
enum Flight {
    Frame {
        to: Node,
        key: Arc<str>,
        frame: Arc<[u8]>,
    },
    /// The base station sees a crashed robot's liveliness go.
    Lost(usize),
}

/// The whole system.
#[derive(Clone)]
struct Sys<'a> {
    base: BaseMachine<'a>,
    robots: Vec<RobotMachine<SimBody>>,
    gone: Vec<bool>,
    now: Duration,
    flight: Vec<Flight>,
    drops: u8,
    dups: u8,
    crashes: u8,
    checks: Checks,
    subscriptions: Arc<Vec<(Node, Vec<String>)>>,
    bounds: Bounds,
}

/// What the search found.
#[derive(Debug)]
pub(crate) struct Explored {
    pub(crate) states: usize,
    pub(crate) transitions: u64,
    pub(crate) ended: u64,
    pub(crate) deepest: usize,
    pub(crate) violation: Option<String>,
}

/// The small team's mission: instance 1's first two robots and three tasks, moved close.
pub(crate) fn small_mission() -> Mission {
    let mut scenario = frta_sim::Scenario::paper_instance(1).expect("instance 1");
    scenario.robots.truncate(2);
    scenario.tasks.truncate(3);
    scenario.mission_ticks = MISSION_TICKS;
    scenario.world = frta_sim::WorldSize {
        width: 12.0,
        height: 12.0,
    };
    for (r, (x, y)) in scenario.robots.iter_mut().zip([(2.0, 2.0), (9.0, 9.0)]) {
        (r.x, r.y) = (x, y);
    }
    for (t, (x, y)) in scenario
        .tasks
        .iter_mut()
        .zip([(3.0, 2.0), (9.0, 8.0), (5.0, 5.0)])
    {
        (t.x, t.y, t.execution_ticks) = (x, y, 1);
    }
    let mut s = crate::schedule::Schedule::generate(0);
    (s.lockstep, s.keyed, s.lease_ms, s.ack_timeout_ms, s.tick_ms) = (false, true, 60_000, 50, 20);
    crate::net::mission_for(
        &s,
        &scenario,
        frta_sim::SimConfig::static_scenario(),
        "FRTA",
    )
}

/// Every reachable state of the small team of `mission`.
pub(crate) fn explore(mission: &Mission, bounds: Bounds, broken: Broken) -> Explored {
    let checked = mission
        .check(Some(crate::net::mission_key(mission)))
        .expect("the small mission");
    let mut sys = start(mission, &checked, bounds, broken);
    let mut out = Explored {
        states: 0,
        transitions: 0,
        ended: 0,
        deepest: 0,
        violation: None,
    };
    sys.check();
    let mut seen: HashSet<u64> = HashSet::new();
    seen.insert(sys.digest());
    let mut stack = vec![(sys, 0usize)];
    while let Some((sys, depth)) = stack.pop() {
        out.states += 1;
        out.deepest = out.deepest.max(depth);
        if out.states > MAX_STATES {
            out.violation = Some(format!(
                "more than {MAX_STATES} states: the bounds are too loose"
            ));
            return out;
        }
        if sys.finished() {
            out.ended += 1;
            continue;
        }
        for next in sys.successors() {
            out.transitions += 1;
            if let Some(v) = next.checks.violation.clone() {
                out.violation = Some(format!("at depth {}: {v}", depth + 1));
                return out;
            }
            if seen.insert(next.digest()) {
                stack.push((next, depth + 1));
            }
        }
    }
    out
}

fn start<'a>(
    mission: &'a Mission,
    checked: &'a CheckedMission<'a>,
    bounds: Bounds,
    broken: Broken,
) -> Sys<'a> {
    let (base, robots) = crate::net::machines(mission, checked, broken).expect("the small team");
    let subscriptions = crate::net::subscriptions(&base, robots.iter());
    let n = robots.len();
    let mut sys = Sys {
        base,
        robots,
        gone: vec![false; n],
        now: Duration::ZERO,
        flight: Vec::new(),
        drops: 0,
        dups: 0,
        crashes: 0,
        checks: Checks::new(n, false),
        subscriptions: Arc::new(subscriptions),
        bounds,
    };
    for i in 0..n {
        let id = sys.robots[i].id();
        sys.base
            .handle_alive(Duration::ZERO, id, true)
            .expect("alive");
    }
    sys.flush(Node::Base);
    sys
}

impl Sys<'_> {
    fn finished(&self) -> bool {
        self.base.is_done()
            && self
                .robots
                .iter()
                .zip(&self.gone)
                .all(|(r, &g)| g || r.end().is_some())
    }

    fn digest(&self) -> u64 {
        use std::hash::{DefaultHasher, Hash, Hasher};
        let mut h = DefaultHasher::new();
        self.base.state_digest().hash(&mut h);
        for r in &self.robots {
            r.state_digest().hash(&mut h);
        }
        let mut flight = self.flight.clone();
        flight.sort();
        (
            &self.gone,
            self.now,
            flight,
            self.drops,
            self.dups,
            self.crashes,
        )
            .hash(&mut h);
        format!("{:?}", self.checks).hash(&mut h);
        h.finish()
    }

    /// Every state one step away.
    fn successors(&self) -> Vec<Self> {
        let mut out = Vec::new();
        for i in 0..self.flight.len() {
            let mut next = self.clone();
            let f = next.flight.remove(i);
            next.deliver(f);
            out.push(next);
            let droppable = matches!(self.flight[i], Flight::Frame { .. });
            if droppable && self.drops < self.bounds.drops {
                let mut next = self.clone();
                next.flight.remove(i);
                next.drops += 1;
                next.check();
                out.push(next);
            }
            if droppable && self.dups < self.bounds.dups {
                let mut next = self.clone();
                next.flight.push(self.flight[i].clone());
                next.dups += 1;
                out.push(next);
            }
        }
        if self.crashes < self.bounds.crashes && !self.base.is_done() {
            for r in (0..self.robots.len()).filter(|&r| !self.gone[r]) {
                let mut next = self.clone();
                next.gone[r] = true;
                next.crashes += 1;
                next.flight.push(Flight::Lost(r));
                next.check();
                out.push(next);
            }
        }
        if self.flight.is_empty()
            && let Some(next) = self.advanced()
        {
            out.push(next);
        }
        out
    }

    /// The clock moved to the next timer; every node's timers due then fired.
    fn advanced(&self) -> Option<Self> {
        let mut next = self.clone();
        let mut at = next.base.poll_timeout();
        for (r, &g) in next.robots.iter().zip(&next.gone) {
            if let Some(t) = r.poll_timeout().filter(|_| !g) {
                at = Some(at.map_or(t, |a| a.min(t)));
            }
        }
        let at = at?;
        next.now = next.now.max(at);
        let now = next.now;
        if next.base.poll_timeout().is_some_and(|t| t <= now) {
            let e = next.base.handle_timeout(now).err();
            next.fail_on(e, Node::Base);
            next.flush(Node::Base);
        }
        for i in 0..next.robots.len() {
            if !next.gone[i] && next.robots[i].poll_timeout().is_some_and(|t| t <= now) {
                let e = next.robots[i].handle_timeout(now).err();
                next.fail_on(e, Node::Robot(i));
                next.flush(Node::Robot(i));
            }
        }
        next.check();
        Some(next)
    }

    fn fail_on(&mut self, e: Option<frta_proto::ProtoError>, node: Node) {
        if let Some(e) = e {
            self.checks.violation = Some(format!("{node:?} failed: {e}"));
        }
    }

    fn deliver(&mut self, f: Flight) {
        let now = self.now;
        match f {
            Flight::Lost(r) => {
                let id = self.robots[r].id();
                let e = self.base.handle_alive(now, id, false).err();
                self.fail_on(e, Node::Base);
                self.flush(Node::Base);
            }
            Flight::Frame { to, key, frame } => {
                let e = match to {
                    Node::Base => self.base.handle_frame(now, &key, &frame).err(),
                    Node::Robot(i) if !self.gone[i] => {
                        self.robots[i].handle_frame(now, &key, &frame).err()
                    }
                    Node::Robot(_) => None,
                };
                self.fail_on(e, to);
                self.flush(to);
            }
        }
        self.check();
    }

    fn flush(&mut self, node: Node) {
        loop {
            let t = match node {
                Node::Base => self.base.poll_transmit(),
                Node::Robot(i) => self.robots[i].poll_transmit(),
            };
            let Some(t) = t else { break };
            let key: Arc<str> = t.key.as_str().into();
            let frame: Arc<[u8]> = t.frame.into();
            let subs = self.subscriptions.clone();
            for (to, keys) in subs.iter() {
                if keys.iter().any(|s| crate::net::key_matches(s, &key)) {
                    self.flight.push(Flight::Frame {
                        to: *to,
                        key: key.clone(),
                        frame: frame.clone(),
                    });
                }
            }
        }
        if node == Node::Base {
            // A kill or a pause the plan asks for: this plan has none.
            while self.base.poll_signal().is_some() {}
        }
    }

    fn check(&mut self) {
        let seen: Vec<Seen<'_>> = self
            .robots
            .iter()
            .zip(&self.gone)
            .map(|(machine, &g)| Seen {
                machine,
                running: !g && machine.end().is_none(),
            })
            .collect();
        let in_flight = self
            .flight
            .iter()
            .filter(|f| matches!(f, Flight::Frame { .. }))
            .count();
        self.checks.after_event(&self.base, &seen, in_flight);
    }
}
