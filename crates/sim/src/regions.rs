//! The scale-out mode: one mission token per region of the world (docs/design.md, "Scale-out").
//!
//! The paper's model has one token and one hand-over per tick, so a team allocates at most a
//! couple of tasks per tick whatever its size. Here the world is cut into a grid of regions;
//! each region has its own token over its own robots and tasks, run as a [`World`] of its own
//! with its own random streams. Regions share nothing while they run, so they run on all
//! cores at once and the result does not depend on the thread count.

use frta_alloc::Allocator;
use frta_token::{MissionToken, TokenSet};
use rand_chacha::rand_core::Rng;
use rayon::prelude::*;

use crate::observer::Observer;
use crate::rng::{Stream, splitmix64};
use crate::{RunReport, Scenario, SimConfig, SimError, Tokens, World};

/// One region of a [`Partition`]: a grid cell (with the cells merged into it), its robots,
/// its tasks, and the scenario of that part alone.
#[derive(Debug, Clone)]
pub struct Region {
    /// Column and row of the region's grid cell.
    pub cell: (u32, u32),
    /// The region's robots, as indices into the whole scenario's robots.
    pub robots: Vec<usize>,
    /// The region's tasks, as indices into the whole scenario's tasks.
    pub tasks: Vec<usize>,
    /// The scenario of the region: the whole world, the region's robots and tasks (ids kept),
    /// in the whole scenario's order.
    pub scenario: Scenario,
}

/// The world cut into regions, one token each.
///
/// The cut is a grid of `columns x rows` cells of equal size, about as many as asked and as
/// square as the world allows. A robot belongs to the cell of its start position, a task to
/// the cell of its position. A cell without robots gives its tasks to the nearest cell (by
/// centre distance, then lowest index) that has robots; then a cell without tasks gives its
/// robots to the nearest cell that has tasks (if any has). Robots never change region: a
/// robot claims only its region's tasks, so a failed robot's tasks go back to the token that
/// owns them.
///
/// ```
/// use frta_sim::{Partition, Scenario, Tokens};
/// let scenario = Scenario::paper_instance(4)?;
/// let part = Partition::new(&scenario, Tokens::Count(4))?;
/// assert!(part.len() >= 1 && part.len() <= 4);
/// let robots: usize = part.regions().iter().map(|r| r.robots.len()).sum();
/// let tasks: usize = part.regions().iter().map(|r| r.tasks.len()).sum();
/// assert_eq!((robots, tasks), (scenario.robots.len(), scenario.tasks.len()));
/// # Ok::<(), frta_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Partition {
    regions: Vec<Region>,
    columns: u32,
    rows: u32,
}

impl Partition {
    /// Cuts `scenario`'s world for `tokens`.
    ///
    /// # Errors
    /// [`SimError::Invalid`] for an invalid scenario, [`SimError::InvalidParameter`] for an
    /// invalid count.
    pub fn new(scenario: &Scenario, tokens: Tokens) -> Result<Self, SimError> {
        scenario.validate()?;
        tokens.validate()?;
        let want = tokens.cells(scenario.robots.len());
        let (w, h) = (scenario.world.width, scenario.world.height);
        let columns = ((f64::from(want) * w / h).sqrt().round() as u32).clamp(1, want);
        let rows = want.div_ceil(columns).max(1);
        let cell_of = |x: f64, y: f64| {
            let c = ((x / w * f64::from(columns)) as u32).min(columns - 1);
            let r = ((y / h * f64::from(rows)) as u32).min(rows - 1);
            (r * columns + c) as usize
        };
        let n = (columns * rows) as usize;
        let mut robots = vec![Vec::new(); n];
        let mut tasks = vec![Vec::new(); n];
        for (i, r) in scenario.robots.iter().enumerate() {
            robots[cell_of(r.x, r.y)].push(i);
        }
        for (k, t) in scenario.tasks.iter().enumerate() {
            tasks[cell_of(t.x, t.y)].push(k);
        }
        let centre = |c: usize| {
            let (col, row) = (c as u32 % columns, c as u32 / columns);
            (f64::from(col) + 0.5, f64::from(row) + 0.5)
        };
        give_to_nearest(&mut tasks, &robots, &centre);
        give_to_nearest(&mut robots, &tasks, &centre);
        let occupied: Vec<usize> = (0..n).filter(|&c| !robots[c].is_empty()).collect();
        let regions = occupied
            .into_iter()
            .map(|c| {
                let (mut rs, mut ts) = (
                    std::mem::take(&mut robots[c]),
                    std::mem::take(&mut tasks[c]),
                );
                rs.sort_unstable();
                ts.sort_unstable();
                Region {
                    cell: (c as u32 % columns, c as u32 / columns),
                    scenario: Scenario {
                        name: format!("{} (region {c})", scenario.name),
                        robots: rs.iter().map(|&i| scenario.robots[i].clone()).collect(),
                        tasks: ts.iter().map(|&k| scenario.tasks[k].clone()).collect(),
                        description: scenario.description.clone(),
                        source: scenario.source.clone(),
                        world: scenario.world,
                        mission_ticks: scenario.mission_ticks,
                        affinity: scenario.affinity.clone(),
                        base_station: scenario.base_station,
                    },
                    robots: rs,
                    tasks: ts,
                }
            })
            .collect();
        Ok(Partition {
            regions,
            columns,
            rows,
        })
    }

    /// The regions, in grid order (row by row).
    #[must_use]
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// The number of regions (tokens).
    #[must_use]
    pub fn len(&self) -> usize {
        self.regions.len()
    }

    /// Whether there is no region (never, for a valid scenario: it has a robot).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.regions.is_empty()
    }

    /// The grid's columns and rows.
    #[must_use]
    pub fn grid(&self) -> (u32, u32) {
        (self.columns, self.rows)
    }
}

/// Gives the items of every cell with no `owners` to the nearest cell that has owners (by
/// centre distance, ties to the lowest index); nothing moves if no cell has owners.
fn give_to_nearest(
    items: &mut [Vec<usize>],
    owners: &[Vec<usize>],
    centre: &dyn Fn(usize) -> (f64, f64),
) {
    let holders: Vec<usize> = (0..owners.len())
        .filter(|&c| !owners[c].is_empty())
        .collect();
    if holders.is_empty() {
        return;
    }
    for c in 0..items.len() {
        if !owners[c].is_empty() || items[c].is_empty() {
            continue;
        }
        let (x, y) = centre(c);
        let to = holders
            .iter()
            .copied()
            .min_by(|&a, &b| {
                let d = |o: usize| {
                    let (ox, oy) = centre(o);
                    (ox - x).powi(2) + (oy - y).powi(2)
                };
                d(a).total_cmp(&d(b)).then(a.cmp(&b))
            })
            .unwrap_or(c);
        let moved = std::mem::take(&mut items[c]);
        items[to].extend(moved);
    }
}

/// The run seed of region `k` of a run seeded with `run_seed`: its own stream, so that every
/// region draws independently and no draw of the one-token mode shifts.
#[must_use]
pub fn region_seed(run_seed: u64, k: usize) -> u64 {
    let mut rng = crate::rng::stream(run_seed, Stream::Region);
    let base = rng.next_u64();
    splitmix64(base ^ splitmix64(k as u64))
}

/// One run in the scale-out mode: a [`World`] per region of a [`Partition`].
///
/// ```
/// use frta_sim::{Partition, Regions, Scenario, SimConfig, Tokens};
/// let scenario = Scenario::paper_instance(4)?;
/// let part = Partition::new(&scenario, Tokens::Count(4))?;
/// let frta = frta_alloc::Frta::new();
/// let config = SimConfig::default();
/// let mut run = Regions::new(&scenario, &part, &frta, &config, 7, 0)?;
/// run.run()?;
/// let report = run.report();
/// assert_eq!(report.tasks, 500);
/// run.token_set()?.check_invariants()?; // the tokens still partition the mission
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Regions<'a> {
    scenario: &'a Scenario,
    partition: &'a Partition,
    config: &'a SimConfig,
    worlds: Vec<World<'a>>,
    seed: u64,
    run: u64,
}

impl std::fmt::Debug for Regions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Regions")
            .field("scenario", &self.scenario.name)
            .field("regions", &self.worlds.len())
            .field("tick", &self.tick())
            .finish_non_exhaustive()
    }
}

impl<'a> Regions<'a> {
    /// A run of `scenario`, cut by `partition` (made from the same scenario), with
    /// `allocator` under `config`; region `k` is seeded with [`region_seed`]`(run_seed, k)`.
    ///
    /// # Errors
    /// As [`World::new`]; [`SimError::InvalidParameter`] if the partition does not cover
    /// the scenario's robots and tasks.
    pub fn new(
        scenario: &'a Scenario,
        partition: &'a Partition,
        allocator: &'a dyn Allocator,
        config: &'a SimConfig,
        run_seed: u64,
        run: u64,
    ) -> Result<Self, SimError> {
        let robots: usize = partition.regions.iter().map(|r| r.robots.len()).sum();
        let tasks: usize = partition.regions.iter().map(|r| r.tasks.len()).sum();
        if robots != scenario.robots.len() || tasks != scenario.tasks.len() {
            return Err(SimError::InvalidParameter {
                name: "partition",
                reason: format!(
                    "covers {robots} robots and {tasks} tasks, the scenario has {} and {}",
                    scenario.robots.len(),
                    scenario.tasks.len()
                ),
            });
        }
        let worlds = partition
            .regions
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let seed = region_seed(run_seed, k);
                let w = World::new(&r.scenario, allocator, config, seed, run)?;
                let n = partition.regions.len();
                Ok(w.in_team_of(scenario.robots.len()).in_region(k, n))
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        Ok(Regions {
            scenario,
            partition,
            config,
            worlds,
            seed: run_seed,
            run,
        })
    }

    /// Every unfinished region simulates its next tick, on all cores.
    ///
    /// # Errors
    /// The first region's error, in region order.
    pub fn step(&mut self) -> Result<(), SimError> {
        let results: Vec<Result<(), SimError>> = self
            .worlds
            .par_iter_mut()
            .filter(|w| !w.is_done())
            .map(|w| w.step().map(|_| ()))
            .collect();
        results.into_iter().collect()
    }

    /// Every unfinished region simulates its next tick, one after the other in region order,
    /// telling `observer` (each region's events and its own [`crate::WorldView`]).
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn step_observed(&mut self, observer: &mut dyn Observer) -> Result<(), SimError> {
        for w in self.worlds.iter_mut().filter(|w| !w.is_done()) {
            w.step_observed(observer)?;
        }
        Ok(())
    }

    /// Runs every region to its end, on all cores (regions never wait for each other).
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn run(&mut self) -> Result<(), SimError> {
        let results: Vec<Result<(), SimError>> = self
            .worlds
            .par_iter_mut()
            .map(|w| {
                while !w.is_done() {
                    w.step()?;
                }
                Ok(())
            })
            .collect();
        results.into_iter().collect()
    }

    /// Whether every region has ended.
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.worlds.iter().all(World::is_done)
    }

    /// The last tick simulated by any region.
    #[must_use]
    pub fn tick(&self) -> u32 {
        self.worlds.iter().map(World::tick).max().unwrap_or(0)
    }

    /// The regions' worlds, in partition order.
    #[must_use]
    pub fn worlds(&self) -> &[World<'a>] {
        &self.worlds
    }

    /// Mutable access to the regions' worlds (to schedule failures, say).
    pub fn worlds_mut(&mut self) -> &mut [World<'a>] {
        &mut self.worlds
    }

    /// The partition the run uses.
    #[must_use]
    pub fn partition(&self) -> &Partition {
        self.partition
    }

    /// The regions' tokens as one [`TokenSet`] (copies), whose check extends the token's
    /// guarantees across regions.
    ///
    /// # Errors
    /// [`SimError::Token`] if two regions' tokens share a robot or a task (a defect).
    pub fn token_set(&self) -> Result<TokenSet, SimError> {
        let tokens: Vec<MissionToken> = self.worlds.iter().map(|w| w.token().clone()).collect();
        Ok(TokenSet::from_tokens(tokens)?)
    }

    /// Each task's state, by the scenario's task index (robots by the scenario's index),
    /// gathered from the regions.
    #[must_use]
    pub fn task_status(&self) -> Vec<crate::TaskStatus> {
        use crate::TaskStatus;
        let mut out = vec![TaskStatus::Pending; self.scenario.tasks.len()];
        for (w, region) in self.worlds.iter().zip(self.partition.regions()) {
            let robot = |i: usize| region.robots[i];
            for (k, s) in region.tasks.iter().zip(w.task_status()) {
                out[*k] = match *s {
                    TaskStatus::Claimed {
                        robot: r,
                        capability,
                    } => TaskStatus::Claimed {
                        robot: robot(r),
                        capability,
                    },
                    TaskStatus::Completed {
                        robot: r,
                        capability,
                        tick,
                    } => TaskStatus::Completed {
                        robot: robot(r),
                        capability,
                        tick,
                    },
                    other => other,
                };
            }
        }
        out
    }

    /// The whole run's report, merged from the regions': counts and sums added, means
    /// weighted, percentiles over all tasks, ticks the longest region's.
    #[must_use]
    pub fn report(&self) -> RunReport {
        let parts: Vec<crate::report::Part<'_>> = self.worlds.iter().map(World::part).collect();
        let of = crate::report::Of {
            scenario: self.scenario,
            algorithm: self.worlds.first().map_or("", World::algorithm),
            protocol: self.config.coordination.name(),
            utilization: self.config.utilization,
            seed: self.seed,
            run: self.run,
        };
        crate::report::build(&of, &parts)
    }
}
