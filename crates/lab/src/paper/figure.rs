//! Figures 4-7 as SVG ([`crate::chart::grouped_bars`] over an experiment's report).

use super::metric;
use crate::chart::grouped_bars;
use frta_sim::ExperimentReport;

/// A figure in the layout of the paper's Figures 4-7: one panel per condition, grouped bars per
/// scenario (one bar per algorithm), error bars of one standard deviation. SVG text.
#[must_use]
pub fn figure_svg(report: &ExperimentReport, key: &str, title: &str) -> String {
    let conditions: Vec<String> = dedup(report.results.iter().map(|c| c.condition.clone()));
    let scenarios: Vec<String> = dedup(report.results.iter().map(|c| c.scenario.clone()));
    let algos: Vec<String> = dedup(report.results.iter().map(|c| c.algorithm.clone()));
    let value = |p: usize, g: usize, s: usize| {
        report
            .cell(&scenarios[g], &conditions[p], &algos[s])
            .and_then(|c| metric(c, key))
    };
    grouped_bars(title, &conditions, &scenarios, &algos, &value)
}

fn dedup(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for x in it {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}
