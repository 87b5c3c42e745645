//! The market protocols' one window on the world: [`Field`].
//!
//! A protocol knows only what it hears. Through a [`Field`] it sees what every robot knows
//! of itself (its position, plan and resource), what is public (the tasks that have arrived
//! and whose deadline has not passed: their places, types and durations; the tick; the base
//! station's notice of failed robots, which the token's base station gets too: Algorithm 2),
//! and what reaches it by radio; it acts by sending messages (each through [`crate::Comm`]:
//! range, loss, acknowledgements and retries, counted, with their bytes when measured) and by
//! a robot taking tasks into its own plan or dropping them. The world's book of claims and
//! its tasks' states are not in it: a protocol keeps its own (the auctioneer's awards,
//! every CBBA robot's consensus table), learns of a completion only from the robot that made
//! it or from messages, and two robots that both take a task both go there (the first to
//! arrive does it; the other's travel is counted as wasted, `wasted_travel`, and the clash in
//! `conflicts`).
//!
//! A protocol that would read the world's claims cannot be written against it: the type has
//! no such method, and its fields are private to this module.
//!
//! ```compile_fail
//! fn peek(field: &frta_sim::market::Field<'_>) -> bool {
//!     field.board().token().claimant(frta_token::TaskId(1)).is_ok() // no such method
//! }
//! ```
//!
//! ```
//! // What a protocol may read: its robots' own state and the public tasks.
//! fn look(field: &frta_sim::market::Field<'_>) -> usize {
//!     (0..field.tasks()).filter(|&k| field.known(k)).count() + field.robots()
//! }
//! ```

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use frta_alloc::{Point, RobotView, TaskView};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::value::{OpenTasks, Valuer};
use crate::visit::Visitor;
use crate::{Comm, RobotState, SimError};

/// A radio node: a robot (its index) or the base station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Node {
    /// Robot `i` (its index in the scenario).
    Robot(usize),
    /// The base station.
    Base,
}

/// A task taken into a robot's plan: the scenario index, its reward (the run's pricing at
/// the decision) and the resource it commits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TakenJob {
    pub(crate) task: usize,
    pub(crate) reward: f64,
    pub(crate) cost: u32,
}

/// Tasks a robot takes, once the message that tells it arrives (`due`); `placed` once they
/// are in its plan (at once when due now).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Take {
    pub(crate) robot: usize,
    pub(crate) due: u32,
    pub(crate) jobs: Vec<TakenJob>,
    pub(crate) placed: bool,
}

/// What a robot learnt by itself since the last round: a task it completed, or found done or
/// being done by another (`by`) when it got there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seen {
    /// The robot.
    pub robot: usize,
    /// The task (scenario index).
    pub task: usize,
    /// Who did it, or is at work on it (the robot itself for its own completion).
    pub by: usize,
    /// Whether it is done (else `by` is at work on it).
    pub done: bool,
}

/// What came of [`Field::take`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Taken {
    /// Taken (or on its way, with its award).
    Yes,
    /// Not: the tick's claims budget is spent.
    OverBudget,
    /// Not: beyond what the robot can still commit (Eq. 7).
    Unaffordable,
}

/// What the world tells the protocols between rounds: the base station's failure notices
/// (Algorithm 2's: the robot, and the tasks it held uncompleted), what each robot saw.
#[derive(Debug, Clone, Default)]
pub(crate) struct News {
    pub(crate) failed: Vec<(usize, Vec<usize>)>,
    pub(crate) seen: Vec<Seen>,
    /// Tasks a robot lost from its plan without doing them (a deadline, a reshuffle).
    pub(crate) dropped: Vec<(usize, usize)>,
}

/// The counts a protocol's actions add up.
#[derive(Debug, Clone, Default)]
pub(crate) struct Tally {
    pub(crate) messages: u64,
    pub(crate) bytes: u64,
    /// Wall time in decisions (choosing, bidding, consensus, solving), ns; encoding for the
    /// byte count is outside it.
    pub(crate) decision_ns: u128,
}

/// What the world lends a [`Field`] for one tick (the world builds it; a protocol sees only
/// the [`Field`]).
pub(crate) struct Parts<'w> {
    pub(crate) tick: u32,
    pub(crate) robots: &'w mut [RobotState],
    pub(crate) tasks: &'w [TaskView],
    pub(crate) known: &'w [bool],
    pub(crate) types: usize,
    pub(crate) comm: Comm,
    pub(crate) base: Point,
    pub(crate) rng: &'w mut ChaCha8Rng,
    pub(crate) tally: &'w mut Tally,
    pub(crate) count_bytes: bool,
    pub(crate) measure: bool,
    pub(crate) budget: Option<u32>,
    pub(crate) takes: &'w mut Vec<Take>,
    pub(crate) drops: &'w mut Vec<(usize, usize)>,
    pub(crate) news: &'w News,
    pub(crate) valuer: &'w Valuer,
    pub(crate) pricer: &'w mut Visitor,
    pub(crate) stop: Option<&'w AtomicBool>,
}

/// The protocols' window on the world for one tick (see the module's notes). What the world
/// lent it is private to this module: a protocol reaches it only through the methods below.
pub struct Field<'w> {
    p: Parts<'w>,
}

impl<'w> Field<'w> {
    /// The field of `p`.
    pub(crate) fn new(p: Parts<'w>) -> Self {
        Field { p }
    }

    /// The tick.
    #[must_use]
    pub fn tick(&self) -> u32 {
        self.p.tick
    }

    /// The number of robots.
    #[must_use]
    pub fn robots(&self) -> usize {
        self.p.robots.len()
    }

    /// The number of tasks (scenario indices `0..tasks()`).
    #[must_use]
    pub fn tasks(&self) -> usize {
        self.p.tasks.len()
    }

    /// Whether task `k` is public now: it has arrived and its deadline has not passed.
    #[must_use]
    pub fn known(&self, k: usize) -> bool {
        self.p.known.get(k).copied().unwrap_or(false)
    }

    /// Robot `i` as it knows itself (position, plan, resource, affinities).
    #[must_use]
    pub fn robot(&self, i: usize) -> RobotView<'_> {
        self.p.robots[i].view(self.p.tasks)
    }

    /// Whether robot `i` can act this tick (alive, resource left): its own state.
    #[must_use]
    pub fn active(&self, i: usize) -> bool {
        self.p.robots[i].active()
    }

    /// Whether robot `i` is alive: its own state (it broadcasts while alive).
    #[must_use]
    pub fn alive(&self, i: usize) -> bool {
        self.p.robots[i].alive
    }

    /// The tasks of robot `i`'s plan (under way first, then scheduled), scenario indices.
    pub fn plan(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        let r = &self.p.robots[i];
        r.current
            .map(|(j, _)| j.task)
            .into_iter()
            .chain(r.schedule.iter().map(|j| j.task))
    }

    /// Whether robot `i` has started towards task `k` (it is under way).
    #[must_use]
    pub fn under_way(&self, i: usize, k: usize) -> bool {
        self.p.robots[i].current.is_some_and(|(j, _)| j.task == k)
    }

    /// The public tasks `index` (scenario indices, in this order) as an offer.
    #[must_use]
    pub fn offer(&self, index: Vec<usize>) -> OpenTasks {
        OpenTasks::new(self.p.tasks, index, self.p.types)
    }

    /// The valuation every protocol uses.
    #[must_use]
    pub fn valuer(&self) -> &'w Valuer {
        self.p.valuer
    }

    /// The base station's failure notices since the last tick: the robot and the tasks it
    /// held uncompleted (what Algorithm 2 releases; the token's base station hears the same).
    #[must_use]
    pub fn failures(&self) -> &[(usize, Vec<usize>)] {
        &self.p.news.failed
    }

    /// What robots saw for themselves since the last tick.
    #[must_use]
    pub fn seen(&self) -> &[Seen] {
        &self.p.news.seen
    }

    /// Tasks robots lost from their plans without doing them since the last tick.
    #[must_use]
    pub fn dropped(&self) -> &[(usize, usize)] {
        &self.p.news.dropped
    }

    /// Claims left in this tick's budget (`None`: no budget).
    #[must_use]
    pub fn budget_left(&self) -> Option<u32> {
        self.p.budget
    }

    /// Where node `n` is.
    fn at(&self, n: Node) -> Point {
        match n {
            Node::Robot(i) => Point::from(self.p.robots[i].position),
            Node::Base => self.p.base,
        }
    }

    /// Whether `a` reaches `b`: within the robots' range between robots, the base
    /// station's with it.
    #[must_use]
    pub fn reaches(&self, a: Node, b: Node) -> bool {
        let range = if a == Node::Base || b == Node::Base {
            self.p.comm.base_range
        } else {
            self.p.comm.range
        };
        range.is_none_or(|r| self.at(a).distance(self.at(b)) <= r)
    }

    /// The bytes of `body`'s frame, when counted (0 otherwise).
    fn frame_bytes<T: Serialize + ?Sized>(&self, body: &T) -> Result<u64, SimError> {
        if !self.p.count_bytes {
            return Ok(0);
        }
        frta_token::wire::frame_len(body, true)
            .map(|n| n as u64)
            .map_err(|e| SimError::InvalidParameter {
                name: "message",
                reason: e.to_string(),
            })
    }

    /// `body` sent from `from` to `to` with acknowledgements and retries
    /// ([`Comm`]'s one rule of time): every transmission counted; `Some(delay)`, the ticks
    /// after which `to` has it, or `None` when it never arrives (out of reach: nothing is
    /// sent; or lost `max_attempts` times).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] if `body` cannot be encoded.
    pub fn unicast<T: Serialize>(
        &mut self,
        from: Node,
        to: Node,
        body: &T,
    ) -> Result<Option<u32>, SimError> {
        if !self.reaches(from, to) {
            return Ok(None);
        }
        let sent = self.p.comm.send(self.p.rng);
        let bytes = self.frame_bytes(body)?;
        let sends = 1 + sent.extra;
        self.p.tally.messages += sends;
        self.p.tally.bytes += sends * bytes;
        Ok(sent.delay)
    }

    /// `body` broadcast once by `from`: one transmission, counted.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] if `body` cannot be encoded.
    pub fn broadcast<T: Serialize + ?Sized>(&mut self, body: &T) -> Result<(), SimError> {
        let bytes = self.frame_bytes(body)?;
        self.p.tally.messages += 1;
        self.p.tally.bytes += bytes;
        Ok(())
    }

    /// Whether `to` hears a broadcast of `from`: in reach, and its copy not lost (one draw of
    /// the protocols' stream when the radio loses).
    pub fn hears(&mut self, from: Node, to: Node) -> bool {
        if !self.reaches(from, to) {
            return false;
        }
        let loss = self.p.comm.loss;
        !(loss > 0.0 && frta_rng::uniform01(self.p.rng) < loss)
    }

    /// Runs `decide` and counts its wall time as the protocol's decisions (when the run
    /// measures it).
    pub fn timed<R>(&mut self, decide: impl FnOnce(&Self) -> R) -> R {
        let started = self.p.measure.then(Instant::now);
        let r = decide(self);
        if let Some(s) = started {
            self.p.tally.decision_ns += s.elapsed().as_nanos();
        }
        r
    }

    /// The wall time since `started` counted as the protocol's decisions (when the run
    /// measures it): for a decision that needs the field while it runs.
    pub fn add_decision_time(&mut self, started: Instant) {
        if self.p.measure {
            self.p.tally.decision_ns += started.elapsed().as_nanos();
        }
    }

    /// [`SimError::Cancelled`] once the run was told to stop ([`crate::World::stop_when`]).
    ///
    /// # Errors
    /// As said.
    pub fn check_stop(&self) -> Result<(), SimError> {
        if self.stopped() {
            return Err(cancelled());
        }
        Ok(())
    }

    /// Whether the run was told to stop.
    #[must_use]
    pub fn stopped(&self) -> bool {
        self.p.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }

    /// Robot `i` takes the offered tasks at `picks` (positions into `open`, in the order it
    /// will do them) once `delay` ticks have passed (0: now, before this tick's motion):
    /// each priced on the run's reward reading over `open`, its resource committed. Nothing
    /// is taken when they do not fit in this tick's budget, or in what the robot can still
    /// commit from where its plan leaves it now (Eq. 7).
    ///
    /// # Errors
    /// [`SimError::Alloc`] if a valuation fails.
    pub fn take(
        &mut self,
        i: usize,
        open: &OpenTasks,
        picks: &[usize],
        delay: u32,
    ) -> Result<Taken, SimError> {
        let n = picks.len() as u32;
        if self.p.budget.is_some_and(|b| b < n) {
            return Ok(Taken::OverBudget);
        }
        let robot = self.p.robots[i].view(self.p.tasks);
        let selection = super::chain(self.p.valuer, open, &robot, picks)?;
        let cost: u64 = selection.picks.iter().map(|p| u64::from(p.cost)).sum();
        if cost > u64::from(robot.available) {
            return Ok(Taken::Unaffordable);
        }
        if let Some(b) = &mut self.p.budget {
            *b -= n;
        }
        let rewards = self.p.pricer.price(&robot, open.views(), &selection)?;
        let jobs = picks
            .iter()
            .zip(&selection.picks)
            .zip(rewards)
            .map(|((&p, pick), &reward)| TakenJob {
                task: open.indices()[p],
                reward,
                cost: pick.cost,
            })
            .collect();
        let mut take = Take {
            robot: i,
            due: self.p.tick.saturating_add(delay),
            jobs,
            placed: false,
        };
        if delay == 0 {
            place(&mut self.p.robots[i], &mut take);
        }
        self.p.takes.push(take);
        Ok(Taken::Yes)
    }

    /// Whether robot `i` is executing task `k` (it is there).
    #[must_use]
    pub fn executing(&self, i: usize, k: usize) -> bool {
        self.p.robots[i]
            .current
            .is_some_and(|(j, p)| j.task == k && matches!(p, crate::Phase::Executing(_)))
    }

    /// Robot `i` drops task `k` from its plan (it learnt that another does it), unless it is
    /// executing it; travel towards it so far is wasted.
    pub fn drop_job(&mut self, i: usize, k: usize) {
        self.p.drops.push((i, k));
    }
}

/// `take`'s jobs into its robot's plan.
pub(crate) fn place(robot: &mut RobotState, take: &mut Take) {
    for j in &take.jobs {
        robot.take(crate::Job {
            task: j.task,
            capability: j.reward,
            cost: j.cost,
        });
    }
    take.placed = true;
}

/// The world's error once stopped: its one run, unfinished.
pub(crate) fn cancelled() -> SimError {
    SimError::Cancelled { done: 0, total: 1 }
}
