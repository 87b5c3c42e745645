//! The tick loop (spec §1, §5 Algorithm 2, §7).

use std::collections::VecDeque;
use std::time::Instant;

use frta_alloc::{Allocator, CostModel, Point, RobotView, Selection, TaskView, Workspace};
use frta_token::{MissionToken, RobotId, TaskId};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::Rng;
use serde::{Deserialize, Serialize};

use crate::observer::{Observer, PassEvent, WorldView};
use crate::report::{RunReport, TypeCompletion};
use crate::rng::{Stream, stream};
use crate::{FailureModel, Scenario, SimError};

/// How a moving robot arrives at its task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Arrival {
    /// Land on the task when the remaining distance is at most one step (the default).
    #[default]
    Land,
    /// NetLogo compatibility: step a full step and arrive when `round(x) == task.x` and
    /// `round(y) == task.y` (round half up). Reproduces a defect of Schwarzrock et al.'s model:
    /// a robot that starts within about one step of its task can step past it for ever.
    NetLogo,
}

/// Settings of a run beyond the scenario and the allocator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Random failures (the dynamic scenario); scheduled failures of the scenario always apply.
    pub failures: FailureModel,
    /// The arrival rule.
    pub arrival: Arrival,
    /// The cost model used for Algorithm 1's line 15 (who becomes unavailable); the paper's
    /// default, the same as the allocators'.
    pub cost: CostModel,
    /// Whether to measure the wall time spent in the allocator.
    pub measure_runtime: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            failures: FailureModel::None,
            arrival: Arrival::Land,
            cost: CostModel::default(),
            measure_runtime: true,
        }
    }
}

impl SimConfig {
    /// The paper's static scenario.
    #[must_use]
    pub fn static_scenario() -> Self {
        Self::default()
    }

    /// The paper's dynamic scenario: per-robot failures with `h = 150 000`.
    #[must_use]
    pub fn dynamic_scenario() -> Self {
        Self {
            failures: FailureModel::paper_dynamic(),
            ..Self::default()
        }
    }
}

/// What a robot is doing with its current task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Travelling to the task.
    Moving,
    /// Executing; ticks left.
    Executing(u32),
}

/// A task a robot has taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    /// Index of the task in the scenario.
    pub task: usize,
    /// The capability it was allocated with (its reward).
    pub capability: f64,
}

/// A robot during a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    /// Its id.
    pub id: RobotId,
    /// Where it is.
    pub position: Point,
    /// Heading in degrees, NetLogo convention (0 = +y, clockwise).
    pub heading: f64,
    /// Pixels per tick.
    pub speed: f64,
    /// Resource left, in ticks.
    pub resource: u32,
    /// Resource committed to its schedule.
    pub committed: u32,
    /// Affinity per target type.
    pub affinity: Vec<f64>,
    /// The task under way and its phase.
    pub current: Option<(Job, Phase)>,
    /// Tasks taken but not started, in order.
    pub schedule: VecDeque<Job>,
    /// False once failed.
    pub alive: bool,
    /// Pixels travelled.
    pub travelled: f64,
    /// Ticks spent idle.
    pub idle_ticks: u64,
    fail_at: Option<u32>,
}

impl RobotState {
    /// Whether it has a current or scheduled task.
    #[must_use]
    pub fn busy(&self) -> bool {
        self.current.is_some() || !self.schedule.is_empty()
    }

    /// Resource it can still commit.
    #[must_use]
    pub fn available(&self) -> u32 {
        self.resource.saturating_sub(self.committed)
    }
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn heading(rng: &mut ChaCha8Rng) -> f64 {
    ((u128::from(rng.next_u64()) * 360) >> 64) as f64
}

fn round_half_up(v: f64) -> f64 {
    (v + 0.5).floor()
}

/// One simulation run: a scenario, an allocator, a configuration and a run seed.
///
/// ```
/// use frta_sim::{Scenario, SimConfig, simulate, NoObserver};
/// let scenario = Scenario::paper_instance(1)?;
/// let frta = frta_alloc::Frta::new();
/// let report = simulate(&scenario, &frta, &SimConfig::default(), 7, 0, &mut NoObserver)?;
/// assert!(report.completed > 0 && report.completed <= 64);
/// assert_eq!(report.tasks, 64);
/// # Ok::<(), frta_sim::SimError>(())
/// ```
///
/// # Errors
/// [`SimError::Invalid`] for a scenario that breaks the model (see [`Scenario::validate`]);
/// [`SimError::InvalidParameter`] for an invalid failure model; [`SimError::Alloc`] if the
/// allocator fails; [`SimError::Token`] if it picks outside the candidates.
pub fn simulate(
    scenario: &Scenario,
    allocator: &dyn Allocator,
    config: &SimConfig,
    run_seed: u64,
    run: u64,
    observer: &mut dyn Observer,
) -> Result<RunReport, SimError> {
    scenario.validate()?;
    config.failures.validate()?;
    config.cost.validate()?;
    let mut token_rng = stream(run_seed, Stream::Token);
    let mut alloc_rng = stream(run_seed, Stream::Allocation);
    let mut wander_rng = stream(run_seed, Stream::Wander);
    let mut fail_rng = stream(run_seed, Stream::Failure);
    let world = scenario.world;
    let m = scenario.tasks.len();
    let p = scenario.robots.len();
    let mut robots: Vec<RobotState> = Vec::with_capacity(p);
    let mut affinities: Vec<Vec<f64>> = Vec::with_capacity(p);
    for r in &scenario.robots {
        affinities.push(scenario.affinity.robot_affinity(&r.as_combinations)?);
        robots.push(RobotState {
            id: RobotId(r.id),
            position: Point::new(r.x, r.y),
            heading: heading(&mut wander_rng),
            speed: r.speed.unwrap_or(1.0),
            resource: scenario.mission_ticks,
            committed: 0,
            affinity: scenario.affinity.robot_affinity(&r.as_combinations)?,
            current: None,
            // Room for a few visits' picks, so that scheduling does not allocate per pass.
            schedule: VecDeque::with_capacity(8),
            alive: true,
            travelled: 0.0,
            idle_ticks: 0,
            fail_at: r.fail_at,
        });
    }
    let mut token = MissionToken::new(
        robots.iter().map(|r| r.id),
        scenario.tasks.iter().map(|t| TaskId(t.id)),
    )?;
    // Task id -> index (ids need not be 0..m).
    let mut task_index: Vec<(u32, usize)> = scenario
        .tasks
        .iter()
        .enumerate()
        .map(|(k, t)| (t.id, k))
        .collect();
    task_index.sort_unstable();
    let index_of = |id: TaskId| {
        task_index
            .binary_search_by_key(&id.0, |e| e.0)
            .map(|k| task_index[k].1)
            .ok()
    };
    let robot_of = |robots: &[RobotState], id: RobotId| robots.iter().position(|r| r.id == id);
    let views: Vec<TaskView> = scenario
        .tasks
        .iter()
        .map(|t| TaskView {
            id: TaskId(t.id),
            position: Point::new(t.x, t.y),
            target_type: t.target_type,
            execution_ticks: t.execution_ticks,
            stimulus: t.stimulus,
        })
        .collect();
    let mut completed = vec![false; m];
    let mut reward = vec![0.0_f64; m];
    let mut responsible: Vec<Option<usize>> = vec![None; m];
    let mut released_flag = vec![false; m];
    let (mut failures, mut released_tasks, mut reallocated) = (0u32, 0u32, 0u32);
    // Claimed but not completed tasks, kept up to date for the termination test.
    let mut in_progress: usize = 0;
    let mut n_completed: usize = 0;
    let mut last_completion: Option<u32> = None;
    let mut runtime_ns: u128 = 0;
    let mut ws = Workspace::new();
    ws.reserve(m);
    let mut sel = Selection::new();
    // The unallocated tasks in token order, kept in step with the token.
    let mut cands: Vec<TaskView> = Vec::with_capacity(m);
    let mut cands_stale = true;
    let mut ids: Vec<TaskId> = Vec::with_capacity(16);
    let mut failing: Vec<usize> = Vec::new();
    let mut t: u32 = 0;
    let limit = scenario.mission_ticks.saturating_add(1);
    loop {
        t += 1;
        // 1. Failures, before the token pass (Eq. 8 and scheduled ones).
        failing.clear();
        let alive_count = robots.iter().filter(|r| r.alive).count();
        let tf = f64::from(t);
        match config.failures {
            FailureModel::None => {}
            FailureModel::PerRobot { h } | FailureModel::PDivided { h } => {
                let prob = match config.failures {
                    FailureModel::PerRobot { .. } => tf / h,
                    _ => tf / (h * p as f64),
                };
                for (i, r) in robots.iter().enumerate() {
                    if r.alive && unit(&mut fail_rng) < prob {
                        failing.push(i);
                    }
                }
            }
            FailureModel::Event { h } => {
                if alive_count > 0 && unit(&mut fail_rng) < tf / (h * p as f64) {
                    let k =
                        ((u128::from(fail_rng.next_u64()) * alive_count as u128) >> 64) as usize;
                    if let Some((i, _)) = robots.iter().enumerate().filter(|(_, r)| r.alive).nth(k)
                    {
                        failing.push(i);
                    }
                }
            }
        }
        for (i, r) in robots.iter().enumerate() {
            if r.alive && r.fail_at == Some(t) && !failing.contains(&i) {
                failing.push(i);
            }
        }
        failing.sort_unstable();
        for &i in &failing {
            let r = &mut robots[i];
            r.alive = false;
            r.current = None;
            r.schedule.clear();
            r.committed = 0;
            failures += 1;
            let report = token.handle_failure(r.id, &mut token_rng)?;
            in_progress -= report.released.len();
            cands_stale |= !report.released.is_empty();
            for &tid in &report.released {
                if let Some(k) = index_of(tid) {
                    reward[k] = 0.0;
                    responsible[k] = None;
                    released_flag[k] = true;
                    released_tasks += 1;
                }
            }
            observer.on_failure(t, r.id, &report.released, report.reissued_to);
        }

        // 2. At most one token pass, before movement, while tasks are unallocated.
        if token.num_unallocated() > 0 {
            let holder = match token.holder() {
                Some(h) if !token.visit_done() => Some((h, false)),
                None => {
                    if token.unvisited().len() > 0 {
                        Some((token.issue_random(&mut token_rng)?, true))
                    } else {
                        None
                    }
                }
                Some(_) => {
                    if token.unvisited().len() > 0 {
                        Some((token.hand_over_random(&mut token_rng)?, true))
                    } else {
                        None
                    }
                }
            };
            if let Some((h, received)) = holder {
                let ri = robot_of(&robots, h).ok_or_else(|| SimError::InvalidParameter {
                    name: "holder",
                    reason: format!("{h} is not in the scenario"),
                })?;
                if cands_stale {
                    // The token was built from the scenario's tasks in order: positions are
                    // indices. Rebuilt only after releases; visits keep it current below.
                    cands.clear();
                    cands.extend(token.unallocated_positions().map(|k| views[k]));
                    cands_stale = false;
                }
                let r = &robots[ri];
                let planned = planned_position(r, &views);
                let view = RobotView {
                    id: r.id,
                    position: r.position,
                    planned,
                    available: r.available(),
                    busy: r.busy(),
                    affinity: &affinities[ri],
                };
                let started = config.measure_runtime.then(Instant::now);
                allocator.select_into(&view, &cands, &mut alloc_rng, &mut ws, &mut sel)?;
                if let Some(s) = started {
                    runtime_ns += s.elapsed().as_nanos();
                }
                ids.clear();
                ids.extend(sel.tasks());
                token.claim_all(h, &ids)?;
                in_progress += ids.len();
                let mut after_planned = planned;
                let mut after_available = view.available;
                let r = &mut robots[ri];
                for pick in &sel.picks {
                    let Some(k) = index_of(pick.task) else {
                        continue;
                    };
                    r.schedule.push_back(Job {
                        task: k,
                        capability: pick.capability,
                    });
                    r.committed = r.committed.saturating_add(pick.cost);
                    after_planned = views[k].position;
                    after_available = after_available.saturating_sub(pick.cost);
                    reward[k] = pick.capability;
                    responsible[k] = Some(ri);
                    if released_flag[k] {
                        released_flag[k] = false;
                        reallocated += 1;
                    }
                }
                // Algorithm 1 line 15: can it still afford any remaining task?
                if !sel.is_empty() {
                    cands.retain(|c| !sel.contains(c.id));
                }
                debug_assert!(cands.iter().map(|c| c.id).eq(token.unallocated()));
                let after = RobotView {
                    planned: after_planned,
                    available: after_available,
                    busy: r.busy(),
                    ..view
                };
                let available = config.cost.any_affordable(&after, &cands);
                token.finish_visit(h, available)?;
                observer.on_pass(
                    t,
                    &PassEvent {
                        holder: h,
                        selection: &sel,
                        unavailable: !available,
                        received,
                    },
                );
            }
        }

        // 3. Movement, execution and resource, for every alive robot with resource left.
        for r in robots.iter_mut().filter(|r| r.alive && r.resource > 0) {
            r.resource -= 1;
            if r.current.is_none() {
                if let Some(job) = r.schedule.pop_front() {
                    // The tick a robot starts a task it only turns to face it.
                    let to = views[job.task].position;
                    if to != r.position {
                        r.heading = (to.x - r.position.x)
                            .atan2(to.y - r.position.y)
                            .to_degrees();
                    }
                    r.current = Some((job, Phase::Moving));
                    r.committed = r.committed.saturating_sub(1);
                    continue;
                }
                // Idle: wander one step, or turn at the world's edge.
                r.idle_ticks += 1;
                r.committed = 0;
                let rad = r.heading.to_radians();
                let next = Point::new(
                    r.position.x + r.speed * rad.sin(),
                    r.position.y + r.speed * rad.cos(),
                );
                if world.contains(next) {
                    r.position = next;
                    r.travelled += r.speed;
                } else {
                    r.heading = heading(&mut wander_rng);
                }
                continue;
            }
            r.committed = r.committed.saturating_sub(1);
            let Some((job, phase)) = r.current else {
                continue;
            };
            let task = &views[job.task];
            match phase {
                Phase::Moving => {
                    let to = task.position;
                    let dist = r.position.distance(to);
                    let arrived = match config.arrival {
                        Arrival::Land => {
                            if dist <= r.speed {
                                r.position = to;
                                r.travelled += dist;
                                true
                            } else {
                                step_towards(r, to, dist);
                                false
                            }
                        }
                        Arrival::NetLogo => {
                            if dist > 0.0 {
                                let rad = r.heading.to_radians();
                                r.position = Point::new(
                                    r.position.x + r.speed * rad.sin(),
                                    r.position.y + r.speed * rad.cos(),
                                );
                                r.travelled += r.speed;
                            }
                            round_half_up(r.position.x) == to.x
                                && round_half_up(r.position.y) == to.y
                        }
                    };
                    if arrived {
                        if task.execution_ticks == 0 {
                            complete(&mut token, r, job, t, &mut completed, &mut last_completion)?;
                            in_progress -= 1;
                            n_completed += 1;
                            n_completed += 1;
                        } else {
                            r.current = Some((job, Phase::Executing(task.execution_ticks)));
                        }
                    }
                }
                Phase::Executing(left) => {
                    if left <= 1 {
                        complete(&mut token, r, job, t, &mut completed, &mut last_completion)?;
                        in_progress -= 1;
                        n_completed += 1;
                    } else {
                        r.current = Some((job, Phase::Executing(left - 1)));
                    }
                }
            }
        }

        observer.on_tick(
            t,
            &WorldView {
                robots: &robots,
                tasks: &scenario.tasks,
                token: &token,
            },
        );

        // 4. Termination (spec §1.1).
        let any_resource = robots.iter().any(|r| r.alive && r.resource > 0);
        let all_done = n_completed == m;
        debug_assert_eq!(
            in_progress,
            scenario
                .tasks
                .iter()
                .enumerate()
                .filter(|(k, tk)| !completed[*k]
                    && token.claimant(TaskId(tk.id)).ok().flatten().is_some())
                .count()
        );
        let stuck = token.unvisited().len() == 0 && in_progress == 0;
        if !any_resource || all_done || stuck || t >= limit {
            break;
        }
    }

    let n_done = completed.iter().filter(|c| **c).count() as u32;
    let types = scenario.affinity.target_types();
    let mut per_type: Vec<TypeCompletion> = (0..types)
        .map(|y| TypeCompletion {
            target_type: y,
            completed: 0,
            total: 0,
        })
        .collect();
    let (mut aff_sum, mut reward_sum) = (0.0, 0.0);
    for (k, tk) in scenario.tasks.iter().enumerate() {
        per_type[tk.target_type].total += 1;
        if completed[k] {
            per_type[tk.target_type].completed += 1;
            reward_sum += reward[k];
            if let Some(ri) = responsible[k] {
                aff_sum += robots[ri].affinity[tk.target_type];
            }
        }
    }
    Ok(RunReport {
        scenario: scenario.name.clone(),
        algorithm: allocator.name().to_owned(),
        run,
        seed: run_seed,
        completed: n_done,
        tasks: m as u32,
        completed_pct: if m == 0 {
            100.0
        } else {
            100.0 * f64::from(n_done) / m as f64
        },
        normalized_affinity: if n_done == 0 {
            0.0
        } else {
            aff_sum / f64::from(n_done)
        },
        reward_sum,
        resource_utilization: f64::from(t) / f64::from(scenario.mission_ticks),
        messages: token.messages(),
        runtime_ms: runtime_ns as f64 / 1e6,
        per_type,
        distance_travelled: robots.iter().map(|r| r.travelled).sum(),
        idle_ticks: robots.iter().map(|r| r.idle_ticks).sum(),
        failures,
        released_tasks,
        reallocated_tasks: reallocated,
        last_completion_tick: last_completion,
        ticks: t,
        evaluations: ws.evaluations(),
    })
}

fn step_towards(r: &mut RobotState, to: Point, dist: f64) {
    let f = r.speed / dist;
    r.position = Point::new(
        r.position.x + (to.x - r.position.x) * f,
        r.position.y + (to.y - r.position.y) * f,
    );
    r.travelled += r.speed;
}

fn complete(
    token: &mut MissionToken,
    r: &mut RobotState,
    job: Job,
    t: u32,
    completed: &mut [bool],
    last: &mut Option<u32>,
) -> Result<(), SimError> {
    token.mark_completed(token.tasks()[job.task])?;
    completed[job.task] = true;
    *last = Some(t);
    r.current = None;
    if r.schedule.is_empty() {
        r.committed = 0;
    }
    Ok(())
}

/// Where the robot will be after its last scheduled task (its position if it has none).
fn planned_position(r: &RobotState, views: &[TaskView]) -> Point {
    if let Some(j) = r.schedule.back() {
        views[j.task].position
    } else if let Some((j, _)) = r.current {
        views[j.task].position
    } else {
        r.position
    }
}
