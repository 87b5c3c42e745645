//! What an experiment reports: each cell's result, in JSON and CSV.

use serde::{Deserialize, Serialize};

use super::metrics::Metrics;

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
