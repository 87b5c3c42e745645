//! The paper's experiments: the plan, Tables 3 and 4, the stated comparisons and Figures 4-7.
//!
//! The comparisons the paper states are shipped as data (`data/paper-claims.json`, one entry
//! per checkable claim) and judged against measured means as the data file suggests:
//! directional claims (at least 0 %, lowest, highest, slower than, dynamic below / above
//! static) hold or not on the means; a stated relative magnitude is *reproduced* when the sign
//! matches and the measured figure is within half of the stated magnitude or 1 percentage
//! point of it, whichever is larger; an "at least X %" claim when the measured difference is
//! positive and at least X minus that tolerance; message ratios within a factor of 1.5; stated
//! absolute values within 1 percentage point (completion) or 1 % (utilisation).

use std::sync::Arc;

use frta_alloc::{Allocator, by_name};

use frta_sim::{Cell, Experiment, Scenario, SimConfig, SimError};

mod check;
mod claims;
mod figure;
mod table;

pub use check::{CompletionReading, check_claims, check_claims_with, format_claims};
pub use claims::{Check, Claim, ClaimKind, ClaimResult, claims};
pub use figure::figure_svg;
pub use table::table;

/// The master seed of the reproduction (`reproduce_paper --seed`, `run_scenario --seed` and
/// the Python package's default): the paper's DOI number.
pub const DEFAULT_SEED: u64 = 20_230_196;

/// The paper's algorithm names, in its order.
pub const ALGORITHMS: [&str; 6] = ["FCFS", "SAL", "LAL", "FIA", "IFIS", "FRTA"];

/// Parses a comma-separated list of the paper's algorithm names (case-insensitive) into their
/// canonical spelling, e.g. `"frta,sal"` into `["FRTA", "SAL"]`.
///
/// # Errors
/// [`SimError::InvalidParameter`] naming the first unknown name.
pub fn parse_algorithms(list: &str) -> Result<Vec<String>, SimError> {
    list.split(',')
        .map(|s| {
            let up = s.trim().to_ascii_uppercase();
            if ALGORITHMS.contains(&up.as_str()) {
                Ok(up)
            } else {
                Err(SimError::InvalidParameter {
                    name: "algorithm",
                    reason: format!(
                        "unknown algorithm '{}' (expected some of {})",
                        s.trim(),
                        ALGORITHMS.join(",")
                    ),
                })
            }
        })
        .collect()
}

/// The metrics of Tables 3 and 4: (key, column title).
pub const TABLE_METRICS: [(&str, &str); 6] = [
    ("completed_pct", "completed %"),
    ("normalized_affinity", "norm. affinity"),
    ("reward_sum", "reward sum"),
    ("resource_utilization", "resource util."),
    ("messages", "messages"),
    ("runtime_ms", "run time ms"),
];

/// The paper's experiment: `instances` (1-4) x `scenarios` ("static", "dynamic") x
/// `algorithms`, `runs` each.
///
/// # Errors
/// [`SimError::InvalidParameter`] for an unknown instance, scenario or algorithm name.
pub fn experiment(
    instances: &[u32],
    scenarios: &[&str],
    algorithms: &[&str],
    runs: u64,
    seed: u64,
    threads: Option<usize>,
) -> Result<Experiment, SimError> {
    let algos: Vec<Arc<dyn Allocator>> = algorithms
        .iter()
        .map(|n| {
            by_name(n)
                .map(Arc::from)
                .ok_or_else(|| SimError::InvalidParameter {
                    name: "algorithm",
                    reason: format!(
                        "unknown algorithm '{n}' (expected one of {})",
                        ALGORITHMS.join(", ")
                    ),
                })
        })
        .collect::<Result<_, _>>()?;
    let mut cells = Vec::new();
    for &i in instances {
        let s = Arc::new(Scenario::paper_instance(i)?);
        for &sc in scenarios {
            let config = match sc {
                "static" => SimConfig::static_scenario(),
                "dynamic" => SimConfig::dynamic_scenario(),
                other => {
                    return Err(SimError::InvalidParameter {
                        name: "scenario",
                        reason: format!("unknown scenario '{other}' (expected static or dynamic)"),
                    });
                }
            };
            for a in &algos {
                cells.push(Cell {
                    scenario: s.clone(),
                    condition: sc.to_owned(),
                    config: config.clone(),
                    algorithm: a.clone(),
                });
            }
        }
    }
    Ok(Experiment {
        cells,
        runs,
        seed,
        threads,
    })
}

pub(crate) fn metric(c: &frta_sim::CellResult, key: &str) -> Option<frta_sim::Stat> {
    c.metrics
        .named()
        .into_iter()
        .find(|(k, _)| *k == key)
        .map(|(_, s)| s)
}

#[cfg(test)]
mod tests {
    /// The paper's names are the allocators' own, in the same order.
    #[test]
    fn the_papers_algorithms_lead_the_allocators_names() {
        assert_eq!(
            &frta_alloc::ALGORITHM_NAMES[..super::ALGORITHMS.len()],
            &super::ALGORITHMS[..]
        );
    }
}
