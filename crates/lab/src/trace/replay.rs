//! What a trace's events alone tell: each task's end, the figures, each robot's motion.

use serde::{Deserialize, Serialize};

use super::record::Record;
use frta_sim::ids::IdIndex;
use frta_sim::{Scenario, SimError};

/// A motion segment of a trace: start tick, end tick, from, to.
pub(crate) type Motion = (u32, u32, [f64; 2], [f64; 2]);

/// Each robot's motion segments (in `scenario`'s robot order), by start tick.
pub(crate) fn motions(records: &[Record], scenario: &Scenario) -> Vec<Vec<Motion>> {
    let index = IdIndex::new(scenario.robots.iter().map(|r| r.id));
    let mut segs: Vec<Vec<Motion>> = vec![Vec::new(); scenario.robots.len()];
    for r in records {
        if let Record::Move {
            robot,
            from,
            to,
            t0,
            t1,
        } = r
            && let Some(i) = index.get(*robot)
        {
            segs[i].push((*t0, *t1, *from, *to));
        }
    }
    for v in &mut segs {
        v.sort_by_key(|m| m.0);
    }
    segs
}

/// Where a task ended, as the events of a trace tell it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum Ended {
    /// Never known (it would have arrived later).
    Pending,
    /// Unallocated.
    Open,
    /// Claimed by this robot, not completed.
    Claimed {
        /// The robot's id.
        robot: u32,
    },
    /// Completed by this robot.
    Completed {
        /// The robot's id.
        robot: u32,
    },
    /// Its deadline passed.
    Missed,
}

/// What [`replay`] rebuilds from a trace's events.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// Each task's end, by task id (sorted).
    pub tasks: Vec<(u32, Ended)>,
    /// Tasks completed.
    pub completed: u32,
    /// Sum of the completed tasks' rewards, in the scenario's task order (as the report).
    pub reward_sum: f64,
    /// Token messages: passes that handed the token over, plus re-issues (with a perfect
    /// radio, the report's `messages`; a lossy radio's extra sends are in the `Tick`
    /// records).
    pub messages: u64,
    /// Robots that failed.
    pub failures: u32,
}

/// Rebuilds the final allocation and the report's figures from a trace's events alone.
///
/// # Errors
/// [`SimError::InvalidParameter`] for a trace without a header or whose events contradict
/// each other (a claim of a claimed task, a completion of an unclaimed one, an unknown id).
pub fn replay(records: &[Record]) -> Result<Replay, SimError> {
    let bad = |reason: String| SimError::InvalidParameter {
        name: "trace",
        reason,
    };
    let Some(Record::Header(h)) = records.first() else {
        return Err(bad("the first record is not a header".into()));
    };
    let mut ids: Vec<u32> = h.scenario.tasks.iter().map(|t| t.id).collect();
    ids.sort_unstable();
    let at = |id: u32| {
        ids.binary_search(&id)
            .map_err(|_| bad(format!("task {id} is not in the scenario")))
    };
    let mut state: Vec<Ended> = vec![Ended::Open; ids.len()];
    let mut reward = vec![0.0; ids.len()];
    let mut done = vec![false; ids.len()];
    for t in &h.scenario.tasks {
        if t.arrival_tick.is_some_and(|a| a > 0) {
            state[at(t.id)?] = Ended::Pending;
        }
    }
    let (mut completed, mut messages, mut failures) = (0, 0, 0);
    for r in &records[1..] {
        match r {
            Record::Arrived { task, .. } => state[at(*task)?] = Ended::Open,
            Record::Pass {
                holder,
                received,
                claimed,
                ..
            } => {
                messages += u64::from(*received);
                for c in claimed {
                    let k = at(c.task)?;
                    if state[k] != Ended::Open {
                        return Err(bad(format!("task {} claimed while {:?}", c.task, state[k])));
                    }
                    state[k] = Ended::Claimed { robot: *holder };
                }
            }
            Record::Finish {
                robot,
                task,
                reward: r,
                ..
            } => {
                let k = at(*task)?;
                if state[k] != (Ended::Claimed { robot: *robot }) {
                    return Err(bad(format!("task {task} finished while {:?}", state[k])));
                }
                state[k] = Ended::Completed { robot: *robot };
                completed += 1;
                reward[k] = *r;
                done[k] = true;
            }
            Record::Failure { released, .. } => {
                failures += 1;
                for t in released {
                    state[at(*t)?] = Ended::Open;
                }
            }
            Record::Reissue { .. } => messages += 1,
            Record::Expire { task, .. } => state[at(*task)?] = Ended::Missed,
            _ => {}
        }
    }
    // Summed in the scenario's task order, as the report does.
    let mut reward_sum = 0.0;
    for t in &h.scenario.tasks {
        let k = at(t.id)?;
        if done[k] {
            reward_sum += reward[k];
        }
    }
    Ok(Replay {
        tasks: ids.into_iter().zip(state).collect(),
        completed,
        reward_sum,
        messages,
        failures,
    })
}
