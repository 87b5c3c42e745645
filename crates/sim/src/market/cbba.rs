//! The consensus-based bundle algorithm (CBBA) of Choi, Brunet and How (IEEE Transactions on
//! Robotics 25(4), 2009): one robot's state and its two phases.
//!
//! 1. **Bundle construction.** The robot adds, one at a time and up to its bundle's limit,
//!    the task of the largest marginal score along its path (the score of the path with the
//!    task appended, less the path's), among those whose bid beats the winning bid it
//!    knows; each task added gets that bid. Bids are *warped* (Johnson, Choi, Ponda and How,
//!    "Allowing non-submodular score functions in distributed task allocation", IEEE CDC
//!    2012): a new bid is at most the bundle's previous one, which gives the scores the
//!    diminishing marginal gain CBBA's convergence needs even when a task near an earlier
//!    pick is worth more after it. Ties go to the larger marginal score, then the earlier
//!    candidate. Choi et al. insert a task at its best position in the path; here the path
//!    is the bundle's order (a robot does its tasks in the order it won them, as the token's
//!    allocators do their two picks), so with scores that do not depend on the path the two
//!    are the same algorithm.
//! 2. **Consensus.** Robots that hear each other exchange their winning bids `y`, winners `z`
//!    and timestamps `s` (when each last heard, directly or not, from each robot); the
//!    receiver applies the published decision table (Table I: *update*, *reset* or *leave*
//!    per task, by whom each side thinks wins and whose information is newer), then releases
//!    the first bundle task it was outbid on and every task it added after it.
//!
//! Equal bids go to the lower robot index. A task the robot has committed to (taken into its
//! schedule) carries [`COMMITTED_BID`], above every score, so no bid takes it away (two
//! commitments to one task, made out of each other's hearing, are settled by the same table:
//! the lower index keeps it); a winner silent for longer than the caller's limit is
//! forgotten ([`Agent::age_out`]), which puts a lost robot's tasks back on offer. Tasks known
//! done travel with the messages too ([`Message::done`]), so that nobody bids on them again.
//!
//! ```
//! use frta_sim::market::cbba::{Agent, BruteForce, PathScore};
//! /// Scores that do not depend on the path: robot r values task t at v[r][t].
//! struct Fixed(Vec<Vec<f64>>);
//! impl PathScore for Fixed {
//!     fn score(&mut self, r: usize, path: &[u32]) -> Option<f64> {
//!         Some(path.iter().map(|&t| self.0[r][t as usize]).sum())
//!     }
//! }
//! let mut scores = Fixed(vec![vec![0.9, 0.5, 0.1], vec![0.8, 0.6, 0.2]]);
//! let (mut a, mut b) = (Agent::new(0, 3, 2), Agent::new(1, 3, 2));
//! for now in 1..10 {
//!     a.build(2, &mut BruteForce { scores: &mut scores, candidates: &[0, 1, 2] });
//!     b.build(2, &mut BruteForce { scores: &mut scores, candidates: &[0, 1, 2] });
//!     let (ma, mb) = (a.message(now), b.message(now));
//!     a.receive(&mb, now);
//!     b.receive(&ma, now);
//!     a.release_outbid();
//!     b.release_outbid();
//! }
//! // The greedy assignment: robot 0 wins task 0 (0.9 beats 0.8), robot 1 then task 1 (0.6
//! // beats 0.5) and task 2 (0.2 beats 0.1).
//! assert_eq!(a.bundle(), [0]);
//! assert_eq!(b.bundle(), [1, 2]);
//! ```

use serde::Serialize;

/// Tasks a receiver compares with the sender's at once ([`Agent::receive`]).
const BLOCK: usize = 32;

/// Nobody (a task no robot is known to win).
pub const NOBODY: u32 = u32::MAX;

/// The bid of a task its winner has committed to: above every score (capabilities are in
/// `[0, 1]`, a bundle of two at most 2).
pub const COMMITTED_BID: f64 = 1e9;

/// How robots score a path (its tasks in the order the robot would do them): `None` when the
/// robot cannot do it (the resource it needs, Eq. 7, or a task of no affinity).
pub trait PathScore {
    /// The score of `path` for robot `robot`.
    fn score(&mut self, robot: usize, path: &[u32]) -> Option<f64>;
}

/// Chooses a robot's next bundle task: the task to append to its path, and its bid.
pub trait Bidder {
    /// For robot `robot` with `path`: the task (not in the path) whose bid, its marginal
    /// score capped at `cap`, is above 0 and beats the winning bid `known(task)` returns
    /// (`(bid, winner)`, by [`beats`]); the largest bid, ties to the larger marginal score,
    /// then the earlier candidate. `None` when no task qualifies.
    fn next(
        &mut self,
        robot: usize,
        path: &[u32],
        cap: f64,
        known: &dyn Fn(u32) -> (f64, u32),
    ) -> Option<(u32, f64)>;
}

/// The [`Bidder`] that scores every candidate: the definition, for any [`PathScore`].
pub struct BruteForce<'a, S: PathScore + ?Sized> {
    /// The scores.
    pub scores: &'a mut S,
    /// The candidates, in offer order.
    pub candidates: &'a [u32],
}

impl<S: PathScore + ?Sized> Bidder for BruteForce<'_, S> {
    fn next(
        &mut self,
        robot: usize,
        path: &[u32],
        cap: f64,
        known: &dyn Fn(u32) -> (f64, u32),
    ) -> Option<(u32, f64)> {
        let base = self.scores.score(robot, path)?;
        let mut trial = path.to_vec();
        let mut best: Option<(u32, f64, f64)> = None;
        for &j in self.candidates {
            if path.contains(&j) {
                continue;
            }
            trial.push(j);
            let score = self.scores.score(robot, &trial);
            trial.pop();
            let Some(s) = score else { continue };
            let (gain, bid) = (s - base, (s - base).min(cap));
            let (y, z) = known(j);
            if bid > 0.0
                && beats(bid, robot as u32, y, z)
                && best.is_none_or(|(_, b, g)| bid > b || (bid == b && gain > g))
            {
                best = Some((j, bid, gain));
            }
        }
        best.map(|(j, bid, _)| (j, bid))
    }
}

/// What one robot broadcasts: its winning bids, winners and timestamps (a copy of its state:
/// rounds are synchronous, every robot hears what the others held before the round's
/// consensus), stamped with the time it sends them. Its tables are indexed by task, so that a
/// receiver compares them with its own in one pass; on the wire (its `Serialize` form, the
/// byte count's) it carries only the tasks the sender speaks of.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Message {
    /// The sender's index.
    pub sender: u32,
    /// When it sends.
    pub time: u64,
    /// Per task: whether the sender speaks of it (those it knows on offer or committed; a
    /// task known done is settled, in `done`).
    pub spoken: Vec<bool>,
    /// `y`: per task, the winning bid as the sender knows it (0 where it does not speak).
    pub bids: Vec<f64>,
    /// `z`: per task, the winner ([`NOBODY`]: none).
    pub winners: Vec<u32>,
    /// `s`: when the sender last had news of each robot (its own entry: `time`).
    pub stamps: Vec<u64>,
    /// The tasks the sender knows done, as a bit set: task `t` is bit `t % 64` of word
    /// `t / 64`.
    pub done: Vec<u64>,
}

impl Message {
    /// The tasks it speaks of, in index order.
    pub fn tasks(&self) -> impl Iterator<Item = u32> + '_ {
        self.spoken
            .iter()
            .enumerate()
            .filter(|(_, s)| **s)
            .map(|(t, _)| t as u32)
    }
}

/// A message as it goes on the wire: the spoken tasks' entries only.
#[derive(Serialize)]
struct Wire<'a> {
    sender: u32,
    time: u64,
    tasks: Vec<u32>,
    bids: Vec<f64>,
    winners: Vec<u32>,
    stamps: &'a [u64],
    done: Vec<u32>,
}

impl Serialize for Message {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let tasks: Vec<u32> = self.tasks().collect();
        Wire {
            sender: self.sender,
            time: self.time,
            bids: tasks.iter().map(|&t| self.bids[t as usize]).collect(),
            winners: tasks.iter().map(|&t| self.winners[t as usize]).collect(),
            tasks,
            stamps: &self.stamps,
            done: (0..(64 * self.done.len()) as u32)
                .filter(|&t| bit(&self.done, t as usize))
                .collect(),
        }
        .serialize(serializer)
    }
}

/// One robot's CBBA state.
#[derive(Debug, Clone)]
pub struct Agent {
    index: u32,
    /// The bundle, which is also its path (tasks are appended: see the module's notes).
    bundle: Vec<u32>,
    bids: Vec<f64>,
    winners: Vec<u32>,
    stamps: Vec<u64>,
    /// The tasks it knows done (a bit set, as [`Message::done`]).
    done: Vec<u64>,
    /// Consecutive rounds with the bundle unchanged.
    stable: u32,
    /// The consensus table's third-party rules left out (a defect, for tests' teeth).
    blind: bool,
    /// Tasks whose belief changed since the caller last drained them.
    touched: Vec<u32>,
}

/// What the decision table says for one task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Action {
    Update,
    Reset,
    Leave,
}

impl Agent {
    /// Robot `index` of `agents`, over `tasks` tasks, knowing nothing yet (a team of at
    /// least `index + 1`: an index beyond `agents` counts itself in).
    #[must_use]
    pub fn new(index: usize, tasks: usize, agents: usize) -> Self {
        Agent {
            index: index as u32,
            bundle: Vec::new(),
            bids: vec![0.0; tasks],
            winners: vec![NOBODY; tasks],
            stamps: vec![0; agents.max(index + 1)],
            done: vec![0; tasks.div_ceil(64)],
            stable: 0,
            blind: false,
            touched: Vec::new(),
        }
    }

    /// Its belief of task `j` set to `(y, z)`, the change noted.
    fn set(&mut self, j: usize, y: f64, z: u32) {
        if self.bids[j] != y || self.winners[j] != z {
            self.bids[j] = y;
            self.winners[j] = z;
            self.touched.push(j as u32);
        }
    }

    /// The tasks whose belief changed since the last call (each at least once), into `out`.
    pub fn drain_touched(&mut self, out: &mut Vec<u32>) {
        out.append(&mut self.touched);
    }

    /// A defective agent for tests' teeth: it applies the consensus table as if it never had
    /// news of a third robot (every timestamp rule false), which the published algorithm
    /// needs to converge on networks that are not complete.
    #[doc(hidden)]
    #[must_use]
    pub fn ignoring_third_party_stamps(mut self) -> Self {
        self.blind = true;
        self
    }

    /// Whether it knows `task` done.
    #[must_use]
    pub fn is_done(&self, task: usize) -> bool {
        task < self.bids.len() && bit(&self.done, task)
    }

    /// Learns that `task` is done (by itself, or seen done): it leaves its bundle (with the
    /// tasks after it) and is never bid on again.
    pub fn learn_done(&mut self, task: usize) {
        if task >= self.bids.len() {
            return;
        }
        self.done[task / 64] |= 1 << (task % 64);
        self.drop_unavailable(|t| t as usize != task);
    }

    /// Forgets its own claim on `task` (a task it committed to and no longer holds): its
    /// bid back to 0, so that it is on offer again; another winner it knows is kept.
    pub fn forget(&mut self, task: usize) {
        if self.winners.get(task) == Some(&self.index) {
            self.set(task, 0.0, NOBODY);
        }
        self.drop_unavailable(|t| t as usize != task);
    }

    /// Its bundle: tasks in the order it added them.
    #[must_use]
    pub fn bundle(&self) -> &[u32] {
        &self.bundle
    }

    /// Its path: the bundle's tasks in the order it would do them (the bundle's order).
    #[must_use]
    pub fn path(&self) -> &[u32] {
        &self.bundle
    }

    /// Who it thinks wins `task`, and at what bid (`None` for a task it does not know).
    #[must_use]
    pub fn belief(&self, task: usize) -> Option<(u32, f64)> {
        Some((*self.winners.get(task)?, *self.bids.get(task)?))
    }

    /// Rounds its bundle has stayed the same (counted by [`release_outbid`](Self::release_outbid)).
    #[must_use]
    pub fn stable_rounds(&self) -> u32 {
        self.stable
    }

    /// Phase 1: appends the tasks `bidder` chooses until the bundle holds `limit` or none
    /// qualifies. Returns whether the bundle grew.
    pub fn build(&mut self, limit: usize, bidder: &mut dyn Bidder) -> bool {
        let mut grew = false;
        while self.bundle.len() < limit {
            let cap = self
                .bundle
                .last()
                .map_or(f64::INFINITY, |&t| self.bids[t as usize]);
            let (bids, winners) = (&self.bids, &self.winners);
            let known = |t: u32| {
                let t = t as usize;
                (
                    bids.get(t).copied().unwrap_or(COMMITTED_BID),
                    winners.get(t).copied().unwrap_or(NOBODY),
                )
            };
            let Some((j, bid)) = bidder.next(self.index as usize, &self.bundle, cap, &known) else {
                break;
            };
            if (j as usize) >= self.bids.len() || self.bundle.contains(&j) {
                break;
            }
            self.bundle.push(j);
            self.set(j as usize, bid, self.index);
            grew = true;
        }
        if grew {
            // A bundle that grew has not stayed the same.
            self.stable = 0;
        }
        grew
    }

    /// What it broadcasts at `now` (its own timestamp set to `now` first).
    pub fn message(&mut self, now: u64) -> Message {
        let mut m = Message::default();
        let every: Vec<u32> = (0..self.bids.len() as u32).collect();
        self.write_message(now, &every, &mut m);
        m
    }

    /// What it broadcasts at `now` about `tasks` (those on offer) into `out`, reusing its
    /// buffers.
    pub fn write_message(&mut self, now: u64, tasks: &[u32], out: &mut Message) {
        let m = self.bids.len();
        self.stamps[self.index as usize] = now;
        out.sender = self.index;
        out.time = now;
        out.spoken.clear();
        out.spoken.resize(m, false);
        for &t in tasks {
            if let Some(s) = out.spoken.get_mut(t as usize) {
                *s = true;
            }
        }
        out.bids.clone_from(&self.bids);
        out.winners.clone_from(&self.winners);
        out.stamps.clone_from(&self.stamps);
        out.done.clone_from(&self.done);
    }

    /// Phase 2 for one message heard at `now`: the decision table per task, then the
    /// timestamps merged (the sender's now `now`, the others the newer of both). A message
    /// that does not fit this team (its own, a sender or lists of other sizes) is ignored,
    /// and so is a task it names that this robot does not know or whose winner is no robot
    /// of the team.
    pub fn receive(&mut self, m: &Message, now: u64) {
        if !self.fits(m) {
            return;
        }
        let (k, n) = (m.sender, m.spoken.len().min(self.bids.len()));
        // Where both sides hold the same beliefs every rule of the table leaves them as they
        // are: whole blocks alike are passed over at once, the others task by task.
        let mut j = 0;
        while j < n {
            let end = (j + BLOCK).min(n);
            if m.bids[j..end] != self.bids[j..end] || m.winners[j..end] != self.winners[j..end] {
                for t in j..end {
                    self.apply_entry(k, m, t);
                }
            }
            j = end;
        }
        self.merge(m, now);
    }

    /// [`receive`](Self::receive) with the decision table applied to `tasks` only: the
    /// caller vouches that on every other task the message and this robot hold the same
    /// belief (or the message does not speak of it), where every rule of the table leaves it.
    /// Same checks, same timestamps and tasks known done merged.
    pub fn receive_at(&mut self, m: &Message, now: u64, tasks: &[u32]) {
        if !self.fits(m) {
            return;
        }
        let n = m.spoken.len().min(self.bids.len());
        for &t in tasks {
            if (t as usize) < n {
                self.apply_entry(m.sender, m, t as usize);
            }
        }
        self.merge(m, now);
    }

    /// Whether `m` fits this team (not its own; its sender and lists of the right sizes).
    fn fits(&self, m: &Message) -> bool {
        let team = self.stamps.len();
        let n = m.spoken.len();
        m.sender != self.index
            && (m.sender as usize) < team
            && m.stamps.len() == team
            && m.bids.len() == n
            && m.winners.len() == n
    }

    /// After a message's table: the tasks it knows done learnt, the timestamps merged.
    fn merge(&mut self, m: &Message, now: u64) {
        for w in 0..m.done.len().min(self.done.len()) {
            // What the sender knows done and this robot does not.
            let mut news = m.done[w] & !self.done[w];
            while news != 0 {
                let t = 64 * w + news.trailing_zeros() as usize;
                news &= news - 1;
                self.learn_done(t);
            }
        }
        for (mine, &theirs) in self.stamps.iter_mut().zip(&m.stamps) {
            *mine = (*mine).max(theirs);
        }
        self.stamps[m.sender as usize] = now;
    }

    /// The decision table for task `j` of sender `k`'s message `m`.
    fn apply_entry(&mut self, k: u32, m: &Message, j: usize) {
        let (yk, zk) = (m.bids[j], m.winners[j]);
        if !m.spoken[j] || (yk == self.bids[j] && zk == self.winners[j]) {
            return;
        }
        if zk != NOBODY && zk as usize >= self.stamps.len() {
            return;
        }
        match self.action(k, yk, zk, self.bids[j], self.winners[j], &m.stamps) {
            Action::Update => self.set(j, yk, zk),
            Action::Reset => self.set(j, 0.0, NOBODY),
            Action::Leave => {}
        }
    }

    /// Table I of Choi et al.: what receiver `i` (this robot) does with the sender `k`'s
    /// `(yk, zk)` for a task it holds as `(yi, zi)`.
    fn action(&self, k: u32, yk: f64, zk: u32, yi: f64, zi: u32, sk: &[u64]) -> Action {
        let i = self.index;
        // Whether the sender's news of robot m is newer than the receiver's.
        let blind = self.blind;
        let newer = |m: u32| !blind && sk[m as usize] > self.stamps[m as usize];
        let older = |m: u32| !blind && self.stamps[m as usize] > sk[m as usize];
        let higher = beats(yk, zk, yi, zi);
        use Action::{Leave, Reset, Update};
        let pick = |c: bool, a: Action| if c { a } else { Leave };
        if zk == k {
            match zi {
                _ if zi == i => pick(higher, Update),
                _ if zi == k || zi == NOBODY => Update,
                m => pick(newer(m) || higher, Update),
            }
        } else if zk == i {
            match zi {
                _ if zi == i || zi == NOBODY => Leave,
                _ if zi == k => Reset,
                m => pick(newer(m), Reset),
            }
        } else if zk == NOBODY {
            match zi {
                _ if zi == i || zi == NOBODY => Leave,
                _ if zi == k => Update,
                m => pick(newer(m), Update),
            }
        } else {
            let m = zk;
            match zi {
                _ if zi == i => pick(newer(m) && higher, Update),
                _ if zi == k => {
                    if newer(m) {
                        Update
                    } else {
                        Reset
                    }
                }
                _ if zi == m || zi == NOBODY => pick(newer(m), Update),
                n => {
                    if newer(m) && (newer(n) || higher) {
                        Update
                    } else if newer(n) && older(m) {
                        Reset
                    } else {
                        Leave
                    }
                }
            }
        }
    }

    /// After a round's messages: the first bundle task it no longer wins is released with
    /// every task added after it (those it still won reset: they were bid on the lost one's
    /// strength). Counts the rounds the bundle stays the same.
    pub fn release_outbid(&mut self) {
        let first_lost = self
            .bundle
            .iter()
            .position(|&t| self.winners[t as usize] != self.index);
        let Some(at) = first_lost else {
            self.stable = self.stable.saturating_add(1);
            return;
        };
        let tail = self.bundle.split_off(at);
        for &t in &tail[1..] {
            if self.winners[t as usize] == self.index {
                self.set(t as usize, 0.0, NOBODY);
            }
        }
        self.stable = 0;
    }

    /// Forgets the winners it has not heard of (directly or not) for more than `stale_after`
    /// time by `now`: their tasks are open again to it.
    pub fn age_out(&mut self, now: u64, stale_after: u64) {
        for j in 0..self.bids.len() {
            let z = self.winners[j];
            if z != NOBODY
                && z != self.index
                && now.saturating_sub(self.stamps[z as usize]) > stale_after
            {
                self.set(j, 0.0, NOBODY);
            }
        }
    }

    /// Drops from its bundle the tasks `keep` refuses (taken by others, gone), with the ones
    /// added after them, as an outbid would.
    pub fn drop_unavailable(&mut self, mut keep: impl FnMut(u32) -> bool) {
        if let Some(at) = self.bundle.iter().position(|&t| !keep(t)) {
            for t in self.bundle.split_off(at) {
                if self.winners[t as usize] == self.index {
                    self.set(t as usize, 0.0, NOBODY);
                }
            }
            self.stable = 0;
        }
    }

    /// Commits to its path: returns it (in execution order) and marks each of its tasks as
    /// its own for good ([`COMMITTED_BID`], until [`forget`](Self::forget)); the bundle
    /// starts again empty.
    pub fn commit(&mut self) -> Vec<u32> {
        self.commit_head(self.bundle.len())
    }

    /// Commits to the first `n` tasks of its path (all of it if `n` is longer): returns
    /// them and marks each as its own for good, as [`commit`](Self::commit) does; the rest
    /// of the bundle stays, its bids made from where those leave it.
    pub fn commit_head(&mut self, n: usize) -> Vec<u32> {
        let rest = self.bundle.split_off(n.min(self.bundle.len()));
        let head = std::mem::replace(&mut self.bundle, rest);
        for &t in &head {
            self.set(t as usize, COMMITTED_BID, self.index);
        }
        self.stable = 0;
        head
    }

    /// Learns at `now` that robot `winner` holds `task` for good (its claim was seen); a
    /// task it does not know, or a winner outside the team, teaches it nothing.
    pub fn learn_taken(&mut self, task: usize, winner: u32, now: u64) {
        if task >= self.bids.len() || winner as usize >= self.stamps.len() {
            return;
        }
        self.set(task, COMMITTED_BID, winner);
        let s = &mut self.stamps[winner as usize];
        *s = (*s).max(now);
    }
}

/// Bit `t` of a bit set of words.
fn bit(words: &[u64], t: usize) -> bool {
    words.get(t / 64).is_some_and(|w| w >> (t % 64) & 1 == 1)
}

/// Whether bid `y1` of robot `z1` beats bid `y2` of robot `z2`: higher, ties to the lower
/// index ([`NOBODY`] loses every tie).
#[must_use]
pub fn beats(y1: f64, z1: u32, y2: f64, z2: u32) -> bool {
    y1 > y2 || (y1 == y2 && z1 < z2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_that_does_not_fit_the_team_is_ignored() {
        let mut a = Agent::new(0, 3, 2);
        let mut sender = Agent::new(1, 3, 2);
        let fitting = sender.message(4);
        let before = a.clone();
        let mut bad = fitting.clone();
        bad.sender = 7;
        a.receive(&bad, 5);
        let mut short = fitting.clone();
        short.bids.pop();
        a.receive(&short, 5);
        assert_eq!(a.belief(0), before.belief(0));
        let mut winner_out = fitting.clone();
        winner_out.bids[1] = 0.9;
        winner_out.winners[1] = 9;
        a.receive(&winner_out, 5);
        assert_eq!(a.belief(1), before.belief(1));
        assert_eq!(a.belief(3), None);
        a.learn_taken(3, 1, 5);
        a.learn_taken(1, 9, 5);
        assert_eq!(a.belief(1), Some((NOBODY, 0.0)));
        // A fitting message with a real winner is taken.
        let mut good = fitting;
        good.bids[1] = 0.9;
        good.winners[1] = 1;
        a.receive(&good, 5);
        assert_eq!(a.belief(1), Some((1, 0.9)));
        // An index beyond its team's size still broadcasts.
        let mut lone = Agent::new(4, 3, 2);
        assert_eq!(lone.message(1).stamps.len(), 5);
    }
}
