//! A machine's timer table: one deadline per named timer, the earliest one its next
//! wake-up. Time is whatever the machine is given (a [`Duration`] since the node's origin).

use std::collections::BTreeMap;
use std::time::Duration;

/// Deadlines by timer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Timers<K: Ord> {
    deadlines: BTreeMap<K, Duration>,
}

impl<K: Ord> Default for Timers<K> {
    fn default() -> Self {
        Timers {
            deadlines: BTreeMap::new(),
        }
    }
}

impl<K: Ord + Copy> Timers<K> {
    /// `timer` expires at `at` (replacing its deadline).
    pub fn set(&mut self, timer: K, at: Duration) {
        self.deadlines.insert(timer, at);
    }

    /// `timer` no longer runs.
    pub fn clear(&mut self, timer: K) {
        self.deadlines.remove(&timer);
    }

    /// No timer runs.
    pub fn clear_all(&mut self) {
        self.deadlines.clear();
    }

    /// `timer`'s deadline, when it runs.
    #[must_use]
    pub fn get(&self, timer: K) -> Option<Duration> {
        self.deadlines.get(&timer).copied()
    }

    /// Whether `timer` runs and its deadline has come at `now`.
    #[must_use]
    pub fn is_due(&self, timer: K, now: Duration) -> bool {
        self.get(timer).is_some_and(|at| at <= now)
    }

    /// When `timer` is due at `now`: its deadline, and it stops running.
    pub fn take_due(&mut self, timer: K, now: Duration) -> Option<Duration> {
        let at = self.get(timer).filter(|&at| at <= now)?;
        self.clear(timer);
        Some(at)
    }

    /// The earliest deadline.
    #[must_use]
    pub fn next(&self) -> Option<Duration> {
        self.deadlines.values().min().copied()
    }

    /// The timers due at `now`, in their order.
    #[must_use]
    pub fn due(&self, now: Duration) -> Vec<K> {
        self.deadlines
            .iter()
            .filter(|&(_, &at)| at <= now)
            .map(|(&k, _)| k)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_earliest_deadline_wakes_and_a_taken_timer_stops() {
        let ms = Duration::from_millis;
        let mut t = Timers::default();
        t.set(2, ms(50));
        t.set(1, ms(80));
        assert_eq!(t.next(), Some(ms(50)));
        assert_eq!(t.take_due(1, ms(60)), None);
        assert_eq!(t.due(ms(60)), vec![2]);
        assert_eq!(t.take_due(2, ms(60)), Some(ms(50)));
        assert_eq!(t.next(), Some(ms(80)));
        t.clear_all();
        assert_eq!(t.next(), None);
    }
}
