//! The base station's own book of its awards, kept by the auction and the planner from what
//! they did and heard: a task it awarded is off the market until the base station hears that
//! its robot failed without doing it (Algorithm 2's notice) or dropped it.

use super::field::Field;

/// Who the base station awarded each task to (scenario indices).
#[derive(Debug, Clone, Default)]
pub(crate) struct Book {
    holder: Vec<Option<usize>>,
}

impl Book {
    /// A book of `tasks` tasks, none awarded.
    pub(crate) fn new(tasks: usize) -> Self {
        Book {
            holder: vec![None; tasks],
        }
    }

    /// The notices since the last tick: a failed robot's uncompleted tasks, and tasks
    /// robots dropped, open again.
    pub(crate) fn hear(&mut self, field: &Field<'_>) {
        for (robot, tasks) in field.failures() {
            for &k in tasks {
                if self.holder.get(k) == Some(&Some(*robot)) {
                    self.holder[k] = None;
                }
            }
        }
        for &(robot, k) in field.dropped() {
            if self.holder.get(k) == Some(&Some(robot)) {
                self.holder[k] = None;
            }
        }
    }

    /// The public tasks it has not awarded, in scenario order.
    pub(crate) fn open(&self, field: &Field<'_>) -> Vec<usize> {
        (0..self.holder.len())
            .filter(|&k| self.holder[k].is_none() && field.known(k))
            .collect()
    }

    /// Task `k` awarded to robot `robot`.
    pub(crate) fn award(&mut self, k: usize, robot: usize) {
        if let Some(h) = self.holder.get_mut(k) {
            *h = Some(robot);
        }
    }
}
