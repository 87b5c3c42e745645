//! The protocol's promises, checked after every event of a simulated mission.

use std::collections::BTreeMap;

use frta_proto::base::{BaseMachine, Membership};
use frta_proto::robot::Possession;
use frta_token::RobotId;

use frta_proto::body::SimBody;
use frta_proto::robot::RobotMachine;

/// A robot as the checks see it: its machine, and whether its process runs.
#[derive(Clone, Copy)]
pub(crate) struct Seen<'r> {
    pub(crate) machine: &'r RobotMachine<SimBody>,
    pub(crate) running: bool,
}

/// What the checks remember between events, and the first promise broken.
#[derive(Debug, Default, Clone)]
pub(crate) struct Checks {
    /// Per robot: the highest epoch it has been in, and its count of accepted envelopes
    /// with the version of the last.
    epochs: Vec<u32>,
    /// Per robot: the last re-issue it knew of after the last event.
    reissues: Vec<u32>,
    accepted: Vec<(u64, Option<(u32, u64)>)>,
    /// How many times the "no task lost" check found the team quiet.
    pub(crate) quiet_checks: u64,
    /// Whether no process fails, pauses or is cut off in this schedule: the token then
    /// never vanishes (someone holds it, or passes it on) once a robot has taken it.
    pub(crate) token_must_persist: bool,
    pub(crate) violation: Option<String>,
    /// Task ids to their index in the scenario.
    task_index: BTreeMap<u32, usize>,
}

impl Checks {
    pub(crate) fn new(robots: usize, token_must_persist: bool) -> Self {
        Checks {
            token_must_persist,
            epochs: vec![0; robots],
            reissues: vec![0; robots],
            accepted: vec![(0, None); robots],
            ..Checks::default()
        }
    }

    pub(crate) fn after_event(
        &mut self,
        base: &BaseMachine<'_>,
        robots: &[Seen<'_>],
        in_flight: usize,
    ) {
        if self.violation.is_some() {
            return;
        }
        self.violation = self
            .completed_at_most_once(base)
            .or_else(|| self.epochs_forward(robots))
            .or_else(|| one_token_per_epoch(base, robots))
            .or_else(|| self.token_persists(base, robots))
            .or_else(|| {
                (in_flight == 0)
                    .then(|| self.nothing_lost(base, robots))
                    .flatten()
            });
    }

    /// Epochs never go backwards at any robot, and what a robot accepts is newer than what
    /// it accepted before and of no older epoch than the one it was in.
    fn epochs_forward(&mut self, robots: &[Seen<'_>]) -> Option<String> {
        for (i, r) in robots.iter().enumerate() {
            let m = &r.machine;
            let (count, last) = self.accepted[i];
            if m.accepted() != count {
                let now = m.last_accepted();
                if now.is_some_and(|(e, _)| e < self.reissues[i]) {
                    return Some(format!(
                        "robot {i} accepted an envelope of epoch {:?}, older than the re-issue \
                         of epoch {} it knew of",
                        now.map(|v| v.0),
                        self.reissues[i]
                    ));
                }
                if last.is_some() && now <= last {
                    return Some(format!(
                        "robot {i} accepted envelope {now:?} after {last:?}: the same or older"
                    ));
                }
                self.accepted[i] = (m.accepted(), now);
            }
            if m.epoch() < self.epochs[i] {
                return Some(format!(
                    "robot {i}'s epoch went back from {} to {}",
                    self.epochs[i],
                    m.epoch()
                ));
            }
            self.epochs[i] = m.epoch();
            self.reissues[i] = m.last_reissue();
        }
        None
    }

    /// When no frame is in flight and every live robot knows every failure the base station
    /// declared: each task of each live holder's token is completed, unallocated, or
    /// claimed by a robot not declared failed.
    fn nothing_lost(&mut self, base: &BaseMachine<'_>, robots: &[Seen<'_>]) -> Option<String> {
        let declared: Vec<RobotId> = robots
            .iter()
            .map(|r| r.machine.id())
            .filter(|&id| base.membership(id) == Some(Membership::Failed))
            .collect();
        let live: Vec<&Seen<'_>> = robots.iter().filter(|r| is_live(base, r)).collect();
        if live
            .iter()
            .any(|r| declared.iter().any(|d| !r.machine.failed().contains(d)))
        {
            return None;
        }
        self.quiet_checks += 1;
        for r in live {
            let Possession::Holding(held) = r.machine.possession() else {
                continue;
            };
            let token = &held.token;
            for &task in token.tasks() {
                let claimant = token.claimant(task).ok().flatten();
                let done = token.is_completed(task).unwrap_or(false);
                if let Some(c) = claimant
                    && !done
                    && declared.contains(&c)
                {
                    return Some(format!(
                        "{task} is lost: claimed by {c}, declared failed, in the token {} holds",
                        r.machine.id()
                    ));
                }
            }
        }
        None
    }
}

impl Checks {
    fn token_persists(&self, base: &BaseMachine<'_>, robots: &[Seen<'_>]) -> Option<String> {
        let taken = robots.iter().any(|r| r.machine.accepted() > 0);
        let running = matches!(base.phase(), frta_proto::base::Phase::Running { .. });
        // A robot that fenced itself (the frames lost were its base station's) is a failure
        // too: its token is re-issued.
        let failure = robots
            .iter()
            .any(|r| base.membership(r.machine.id()) == Some(Membership::Failed));
        if !self.token_must_persist || !taken || !running || failure {
            return None;
        }
        let somewhere = base.issuing()
            || robots
                .iter()
                .any(|r| !matches!(r.machine.possession(), Possession::Empty));
        (!somewhere).then(|| "the token vanished: no robot holds it or passes it on".into())
    }
}

/// A robot the base station has not declared failed, whose process runs.
fn is_live(base: &BaseMachine<'_>, r: &Seen<'_>) -> bool {
    r.running && base.membership(r.machine.id()) != Some(Membership::Failed)
}

impl Checks {
    /// No task completed twice, and every completion counted is one the base station's
    /// model recorded (from a robot it had not declared failed, which held the claim).
    fn completed_at_most_once(&mut self, base: &BaseMachine<'_>) -> Option<String> {
        let world = base.model().world();
        if self.task_index.is_empty() {
            self.task_index = world
                .tasks()
                .iter()
                .enumerate()
                .map(|(k, t)| (t.id, k))
                .collect();
        }
        base.counts().iter().find_map(|(&t, &n)| {
            if n > 1 {
                return Some(format!("{t} was counted completed {n} times"));
            }
            let status = world.task_status()[*self.task_index.get(&t.0)?];
            (!matches!(status, frta_sim::TaskStatus::Completed { .. }))
                .then(|| format!("{t} was counted completed, and the model has it {status:?}"))
        })
    }
}

/// At most one token accepted per epoch among live robots: no two of them hold a token of
/// the same epoch.
fn one_token_per_epoch(base: &BaseMachine<'_>, robots: &[Seen<'_>]) -> Option<String> {
    let mut holders: BTreeMap<u32, RobotId> = BTreeMap::new();
    for r in robots.iter().filter(|r| is_live(base, r)) {
        if let Possession::Holding(held) = r.machine.possession()
            && let Some(other) = holders.insert(held.epoch, r.machine.id())
        {
            return Some(format!(
                "{other} and {} both hold a token of epoch {}",
                r.machine.id(),
                held.epoch
            ));
        }
    }
    None
}
