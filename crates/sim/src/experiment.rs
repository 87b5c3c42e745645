//! Experiments: scenarios x algorithms x runs, in parallel, reproducible bit for bit.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use frta_alloc::Allocator;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::rng::run_seed;
use crate::{NoObserver, RunReport, Scenario, SimConfig, SimError, simulate};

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

/// Mean, standard deviation and 95 % confidence half-width of one metric over the runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1); 0 for one run.
    pub sd: f64,
    /// Half-width of the 95 % confidence interval of the mean (Student's t).
    pub ci95: f64,
}

/// Two-sided 97.5 % quantiles of Student's t for 1 to 30 degrees of freedom.
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

impl Stat {
    /// All zero.
    #[must_use]
    pub fn zero() -> Stat {
        Stat {
            mean: 0.0,
            sd: 0.0,
            ci95: 0.0,
        }
    }

    /// The statistics of `xs` (all zero for an empty slice), folded in order by
    /// [`Accumulator`].
    #[must_use]
    pub fn of(xs: &[f64]) -> Stat {
        let mut a = Accumulator::default();
        for &x in xs {
            a.add(x);
        }
        a.stat()
    }
}

/// Mean and variance of a stream of values, one at a time (Welford's algorithm), so that an
/// experiment's memory does not grow with its runs. The same values in the same order give
/// the same result, bit for bit.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Accumulator {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Accumulator {
    /// Adds one value.
    pub fn add(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Values added.
    #[must_use]
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The statistics so far (all zero with no value; sd 0 with one).
    #[must_use]
    pub fn stat(&self) -> Stat {
        let n = self.n;
        if n < 2 {
            return Stat {
                mean: self.mean,
                sd: 0.0,
                ci95: 0.0,
            };
        }
        let sd = (self.m2.max(0.0) / (n - 1) as f64).sqrt();
        let t = usize::try_from(n - 2)
            .ok()
            .and_then(|k| T975.get(k).copied())
            .unwrap_or(1.96);
        Stat {
            mean: self.mean,
            sd,
            ci95: t * sd / (n as f64).sqrt(),
        }
    }
}

/// The aggregated metrics of a cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Completed tasks, %.
    pub completed_pct: Stat,
    /// Normalised affinity.
    pub normalized_affinity: Stat,
    /// Reward sum.
    pub reward_sum: Stat,
    /// Resource utilisation.
    pub resource_utilization: Stat,
    /// Exchanged messages.
    pub messages: Stat,
    /// Allocation run time, ms (wall time).
    pub runtime_ms: Stat,
    /// Distance travelled, px.
    pub distance_travelled: Stat,
    /// Idle robot-ticks.
    pub idle_ticks: Stat,
    /// Failures.
    pub failures: Stat,
    /// Released tasks.
    pub released_tasks: Stat,
    /// Re-allocated tasks.
    pub reallocated_tasks: Stat,
    /// Tick of the last completion (runs without a completion count as 0).
    pub last_completion_tick: Stat,
    /// Retransmissions of the token.
    #[serde(default = "Stat::zero")]
    pub retransmissions: Stat,
    /// Ticks with the token in flight.
    #[serde(default = "Stat::zero")]
    pub ticks_in_flight: Stat,
    /// Ticks with the holder stalled.
    #[serde(default = "Stat::zero")]
    pub ticks_stalled: Stat,
    /// Tasks missed (deadlines).
    #[serde(default = "Stat::zero")]
    pub tasks_missed: Stat,
    /// Mean arrival-to-claim latency.
    #[serde(default = "Stat::zero")]
    pub claim_latency_mean: Stat,
    /// 95th percentile arrival-to-claim latency.
    #[serde(default = "Stat::zero")]
    pub claim_latency_p95: Stat,
    /// Mean arrival-to-completion latency.
    #[serde(default = "Stat::zero")]
    pub completion_latency_mean: Stat,
    /// 95th percentile arrival-to-completion latency.
    #[serde(default = "Stat::zero")]
    pub completion_latency_p95: Stat,
}

/// The values of a run report that [`Metrics`] aggregates, in [`Metrics::named`] order.
fn metric_values(r: &RunReport) -> [f64; METRICS] {
    [
        r.completed_pct,
        r.normalized_affinity,
        r.reward_sum,
        r.resource_utilization,
        r.messages as f64,
        r.runtime_ms,
        r.distance_travelled,
        r.idle_ticks as f64,
        f64::from(r.failures),
        f64::from(r.released_tasks),
        f64::from(r.reallocated_tasks),
        f64::from(r.last_completion_tick.unwrap_or(0)),
        r.retransmissions as f64,
        r.ticks_in_flight as f64,
        r.ticks_stalled as f64,
        f64::from(r.tasks_missed),
        r.claim_latency_mean,
        r.claim_latency_p95,
        r.completion_latency_mean,
        r.completion_latency_p95,
    ]
}

/// The number of aggregated metrics.
const METRICS: usize = 20;

/// [`Metrics`] of a stream of run reports, one at a time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MetricsAccumulator {
    acc: [Accumulator; METRICS],
}

impl MetricsAccumulator {
    /// Adds one run.
    pub fn add(&mut self, r: &RunReport) {
        for (a, x) in self.acc.iter_mut().zip(metric_values(r)) {
            a.add(x);
        }
    }

    /// Runs added.
    #[must_use]
    pub fn runs(&self) -> u64 {
        self.acc[0].count()
    }

    /// The aggregates so far.
    #[must_use]
    pub fn metrics(&self) -> Metrics {
        let s = |k: usize| self.acc[k].stat();
        Metrics {
            completed_pct: s(0),
            normalized_affinity: s(1),
            reward_sum: s(2),
            resource_utilization: s(3),
            messages: s(4),
            runtime_ms: s(5),
            distance_travelled: s(6),
            idle_ticks: s(7),
            failures: s(8),
            released_tasks: s(9),
            reallocated_tasks: s(10),
            last_completion_tick: s(11),
            retransmissions: s(12),
            ticks_in_flight: s(13),
            ticks_stalled: s(14),
            tasks_missed: s(15),
            claim_latency_mean: s(16),
            claim_latency_p95: s(17),
            completion_latency_mean: s(18),
            completion_latency_p95: s(19),
        }
    }
}

impl Metrics {
    /// Aggregates run reports, in order.
    #[must_use]
    pub fn of(reports: &[RunReport]) -> Metrics {
        let mut a = MetricsAccumulator::default();
        for r in reports {
            a.add(r);
        }
        a.metrics()
    }

    /// The metrics by name, in report order.
    #[must_use]
    pub fn named(&self) -> [(&'static str, Stat); METRICS] {
        [
            ("completed_pct", self.completed_pct),
            ("normalized_affinity", self.normalized_affinity),
            ("reward_sum", self.reward_sum),
            ("resource_utilization", self.resource_utilization),
            ("messages", self.messages),
            ("runtime_ms", self.runtime_ms),
            ("distance_travelled", self.distance_travelled),
            ("idle_ticks", self.idle_ticks),
            ("failures", self.failures),
            ("released_tasks", self.released_tasks),
            ("reallocated_tasks", self.reallocated_tasks),
            ("last_completion_tick", self.last_completion_tick),
            ("retransmissions", self.retransmissions),
            ("ticks_in_flight", self.ticks_in_flight),
            ("ticks_stalled", self.ticks_stalled),
            ("tasks_missed", self.tasks_missed),
            ("claim_latency_mean", self.claim_latency_mean),
            ("claim_latency_p95", self.claim_latency_p95),
            ("completion_latency_mean", self.completion_latency_mean),
            ("completion_latency_p95", self.completion_latency_p95),
        ]
    }
}

/// The result of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// The scenario's name (e.g. `"instance1"`).
    pub scenario: String,
    /// The condition's name (e.g. `"static"`).
    pub condition: String,
    /// The allocator's name.
    pub algorithm: String,
    /// Runs.
    pub runs: u64,
    /// The scenario's robots.
    #[serde(default)]
    pub robots: u32,
    /// The scenario's tasks.
    #[serde(default)]
    pub tasks: u32,
    /// Aggregates.
    pub metrics: Metrics,
}

/// Everything an experiment measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentReport {
    /// The master seed.
    pub seed: u64,
    /// Runs per cell.
    pub runs: u64,
    /// The seed of each run index (the same for every cell).
    pub run_seeds: Vec<u64>,
    /// One entry per cell, in experiment order.
    pub results: Vec<CellResult>,
}

impl ExperimentReport {
    /// The report as pretty JSON.
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The aggregates as CSV: one row per cell, `mean`, `sd` and `ci95` columns per metric.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::from("scenario,condition,algorithm,runs");
        let names = self
            .results
            .first()
            .map(|c| c.metrics.named().map(|(n, _)| n));
        if let Some(names) = names {
            for n in names {
                out.push_str(&format!(",{n}_mean,{n}_sd,{n}_ci95"));
            }
        }
        out.push('\n');
        for c in &self.results {
            out.push_str(&format!(
                "{},{},{},{}",
                csv(&c.scenario),
                csv(&c.condition),
                csv(&c.algorithm),
                c.runs
            ));
            for (_, s) in c.metrics.named() {
                out.push_str(&format!(",{},{},{}", s.mean, s.sd, s.ci95));
            }
            out.push('\n');
        }
        out
    }

    /// The cell for `(scenario, condition, algorithm)`, if any.
    #[must_use]
    pub fn cell(&self, scenario: &str, condition: &str, algorithm: &str) -> Option<&CellResult> {
        self.results.iter().find(|c| {
            c.scenario == scenario && c.condition == condition && c.algorithm == algorithm
        })
    }
}

fn csv(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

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
    /// [`Merge`] rebuilds the whole experiment's from the shards' run reports.
    ///
    /// # Errors
    /// As [`run`](Self::run), and what `sink` returns.
    pub fn run_with(
        &self,
        shard: Option<Shard>,
        progress: &(dyn Fn(usize, usize) + Sync),
        sink: &mut dyn FnMut(CellRun, &RunReport) -> Result<(), SimError>,
    ) -> Result<ExperimentReport, SimError> {
        let pool = self.pool()?;
        let jobs = self.jobs(shard);
        let total = jobs.len();
        let done = AtomicUsize::new(0);
        let mut merge = Merge::new(self);
        let chunk = CHUNK_PER_THREAD * pool.current_num_threads().max(1);
        for batch in jobs.chunks(chunk) {
            let reports = pool.install(|| {
                batch
                    .par_iter()
                    .map(|&job| {
                        let rep = self.simulate(job);
                        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                        rep
                    })
                    .collect::<Result<Vec<RunReport>, SimError>>()
            })?;
            for (&job, rep) in batch.iter().zip(&reports) {
                sink(job, rep)?;
                merge.add(job, rep)?;
            }
        }
        Ok(merge.finish())
    }

    /// A fingerprint of what the experiment computes: every cell's scenario (as JSON), its
    /// condition and configuration, its algorithm's name, the seed and the runs (FNV-1a, 64
    /// bits, hex). Shards of one experiment share it; [`Merge`] users compare it.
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

/// Aggregates of an experiment built from its runs' reports, folded cell by cell in run
/// order: the runner uses it as runs come in, and it rebuilds an experiment split into shards
/// from their reports, identical bit for bit to the unsplit run.
#[derive(Debug, Clone)]
pub struct Merge {
    seed: u64,
    runs: u64,
    cells: Vec<CellResult>,
    acc: Vec<MetricsAccumulator>,
    /// The smallest run index each cell accepts next.
    next: Vec<u64>,
}

/// FNV-1a, 64 bits, over byte strings each closed by a separator: a fingerprint that is the
/// same on every platform and release (not for security), of an experiment
/// ([`Experiment::fingerprint`]) or of a study's rows, so that shards of one run can be told
/// from shards of another.
///
/// ```
/// let mut f = frta_sim::Fingerprint::default();
/// f.add(b"ab");
/// f.add(b"c");
/// let mut g = frta_sim::Fingerprint::default();
/// g.add(b"a");
/// g.add(b"bc");
/// assert_ne!(f.hex(), g.hex()); // the separator tells the parts apart
/// assert_eq!(f.hex().len(), 16);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fingerprint(u64);

impl Default for Fingerprint {
    fn default() -> Self {
        Fingerprint(0xcbf2_9ce4_8422_2325)
    }
}

impl Fingerprint {
    /// Adds `bytes`, then a separator, so that ("ab", "c") and ("a", "bc") differ.
    pub fn add(&mut self, bytes: &[u8]) {
        for &b in bytes.iter().chain(&[0xff]) {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash as 16 lower-case hexadecimal digits.
    #[must_use]
    pub fn hex(self) -> String {
        format!("{:016x}", self.0)
    }
}

impl Merge {
    /// An empty merge of `exp`'s cells.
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
        Merge::with_cells(exp.seed, exp.runs, cells)
    }

    /// An empty merge of an experiment known by its cells (their names, robots and tasks;
    /// runs and metrics are recomputed), for example from shard manifests.
    #[must_use]
    pub fn with_cells(seed: u64, runs: u64, cells: Vec<CellResult>) -> Self {
        Merge {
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
