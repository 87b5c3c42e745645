//! An experiment split into shards, and its aggregates folded from run reports in run
//! order (whole or from shards, identical bit for bit).

use serde::{Deserialize, Serialize};

use super::metrics::{Metrics, MetricsAccumulator};
use super::results::{CellResult, ExperimentReport};
use super::{CellRun, Experiment, MAX_SHARDS};
use crate::rng::run_seed;
use crate::{RunReport, SimError};

/// Shard `index` of `count` (`index` from 0): the runs of an experiment split without
/// coordination, job `j` (run-major: `run * cells + cell`) going to shard `j % count`, so that
/// every shard gets the same mix of cells and about the same work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, from 0.
    pub index: u32,
    /// How many shards.
    pub count: u32,
}

impl Shard {
    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] unless `count` is from 1 to [`MAX_SHARDS`] and `index`
    /// below `count`.
    pub fn new(index: u32, count: u32) -> Result<Self, SimError> {
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(SimError::InvalidParameter {
                name: "shard",
                reason: format!(
                    "shard {index}/{count}: the count must be from 1 to {MAX_SHARDS} and the index from 0 to count - 1"
                ),
            });
        }
        Ok(Shard { index, count })
    }

    /// Parses `I/N`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for another form or values out of range.
    pub fn parse(s: &str) -> Result<Self, SimError> {
        let bad = || SimError::InvalidParameter {
            name: "shard",
            reason: format!(
                "'{}' is not I/N (for example 0/4: shard 0 of 4)",
                s.chars().take(40).collect::<String>()
            ),
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n)
    }

    /// Whether job `job` belongs to this shard.
    #[must_use]
    pub fn contains(&self, job: u64) -> bool {
        job % u64::from(self.count) == u64::from(self.index)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Aggregates of an experiment built from its runs' reports, folded cell by cell in run
/// order: the runner uses it as runs come in, and it rebuilds an experiment split into shards
/// from their reports, identical bit for bit to the unsplit run.
#[derive(Debug, Clone)]
pub struct Aggregates {
    seed: u64,
    runs: u64,
    cells: Vec<CellResult>,
    acc: Vec<MetricsAccumulator>,
    /// The smallest run index each cell accepts next.
    next: Vec<u64>,
}

impl Aggregates {
    /// Empty aggregates of `exp`'s cells.
    #[must_use]
    pub fn new(exp: &Experiment) -> Self {
        let cells = exp
            .cells
            .iter()
            .map(|c| CellResult {
                scenario: c.scenario.name.clone(),
                condition: c.condition.clone(),
                algorithm: c.algorithm.name().to_owned(),
                runs: 0,
                robots: c.scenario.robots.len() as u32,
                tasks: c.scenario.tasks.len() as u32,
                metrics: Metrics::of(&[]),
            })
            .collect();
        Aggregates::with_cells(exp.seed, exp.runs, cells)
    }

    /// Empty aggregates of an experiment known by its cells (their names, robots and tasks;
    /// runs and metrics are recomputed), for example from shard manifests.
    #[must_use]
    pub fn with_cells(seed: u64, runs: u64, cells: Vec<CellResult>) -> Self {
        Aggregates {
            seed,
            runs,
            acc: vec![MetricsAccumulator::default(); cells.len()],
            next: vec![0; cells.len()],
            cells,
        }
    }

    /// Folds in the report of `job`. Each cell's runs must come in increasing run order, each
    /// once (what makes the result independent of how the runs were split); a shard's runs
    /// leave gaps, which [`missing`](Self::missing) shows.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for an unknown cell or a run out of order.
    pub fn add(&mut self, job: CellRun, report: &RunReport) -> Result<(), SimError> {
        let Some(next) = self.next.get_mut(job.cell) else {
            return Err(SimError::InvalidParameter {
                name: "cell",
                reason: format!("cell {} is not in the experiment", job.cell),
            });
        };
        if job.run < *next || job.run >= self.runs {
            return Err(SimError::InvalidParameter {
                name: "run",
                reason: format!(
                    "cell {}: run {} came after run {} (each run once, in order, below {})",
                    job.cell,
                    job.run,
                    next.saturating_sub(1),
                    self.runs
                ),
            });
        }
        *next = job.run + 1;
        self.acc[job.cell].add(report);
        Ok(())
    }

    /// The cells whose runs are not all in: (cell index, runs in).
    #[must_use]
    pub fn missing(&self) -> Vec<(usize, u64)> {
        self.acc
            .iter()
            .enumerate()
            .filter(|(_, a)| a.runs() < self.runs)
            .map(|(c, a)| (c, a.runs()))
            .collect()
    }

    /// The report.
    #[must_use]
    pub fn finish(self) -> ExperimentReport {
        let results = self
            .cells
            .into_iter()
            .zip(&self.acc)
            .map(|(mut c, a)| {
                c.runs = a.runs();
                c.metrics = a.metrics();
                c
            })
            .collect();
        ExperimentReport {
            seed: self.seed,
            runs: self.runs,
            run_seeds: (0..self.runs).map(|r| run_seed(self.seed, r)).collect(),
            results,
        }
    }
}
