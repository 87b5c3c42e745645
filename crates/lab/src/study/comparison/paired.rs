//! Paired comparisons: every contender of a cell runs on the same world draws (the same run
//! seeds), so FRTA and a rival are compared run by run. A comparison is the mean of the
//! per-run differences (FRTA's minus the rival's) with its 95 % confidence interval
//! (Student's t over the runs both have a value for), and its word follows the interval:
//! `better` or `worse` when it excludes 0 (for a metric where less is better, better means
//! less), `indistinguishable` when it does not. Also each cell's frontier of completion
//! against messages, and completion against the claims budget.
//!
//! ```
//! use frta_lab::study::comparison::paired::verdict;
//! use frta_sim::Stat;
//! let ci = |mean, ci95| Stat { mean, sd: 0.0, ci95 };
//! assert_eq!(verdict("completed_pct", ci(2.0, 1.0)), "better");
//! assert_eq!(verdict("messages", ci(2.0, 1.0)), "worse");
//! assert_eq!(verdict("completed_pct", ci(2.0, 3.0)), "indistinguishable");
//! ```

use serde::{Deserialize, Serialize};

use super::{METRICS, Measure, Row, budget_name, higher_is_better, label};
use frta_sim::Stat;

/// FRTA's contenders on the page: the paper's token, a token per region, a relayed token.
pub const FRTA_CONTENDERS: [&str; 3] = ["FRTA", "FRTA-regions", "FRTA-relay"];

/// The rivals they are held against, by their labels.
pub const RIVALS: [&str; 3] = ["auction", "CBBA", "planner"];

/// One paired comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    /// The cell: scenario, condition, radio, budget (`None`: unlimited).
    pub scenario: String,
    /// `"static"` or `"dynamic"`.
    pub condition: String,
    /// `"perfect"`, `"lossy"` or `"short"`.
    pub radio: String,
    /// The claims budget.
    pub budget: Option<u32>,
    /// The contender, as on the page (`FRTA`, `FRTA-regions`, `FRTA-relay`).
    pub contender: String,
    /// The rival, as on the page (`auction`, `CBBA`, `planner`).
    pub against: String,
    /// The metric, as in [`METRICS`].
    pub metric: String,
    /// The mean of the contender's value minus the rival's, over the paired runs.
    pub diff_mean: f64,
    /// Its 95 % confidence interval.
    pub ci95: [f64; 2],
    /// `better`, `worse` or `indistinguishable`, by the interval.
    pub verdict: String,
    /// The runs paired (those where both had a value).
    pub pairs: u64,
}

/// The word for a paired difference `d` on `metric`: better or worse when its interval
/// excludes 0, else indistinguishable.
#[must_use]
pub fn verdict(metric: &str, d: Stat) -> &'static str {
    let (lo, hi) = (d.mean - d.ci95, d.mean + d.ci95);
    let higher = higher_is_better(metric).unwrap_or(true);
    if lo > 0.0 {
        if higher { "better" } else { "worse" }
    } else if hi < 0.0 {
        if higher { "worse" } else { "better" }
    } else {
        "indistinguishable"
    }
}

/// The paired difference of `a` and `b` on `metric` over the runs both have it for, and
/// their number (`None` for fewer than two).
#[must_use]
pub fn difference(a: &Measure, b: &Measure, metric: &str) -> Option<(Stat, usize)> {
    let (xa, xb) = (a.values.get(metric)?, b.values.get(metric)?);
    let d: Vec<f64> = xa
        .iter()
        .zip(xb)
        .filter_map(|(x, y)| Some((*x)? - (*y)?))
        .collect();
    (d.len() >= 2).then(|| (Stat::of(&d), d.len()))
}

/// The measure labelled `name` in `r`.
#[must_use]
pub fn find<'r>(r: &'r Row, name: &str) -> Option<&'r Measure> {
    r.measures.iter().find(|m| label(m) == name)
}

/// Every paired comparison of an FRTA contender with a rival, per cell and metric.
#[must_use]
pub fn paired(rows: &[Row]) -> Vec<Paired> {
    let mut out = Vec::new();
    for r in rows {
        for c in FRTA_CONTENDERS {
            let Some(a) = find(r, c) else { continue };
            for rival in RIVALS {
                let Some(b) = find(r, rival) else { continue };
                for (metric, _) in METRICS {
                    let Some((d, n)) = difference(a, b, metric) else {
                        continue;
                    };
                    out.push(Paired {
                        scenario: r.scenario.clone(),
                        condition: r.condition.clone(),
                        radio: r.radio.clone(),
                        budget: r.budget,
                        contender: c.to_owned(),
                        against: rival.to_owned(),
                        metric: metric.to_owned(),
                        diff_mean: d.mean,
                        ci95: [d.mean - d.ci95, d.mean + d.ci95],
                        verdict: verdict(metric, d).to_owned(),
                        pairs: n as u64,
                    });
                }
            }
        }
    }
    out
}

/// Per contender of `r`: whether it is on the cell's frontier of completion (more is better)
/// against messages (fewer is better): no other has at least its completion with fewer
/// messages, or more completion with at most its messages.
#[must_use]
pub fn frontier(r: &Row) -> Vec<bool> {
    let pts: Vec<Option<(f64, f64)>> = r
        .measures
        .iter()
        .map(|m| Some((m.mean("completed_pct")?, m.mean("messages")?)))
        .collect();
    pts.iter()
        .map(|p| {
            let Some((c, n)) = *p else { return false };
            !pts.iter()
                .flatten()
                .any(|&(c2, n2)| (c2 >= c && n2 < n) || (c2 > c && n2 <= n))
        })
        .collect()
}

/// The frontier figure: a panel per cell, each contender at (messages, completion), those on
/// the frontier filled.
#[must_use]
pub fn frontier_figure(rows: &[&Row], names: &[String]) -> String {
    let panels: Vec<crate::chart::ScatterPanel> = rows
        .iter()
        .map(|r| {
            let on = frontier(r);
            let points = r
                .measures
                .iter()
                .enumerate()
                .filter_map(|(k, m)| {
                    Some((k, m.mean("messages")?, m.mean("completed_pct")?, on[k]))
                })
                .collect();
            (
                format!("{} {} {}", r.scenario, r.condition, r.radio),
                points,
            )
        })
        .collect();
    crate::chart::scatter_grid(
        "Completion against messages, every cell",
        ("messages", "completed %", 100.0),
        names,
        &panels,
        6,
    )
}

/// Completion against the claims budget, a panel per radio, each point the mean over the
/// instances and conditions; `None` when one budget was run.
#[must_use]
pub fn budget_figure(rows: &[Row], names: &[String]) -> Option<String> {
    let mut budgets: Vec<Option<u32>> = Vec::new();
    for r in rows {
        if !budgets.contains(&r.budget) {
            budgets.push(r.budget);
        }
    }
    if budgets.len() < 2 {
        return None;
    }
    // Unlimited last.
    budgets.sort_by_key(|b| b.unwrap_or(u32::MAX));
    let labels: Vec<String> = budgets.iter().map(|&b| budget_name(b)).collect();
    let radios = ["perfect", "lossy", "short"];
    let panels: Vec<crate::chart::LinePanel<'_>> = radios
        .iter()
        .map(|&radio| crate::chart::LinePanel {
            title: radio,
            lines: (0..names.len())
                .map(|k| {
                    budgets
                        .iter()
                        .map(|&b| mean_completion(rows, radio, b, k))
                        .collect()
                })
                .collect(),
        })
        .collect();
    Some(crate::chart::line_panels(
        "Completed tasks (%) against the claims budget (mean over instances and conditions)",
        &labels,
        names,
        &panels,
    ))
}

/// The mean completion of contender `k` over the rows of `radio` at budget `b`.
fn mean_completion(rows: &[Row], radio: &str, b: Option<u32>, k: usize) -> Option<f64> {
    let v: Vec<f64> = rows
        .iter()
        .filter(|r| r.radio == radio && r.budget == b)
        .filter_map(|r| r.measures.get(k)?.mean("completed_pct"))
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}
