//! Run traces: every event of a run and each robot's motion as straight segments, recorded by
//! an [`Observer`], written as JSON Lines, and replayed.
//!
//! A trace is a header (the scenario, the configuration, the algorithm, the seed, the crate
//! version), then the events in the order they happened, one [`Record`] per line, then the
//! run's [`RunReport`]. Motion is stored as segments of constant velocity (from, to, start and
//! end tick), so a player interpolates instead of reading a position per robot per tick.
//! [`replay`] rebuilds the final allocation and the report's figures from the events alone.

use std::io::{BufRead, Write};

use frta_token::RobotId;
use serde::{Deserialize, Serialize};

use crate::observer::{Observer, PassEvent, WorldView};
use crate::{RunReport, Scenario, SimConfig, SimError, TaskStatus};

/// The trace format's name and version, the header's `format`.
pub const TRACE_FORMAT: &str = "frta-trace/2";

/// The longest trace line [`read_jsonl`] accepts, in bytes (a header carries the scenario).
pub const MAX_TRACE_LINE: usize = 64 << 20;

/// The most records [`read_jsonl`] reads.
pub const MAX_TRACE_RECORDS: usize = 50_000_000;

/// What a trace says of the run it records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`TRACE_FORMAT`].
    pub format: String,
    /// The version of `frta-sim` that made the trace.
    pub crate_version: String,
    /// The scenario (read back through [`Scenario::from_json`], so it is validated).
    #[serde(deserialize_with = "scenario_from_json")]
    pub scenario: Scenario,
    /// The configuration.
    pub config: SimConfig,
    /// The allocator's name.
    pub algorithm: String,
    /// The run seed, written as a decimal string (a JSON number loses the last digits of a
    /// 64-bit seed in JavaScript and many JSON readers); a number reads too (format 1).
    #[serde(with = "decimal")]
    pub seed: u64,
    /// The master seed of the experiment the run belongs to (the run seed is
    /// `rng::run_seed(master_seed, run)`), when the tracer was told it; a decimal string.
    #[serde(
        default,
        with = "decimal_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub master_seed: Option<u64>,
    /// The run's index.
    pub run: u64,
}

/// A `u64` written as a decimal string, read from a string or a number.
mod decimal {
    use serde::{Deserialize, Deserializer, Serializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub(super) enum Either {
        Number(u64),
        Text(String),
    }

    impl Either {
        pub(super) fn value<E: serde::de::Error>(self) -> Result<u64, E> {
            match self {
                Either::Number(n) => Ok(n),
                Either::Text(t) => t.parse().map_err(|_| {
                    E::custom(format!(
                        "'{}' is not a seed (a decimal u64)",
                        crate::error::short(&t)
                    ))
                }),
            }
        }
    }

    pub(super) fn serialize<S: Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(v)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        Either::deserialize(d)?.value()
    }
}

/// [`decimal`] for an optional seed.
mod decimal_option {
    use serde::{Deserialize, Deserializer, Serializer};

    #[allow(clippy::ref_option)] // serde's `with` passes `&Option<T>`
    pub(super) fn serialize<S: Serializer>(v: &Option<u64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => super::decimal::serialize(v, s),
            None => s.serialize_none(),
        }
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
        Option::<super::decimal::Either>::deserialize(d)?
            .map(super::decimal::Either::value)
            .transpose()
    }
}

fn scenario_from_json<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Scenario, D::Error> {
    let value = serde_json::Value::deserialize(d)?;
    Scenario::from_json(&value.to_string(), "trace").map_err(serde::de::Error::custom)
}

/// A task claimed in a token visit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Claimed {
    /// The task's id.
    pub task: u32,
    /// The capability it was claimed with (its reward once completed).
    pub capability: f64,
}

/// One line of a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Record {
    /// The first line.
    Header(Box<Header>),
    /// A task that arrived during the run became known (added to the token).
    Arrived {
        /// The tick.
        tick: u32,
        /// The task's id.
        task: u32,
    },
    /// A token visit: the holder (issued or handed the token if `received`), the token's epoch
    /// (re-issues so far), what it claimed, whether it became unavailable.
    Pass {
        /// The tick.
        tick: u32,
        /// The visiting robot's id.
        holder: u32,
        /// Re-issues of the token so far.
        epoch: u32,
        /// Whether the token was passed to the holder for this visit (one message).
        received: bool,
        /// The tasks claimed.
        claimed: Vec<Claimed>,
        /// Whether the holder was marked unavailable.
        unavailable: bool,
    },
    /// A robot started executing a task (it arrived there).
    Start {
        /// The tick.
        tick: u32,
        /// The robot's id.
        robot: u32,
        /// The task's id.
        task: u32,
    },
    /// A robot completed a task.
    Finish {
        /// The tick.
        tick: u32,
        /// The robot's id.
        robot: u32,
        /// The task's id.
        task: u32,
        /// Its reward (the capability the run credits it with).
        reward: f64,
    },
    /// A robot failed and released these tasks.
    Failure {
        /// The tick.
        tick: u32,
        /// The robot's id.
        robot: u32,
        /// The released tasks' ids.
        released: Vec<u32>,
    },
    /// The base station re-issued the token after its holder failed (one message).
    Reissue {
        /// The tick.
        tick: u32,
        /// The receiver's id.
        to: u32,
        /// The token's epoch from now on.
        epoch: u32,
    },
    /// A task's deadline passed before it was completed.
    Expire {
        /// The tick.
        tick: u32,
        /// The task's id.
        task: u32,
    },
    /// A robot moved (or stood, `from == to`) at constant velocity from tick `t0` to `t1`.
    Move {
        /// The robot's id.
        robot: u32,
        /// Position at `t0`.
        from: [f64; 2],
        /// Position at `t1`.
        to: [f64; 2],
        /// Start tick.
        t0: u32,
        /// End tick.
        t1: u32,
    },
    /// The figures after a tick, cumulative.
    Tick {
        /// The tick.
        tick: u32,
        /// Tasks completed.
        completed: u32,
        /// Messages (the report's `messages`).
        messages: u64,
        /// Sum of the completed tasks' rewards.
        reward: f64,
        /// Resource spent by all robots (robot-ticks).
        resource_used: u64,
    },
    /// The last line: the run's report.
    End(Box<RunReport>),
}

impl Record {
    /// `(tick, phase)` for ordering a trace's records (see [`Tracer::finish`]).
    fn order(&self) -> (u32, u8) {
        match *self {
            Record::Header(_) => (0, 0),
            Record::Arrived { tick, .. } => (tick, 1),
            Record::Failure { tick, .. } | Record::Reissue { tick, .. } => (tick, 2),
            Record::Pass { tick, .. } => (tick, 3),
            Record::Start { tick, .. } | Record::Finish { tick, .. } => (tick, 4),
            Record::Expire { tick, .. } => (tick, 5),
            Record::Tick { tick, .. } => (tick, 6),
            Record::Move { .. } => (u32::MAX, 7),
            Record::End(_) => (u32::MAX, 8),
        }
    }
}

/// A robot's current segment of constant velocity.
#[derive(Debug, Clone, Copy)]
struct Segment {
    from: [f64; 2],
    t0: u32,
    last: [f64; 2],
    t_last: u32,
    velocity: Option<[f64; 2]>,
}

/// The [`Observer`] that records a trace.
///
/// ```
/// use frta_sim::{Scenario, SimConfig, simulate, trace::{Tracer, replay}};
/// let scenario = Scenario::paper_instance(1)?;
/// let frta = frta_alloc::Frta::new();
/// let config = SimConfig::dynamic_scenario();
/// let mut tracer = Tracer::new(&scenario, &config, "FRTA", 7, 0);
/// let report = simulate(&scenario, &frta, &config, 7, 0, &mut tracer)?;
/// let records = tracer.finish(&report);
/// let again = replay(&records)?;
/// assert_eq!(again.completed, report.completed);
/// assert_eq!(again.messages, report.messages);
/// # Ok::<(), frta_sim::SimError>(())
/// ```
#[derive(Debug)]
pub struct Tracer {
    records: Vec<Record>,
    /// `(robot id, index)` and `(task id, index)` into the header scenario, sorted by id.
    robot_index: IdIndex,
    task_index: IdIndex,
    /// Robot ids by header index.
    robot_ids: Vec<u32>,
    segments: Vec<Segment>,
    /// Last seen state of each task and each robot's current task (by header index).
    status: Vec<TaskStatus>,
    executing: Vec<Option<u32>>,
    epoch: u32,
    /// Per region: completed, reward, resource, messages (the scale-out mode sums regions).
    completed: u32,
    reward: f64,
    resource: Vec<u64>,
    messages: Vec<(usize, u64)>,
    /// The tick whose figures are still to be written (regions report one tick in turn).
    pending: Option<u32>,
}

impl Tracer {
    /// A tracer for one run of `scenario` under `config` with `algorithm`, seed and index.
    #[must_use]
    pub fn new(
        scenario: &Scenario,
        config: &SimConfig,
        algorithm: &str,
        seed: u64,
        run: u64,
    ) -> Self {
        let robot_index = IdIndex::new(scenario.robots.iter().map(|r| r.id));
        let task_index = IdIndex::new(scenario.tasks.iter().map(|t| t.id));
        let segments = scenario
            .robots
            .iter()
            .map(|r| Segment {
                from: [r.x, r.y],
                t0: 0,
                last: [r.x, r.y],
                t_last: 0,
                velocity: None,
            })
            .collect();
        let status = scenario
            .tasks
            .iter()
            .map(|t| {
                if t.arrival_tick.is_some_and(|a| a > 0) {
                    TaskStatus::Pending
                } else {
                    TaskStatus::Open
                }
            })
            .collect();
        Tracer {
            records: vec![Record::Header(Box::new(Header {
                format: TRACE_FORMAT.into(),
                crate_version: env!("CARGO_PKG_VERSION").into(),
                scenario: scenario.clone(),
                config: config.clone(),
                algorithm: algorithm.into(),
                seed,
                master_seed: None,
                run,
            }))],
            robot_index,
            task_index,
            segments,
            status,
            executing: vec![None; scenario.robots.len()],
            epoch: 0,
            completed: 0,
            reward: 0.0,
            resource: vec![0; scenario.robots.len()],
            messages: Vec::new(),
            pending: None,
            robot_ids: scenario.robots.iter().map(|r| r.id).collect(),
        }
    }

    /// Records the master seed of the experiment the run belongs to in the header
    /// ([`Header::master_seed`]), so that a viewer can name the run as it was asked for.
    #[must_use]
    pub fn with_master_seed(mut self, master: u64) -> Self {
        if let Some(Record::Header(h)) = self.records.first_mut() {
            h.master_seed = Some(master);
        }
        self
    }

    fn robot(&self, id: u32) -> Option<usize> {
        self.robot_index.get(id)
    }

    fn task(&self, id: u32) -> Option<usize> {
        self.task_index.get(id)
    }

    /// Closes every robot's segment, appends the report and gives the records.
    ///
    /// Records are put in the order things happened: by tick, and within a tick by the phase
    /// (arrivals, failures and re-issues, visits, starts and completions, expiries, the
    /// tick's figures), then the motion segments; the observer learns of arrivals, completions
    /// and expiries only at the tick's end.
    #[must_use]
    pub fn finish(mut self, report: &RunReport) -> Vec<Record> {
        self.flush(u32::MAX);
        for i in 0..self.segments.len() {
            self.close(i);
        }
        self.records[1..].sort_by_key(Record::order);
        self.records.push(Record::End(Box::new(report.clone())));
        self.records
    }

    /// Writes segment `i` as a record (if it spans a tick or moved).
    fn close(&mut self, i: usize) {
        let s = self.segments[i];
        if s.t_last > s.t0 {
            self.records.push(Record::Move {
                robot: self.robot_ids[i],
                from: s.from,
                to: s.last,
                t0: s.t0,
                t1: s.t_last,
            });
        }
    }

    /// Extends robot `i`'s segment to `p` at `tick`, or closes it and starts another.
    fn track(&mut self, i: usize, p: [f64; 2], tick: u32) {
        let s = self.segments[i];
        let v = [p[0] - s.last[0], p[1] - s.last[1]];
        let straight = s
            .velocity
            .is_none_or(|u| (u[0] - v[0]).abs() <= 1e-9 && (u[1] - v[1]).abs() <= 1e-9)
            && tick == s.t_last + 1;
        if straight {
            let seg = &mut self.segments[i];
            seg.last = p;
            seg.t_last = tick;
            seg.velocity = Some(v);
            return;
        }
        self.close(i);
        self.segments[i] = Segment {
            from: s.last,
            t0: s.t_last,
            last: p,
            t_last: tick,
            velocity: Some(v),
        };
    }

    /// The tick's state changes of the tasks in `world`: arrivals, completions, expiries.
    fn diff_tasks(&mut self, tick: u32, world: &WorldView<'_>) {
        for (k, st) in world.status.iter().enumerate() {
            let id = world.tasks[k].id;
            let Some(g) = self.task(id) else { continue };
            let before = self.status[g];
            if before == *st {
                continue;
            }
            match (*st, before) {
                (TaskStatus::Open, TaskStatus::Pending) => {
                    self.records.push(Record::Arrived { tick, task: id });
                }
                (
                    TaskStatus::Completed {
                        robot, capability, ..
                    },
                    _,
                ) => {
                    self.completed += 1;
                    self.reward += capability;
                    let robot = world.robots[robot].id.0;
                    if let Some(r) = self.robot(robot) {
                        self.executing[r] = None;
                    }
                    self.records.push(Record::Finish {
                        tick,
                        robot,
                        task: id,
                        reward: capability,
                    });
                }
                (TaskStatus::Missed { .. }, _) => {
                    self.records.push(Record::Expire { tick, task: id });
                }
                _ => {}
            }
            self.status[g] = *st;
        }
    }
}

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

/// Positions by id (of a scenario's robots or tasks): `(id, position)` sorted by id.
#[derive(Debug, Clone, Default)]
pub(crate) struct IdIndex(Vec<(u32, usize)>);

impl IdIndex {
    pub(crate) fn new(ids: impl Iterator<Item = u32>) -> Self {
        let mut v: Vec<(u32, usize)> = ids.enumerate().map(|(k, id)| (id, k)).collect();
        v.sort_unstable();
        IdIndex(v)
    }

    /// The position of `id`.
    pub(crate) fn get(&self, id: u32) -> Option<usize> {
        self.0
            .binary_search_by_key(&id, |e| e.0)
            .ok()
            .map(|k| self.0[k].1)
    }
}

impl Tracer {
    /// Writes the figures of the pending tick once events of another tick come.
    fn flush(&mut self, now: u32) {
        let Some(tick) = self.pending else { return };
        if tick == now {
            return;
        }
        self.pending = None;
        self.records.push(Record::Tick {
            tick,
            completed: self.completed,
            messages: self.messages.iter().map(|e| e.1).sum(),
            reward: self.reward,
            resource_used: self.resource.iter().sum(),
        });
    }
}

impl Observer for Tracer {
    fn on_tick(&mut self, tick: u32, world: &WorldView<'_>) {
        self.flush(tick);
        self.diff_tasks(tick, world);
        for r in world.robots {
            let Some(i) = self.robot(r.id.0) else {
                continue;
            };
            if r.alive || self.segments[i].t_last + 1 == tick {
                self.track(i, [r.position.x, r.position.y], tick);
            }
            self.resource[i] = u64::from(self.mission_ticks().saturating_sub(r.resource));
            let doing = match r.current {
                Some((job, crate::Phase::Executing(_))) => Some(world.tasks[job.task].id),
                _ => None,
            };
            if doing.is_some() && doing != self.executing[i] {
                self.records.push(Record::Start {
                    tick,
                    robot: r.id.0,
                    task: doing.unwrap_or_default(),
                });
            }
            self.executing[i] = doing;
        }
        // One entry per token (region) seen this tick, keyed by the token's first robot.
        let key = world.token.robots().first().map_or(0, |r| r.0 as usize);
        match self.messages.iter_mut().find(|e| e.0 == key) {
            Some(e) => e.1 = world.messages,
            None => self.messages.push((key, world.messages)),
        }
        self.pending = Some(tick);
    }

    fn on_pass(&mut self, tick: u32, pass: &PassEvent<'_>) {
        self.flush(tick);
        let claimed = pass
            .selection
            .picks
            .iter()
            .map(|p| Claimed {
                task: p.task.0,
                capability: p.capability,
            })
            .collect();
        self.records.push(Record::Pass {
            tick,
            holder: pass.holder.0,
            epoch: self.epoch,
            received: pass.received,
            claimed,
            unavailable: pass.unavailable,
        });
    }

    fn on_failure(
        &mut self,
        tick: u32,
        robot: RobotId,
        released: &[frta_token::TaskId],
        reissued_to: Option<RobotId>,
    ) {
        self.flush(tick);
        self.records.push(Record::Failure {
            tick,
            robot: robot.0,
            released: released.iter().map(|t| t.0).collect(),
        });
        if let Some(r) = self.robot(robot.0) {
            self.executing[r] = None;
        }
        if let Some(to) = reissued_to {
            self.epoch += 1;
            self.records.push(Record::Reissue {
                tick,
                to: to.0,
                epoch: self.epoch,
            });
        }
    }
}

impl Tracer {
    fn mission_ticks(&self) -> u32 {
        match self.records.first() {
            Some(Record::Header(h)) => h.scenario.mission_ticks,
            _ => 0,
        }
    }
}

/// Writes `records` as JSON Lines.
///
/// # Errors
/// [`SimError::Io`] if writing fails.
pub fn write_jsonl(records: &[Record], out: &mut dyn Write) -> Result<(), SimError> {
    let io = |e: std::io::Error| SimError::Io {
        path: "trace".into(),
        reason: e.to_string(),
    };
    for r in records {
        serde_json::to_writer(&mut *out, r).map_err(|e| io(e.into()))?;
        out.write_all(b"\n").map_err(io)?;
    }
    out.flush().map_err(io)
}

/// Reads a JSON Lines trace, refusing lines over [`MAX_TRACE_LINE`] bytes and traces over
/// [`MAX_TRACE_RECORDS`] records.
///
/// # Errors
/// [`SimError::Json`] naming the line for a bad record, [`SimError::Io`] for a read error or
/// a trace over the limits.
pub fn read_jsonl(input: &mut dyn BufRead, name: &str) -> Result<Vec<Record>, SimError> {
    let mut records = Vec::new();
    let mut line = Vec::new();
    for n in 1.. {
        line.clear();
        let got = std::io::Read::take(&mut *input, MAX_TRACE_LINE as u64 + 1)
            .read_until(b'\n', &mut line)
            .map_err(|e| SimError::Io {
                path: name.into(),
                reason: e.to_string(),
            })?;
        if got == 0 {
            break;
        }
        if line.len() > MAX_TRACE_LINE || records.len() >= MAX_TRACE_RECORDS {
            return Err(SimError::Io {
                path: name.into(),
                reason: format!(
                    "line {n}: over the limits (frta_sim::trace::MAX_TRACE_LINE bytes a line, MAX_TRACE_RECORDS lines)"
                ),
            });
        }
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let r: Record = serde_json::from_slice(&line).map_err(|e| SimError::Json {
            name: name.into(),
            line: n,
            column: e.column(),
            reason: e.to_string(),
        })?;
        records.push(r);
    }
    Ok(records)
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
