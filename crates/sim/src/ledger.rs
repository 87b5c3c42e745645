//! What has become of each task during a run, and the counters derived from it.
//!
//! The ledger is the one place where a task's state changes (claimed, completed, released),
//! and every count the run needs (in progress, completed, released, re-allocated) changes
//! with it in the same method, so that no count can drift from the states it counts.

/// The state of one task in a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskStatus {
    /// Not known yet: it arrives later.
    Pending,
    /// Unallocated: in the token, claimed by nobody.
    Open,
    /// Claimed and not yet completed.
    Claimed {
        /// Index of the claiming robot in the scenario.
        robot: usize,
        /// The capability it was claimed with (its reward once completed).
        capability: f64,
    },
    /// Completed.
    Completed {
        /// Index of the robot that completed it.
        robot: usize,
        /// The capability it was claimed with: its reward.
        capability: f64,
        /// The tick of its completion.
        tick: u32,
    },
    /// Its deadline passed before it was completed.
    Missed {
        /// The deadline tick.
        tick: u32,
    },
}

/// Per-task states and their counts.
#[derive(Debug, Clone)]
pub(crate) struct Ledger {
    status: Vec<TaskStatus>,
    /// Released by a failed robot and not claimed since.
    awaiting_reclaim: Vec<bool>,
    in_progress: usize,
    completed: usize,
    released: u32,
    reallocated: u32,
    last_completion: Option<u32>,
    missed: usize,
    /// The tick each task became known (0 for those known at the start).
    known: Vec<u32>,
    /// The tick of each task's first claim.
    first_claim: Vec<Option<u32>>,
    /// Whether a claim, completion or release out of order is a defect (the simulator's
    /// own run) or news that came late (a base station's, from robots' reports).
    strict: bool,
}

impl Ledger {
    pub(crate) fn new(tasks: usize) -> Self {
        Ledger {
            status: vec![TaskStatus::Open; tasks],
            awaiting_reclaim: vec![false; tasks],
            in_progress: 0,
            completed: 0,
            released: 0,
            reallocated: 0,
            last_completion: None,
            missed: 0,
            known: vec![0; tasks],
            first_claim: vec![None; tasks],
            strict: true,
        }
    }

    /// Task `k` is not known before it arrives.
    pub(crate) fn hold(&mut self, k: usize) {
        self.status[k] = TaskStatus::Pending;
    }

    /// Task `k` arrived at `tick`: it is unallocated now.
    pub(crate) fn arrive(&mut self, k: usize, tick: u32) {
        debug_assert_eq!(self.status[k], TaskStatus::Pending);
        self.status[k] = TaskStatus::Open;
        self.known[k] = tick;
    }

    /// Task `k` passed its deadline `tick` uncompleted.
    pub(crate) fn miss(&mut self, k: usize, tick: u32) {
        match self.status[k] {
            TaskStatus::Claimed { .. } => self.in_progress -= 1,
            TaskStatus::Open | TaskStatus::Pending => {}
            TaskStatus::Completed { .. } | TaskStatus::Missed { .. } => return,
        }
        self.status[k] = TaskStatus::Missed { tick };
        self.missed += 1;
    }

    /// The tick of each claimed task's first claim.
    pub(crate) fn first_claims(&self) -> impl Iterator<Item = u32> + '_ {
        self.first_claim.iter().flatten().copied()
    }

    /// Tasks missed.
    pub(crate) fn missed(&self) -> usize {
        self.missed
    }

    /// Ticks from arrival to first claim (claimed tasks) and to completion (completed ones).
    pub(crate) fn latencies(&self) -> (Vec<f64>, Vec<f64>) {
        let mut claim = Vec::new();
        let mut done = Vec::new();
        for (k, s) in self.status.iter().enumerate() {
            if let Some(c) = self.first_claim[k] {
                claim.push(f64::from(c.saturating_sub(self.known[k])));
            }
            if let TaskStatus::Completed { tick, .. } = s {
                done.push(f64::from(tick.saturating_sub(self.known[k])));
            }
        }
        (claim, done)
    }

    /// Claims, completions and releases out of order are news that came late, not defects
    /// (a base station's ledger, kept from robots' reports).
    pub(crate) fn lenient(&mut self) {
        self.strict = false;
    }

    pub(crate) fn status(&self) -> &[TaskStatus] {
        &self.status
    }

    /// Task `k` claimed by robot `robot` with `capability`.
    pub(crate) fn claim(&mut self, k: usize, robot: usize, capability: f64, tick: u32) {
        debug_assert!(!self.strict || self.status[k] == TaskStatus::Open);
        if self.status[k] != TaskStatus::Open {
            return;
        }
        self.status[k] = TaskStatus::Claimed { robot, capability };
        self.first_claim[k].get_or_insert(tick);
        self.in_progress += 1;
        if std::mem::take(&mut self.awaiting_reclaim[k]) {
            self.reallocated += 1;
        }
    }

    /// Task `k` completed at `tick` by its claimant.
    pub(crate) fn complete(&mut self, k: usize, tick: u32) {
        if let TaskStatus::Claimed { robot, capability } = self.status[k] {
            self.status[k] = TaskStatus::Completed {
                robot,
                capability,
                tick,
            };
            self.in_progress -= 1;
            self.completed += 1;
            self.last_completion = Some(tick);
        } else {
            debug_assert!(!self.strict, "task {k} completed from {:?}", self.status[k]);
        }
    }

    /// Task `k`'s claim withdrawn (its robot left it to another): unallocated again, not
    /// counted as a release.
    pub(crate) fn unclaim(&mut self, k: usize) {
        if let TaskStatus::Claimed { .. } = self.status[k] {
            self.status[k] = TaskStatus::Open;
            self.in_progress -= 1;
        }
    }

    /// Task `k`, claimed by one robot, done by `robot` with `capability` first: the claim is
    /// its (a market protocol's two robots on one task).
    pub(crate) fn reassign(&mut self, k: usize, robot: usize, capability: f64) {
        if let TaskStatus::Claimed { .. } = self.status[k] {
            self.status[k] = TaskStatus::Claimed { robot, capability };
        }
    }

    /// Task `k`, claimed by a robot that failed, is unallocated again.
    pub(crate) fn release(&mut self, k: usize) {
        if let TaskStatus::Claimed { .. } = self.status[k] {
            self.status[k] = TaskStatus::Open;
            self.in_progress -= 1;
            self.awaiting_reclaim[k] = true;
            self.released += 1;
        } else {
            debug_assert!(!self.strict, "task {k} released from {:?}", self.status[k]);
        }
    }

    /// Claimed and not completed.
    pub(crate) fn in_progress(&self) -> usize {
        self.in_progress
    }

    /// Completed.
    pub(crate) fn completed(&self) -> usize {
        self.completed
    }

    /// Releases (each counted).
    pub(crate) fn released(&self) -> u32 {
        self.released
    }

    /// Released tasks claimed again.
    pub(crate) fn reallocated(&self) -> u32 {
        self.reallocated
    }

    /// The tick of the last completion.
    pub(crate) fn last_completion(&self) -> Option<u32> {
        self.last_completion
    }
}
