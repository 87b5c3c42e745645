//! The sensitivity study: the paper's full experiment once with the defaults and once per
//! alternative reconstruction choice (one at a time), each judged against the paper's stated
//! comparisons. An alternative that changes one algorithm reruns only its cells, one that
//! changes the world only the conditions it affects.
//!
//! ```
//! use frta_sim::paper;
//! use frta_sim::study::sensitivity::{self, ALTERNATIVES};
//!
//! // The defaults, then the alternative that fixes FRTA's stimulus at 1.0, on a small run.
//! let base = paper::experiment(&[1], &["static"], &paper::ALGORITHMS, 2, 7, Some(1))?;
//! let default = base.run(&|_, _| {})?;
//! let alt = ALTERNATIVES.iter().find(|a| a.name == "FRTA stimulus fixed at 1.0").unwrap();
//! let outcome = sensitivity::rerun(&base, &default, alt, &|_, _| {})?;
//! assert_eq!(outcome.rerun, "FRTA's cells");
//! assert_eq!(outcome.report.results.len(), default.results.len());
//! # Ok::<(), frta_sim::SimError>(())
//! ```

use std::sync::Arc;

use frta_alloc::{
    Acceptance, AllocError, Allocator, Capability, Evaluation, Fcfs, Fia, Frta, Ifis, Order,
    ThresholdMap,
};
use frta_fuzzy::intuitionistic::IntuitionisticEngine;
use frta_fuzzy::presets::{self, Calibration};

use crate::paper::CompletionReading;
use crate::{
    Cell, DEFAULT_H, Experiment, ExperimentReport, FailureModel, FailureScope, PartialWork,
    PassTiming, Release, Reward, SimConfig, SimError, Utilization,
};

/// What an alternative changes.
#[derive(Clone, Copy)]
pub enum Change {
    /// Nothing: the defaults.
    Default,
    /// One algorithm's allocator (the cells of the algorithm of that name rerun).
    Allocator(&'static str, fn() -> Result<Box<dyn Allocator>, AllocError>),
    /// The simulator's configuration, in the dynamic condition only (`true`) or in both.
    Config(bool, fn(&mut SimConfig)),
    /// Instance 3's robots: a seeded random 50 of the 100-robot list
    /// ([`super::worlds::instance3_random_robots`]).
    Instance3Robots,
    /// The judging of completion differences.
    Judging(CompletionReading),
}

impl std::fmt::Debug for Change {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Change::Default => f.write_str("Default"),
            Change::Allocator(name, _) => write!(f, "Allocator({name})"),
            Change::Config(dynamic_only, _) => write!(f, "Config(dynamic only: {dynamic_only})"),
            Change::Instance3Robots => f.write_str("Instance3Robots"),
            Change::Judging(r) => write!(f, "Judging({r:?})"),
        }
    }
}

/// One alternative reconstruction choice: the open question of the spec (§10) it answers,
/// the spec's section, its name, and what it changes.
#[derive(Debug, Clone, Copy)]
pub struct Alternative {
    /// The open question (`Q1` ... `Q11`), or `default`, or `response`.
    pub question: &'static str,
    /// The spec's section.
    pub section: &'static str,
    /// What the row is called.
    pub name: &'static str,
    /// What it changes.
    pub change: Change,
}

fn frta_with(c: Capability) -> Result<Box<dyn Allocator>, AllocError> {
    Ok(Box::new(Frta::builder().capability(c).build()?))
}

fn calibrated(
    terms: usize,
    distance_weight: f64,
    extended: bool,
) -> Result<Box<dyn Allocator>, AllocError> {
    let c = Calibration {
        terms,
        distance_weight,
        extended,
    };
    let e = presets::calibrated_builder(c)
        .build()
        .map_err(AllocError::from)?;
    frta_with(Capability::Fuzzy(e))
}

fn ifis_with(engine: frta_fuzzy::Engine, lambda: f64) -> Result<Box<dyn Allocator>, AllocError> {
    let e = IntuitionisticEngine::new(engine, lambda).map_err(AllocError::from)?;
    Ok(Box::new(
        Ifis::builder()
            .capability(Capability::Intuitionistic(e))
            .build()?,
    ))
}

fn frta(b: frta_alloc::Builder<Frta>) -> Result<Box<dyn Allocator>, AllocError> {
    Ok(Box::new(b.build()?))
}

const fn alt(
    question: &'static str,
    section: &'static str,
    name: &'static str,
    change: Change,
) -> Alternative {
    Alternative {
        question,
        section,
        name,
        change,
    }
}

use Change::{Allocator as A, Config as C};

/// Every alternative, at least one per open question of the spec (§10), the defaults first.
#[rustfmt::skip]
pub const ALTERNATIVES: [Alternative; 36] = [
    alt("default", "-", "the defaults", Change::Default),
    alt("Q1", "§3", "table D", A("FRTA", || frta_with(Capability::Fuzzy(presets::frta_table_d())))),
    alt("Q1", "§3", "5-term output, same blend", A("FRTA", || calibrated(5, 0.85, false))),
    alt("Q1", "§3", "9-term output, same blend", A("FRTA", || calibrated(9, 0.85, false))),
    alt("Q1", "§3", "blend distance weight 0.7", A("FRTA", || calibrated(7, 0.7, false))),
    alt("Q1", "§3", "blend distance weight 0.8", A("FRTA", || calibrated(7, 0.8, false))),
    alt("Q1", "§3", "blend distance weight 0.9", A("FRTA", || calibrated(7, 0.9, false))),
    alt("Q1", "§3", "blend distance weight 1.0", A("FRTA", || calibrated(7, 1.0, false))),
    alt("Q1", "§3", "full end triangles past [0, 1] (MATLAB)", A("FRTA", || calibrated(7, 0.85, true))),
    alt("Q1", "§3", "linear surrogate FRTA-lin (0.8, 0.2)", A("FRTA", || frta_with(Capability::Linear { alpha: 0.8 }))),
    alt("response", "§2, §4", "FRTA exponent n = 1", A("FRTA", || frta(Frta::builder().exponent(1.0)))),
    alt("response", "§2, §4", "FRTA exponent n = 3", A("FRTA", || frta(Frta::builder().exponent(3.0)))),
    alt("response", "§2, §4", "FRTA exponent n = 4", A("FRTA", || frta(Frta::builder().exponent(4.0)))),
    alt("response", "§2, §4", "FRTA stimulus fixed at 0.8", A("FRTA", || frta(Frta::builder().fixed_stimulus(0.8)))),
    alt("response", "§2, §4", "FRTA stimulus fixed at 1.0", A("FRTA", || frta(Frta::builder().fixed_stimulus(1.0)))),
    alt("response", "§2, §4", "FRTA threshold θ = (1 - C)^2", A("FRTA", || frta(Frta::builder()
        .threshold_map(ThresholdMap::Power { scale: 1.0, power: 2.0 })))),
    alt("Q2", "§4", "FRTA evaluates once per visit", A("FRTA", || frta(Frta::builder().evaluate_once(true)))),
    alt("Q2", "§6.5", "FIA re-evaluates after its first pick", A("FIA", ||
        Ok(Box::new(Fia::builder().evaluation(Evaluation::PerPick).build()?)))),
    alt("Q3", "§8", "instance 3: a seeded random 50 of the 100 robots", Change::Instance3Robots),
    alt("Q4", "§8.1", "completion differences in percentage points", Change::Judging(CompletionReading::PercentagePoints)),
    alt("Q5", "§2 Eq. 8", "h halved (75 000)", C(true, |c| c.failures = FailureModel::PerRobot { h: 75_000.0 })),
    alt("Q5", "§2 Eq. 8", "h doubled (300 000)", C(true, |c| c.failures = FailureModel::PerRobot { h: 300_000.0 })),
    alt("Q5", "§2 Eq. 8", "the p-divided form t / (h p)", C(true, |c| c.failures = FailureModel::PDivided { h: DEFAULT_H })),
    alt("Q5", "§2 Eq. 8", "the event form (one robot at a time)", C(true, |c| c.failures = FailureModel::Event { h: DEFAULT_H })),
    alt("Q5", "§2 Eq. 8", "failures stop when a robot's resource is spent", C(true, |c| c.failure_scope = FailureScope::UntilResourceSpent)),
    alt("Q5", "§5", "a failed robot's partial task resumed", C(true, |c| c.partial_work = PartialWork::Resumed)),
    alt("Q6", "§7", "reward: each algorithm's own capability (the default until 2026-12-16)", C(false, |c| c.reward = Reward::Own)),
    alt("Q7", "§7", "utilisation: resource spent / (p x T_m)", C(true, |c| c.utilization = Utilization::ResourceSpent)),
    alt("Q8", "§6.4", "FCFS greedy (resource test only)", A("FCFS", ||
        Ok(Box::new(Fcfs::builder().acceptance(Acceptance::Greedy).build()?)))),
    alt("Q9", "§5", "Algorithm 2: full reshuffle", C(true, |c| c.release = Release::FullReshuffle)),
    alt("Q10", "§6.6", "IFIS λ = 0.5", A("IFIS", || ifis_with(presets::ifis().engine().clone(), 0.5))),
    alt("Q10", "§6.6", "IFIS λ = 2", A("IFIS", || ifis_with(presets::ifis().engine().clone(), 2.0))),
    alt("Q10", "§6.6", "IFIS with FIA's rule table", A("IFIS", || ifis_with(presets::fia(), 1.0))),
    alt("Q10", "§6.5", "FIA greedy (the earlier reading)", A("FIA", ||
        Ok(Box::new(Fia::builder().order(Order::Capability).acceptance(Acceptance::Greedy).build()?)))),
    alt("Q10", "§6.6", "IFIS greedy (the earlier reading)", A("IFIS", ||
        Ok(Box::new(Ifis::builder().order(Order::Capability).acceptance(Acceptance::Greedy).build()?)))),
    alt("Q11", "§1", "the token pass after movement", C(false, |c| c.pass_timing = PassTiming::AfterMotion)),
];

/// An alternative's experiment report, how its completion differences are judged, and what
/// was rerun (in words, for the study's page).
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The defaults' report with the affected cells' results replaced.
    pub report: ExperimentReport,
    /// How completion differences are judged.
    pub reading: CompletionReading,
    /// What was rerun: "nothing", "FRTA's cells", "the dynamic cells", ...
    pub rerun: String,
}

/// The cells of `base` an alternative changes, with their index, and what they are in words.
fn changed_cells(
    base: &Experiment,
    change: &Change,
) -> Result<(Vec<(usize, Cell)>, String), SimError> {
    let pick = |keep: &dyn Fn(&Cell) -> Option<Cell>| -> Vec<(usize, Cell)> {
        base.cells
            .iter()
            .enumerate()
            .filter_map(|(k, c)| keep(c).map(|c| (k, c)))
            .collect()
    };
    Ok(match *change {
        Change::Default => (Vec::new(), "nothing".into()),
        Change::Judging(_) => (Vec::new(), "nothing (judged again)".into()),
        Change::Allocator(name, make) => {
            let alloc: Arc<dyn Allocator> = make()?.into();
            let cells = pick(&|c| {
                (c.algorithm.name() == name).then(|| Cell {
                    algorithm: alloc.clone(),
                    ..c.clone()
                })
            });
            (cells, format!("{name}'s cells"))
        }
        Change::Config(dynamic_only, edit) => {
            let cells = pick(&|c| {
                (!dynamic_only || c.condition == "dynamic").then(|| {
                    let mut config = c.config.clone();
                    edit(&mut config);
                    Cell {
                        config,
                        ..c.clone()
                    }
                })
            });
            let what = if dynamic_only {
                "the dynamic cells"
            } else {
                "every cell"
            };
            (cells, what.into())
        }
        Change::Instance3Robots => {
            let s = Arc::new(super::worlds::instance3_random_robots()?);
            let cells = pick(&|c| {
                (c.scenario.name == "instance3").then(|| Cell {
                    scenario: s.clone(),
                    ..c.clone()
                })
            });
            (cells, "instance 3's cells".into())
        }
    })
}

/// The report under `alt`: `default` (the report of `base`) with the cells `alt` changes
/// rerun, `progress(done, total)` told of their runs.
///
/// # Errors
/// [`SimError::Alloc`] if the alternative's allocator cannot be built; as
/// [`Experiment::run`].
pub fn rerun(
    base: &Experiment,
    default: &ExperimentReport,
    alt: &Alternative,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Outcome, SimError> {
    let (cells, rerun) = changed_cells(base, &alt.change)?;
    let reading = match alt.change {
        Change::Judging(r) => r,
        _ => CompletionReading::Relative,
    };
    let mut report = default.clone();
    if !cells.is_empty() {
        let exp = Experiment {
            cells: cells.iter().map(|(_, c)| c.clone()).collect(),
            runs: base.runs,
            seed: base.seed,
            threads: base.threads,
        };
        let part = exp.run(progress)?;
        for ((k, _), res) in cells.iter().zip(part.results) {
            report.results[*k] = res;
        }
    }
    Ok(Outcome {
        report,
        reading,
        rerun,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_alternative_builds_and_names_a_paper_algorithm() {
        assert!(matches!(ALTERNATIVES[0].change, Change::Default));
        let mut names = std::collections::BTreeSet::new();
        for a in &ALTERNATIVES {
            assert!(names.insert(a.name), "{} twice", a.name);
            if let Change::Allocator(name, make) = a.change {
                assert!(crate::paper::ALGORITHMS.contains(&name), "{name}");
                assert_eq!(make().expect(a.name).name(), name, "{}", a.name);
            }
        }
    }
}
