//! Experiments: scenarios x algorithms x runs, in parallel, reproducible bit for bit.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use frta_alloc::Allocator;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::rng::run_seed;
use crate::{NoObserver, RunReport, Scenario, SimConfig, SimError, simulate};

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
    /// The statistics of `xs` (all zero for an empty slice).
    #[must_use]
    pub fn of(xs: &[f64]) -> Stat {
        let n = xs.len();
        if n == 0 {
            return Stat {
                mean: 0.0,
                sd: 0.0,
                ci95: 0.0,
            };
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        if n == 1 {
            return Stat {
                mean,
                sd: 0.0,
                ci95: 0.0,
            };
        }
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
        let sd = var.sqrt();
        let t = T975.get(n - 2).copied().unwrap_or(1.96);
        Stat {
            mean,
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
}

impl Metrics {
    /// Aggregates run reports.
    #[must_use]
    pub fn of(reports: &[RunReport]) -> Metrics {
        let s =
            |f: &dyn Fn(&RunReport) -> f64| Stat::of(&reports.iter().map(f).collect::<Vec<_>>());
        Metrics {
            completed_pct: s(&|r| r.completed_pct),
            normalized_affinity: s(&|r| r.normalized_affinity),
            reward_sum: s(&|r| r.reward_sum),
            resource_utilization: s(&|r| r.resource_utilization),
            messages: s(&|r| r.messages as f64),
            runtime_ms: s(&|r| r.runtime_ms),
            distance_travelled: s(&|r| r.distance_travelled),
            idle_ticks: s(&|r| r.idle_ticks as f64),
            failures: s(&|r| f64::from(r.failures)),
            released_tasks: s(&|r| f64::from(r.released_tasks)),
            reallocated_tasks: s(&|r| f64::from(r.reallocated_tasks)),
            last_completion_tick: s(&|r| f64::from(r.last_completion_tick.unwrap_or(0))),
        }
    }

    /// The metrics by name, in report order.
    #[must_use]
    pub fn named(&self) -> [(&'static str, Stat); 12] {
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
    /// Aggregates.
    pub metrics: Metrics,
    /// Every run's report (empty after [`ExperimentReport::without_runs`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reports: Vec<RunReport>,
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
    /// The report without the per-run reports (aggregates only).
    #[must_use]
    pub fn without_runs(mut self) -> Self {
        for c in &mut self.results {
            c.reports.clear();
        }
        self
    }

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

impl Experiment {
    /// Runs every cell `runs` times in parallel; `progress(done, total)` is called after each
    /// run (from worker threads).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for zero threads or a pool that cannot start; the first
    /// run error otherwise.
    pub fn run(
        &self,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<ExperimentReport, SimError> {
        let jobs: Vec<(usize, u64)> = (0..self.cells.len())
            .flat_map(|c| (0..self.runs).map(move |r| (c, r)))
            .collect();
        let total = jobs.len();
        let done = AtomicUsize::new(0);
        let work = || {
            jobs.par_iter()
                .map(|&(c, r)| {
                    let cell = &self.cells[c];
                    let rep = simulate(
                        &cell.scenario,
                        cell.algorithm.as_ref(),
                        &cell.config,
                        run_seed(self.seed, r),
                        r,
                        &mut NoObserver,
                    );
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                    rep
                })
                .collect::<Result<Vec<RunReport>, SimError>>()
        };
        let reports = match self.threads {
            Some(0) => {
                return Err(SimError::InvalidParameter {
                    name: "threads",
                    reason: "must be at least 1".into(),
                });
            }
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| SimError::InvalidParameter {
                    name: "threads",
                    reason: e.to_string(),
                })?
                .install(work)?,
            None => work()?,
        };
        let mut results = Vec::with_capacity(self.cells.len());
        let per = self.runs as usize;
        for (c, chunk) in reports
            .chunks(per.max(1))
            .enumerate()
            .take(self.cells.len())
        {
            let cell = &self.cells[c];
            results.push(CellResult {
                scenario: cell.scenario.name.clone(),
                condition: cell.condition.clone(),
                algorithm: cell.algorithm.name().to_owned(),
                runs: self.runs,
                metrics: Metrics::of(chunk),
                reports: chunk.to_vec(),
            });
        }
        if per == 0 {
            for cell in &self.cells {
                results.push(CellResult {
                    scenario: cell.scenario.name.clone(),
                    condition: cell.condition.clone(),
                    algorithm: cell.algorithm.name().to_owned(),
                    runs: 0,
                    metrics: Metrics::of(&[]),
                    reports: Vec::new(),
                });
            }
        }
        Ok(ExperimentReport {
            seed: self.seed,
            runs: self.runs,
            run_seeds: (0..self.runs).map(|r| run_seed(self.seed, r)).collect(),
            results,
        })
    }
}
