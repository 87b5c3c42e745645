//! The true optimum of small missions, solved exactly: what no allocation can beat.
//!
//! On a static world with every task known, no failure and a perfect radio, each robot does
//! a tour of tasks as the simulator moves it: a tick to start a task, `max(1, ceil(d / v))`
//! ticks of travel over the straight distance `d` at its speed `v`, then the task's
//! execution ticks; a task counts when its tour completes it within the mission's horizon
//! (the robots' resource, so the resource constraint, Eq. 7, holds with the true costs). Two
//! objectives, each solved exactly over every split of the tasks among the robots and every
//! order of each robot's tasks:
//!
//! * **completed**: the most tasks completed;
//! * **reward**: the largest total value on a *static* yardstick: a task done by robot `r`
//!   coming from point `p` (its start, or the task before in its tour) is worth the FRTA
//!   system's capability `C` on Eq. (9)'s inputs normalised over all the world's tasks of
//!   non-zero affinity for `r` from `p` (the normalisation at the mission's start, not at
//!   the time of a claim, which depends on what others claimed first).
//!
//! A robot's tours are solved by dynamic programming over subsets (Held and Karp) keeping,
//! per subset and last task, every tour that no other beats in both time and value; the
//! robots' subsets are then combined over disjoint splits. A run of any contender completes
//! its tasks in some order per robot within the horizon; that order as a plain tour takes no
//! longer (idle wandering and travel towards tasks left to others only add time), so its
//! count and its value on the same yardstick are at most the optimum's. [`brute_force`]
//! checks the solver on the smallest worlds.
//!
//! ```
//! use frta_lab::study::optimum;
//! let world = optimum::small_world(3, 8, 1)?;
//! let best = optimum::solve(&world)?;
//! assert!(best.completed as usize <= world.tasks.len());
//! let brute = optimum::brute_force(&optimum::small_world(2, 5, 1)?)?;
//! assert_eq!(brute, optimum::solve(&optimum::small_world(2, 5, 1)?)?);
//! # Ok::<(), frta_sim::SimError>(())
//! ```

use frta_alloc::{Point, RobotId, RobotView};
use serde::{Deserialize, Serialize};

use frta_sim::market::Valuation;
use frta_sim::market::value::{OpenTasks, Valuer};
use frta_sim::{Scenario, SimError, TaskStatus};

/// The most tasks a world may have for [`solve`] (its tables grow as `3^tasks`).
pub const MAX_TASKS: usize = 14;

/// The most robots a world may have for [`solve`].
pub const MAX_ROBOTS: usize = 8;

/// The small worlds' horizon, ticks: short enough that not every task fits, so that the
/// choice of who does what, and in which order, matters.
pub const SMALL_HORIZON: u32 = 100;

/// Tasks per square pixel in the small worlds: instance 4's (500 tasks on 750 x 750).
pub const SMALL_DENSITY: f64 = 500.0 / (750.0 * 750.0);

/// The optimum of one world under each objective.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Optimum {
    /// The most tasks completed.
    pub completed: u32,
    /// The largest total value on the static yardstick.
    pub reward: f64,
}

/// A small world from the paper's generator ([`super::worlds::like_instance_4`]: instance
/// 4's mix of robots and tasks at its density), `robots` robots and `tasks` tasks, a
/// [`SMALL_HORIZON`]-tick mission, every draw from `seed`.
///
/// # Errors
/// As [`super::worlds::like_instance_4`].
pub fn small_world(robots: u32, tasks: u32, seed: u64) -> Result<Scenario, SimError> {
    let mut s = super::worlds::like_instance_4(robots, tasks, SMALL_HORIZON, SMALL_DENSITY, seed)?;
    s.name = format!("small-{robots}x{tasks}-{seed}");
    Ok(s)
}

/// The comparison's small worlds: `count` worlds of 3 or 4 robots and 8 to 12 tasks, world
/// `k` seeded from `seed` and `k`.
///
/// # Errors
/// As [`small_world`].
pub fn small_worlds(count: usize, seed: u64) -> Result<Vec<Scenario>, SimError> {
    (0..count as u64)
        .map(|k| {
            let s = frta_rng::splitmix64(seed ^ frta_rng::splitmix64(k));
            small_world(3 + (s % 2) as u32, 8 + ((s >> 8) % 5) as u32, s)
        })
        .collect()
}

/// What a world's tours cost and are worth: per robot, from its start (index `tasks`) or a
/// task, to each task.
struct Tables {
    tasks: usize,
    horizon: u32,
    /// `[robot][from][to]`: ticks, and value (`None`: the robot cannot do it).
    ticks: Vec<Vec<Vec<u32>>>,
    value: Vec<Vec<Vec<Option<f64>>>>,
}

/// The ticks a robot at `from` takes to do a task at `to` of `execution` ticks at `speed`.
fn duration(from: Point, to: Point, speed: f64, execution: u32) -> u32 {
    // A hair below the exact quotient: float steps may land a tick early, never late.
    let travel = (from.distance(to) / speed - 1e-9).ceil().max(1.0);
    1 + travel as u32 + execution
}

fn check_size(world: &Scenario) -> Result<(), SimError> {
    world.validate()?;
    let (n, m) = (world.robots.len(), world.tasks.len());
    if m > MAX_TASKS || n > MAX_ROBOTS {
        return Err(SimError::InvalidParameter {
            name: "world",
            reason: format!(
                "{n} robots and {m} tasks: the exact optimum takes at most {MAX_ROBOTS} and \
                 {MAX_TASKS}"
            ),
        });
    }
    Ok(())
}

impl Tables {
    fn of(world: &Scenario) -> Result<Tables, SimError> {
        check_size(world)?;
        let m = world.tasks.len();
        let views: Vec<_> = world.tasks.iter().map(frta_sim::TaskSpec::view).collect();
        let all = OpenTasks::new(&views, (0..m).collect(), world.affinity.target_types());
        let valuer = Valuer::new(Valuation::Common, frta_alloc::CostModel::default());
        let (mut ticks, mut value) = (Vec::new(), Vec::new());
        for r in &world.robots {
            let affinity = world.affinity.robot_affinity(&r.as_combinations)?;
            let speed = r.speed.unwrap_or(1.0);
            let start = Point::new(r.x, r.y);
            let (mut rt, mut rv) = (Vec::new(), Vec::new());
            for from in 0..=m {
                let (at, busy) = if from == m {
                    (start, false)
                } else {
                    (views[from].position, true)
                };
                let robot = RobotView {
                    id: RobotId(r.id),
                    position: at,
                    planned: at,
                    available: world.mission_ticks,
                    busy,
                    speed,
                    affinity: &affinity,
                };
                let eq9 = all.normalised(valuer.cost(), &robot, (at, busy), &[]);
                let mut ft = Vec::with_capacity(m);
                let mut fv = Vec::with_capacity(m);
                for (p, t) in views.iter().enumerate() {
                    ft.push(duration(at, t.position, speed, t.execution_ticks));
                    let q = affinity.get(t.target_type).copied().unwrap_or(0.0);
                    fv.push(if q > 0.0 && p != from {
                        Some(valuer.value(&all, &robot, &eq9, p)?)
                    } else {
                        None
                    });
                }
                rt.push(ft);
                rv.push(fv);
            }
            ticks.push(rt);
            value.push(rv);
        }
        Ok(Tables {
            tasks: m,
            horizon: world.mission_ticks,
            ticks,
            value,
        })
    }

    /// Per subset of tasks: the best value of a tour of robot `r` over exactly it within the
    /// horizon (`None`: no such tour).
    fn tours(&self, r: usize) -> Vec<Option<f64>> {
        let m = self.tasks;
        // Per (subset, last task): the tours that no other beats in both ticks and value.
        let mut front: Vec<Vec<(u32, f64)>> = vec![Vec::new(); (1 << m) * m];
        for t in 0..m {
            let d = self.ticks[r][m][t];
            if let Some(v) = self.value[r][m][t]
                && d <= self.horizon
            {
                front[(1 << t) * m + t].push((d, v));
            }
        }
        let mut best = vec![None; 1 << m];
        best[0] = Some(0.0);
        for set in 1usize..(1 << m) {
            for last in (0..m).filter(|&l| set & (1 << l) != 0) {
                let here = std::mem::take(&mut front[set * m + last]);
                for &(time, val) in &here {
                    best[set] = Some(best[set].map_or(val, |b: f64| b.max(val)));
                    for next in (0..m).filter(|&n| set & (1 << n) == 0) {
                        let Some(v) = self.value[r][last][next] else {
                            continue;
                        };
                        let t2 = time + self.ticks[r][last][next];
                        if t2 <= self.horizon {
                            add(&mut front[(set | 1 << next) * m + next], (t2, val + v));
                        }
                    }
                }
                front[set * m + last] = here;
            }
        }
        best
    }
}

/// `p` into a set of tours that no other beats in both ticks (fewer) and value (more).
fn add(front: &mut Vec<(u32, f64)>, p: (u32, f64)) {
    if front.iter().any(|&(t, v)| t <= p.0 && v >= p.1) {
        return;
    }
    front.retain(|&(t, v)| !(p.0 <= t && p.1 >= v));
    front.push(p);
}

/// The best total of `score` over disjoint subsets, one per robot (each robot's table a
/// value per subset, `None` where it has no tour).
fn combine(per_robot: &[Vec<Option<f64>>], m: usize) -> f64 {
    let full = (1usize << m) - 1;
    // f[u]: the best over the robots so far using tasks within u.
    let mut f: Vec<f64> = vec![0.0; 1 << m];
    for table in per_robot {
        let mut g = vec![f64::NEG_INFINITY; 1 << m];
        for u in 0..=full {
            // Every subset s of u, the empty one included.
            let mut s = u;
            loop {
                if let Some(v) = table[s] {
                    g[u] = g[u].max(v + f[u & !s]);
                }
                if s == 0 {
                    break;
                }
                s = (s - 1) & u;
            }
        }
        f = g;
    }
    f[full]
}

/// The optimum of `world` (static, every task known, no failure, perfect radio).
///
/// # Errors
/// [`SimError::InvalidParameter`] (`world`) for more than [`MAX_ROBOTS`] robots or
/// [`MAX_TASKS`] tasks; [`SimError::Invalid`] for a world the model refuses.
pub fn solve(world: &Scenario) -> Result<Optimum, SimError> {
    let tables = Tables::of(world)?;
    let m = tables.tasks;
    let tours: Vec<Vec<Option<f64>>> = (0..world.robots.len()).map(|r| tables.tours(r)).collect();
    let counts: Vec<Vec<Option<f64>>> = tours
        .iter()
        .map(|t| {
            (0..t.len())
                .map(|s| t[s].map(|_| f64::from(s.count_ones())))
                .collect()
        })
        .collect();
    Ok(Optimum {
        completed: combine(&counts, m).round() as u32,
        reward: combine(&tours, m),
    })
}

/// The most tasks a brute force is given.
pub const MAX_BRUTE_TASKS: usize = 7;

/// The optimum by brute force: every task to a robot or to none, every order of each robot's
/// tasks ([`solve`]'s check, for worlds of at most [`MAX_BRUTE_TASKS`] tasks).
///
/// # Errors
/// As [`solve`]; [`SimError::InvalidParameter`] for more than [`MAX_BRUTE_TASKS`] tasks.
pub fn brute_force(world: &Scenario) -> Result<Optimum, SimError> {
    let tables = Tables::of(world)?;
    let (n, m) = (world.robots.len(), tables.tasks);
    if m > MAX_BRUTE_TASKS {
        return Err(SimError::InvalidParameter {
            name: "world",
            reason: format!("{m} tasks: brute force takes at most {MAX_BRUTE_TASKS}"),
        });
    }
    let mut best = Optimum {
        completed: 0,
        reward: 0.0,
    };
    let assignments = (n as u64 + 1).pow(m as u32);
    for code in 0..assignments {
        let mut owner = vec![n; m];
        let mut c = code;
        for o in &mut owner {
            *o = (c % (n as u64 + 1)) as usize;
            c /= n as u64 + 1;
        }
        let (mut count, mut value, mut ok) = (0, 0.0, true);
        for r in 0..n {
            let mine: Vec<usize> = (0..m).filter(|&t| owner[t] == r).collect();
            match best_order(&tables, r, &mine) {
                Some(v) => {
                    count += mine.len() as u32;
                    value += v;
                }
                None => ok = false,
            }
        }
        if ok {
            best.completed = best.completed.max(count);
            best.reward = best.reward.max(value);
        }
    }
    Ok(best)
}

/// The best value of a tour of robot `r` over `tasks` in some order within the horizon.
fn best_order(tables: &Tables, r: usize, tasks: &[usize]) -> Option<f64> {
    fn go(tb: &Tables, r: usize, left: &mut Vec<usize>, at: usize, time: u32) -> Option<f64> {
        if left.is_empty() {
            return Some(0.0);
        }
        let mut best: Option<f64> = None;
        for k in 0..left.len() {
            let t = left[k];
            let (Some(v), d) = (tb.value[r][at][t], tb.ticks[r][at][t]) else {
                continue;
            };
            if time + d > tb.horizon {
                continue;
            }
            left.remove(k);
            if let Some(rest) = go(tb, r, left, t, time + d) {
                best = Some(best.map_or(v + rest, |b: f64| b.max(v + rest)));
            }
            left.insert(k, t);
        }
        best
    }
    go(tables, r, &mut tasks.to_vec(), tables.tasks, 0)
}

/// What a finished run achieved on the optimum's two objectives: the tasks it completed, and
/// their value on the static yardstick along each robot's tour in the order it completed
/// them.
///
/// # Errors
/// As [`solve`].
pub fn achieved(world: &Scenario, status: &[TaskStatus]) -> Result<Optimum, SimError> {
    let tables = Tables::of(world)?;
    let m = tables.tasks;
    let mut done: Vec<(usize, u32, usize)> = status
        .iter()
        .enumerate()
        .filter_map(|(k, s)| match *s {
            TaskStatus::Completed { robot, tick, .. } => Some((robot, tick, k)),
            _ => None,
        })
        .collect();
    done.sort_unstable();
    let mut reward = 0.0;
    let mut at: Vec<usize> = vec![m; world.robots.len()];
    for &(r, _, k) in &done {
        reward += tables.value[r][at[r]][k].unwrap_or(0.0);
        at[r] = k;
    }
    Ok(Optimum {
        completed: done.len() as u32,
        reward,
    })
}
