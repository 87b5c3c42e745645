//! Experiments: scenarios x algorithms x runs, in parallel, reproducible bit for bit.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use frta_alloc::Allocator;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::rng::run_seed;

mod fingerprint;
mod metrics;
mod results;
mod shards;
mod stats;

use crate::{NoObserver, RunReport, Scenario, SimConfig, SimError, simulate};
pub use fingerprint::Fingerprint;
pub use metrics::{Metrics, MetricsAccumulator};
pub use results::{CellResult, ExperimentReport};
pub use shards::{Aggregates, Shard};
pub use stats::{Accumulator, Stat};

/// The most runs per cell the examples and the Python package accept (aggregates are
/// streamed, so memory does not grow with runs; this bounds the time).
pub const MAX_RUNS: u64 = 1_000_000;

/// The most worker threads an experiment may ask for.
pub const MAX_THREADS: usize = 1024;

/// The most shards an experiment may be split into.
pub const MAX_SHARDS: u32 = 1_000_000;

/// Runs simulated together before their reports are folded into the aggregates: memory stays
/// bounded by this, whatever the number of runs.
const CHUNK_PER_THREAD: usize = 64;

/// One cell of an experiment: a scenario under a condition (a configuration), with one
/// allocator.
#[derive(Clone)]
pub struct Cell {
    /// The scenario.
    pub scenario: Arc<Scenario>,
    /// The condition's name, e.g. `"static"` or `"dynamic"`.
    pub condition: String,
    /// The configuration.
    pub config: SimConfig,
    /// The allocator.
    pub algorithm: Arc<dyn Allocator>,
}

impl std::fmt::Debug for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cell")
            .field("scenario", &self.scenario.name)
            .field("condition", &self.condition)
            .field("algorithm", &self.algorithm.name())
            .finish_non_exhaustive()
    }
}

/// A set of cells, each run `runs` times.
///
/// Run `i` of every cell uses the streams of `run_seed(seed, i)` (common random numbers across
/// cells), so a run's result depends only on the master seed and its index: the same whatever
/// the thread count or scheduling.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The cells, in report order.
    pub cells: Vec<Cell>,
    /// Runs per cell.
    pub runs: u64,
    /// The master seed.
    pub seed: u64,
    /// Worker threads (`None`: rayon's default, one per core).
    pub threads: Option<usize>,
}

/// One run of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CellRun {
    /// The cell's index in the experiment.
    pub cell: usize,
    /// The run index.
    pub run: u64,
}

impl Experiment {
    /// Runs every cell `runs` times in parallel; `progress(done, total)` is called after each
    /// run (from worker threads). Aggregates are folded as the runs come in, so memory does
    /// not grow with `runs`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for zero threads, more than [`MAX_THREADS`], or a pool
    /// that cannot start; the first run error otherwise.
    pub fn run(
        &self,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<ExperimentReport, SimError> {
        self.run_with(None, progress, &mut |_, _| Ok(()))
    }

    /// The jobs of `shard` (all jobs without one), in run-major order.
    #[must_use]
    pub fn jobs(&self, shard: Option<Shard>) -> Vec<CellRun> {
        let cells = self.cells.len() as u64;
        (0..self.runs)
            .flat_map(|run| (0..self.cells.len()).map(move |cell| CellRun { cell, run }))
            .filter(|j| shard.is_none_or(|s| s.contains(j.run * cells + j.cell as u64)))
            .collect()
    }

    /// [`run`](Self::run) restricted to the jobs of `shard` (all when `None`), handing each
    /// run's report to `sink` in job order (deterministic, whatever the thread count) before
    /// folding it into the aggregates. The report's aggregates cover the shard's runs only;
    /// [`Aggregates`] rebuilds the whole experiment's from the shards' run reports.
    ///
    /// # Errors
    /// As [`run`](Self::run), and what `sink` returns.
    pub fn run_with(
        &self,
        shard: Option<Shard>,
        progress: &(dyn Fn(usize, usize) + Sync),
        sink: &mut dyn FnMut(CellRun, &RunReport) -> Result<(), SimError>,
    ) -> Result<ExperimentReport, SimError> {
        self.run_inner(shard, progress, sink, &AtomicBool::new(false))
    }

    /// [`run`](Self::run) that stops soon after `cancel` is set: no run starts after it, the
    /// runs under way finish, and the result is [`SimError::Cancelled`] (for an interactive
    /// caller's Ctrl-C, e.g. the Python package's).
    ///
    /// # Errors
    /// As [`run`](Self::run); [`SimError::Cancelled`] once `cancel` is set.
    pub fn run_cancellable(
        &self,
        progress: &(dyn Fn(usize, usize) + Sync),
        cancel: &AtomicBool,
    ) -> Result<ExperimentReport, SimError> {
        self.run_inner(None, progress, &mut |_, _| Ok(()), cancel)
    }

    fn run_inner(
        &self,
        shard: Option<Shard>,
        progress: &(dyn Fn(usize, usize) + Sync),
        sink: &mut dyn FnMut(CellRun, &RunReport) -> Result<(), SimError>,
        cancel: &AtomicBool,
    ) -> Result<ExperimentReport, SimError> {
        let pool = self.pool()?;
        let jobs = self.jobs(shard);
        let total = jobs.len();
        let done = AtomicUsize::new(0);
        let mut aggregates = Aggregates::new(self);
        let chunk = CHUNK_PER_THREAD * pool.current_num_threads().max(1);
        for batch in jobs.chunks(chunk) {
            let reports = pool.install(|| {
                batch
                    .par_iter()
                    .map(|&job| {
                        if cancel.load(Ordering::Relaxed) {
                            let done = done.load(Ordering::Relaxed);
                            return Err(SimError::Cancelled { done, total });
                        }
                        let rep = self.simulate(job);
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                        rep
                    })
                    .collect::<Result<Vec<RunReport>, SimError>>()
            })?;
            for (&job, rep) in batch.iter().zip(&reports) {
                sink(job, rep)?;
                aggregates.add(job, rep)?;
            }
        }
        Ok(aggregates.finish())
    }

    /// A fingerprint of what the experiment computes: every cell's scenario (as JSON), its
    /// condition and configuration, its algorithm's name, the seed and the runs (FNV-1a, 64
    /// bits, hex). Shards of one experiment share it; [`Aggregates`] users compare it.
    #[must_use]
    pub fn fingerprint(&self) -> String {
        let mut h = Fingerprint::default();
        h.add(&self.seed.to_le_bytes());
        h.add(&self.runs.to_le_bytes());
        for c in &self.cells {
            h.add(c.scenario.to_json().as_bytes());
            h.add(c.condition.as_bytes());
            h.add(
                serde_json::to_string(&c.config)
                    .unwrap_or_default()
                    .as_bytes(),
            );
            h.add(c.algorithm.name().as_bytes());
        }
        h.hex()
    }

    fn simulate(&self, job: CellRun) -> Result<RunReport, SimError> {
        let cell = &self.cells[job.cell];
        simulate(
            &cell.scenario,
            cell.algorithm.as_ref(),
            &cell.config,
            run_seed(self.seed, job.run),
            job.run,
            &mut NoObserver,
        )
    }

    fn pool(&self) -> Result<rayon::ThreadPool, SimError> {
        let mut b = rayon::ThreadPoolBuilder::new();
        match self.threads {
            Some(n) if n == 0 || n > MAX_THREADS => {
                return Err(SimError::InvalidParameter {
                    name: "threads",
                    reason: format!("must be from 1 to {MAX_THREADS}, got {n}"),
                });
            }
            Some(n) => b = b.num_threads(n),
            None => {}
        }
        b.build().map_err(|e| SimError::InvalidParameter {
            name: "threads",
            reason: e.to_string(),
        })
    }
}
