//! The observer that records a run's trace.

use frta_token::RobotId;

use super::record::{Claimed, Header, Record, TRACE_FORMAT};
use frta_sim::ids::IdIndex;
use frta_sim::{Observer, PassEvent, WorldView};
use frta_sim::{RunReport, Scenario, SimConfig, TaskStatus};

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
/// use frta_lab::trace::{Tracer, replay};
/// use frta_sim::{Scenario, SimConfig, simulate};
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
                Some((job, frta_sim::Phase::Executing(_))) => Some(world.tasks[job.task].id),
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
