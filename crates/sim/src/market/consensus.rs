//! CBBA's rounds among the robots of a world ([`super::Coordination::Cbba`]), each robot
//! knowing only its own consensus table ([`super::cbba::Agent`]) and what it hears.
//!
//! A robot offers itself the public tasks it does not know done and nobody it knows of has
//! committed to; builds its bundle over them; broadcasts its table (the tasks it speaks of:
//! every public task it does not know done, its commitments included, and the tasks it knows
//! done); applies what it hears from the robots in range; and commits (takes its path into
//! its plan) once its bundle has stayed the same for `agree_rounds` rounds. A robot that
//! learns that a task of its plan is done, or won by another's commitment, drops it (unless
//! it is already executing it). Robots not heard of for `stale_after` rounds are forgotten,
//! by each robot's own count of rounds.

use super::Node;
use super::cbba::{self, Agent, COMMITTED_BID};
use super::field::{Field, Taken};
use super::value::{NearestBidder, OpenTasks};
use crate::SimError;

/// CBBA's settings.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rule {
    pub(crate) rounds: u32,
    pub(crate) bundle: usize,
    pub(crate) agree_rounds: u32,
    pub(crate) stale_after: u32,
}

/// The team's CBBA state: every robot's table and offer, and the rounds held.
#[derive(Debug, Clone)]
pub(crate) struct Team {
    agents: Vec<Agent>,
    inbox: Vec<cbba::Message>,
    /// Per robot: the tasks it offers itself (scenario indices) and their offer.
    offers: Vec<(Vec<usize>, OpenTasks)>,
    /// Rounds held so far: the robots' clock.
    round: u64,
}

impl Team {
    /// `robots` robots over `tasks` tasks, knowing nothing yet.
    pub(crate) fn new(robots: usize, tasks: usize) -> Self {
        Team {
            agents: (0..robots).map(|i| Agent::new(i, tasks, robots)).collect(),
            inbox: vec![cbba::Message::default(); robots],
            offers: vec![(Vec::new(), OpenTasks::default()); robots],
            round: 0,
        }
    }

    /// This tick's rounds. Returns the tasks committed.
    pub(crate) fn run(&mut self, field: &mut Field<'_>, rule: Rule) -> Result<usize, SimError> {
        self.learn(field);
        let mut claimed = 0;
        for _ in 0..rule.rounds {
            self.round += 1;
            self.bundles(field, rule)?;
            // Nobody bids on anything: nothing to agree on (a silent round).
            if (0..field.robots()).all(|i| !field.active(i) || self.agents[i].bundle().is_empty()) {
                break;
            }
            self.consensus(field)?;
            self.settle(field);
            claimed += self.commits(field, rule)?;
        }
        Ok(claimed)
    }

    /// What robots saw for themselves since the last tick.
    fn learn(&mut self, field: &Field<'_>) {
        for s in field.seen() {
            if s.done {
                self.agents[s.robot].learn_done(s.task);
            } else {
                self.agents[s.robot].learn_taken(s.task, s.by as u32, self.round);
            }
        }
        for &(robot, k) in field.dropped() {
            self.agents[robot].forget(k);
        }
    }

    /// Whether robot `i` offers itself task `k`.
    fn offered(&self, field: &Field<'_>, i: usize, k: usize) -> bool {
        let a = &self.agents[i];
        field.known(k) && !a.is_done(k) && a.belief(k).is_some_and(|(_, y)| y < COMMITTED_BID)
    }

    /// Phase 1 for every active robot, over its own offer.
    fn bundles(&mut self, field: &mut Field<'_>, rule: Rule) -> Result<(), SimError> {
        let now = self.round;
        for i in 0..field.robots() {
            field.check_stop()?;
            if !field.active(i) {
                continue;
            }
            let index: Vec<usize> = (0..field.tasks())
                .filter(|&k| self.offered(field, i, k))
                .collect();
            if self.offers[i].0 != index {
                self.offers[i].1 = field.offer(index.clone());
                self.offers[i].0 = index;
            }
            let (agent, offer) = (&mut self.agents[i], &self.offers[i]);
            agent.drop_unavailable(|t| offer.0.binary_search(&(t as usize)).is_ok());
            agent.age_out(now, u64::from(rule.stale_after));
            let error = field.timed(|f| {
                let robot = f.robot(i);
                let mut bidder = NearestBidder::new(f.valuer(), &offer.1, &robot);
                agent.build(rule.bundle, &mut bidder);
                bidder.take_error()
            });
            if let Some(e) = error {
                return Err(e.into());
            }
        }
        Ok(())
    }

    /// Phase 2: every alive robot broadcasts; each hears those in range whose copy is not
    /// lost (in robot order), then releases what it was outbid on.
    ///
    /// A receiver applies the decision table only where it and the sender may hold
    /// different beliefs: the tasks where the sender's message departs from the round's
    /// reference belief (the most common among the messages), and those where the receiver's
    /// own table departs from it (kept up to date as the table changes). Everywhere else both
    /// hold the reference belief, where every rule of the table leaves it: the same result as
    /// the whole table ([`Agent::receive`]), at a cost that grows with the disagreements
    /// rather than with robots x robots x tasks.
    fn consensus(&mut self, field: &mut Field<'_>) -> Result<(), SimError> {
        let (n, now) = (field.robots(), self.round);
        for k in 0..n {
            if field.alive(k) {
                let speaks: Vec<u32> = (0..field.tasks())
                    .filter(|&t| field.known(t) && !self.agents[k].is_done(t))
                    .map(|t| t as u32)
                    .collect();
                self.agents[k].write_message(now, &speaks, &mut self.inbox[k]);
                field.broadcast(&self.inbox[k])?;
            }
        }
        let alive: Vec<usize> = (0..n).filter(|&k| field.alive(k)).collect();
        let reference = Reference::of(&self.inbox, &alive, field.tasks());
        let departs: Vec<Vec<u32>> = (0..n)
            .map(|k| {
                if field.alive(k) {
                    reference.departures(&self.inbox[k], true)
                } else {
                    Vec::new()
                }
            })
            .collect();
        let mut scratch = Scratch::new(field.tasks());
        for &i in &alive {
            field.check_stop()?;
            scratch.own(&reference, &self.inbox[i]);
            let heard: Vec<usize> = alive
                .iter()
                .copied()
                .filter(|&k| k != i && field.hears(Node::Robot(k), Node::Robot(i)))
                .collect();
            let (agent, inbox) = (&mut self.agents[i], &self.inbox);
            field.timed(|_| {
                for &k in &heard {
                    #[cfg(test)]
                    if WHOLE.with(std::cell::Cell::get) {
                        agent.receive(&inbox[k], now);
                        scratch.touched(&reference, agent);
                        continue;
                    }
                    scratch.candidates(&departs[k]);
                    agent.receive_at(&inbox[k], now, &scratch.tasks);
                    scratch.touched(&reference, agent);
                }
                agent.release_outbid();
                agent.drain_touched(&mut scratch.touched);
                scratch.touched.clear();
            });
        }
        Ok(())
    }

    /// Every robot drops the tasks of its plan it now knows done or won by another.
    fn settle(&mut self, field: &mut Field<'_>) {
        for i in 0..field.robots() {
            if !field.active(i) {
                continue;
            }
            let a = &self.agents[i];
            let lost: Vec<usize> = field
                .plan(i)
                .filter(|&k| a.is_done(k) || a.belief(k).is_some_and(|(z, _)| z as usize != i))
                .filter(|&k| !field.executing(i, k))
                .collect();
            for k in lost {
                field.drop_job(i, k);
            }
        }
    }

    /// The commits of the robots whose bundles have agreed long enough, while the budget
    /// lasts (robots in index order).
    fn commits(&mut self, field: &mut Field<'_>, rule: Rule) -> Result<usize, SimError> {
        let mut claimed = 0;
        for i in 0..field.robots() {
            let agent = &self.agents[i];
            if !field.active(i)
                || agent.bundle().is_empty()
                || agent.stable_rounds() < rule.agree_rounds
            {
                continue;
            }
            // The path's head that fits in what is left of the budget, as the token's
            // holder takes the picks that fit (`Visitor::limit_picks`): a bundle longer than
            // the budget would otherwise never commit.
            let fits = field
                .budget_left()
                .map_or(usize::MAX, |b| b as usize)
                .min(agent.path().len());
            if fits == 0 {
                break;
            }
            let offer = &self.offers[i];
            let picks: Option<Vec<usize>> = agent.path()[..fits]
                .iter()
                .map(|&t| offer.0.binary_search(&(t as usize)).ok())
                .collect();
            let Some(picks) = picks else { continue };
            match field.take(i, &offer.1, &picks, 0)? {
                Taken::Yes => {
                    claimed += picks.len();
                    self.agents[i].commit_head(fits);
                }
                // Its plan moved on while the bundle agreed: it builds again.
                Taken::Unaffordable => self.agents[i].drop_unavailable(|_| false),
                Taken::OverBudget => {}
            }
        }
        Ok(claimed)
    }
}

/// The round's reference belief of each task: the most common among the messages (Boyer and
/// Moore's majority vote; any belief would do, a common one leaves fewer departures).
struct Reference {
    bids: Vec<f64>,
    winners: Vec<u32>,
}

impl Reference {
    fn of(inbox: &[cbba::Message], alive: &[usize], tasks: usize) -> Self {
        let (mut bids, mut winners) = (vec![0.0; tasks], vec![cbba::NOBODY; tasks]);
        for j in 0..tasks {
            let mut count = 0u32;
            for &k in alive {
                let m = &inbox[k];
                let (Some(&y), Some(&z)) = (m.bids.get(j), m.winners.get(j)) else {
                    continue;
                };
                if count == 0 {
                    (bids[j], winners[j], count) = (y, z, 1);
                } else if y == bids[j] && z == winners[j] {
                    count += 1;
                } else {
                    count -= 1;
                }
            }
        }
        Reference { bids, winners }
    }

    /// Whether belief `(y, z)` of task `j` departs from the reference.
    fn departs(&self, j: usize, y: f64, z: u32) -> bool {
        !(y == self.bids[j] && z == self.winners[j])
    }

    /// The tasks where `m` departs from the reference (only those it speaks of, when
    /// `spoken`).
    fn departures(&self, m: &cbba::Message, spoken: bool) -> Vec<u32> {
        (0..m.bids.len().min(self.bids.len()))
            .filter(|&j| (!spoken || m.spoken[j]) && self.departs(j, m.bids[j], m.winners[j]))
            .map(|j| j as u32)
            .collect()
    }
}

/// A receiver's departures from the reference during the round, and the candidates of one
/// message.
struct Scratch {
    /// The tasks where the receiver's table may depart from the reference (a superset).
    own: Vec<u32>,
    flagged: Vec<bool>,
    /// Marks for one message's candidates, and the candidates.
    mark: Vec<bool>,
    tasks: Vec<u32>,
    touched: Vec<u32>,
}

impl Scratch {
    fn new(tasks: usize) -> Self {
        Scratch {
            own: Vec::new(),
            flagged: vec![false; tasks],
            mark: vec![false; tasks],
            tasks: Vec::new(),
            touched: Vec::new(),
        }
    }

    /// Starts receiver `mine`'s round: its table is its own message's.
    fn own(&mut self, reference: &Reference, mine: &cbba::Message) {
        for &j in &self.own {
            self.flagged[j as usize] = false;
        }
        self.own = reference.departures(mine, false);
        for &j in &self.own {
            self.flagged[j as usize] = true;
        }
    }

    /// The tasks to apply the table to for a message departing at `departs`, into `tasks`
    /// (each once; the table's rules for one task touch no other, so their order is free).
    fn candidates(&mut self, departs: &[u32]) {
        self.tasks.clear();
        for &j in departs.iter().chain(&self.own) {
            if !std::mem::replace(&mut self.mark[j as usize], true) {
                self.tasks.push(j);
            }
        }
        for &j in &self.tasks {
            self.mark[j as usize] = false;
        }
    }

    /// The receiver's changed beliefs: those that now depart from the reference join its own.
    fn touched(&mut self, reference: &Reference, agent: &mut Agent) {
        agent.drain_touched(&mut self.touched);
        for j in self.touched.drain(..) {
            let Some((z, y)) = agent.belief(j as usize) else {
                continue;
            };
            if !self.flagged[j as usize] && reference.departs(j as usize, y, z) {
                self.flagged[j as usize] = true;
                self.own.push(j);
            }
        }
    }
}

// Whether receivers apply the whole table (the definition) instead of the candidates: a
// switch for the test that holds the two equal (`sim.rs`'s tests).
#[cfg(test)]
thread_local! {
    pub(crate) static WHOLE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}
