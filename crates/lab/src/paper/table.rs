//! Tables 3 and 4.

use std::fmt::Write as _;

use super::{TABLE_METRICS, metric};
use frta_sim::ExperimentReport;

/// The table of one condition ("static" is the paper's Table 3, "dynamic" its Table 4): per
/// instance and algorithm, mean ± standard deviation of the six metrics.
#[must_use]
pub fn table(report: &ExperimentReport, condition: &str) -> String {
    let mut out = String::new();
    let _ = write!(out, "{:<11} {:<6}", "instance", "algo");
    for (_, title) in TABLE_METRICS {
        let _ = write!(out, " {title:>19}");
    }
    out.push('\n');
    let mut last = String::new();
    for c in report.results.iter().filter(|c| c.condition == condition) {
        if c.scenario != last && !last.is_empty() {
            out.push('\n');
        }
        last.clone_from(&c.scenario);
        let _ = write!(out, "{:<11} {:<6}", c.scenario, c.algorithm);
        for (key, _) in TABLE_METRICS {
            let s = metric(c, key).unwrap_or(frta_sim::Stat {
                mean: 0.0,
                sd: 0.0,
                ci95: 0.0,
            });
            let cell = match key {
                "normalized_affinity" | "resource_utilization" => {
                    format!("{:.3} ± {:.3}", s.mean, s.sd)
                }
                "runtime_ms" => format!("{:.3} ± {:.3}", s.mean, s.sd),
                _ => format!("{:.2} ± {:.2}", s.mean, s.sd),
            };
            let _ = write!(out, " {cell:>19}");
        }
        out.push('\n');
    }
    out
}
