//! The sensitivity study: the paper's full experiment once with the defaults and once per
//! alternative reconstruction choice (one at a time), each judged against the paper's stated
//! comparisons. An alternative that changes one algorithm reruns only its cells, one that
//! changes the world only the conditions it affects.
//!
//! ```
//! use frta_lab::paper;
//! use frta_lab::study::sensitivity::{self, ALTERNATIVES};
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

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Arc;

use frta_alloc::{
    Acceptance, AllocError, Allocator, Capability, Evaluation, Fcfs, Fia, Frta, Ifis, Order,
    ThresholdMap,
};
use frta_fuzzy::intuitionistic::IntuitionisticEngine;
use frta_fuzzy::presets::{self, Calibration};

use crate::paper::{ClaimResult, CompletionReading};
use frta_sim::{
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
    alt("Q1", "§3", "linear surrogate FRTA-lin (0.8, 0.2)", A("FRTA", || frta_with(Capability::Linear { alpha: frta_alloc::FRTA_LIN_ALPHA }))),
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

// The study's rows and its page (written by the `sensitivity` example and by `merge` from its
// shards, identically).

/// The format of a sensitivity shard file.
pub const FORMAT: &str = "frta-sensitivity/1";

/// The prefix of its shard files.
pub const PREFIX: &str = "sensitivity";

/// FRTA's completion rank (1 = most tasks) in one instance and condition.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rank {
    /// The instance.
    pub instance: String,
    /// The condition.
    pub condition: String,
    /// 1 for the most completed tasks of the six algorithms.
    pub rank: usize,
}

/// One alternative and what the paper's verdict became under it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// Its place in the study (0: the defaults).
    pub index: usize,
    /// The open question of the spec's §10 it answers otherwise ("default" for row 0).
    pub question: String,
    /// The section of the spec it changes.
    pub section: String,
    /// The alternative.
    pub name: String,
    /// What was run again for it.
    pub rerun: String,
    /// Claims reproduced in every instance checked, of those checked.
    pub claims_reproduced: usize,
    /// Claims checked.
    pub claims: usize,
    /// Individual checks reproduced.
    pub checks_reproduced: usize,
    /// Individual checks.
    pub checks: usize,
    /// FRTA's completion rank per instance and condition.
    pub frta_rank: Vec<Rank>,
    /// Each claim's verdict (`None`: not checked).
    pub verdicts: BTreeMap<String, Option<bool>>,
}

impl Row {
    /// The row of one alternative's report, judged as `results`.
    pub fn new(
        index: usize,
        (question, section, name, rerun): (&str, &str, &str, &str),
        report: &ExperimentReport,
        results: &[ClaimResult],
    ) -> Row {
        let ran: Vec<bool> = results.iter().filter_map(ClaimResult::reproduced).collect();
        let checks: Vec<bool> = results
            .iter()
            .flat_map(|r| r.checks.iter().filter_map(|c| c.reproduced))
            .collect();
        Row {
            index,
            question: question.into(),
            section: section.into(),
            name: name.into(),
            rerun: rerun.into(),
            claims_reproduced: ran.iter().filter(|r| **r).count(),
            claims: ran.len(),
            checks_reproduced: checks.iter().filter(|c| **c).count(),
            checks: checks.len(),
            frta_rank: ranks(report),
            verdicts: results
                .iter()
                .map(|r| (r.claim.id.clone(), r.reproduced()))
                .collect(),
        }
    }

    /// The claims whose verdict differs from `default`'s.
    pub fn flips(&self, default: &Row) -> Vec<String> {
        self.verdicts
            .iter()
            .filter(|(id, v)| default.verdicts.get(*id) != Some(v))
            .map(|(id, v)| {
                let to = match v {
                    Some(true) => "now holds",
                    Some(false) => "now fails",
                    None => "not checked",
                };
                format!("{id} ({to})")
            })
            .collect()
    }
}

/// FRTA's completion rank in every instance and condition of `report`.
fn ranks(report: &ExperimentReport) -> Vec<Rank> {
    let mut out = Vec::new();
    let mut seen = Vec::new();
    for c in &report.results {
        let key = (c.scenario.clone(), c.condition.clone());
        if seen.contains(&key) {
            continue;
        }
        seen.push(key.clone());
        let cells: Vec<f64> = report
            .results
            .iter()
            .filter(|x| x.scenario == key.0 && x.condition == key.1)
            .map(|x| x.metrics.completed_pct.mean)
            .collect();
        if let Some(f) = report.cell(&key.0, &key.1, "FRTA") {
            let mine = f.metrics.completed_pct.mean;
            out.push(Rank {
                instance: key.0,
                condition: key.1,
                rank: 1 + cells.iter().filter(|m| **m > mine).count(),
            });
        }
    }
    out
}

impl super::rows::Indexed for Row {
    fn index(&self) -> usize {
        self.index
    }
}

/// `sensitivity.json`: the rows (in index order), each with the claims it flips against the
/// first (the defaults), and the study's seed, runs and command.
#[must_use]
pub fn json(rows: &[Row], runs: u64, seed: u64, command: &str) -> serde_json::Value {
    let flips = |r: &Row| rows.first().map_or_else(Vec::new, |d| r.flips(d));
    serde_json::json!({
        "seed": seed,
        "runs": runs,
        "command": command,
        "rows": rows.iter().map(|r| {
            let mut v = serde_json::to_value(r).unwrap_or_default();
            v["flips"] = serde_json::json!(flips(r));
            v
        }).collect::<Vec<_>>(),
    })
}

/// The study's Markdown page, from every row (in index order, the defaults first).
#[must_use]
pub fn page(rows: &[Row], runs: u64, seed: u64, command: &str) -> String {
    let Some(d) = rows.first() else {
        return String::from(
            "# How much of the paper's verdict rests on what had to be reconstructed\n\nNo rows.\n",
        );
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# How much of the paper's verdict rests on what had to be reconstructed\n"
    );
    let _ = writeln!(
        s,
        "Generated by the `sensitivity` example (do not edit by hand):\n\n```sh\n{command}\n```\n"
    );
    let _ = writeln!(
        s,
        "The paper's full experiment (instances 1-4, static and dynamic, the six algorithms, {runs} runs per cell, master seed {seed}) once with the defaults and once per alternative, one reconstruction choice changed at a time. An alternative that changes one algorithm reruns only that algorithm's cells, one that changes the world reruns only the conditions it affects; the other cells are the defaults' (the same runs and seeds). Each row: the stated comparisons reproduced (of those checked) and the individual checks, FRTA's completion rank in each instance and condition (static I1-I4, then dynamic I1-I4; 1 = most tasks), and the claims whose verdict flips against the defaults. The one claim on wall time (S-T-slower) is measured anew by every process, so it can differ between runs of the study at few runs.\n"
    );
    let _ = writeln!(
        s,
        "Every row measures reward on one yardstick (spec §7, Q6): the FRTA system of `frta_fuzzy::presets::frta()` on the normalised inputs at the time of the claim, for every algorithm, also in the rows that give FRTA another capability system (table D, the calibrated outputs, FRTA-lin), so that reward sums compare decisions on one scale. The Q6 row reads each algorithm's own capability instead (the default until 2026-12-16).\n"
    );
    let _ = writeln!(
        s,
        "| # | question | section | alternative | claims | checks | FRTA rank (static / dynamic) | flips against the defaults |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for r in rows {
        let rank = |cond: &str| -> String {
            r.frta_rank
                .iter()
                .filter(|x| x.condition == cond)
                .map(|x| x.rank.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        let flips = r.flips(d);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} / {} | {} / {} | {} / {} | {} |",
            r.index,
            r.question,
            r.section,
            r.name,
            r.claims_reproduced,
            r.claims,
            r.checks_reproduced,
            r.checks,
            rank("static"),
            rank("dynamic"),
            if flips.is_empty() {
                "none".into()
            } else {
                flips.join(", ")
            }
        );
    }
    s.push_str(&reading(rows));
    s
}

/// Which claims hold under every alternative, which never, which depend on which choice.
fn reading(rows: &[Row]) -> String {
    let Some(d) = rows.first() else {
        return String::new();
    };
    let mut s = String::from("\n## Reading\n\n");
    let ids: Vec<&String> = d.verdicts.keys().collect();
    let always: Vec<&str> = ids
        .iter()
        .filter(|id| {
            rows.iter()
                .all(|r| r.verdicts.get(**id) == Some(&Some(true)))
        })
        .map(|id| id.as_str())
        .collect();
    let never: Vec<&str> = ids
        .iter()
        .filter(|id| {
            rows.iter()
                .all(|r| r.verdicts.get(**id) != Some(&Some(true)))
        })
        .map(|id| id.as_str())
        .collect();
    let first_everywhere: Vec<&str> = rows
        .iter()
        .filter(|r| r.frta_rank.iter().all(|x| x.rank == 1))
        .map(|r| r.name.as_str())
        .collect();
    let (lo, hi) = rows.iter().fold((usize::MAX, 0), |(lo, hi), r| {
        (lo.min(r.claims_reproduced), hi.max(r.claims_reproduced))
    });
    let _ = writeln!(
        s,
        "* Across the {} alternatives, between {lo} and {hi} of the {} claims reproduce (defaults: {}).",
        rows.len() - 1,
        d.claims,
        d.claims_reproduced
    );
    let _ = writeln!(
        s,
        "* **Robust** (reproduced under the defaults and every alternative, {} claims): {}.",
        always.len(),
        if always.is_empty() {
            "none".into()
        } else {
            always.join(", ")
        }
    );
    let _ = writeln!(
        s,
        "* **Never reproduced** under any alternative tried ({} claims): {}.",
        never.len(),
        if never.is_empty() {
            "none".into()
        } else {
            never.join(", ")
        }
    );
    let _ = writeln!(
        s,
        "* **Dependent on a choice** (the rest): each with the alternatives that change its verdict:\n"
    );
    for id in &ids {
        if always.contains(&id.as_str()) || never.contains(&id.as_str()) {
            continue;
        }
        let base = d.verdicts.get(*id).cloned().flatten();
        let movers: Vec<String> = rows
            .iter()
            .skip(1)
            .filter(|r| r.verdicts.get(*id).cloned().flatten() != base)
            .map(|r| format!("{} ({})", r.name, r.question))
            .collect();
        let state = if base == Some(true) { "holds" } else { "fails" };
        let _ = writeln!(
            s,
            "  * {id}: {state} by default; changes under {}",
            movers.join(", ")
        );
    }
    let not: Vec<&str> = rows
        .iter()
        .filter(|r| !r.frta_rank.iter().all(|x| x.rank == 1))
        .map(|r| r.name.as_str())
        .collect();
    let _ = writeln!(
        s,
        "\n* FRTA completes the most tasks in all eight instance x condition cells under {} of the {} rows{}.",
        first_everywhere.len(),
        rows.len(),
        if not.is_empty() {
            String::new()
        } else {
            format!("; not under: {}", not.join(", "))
        }
    );
    s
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
