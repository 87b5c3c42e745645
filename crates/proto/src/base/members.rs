//! Each robot's membership as the base station sees it, and the faults it signalled.

use std::collections::{BTreeMap, BTreeSet};
use std::time::Duration;

use frta_token::RobotId;

use crate::report::Detection;

/// A robot's membership.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Membership {
    /// Not announced yet.
    Expected,
    /// Its liveliness token is there.
    Present,
    /// Its liveliness token was lost; it fails at the next tick's start (a robot seen back
    /// before then fails all the same: it may have missed anything meanwhile).
    Lost,
    /// Declared failed (Algorithm 2 applied): nothing it says is applied any more.
    Failed,
}

/// The team's memberships.
#[derive(Debug, Clone)]
pub(super) struct Members {
    team: Vec<RobotId>,
    state: BTreeMap<RobotId, Membership>,
    /// When a fault was signalled to each robot (kill or pause), for the detection times.
    signalled: BTreeMap<RobotId, Duration>,
    /// Robots stopped and not yet let go.
    paused: BTreeSet<RobotId>,
    detections: Vec<Detection>,
    /// The failed, in the order they were declared.
    declared: Vec<RobotId>,
}

impl Members {
    pub(super) fn new(team: impl Iterator<Item = RobotId>) -> Self {
        let team: Vec<RobotId> = team.collect();
        Members {
            state: team.iter().map(|&r| (r, Membership::Expected)).collect(),
            team,
            signalled: BTreeMap::new(),
            paused: BTreeSet::new(),
            detections: Vec::new(),
            declared: Vec::new(),
        }
    }

    pub(super) fn team(&self) -> &[RobotId] {
        &self.team
    }

    pub(super) fn get(&self, r: RobotId) -> Option<Membership> {
        self.state.get(&r).copied()
    }

    pub(super) fn appeared(&mut self, r: RobotId) {
        if let Some(m @ Membership::Expected) = self.state.get_mut(&r) {
            *m = Membership::Present;
        }
    }

    /// Its liveliness was lost at `now`: the time since the fault signalled to it is its
    /// detection time (once per robot).
    pub(super) fn lost(&mut self, r: RobotId, now: Duration) {
        let Some(m) = self.state.get_mut(&r) else {
            return;
        };
        if matches!(*m, Membership::Expected | Membership::Present) {
            *m = Membership::Lost;
        }
        if let Some(at) = self.signalled.remove(&r) {
            self.detections.push(Detection {
                robot: r.0,
                ms: now.saturating_sub(at).as_secs_f64() * 1e3,
            });
        }
    }

    pub(super) fn declare_failed(&mut self, r: RobotId) {
        if let Some(m) = self.state.get_mut(&r) {
            *m = Membership::Failed;
            if !self.declared.contains(&r) {
                self.declared.push(r);
            }
        }
    }

    pub(super) fn signalled(&mut self, r: RobotId, now: Duration) {
        self.signalled.entry(r).or_insert(now);
    }

    pub(super) fn was_signalled(&self, r: RobotId) -> bool {
        self.signalled.contains_key(&r) || self.detections.iter().any(|d| d.robot == r.0)
    }

    pub(super) fn paused(&mut self, r: RobotId) {
        self.paused.insert(r);
    }

    /// Let go: whether it was stopped.
    pub(super) fn resumed(&mut self, r: RobotId) -> bool {
        self.paused.remove(&r)
    }

    pub(super) fn still_paused(&self) -> Vec<RobotId> {
        self.paused.iter().copied().collect()
    }

    pub(super) fn all_present(&self) -> bool {
        self.state.values().all(|m| *m != Membership::Expected)
    }

    pub(super) fn absent(&self) -> impl Iterator<Item = RobotId> + '_ {
        self.with(Membership::Expected)
    }

    /// The failed, in the order they were declared (Algorithm 2's order).
    pub(super) fn failed(&self) -> impl Iterator<Item = RobotId> + '_ {
        self.declared.iter().copied()
    }

    /// Lost and not yet declared failed.
    pub(super) fn lost_not_failed(&self) -> Vec<RobotId> {
        self.with(Membership::Lost).collect()
    }

    /// Lost, or declared failed.
    pub(super) fn is_gone(&self, r: RobotId) -> bool {
        matches!(self.get(r), Some(Membership::Lost | Membership::Failed))
    }

    fn with(&self, m: Membership) -> impl Iterator<Item = RobotId> + '_ {
        self.state
            .iter()
            .filter(move |(_, s)| **s == m)
            .map(|(&r, _)| r)
    }

    pub(super) fn detections(&self) -> &[Detection] {
        &self.detections
    }
}
