//! The world's side of the market protocols ([`crate::market`]), in place of the visits: it
//! lends the protocol a [`Field`] for the tick, then keeps the referee's records of what the
//! robots took (the world's book and ledger, which no protocol reads), delivers the awards
//! that arrive late, tells the protocols what robots saw for themselves, and settles two
//! robots that went for one task (the first to get there does it; the other's travel
//! towards it is wasted).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use frta_alloc::Point;

use crate::market::book::Book;
use crate::market::consensus::{Rule, Team};
use crate::market::field::{self, News, Parts, Take, Tally};
use crate::market::planner::Planner;
use crate::market::value::Valuer;
use crate::market::{Coordination, Field, Seen};
use crate::{Phase, SimError, TaskStatus, World};

/// The protocol's own state.
#[derive(Debug, Clone)]
enum Protocol {
    Auction { book: Book, rounds: u32 },
    Cbba { team: Box<Team>, rule: Rule },
    Planner(Box<Planner>),
}

/// The market protocols' state in a world, and their counts.
#[derive(Debug, Clone)]
pub(crate) struct Market {
    valuer: Valuer,
    protocol: Protocol,
    tally: Tally,
    /// What the protocols are told at their next tick.
    news: News,
    /// Takes on their way (their award needs retries).
    pending: Vec<Take>,
    /// Per robot: the task under way and the distance it had travelled when it started it.
    started: Vec<Option<(usize, f64)>>,
    /// Public tasks (arrived, not past their deadline), rebuilt each tick.
    known: Vec<bool>,
    /// Travel towards tasks another robot did, and the times it happened.
    pub(crate) wasted_travel: f64,
    pub(crate) conflicts: u64,
    /// Set from elsewhere to stop the run within its tick ([`World::stop_when`]).
    stop: Option<Arc<AtomicBool>>,
}

impl Market {
    /// The state for `config`'s protocol (`None` for the token).
    pub(crate) fn new(
        config: &crate::SimConfig,
        robots: usize,
        tasks: usize,
    ) -> Option<Box<Market>> {
        let protocol = match config.coordination {
            Coordination::Token => return None,
            Coordination::Auction { rounds_per_tick } => Protocol::Auction {
                book: Book::new(tasks),
                rounds: rounds_per_tick,
            },
            Coordination::Cbba {
                rounds_per_tick,
                bundle,
                agree_rounds,
                stale_after,
            } => Protocol::Cbba {
                team: Box::new(Team::new(robots, tasks)),
                rule: Rule {
                    rounds: rounds_per_tick,
                    bundle,
                    agree_rounds,
                    stale_after,
                },
            },
            Coordination::Assignment => Protocol::Planner(Box::new(Planner::new(robots, tasks))),
        };
        Some(Box::new(Market {
            valuer: Valuer::new(config.valuation, config.cost),
            protocol,
            tally: Tally::default(),
            news: News::default(),
            pending: Vec::new(),
            started: vec![None; robots],
            known: vec![false; tasks],
            wasted_travel: 0.0,
            conflicts: 0,
            stop: None,
        }))
    }

    /// Transmissions so far.
    pub(crate) fn messages(&self) -> u64 {
        self.tally.messages
    }

    /// Their bytes (when counted).
    pub(crate) fn bytes(&self) -> u64 {
        self.tally.bytes
    }

    /// Wall time in the protocol's decisions, ns.
    pub(crate) fn runtime_ns(&self) -> u128 {
        self.tally.decision_ns
    }
}

impl World<'_> {
    /// Stops the run from elsewhere: once `flag` is set, a market protocol's phase ends its
    /// tick with [`SimError::Cancelled`] (checked between robots and rounds; for long runs on
    /// large worlds, with a time limit). The token's phases finish their tick.
    pub fn stop_when(&mut self, flag: Arc<AtomicBool>) {
        if let Some(m) = &mut self.market {
            m.stop = Some(flag);
        }
    }

    /// The base station's place ([`crate::Scenario::base_position`]).
    pub(super) fn base_position(&self) -> Point {
        self.scenario.base_position()
    }

    /// The claims this tick may make under the budget (`None`: no budget): this world's
    /// share when it is one region of a scale-out run ([`field_share`]).
    pub(super) fn tick_budget(&self) -> Option<u32> {
        self.config
            .claims_per_tick
            .map(|b| field_share(b, self.tick, self.region))
    }

    /// The tick's rounds of the run's market protocol; the tasks claimed.
    pub(super) fn market_phase(&mut self) -> Result<usize, SimError> {
        let Some(mut m) = self.market.take() else {
            return Ok(0);
        };
        let claimed = self.market_tick(&mut m);
        self.market = Some(m);
        claimed
    }

    fn market_tick(&mut self, m: &mut Market) -> Result<usize, SimError> {
        for (k, s) in self.ledger.status().iter().enumerate() {
            m.known[k] = !matches!(s, TaskStatus::Pending | TaskStatus::Missed { .. });
        }
        self.deliver(m)?;
        let (mut takes, mut drops) = (Vec::new(), Vec::new());
        let (budget, base) = (self.tick_budget(), self.base_position());
        let parts = Parts {
            tick: self.tick,
            robots: &mut self.robots,
            tasks: &self.tasks,
            known: &m.known,
            types: self.scenario.affinity.target_types(),
            comm: self.config.comm,
            base,
            rng: &mut self.streams.market,
            tally: &mut m.tally,
            count_bytes: self.config.count_bytes,
            measure: self.config.measure_runtime,
            budget,
            takes: &mut takes,
            drops: &mut drops,
            news: &m.news,
            valuer: &m.valuer,
            pricer: &mut self.visitor,
            stop: m.stop.as_deref(),
        };
        let mut field = Field::new(parts);
        let claimed = match &mut m.protocol {
            Protocol::Auction { book, rounds } => {
                crate::market::auction::run(&mut field, book, *rounds)
            }
            Protocol::Cbba { team, rule } => team.run(&mut field, *rule),
            Protocol::Planner(p) => p.run(&mut field),
        }?;
        m.news = News::default();
        for take in takes {
            if take.placed {
                self.record_take(&take);
            } else {
                m.pending.push(take);
            }
        }
        for (i, k) in drops {
            self.abandon(m, i, k, None)?;
        }
        Ok(claimed)
    }

    /// The takes whose award arrives now, placed in their robots' plans (a robot that has
    /// failed meanwhile takes nothing: its base station's notice named them).
    fn deliver(&mut self, m: &mut Market) -> Result<(), SimError> {
        let now = self.tick;
        let (due, later): (Vec<Take>, Vec<Take>) = m.pending.drain(..).partition(|t| t.due <= now);
        m.pending = later;
        for mut take in due {
            let i = take.robot;
            if !self.robots[i].alive {
                continue;
            }
            // The robot takes what it can still afford from where its plan now leaves it
            // (Eq. 7); it refuses the rest, one message to the base station each.
            let mut refused = Vec::new();
            take.jobs.retain_mut(|j| {
                let r = &self.robots[i];
                let t = &self.tasks[j.task];
                let missed = matches!(self.ledger.status()[j.task], TaskStatus::Missed { .. });
                let cost = self.config.cost.cost(
                    r.planned_position(&self.tasks),
                    t.position,
                    r.busy(),
                    r.speed,
                    t.execution_ticks,
                );
                if missed || cost > r.available() {
                    refused.push(j.task);
                    return false;
                }
                j.cost = cost;
                true
            });
            for k in refused {
                m.tally.messages += 1;
                m.news.dropped.push((i, k));
            }
            field::place(&mut self.robots[i], &mut take);
            self.record_take(&take);
        }
        Ok(())
    }

    /// The referee's record of a take: each task claimed in the world's book and ledger when
    /// nobody holds it there (a second robot on a task is recorded only in its own plan).
    fn record_take(&mut self, take: &Take) {
        for j in &take.jobs {
            if self.ledger.status()[j.task] == TaskStatus::Open
                && self
                    .board
                    .award(self.robots[take.robot].id, &[self.tasks[j.task].id])
                    .is_ok()
            {
                self.ledger.claim(j.task, take.robot, j.reward, self.tick);
            }
        }
    }

    /// Robot `i` leaves task `k` undone because another does it (`by`, when it saw it there;
    /// `None` when the protocol told it): its travel towards it is wasted, the clash counted,
    /// and the referee's claim passed to a robot that still has the task in its plan.
    fn abandon(
        &mut self,
        m: &mut Market,
        i: usize,
        k: usize,
        by: Option<usize>,
    ) -> Result<(), SimError> {
        let r = &mut self.robots[i];
        let under_way = r.current.is_some_and(|(j, _)| j.task == k);
        let planned = under_way || r.schedule.iter().any(|j| j.task == k);
        if !planned {
            return Ok(());
        }
        if under_way && let Some((_, from)) = m.started[i] {
            m.wasted_travel += r.travelled - from;
        }
        r.drop_task(k);
        m.conflicts += 1;
        if let Some(by) = by {
            m.news.seen.push(Seen {
                robot: i,
                task: k,
                by,
                done: matches!(self.ledger.status()[k], TaskStatus::Completed { .. }),
            });
        }
        if let TaskStatus::Claimed { robot, .. } = self.ledger.status()[k]
            && robot == i
        {
            self.pass_claim(k)?;
        }
        Ok(())
    }

    /// Task `k`'s referee claim passed to the first robot that has it in its plan, or
    /// released in the book when none has.
    fn pass_claim(&mut self, k: usize) -> Result<(), SimError> {
        let id = self.tasks[k].id;
        self.board.release_task(id)?;
        self.ledger.unclaim(k);
        let holder = self.robots.iter().position(|r| {
            r.alive
                && (r.current.is_some_and(|(j, _)| j.task == k)
                    || r.schedule.iter().any(|j| j.task == k))
        });
        if let Some(h) = holder {
            let capability = self.robots[h]
                .current
                .map(|(j, _)| j)
                .into_iter()
                .chain(self.robots[h].schedule.iter().copied())
                .find(|j| j.task == k)
                .map_or(0.0, |j| j.capability);
            self.board.award(self.robots[h].id, &[id])?;
            self.ledger.claim(k, h, capability, self.tick);
        }
        Ok(())
    }

    /// Under a market protocol, what robot `i`'s tick of motion (its job `before` it, under
    /// way) came to: a job started is timed from here; arriving where another robot is at
    /// work on the task, or at a task done, it leaves it; a completion, told to the robot's
    /// protocol. Returns whether `job` (what the robot completed) counts as a completion.
    pub(super) fn market_motion(
        &mut self,
        i: usize,
        before: Option<(usize, Phase)>,
        job: Option<crate::Job>,
    ) -> Result<bool, SimError> {
        let Some(mut m) = self.market.take() else {
            return Ok(job.is_some());
        };
        let counted = self.settle_motion(&mut m, i, before, job);
        self.market = Some(m);
        counted
    }

    fn settle_motion(
        &mut self,
        m: &mut Market,
        i: usize,
        before: Option<(usize, Phase)>,
        job: Option<crate::Job>,
    ) -> Result<bool, SimError> {
        let now = self.robots[i].current.map(|(j, p)| (j.task, p));
        if let Some((k, _)) = now
            && before.map(|b| b.0) != Some(k)
        {
            m.started[i] = Some((k, self.robots[i].travelled));
        }
        if let Some(j) = job {
            return self.market_completion(m, i, j);
        }
        // Just arrived: is somebody else at work on it, or is it done?
        if let (Some((k, Phase::Executing(_))), Some((_, Phase::Moving))) = (now, before) {
            let other = (0..self.robots.len()).find(|&o| {
                o != i
                    && self.robots[o]
                        .current
                        .is_some_and(|(j, p)| j.task == k && matches!(p, Phase::Executing(_)))
            });
            let done_by = match self.ledger.status()[k] {
                TaskStatus::Completed { robot, .. } => Some(robot),
                _ => other,
            };
            if let Some(by) = done_by {
                self.abandon(m, i, k, Some(by))?;
            }
        }
        Ok(false)
    }

    /// Robot `i` finished job `j`: the referee's completion if it is the first; a clash
    /// (wasted travel) if another did it before. Whether it counts.
    fn market_completion(
        &mut self,
        m: &mut Market,
        i: usize,
        j: crate::Job,
    ) -> Result<bool, SimError> {
        let k = j.task;
        match self.ledger.status()[k] {
            TaskStatus::Completed { robot, .. } => {
                if let Some((_, from)) = m.started[i] {
                    m.wasted_travel += self.robots[i].travelled - from;
                }
                m.conflicts += 1;
                m.news.seen.push(Seen {
                    robot: i,
                    task: k,
                    by: robot,
                    done: true,
                });
                return Ok(false);
            }
            TaskStatus::Open => {
                self.board.award(self.robots[i].id, &[self.tasks[k].id])?;
                self.ledger.claim(k, i, j.capability, self.tick);
            }
            TaskStatus::Claimed { robot, .. } if robot != i => {
                self.ledger.reassign(k, i, j.capability);
            }
            _ => {}
        }
        m.news.seen.push(Seen {
            robot: i,
            task: k,
            by: i,
            done: true,
        });
        Ok(true)
    }

    /// The base station's notice of robot `i`'s failure, with the tasks Algorithm 2
    /// released; its awards still on their way go with them.
    pub(super) fn market_failure(&mut self, i: usize, released: &[frta_token::TaskId]) {
        let Some(m) = &mut self.market else { return };
        let mut tasks: Vec<usize> = released.iter().filter_map(|&t| self.ids.get(t)).collect();
        for take in m.pending.iter().filter(|t| t.robot == i) {
            tasks.extend(take.jobs.iter().map(|j| j.task));
        }
        m.pending.retain(|t| t.robot != i);
        m.news.failed.push((i, tasks));
    }

    /// Robot `i` lost task `k` from its plan without doing it (a reshuffle): its protocol is
    /// told.
    pub(super) fn market_dropped(&mut self, i: usize, k: usize) {
        if let Some(m) = &mut self.market {
            m.news.dropped.push((i, k));
        }
    }
}

/// This tick's share of a budget of `b` claims for region `k` of `n` (`share`; `None`: the
/// whole world): the claims dealt round robin, starting at a region that moves on each tick,
/// so that every region gets its part over time and the regions' sum is `b`.
pub(crate) fn field_share(b: u32, tick: u32, share: Option<(usize, usize)>) -> u32 {
    let Some((k, n)) = share else { return b };
    let n = n.max(1) as u64;
    let start = (u64::from(tick) * u64::from(b)) % n;
    let k = k as u64;
    // Claims j in 0..b with (start + j) % n == k.
    let first = (k + n - start) % n;
    if u64::from(b) <= first {
        0
    } else {
        (((u64::from(b) - 1 - first) / n) + 1) as u32
    }
}
