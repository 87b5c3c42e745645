//! How much of the paper's verdict rests on what had to be reconstructed: the full experiment
//! once with the defaults and once per alternative reconstruction choice (one at a time), each
//! judged against the paper's stated comparisons.
//!
//! ```text
//! cargo run --release --example sensitivity -- [--runs N] [--seed S] [--out DIR] [--doc FILE]
//!     [--threads N] [--shard I/N]
//! ```
//!
//! Writes `DIR/sensitivity.json` (default `target/frta-sensitivity`) and the page `--doc`
//! (default `docs/sensitivity.md`, the repository's page, so run it from the checkout's root). An alternative that changes one algorithm reruns only its
//! cells, one that changes the world only the conditions it affects. With `--shard I/N` it
//! runs the rows of shard I only; `merge` rebuilds the files.

mod common;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use common::rows::Study;
use common::sensitivity::{FORMAT, PREFIX, Row};
use frta::alloc::{
    Acceptance, AllocError, Allocator, Capability, Evaluation, Fcfs, Fia, Frta, Ifis, Order,
    ThresholdMap,
};
use frta::fuzzy::intuitionistic::IntuitionisticEngine;
use frta::fuzzy::presets::{self, Calibration};
use frta::sim::paper::{self, CompletionReading};
use frta::sim::{
    Cell, Experiment, ExperimentReport, FailureModel, FailureScope, PartialWork, PassTiming,
    Release, Reward, RobotSpec, Scenario, Shard, SimConfig, Utilization,
};

/// Measure how the paper's verdict depends on each reconstruction choice.
#[derive(Parser, Debug)]
#[command(name = "sensitivity", version)]
struct Args {
    /// Runs per cell (1 to 1 000 000).
    #[arg(long, default_value_t = 100, value_parser = common::runs)]
    runs: u64,
    /// Master seed (the paper reproduction's).
    #[arg(long, default_value_t = common::DEFAULT_SEED)]
    seed: u64,
    /// Output folder for sensitivity.json (created; checked before any run).
    #[arg(long, default_value = "target/frta-sensitivity", value_parser = common::out_dir)]
    out: PathBuf,
    /// Where to write the Markdown page.
    #[arg(long, default_value = "docs/sensitivity.md", value_parser = common::out_dir)]
    doc: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = common::threads)]
    threads: Option<usize>,
    /// Run only shard I (from 0) of N of the rows; `merge` rebuilds the files.
    #[arg(long, value_parser = common::shard, value_name = "I/N")]
    shard: Option<Shard>,
}

/// What an alternative changes.
enum Change {
    /// Nothing: the defaults.
    Default,
    /// One algorithm's allocator (its cells rerun).
    Allocator(&'static str, fn() -> Result<Box<dyn Allocator>, AllocError>),
    /// The simulator's configuration, in the dynamic condition only or in both.
    Config(bool, fn(&mut SimConfig)),
    /// Instance 3's robots: a seeded random 50 of the 100-robot list.
    Instance3Robots,
    /// The judging of completion differences.
    Judging(CompletionReading),
}

struct Alternative {
    question: &'static str,
    section: &'static str,
    name: &'static str,
    change: Change,
}

fn frta_with(c: Capability) -> Result<Box<dyn Allocator>, AllocError> {
    Ok(Box::new(Frta::builder().capability(c).build()?))
}

fn calibrated(c: Calibration) -> Result<Box<dyn Allocator>, AllocError> {
    let e = presets::calibrated_builder(c)
        .build()
        .map_err(AllocError::from)?;
    frta_with(Capability::Fuzzy(e))
}

fn ifis_with(engine: frta::fuzzy::Engine, lambda: f64) -> Result<Box<dyn Allocator>, AllocError> {
    let e = IntuitionisticEngine::new(engine, lambda).map_err(AllocError::from)?;
    Ok(Box::new(
        Ifis::builder()
            .capability(Capability::Intuitionistic(e))
            .build()?,
    ))
}

const fn cal(terms: usize, distance_weight: f64, extended: bool) -> Calibration {
    Calibration {
        terms,
        distance_weight,
        extended,
    }
}

macro_rules! alt {
    ($q:expr, $s:expr, $n:expr, $c:expr) => {
        Alternative {
            question: $q,
            section: $s,
            name: $n,
            change: $c,
        }
    };
}

/// Every alternative, at least one per open question of the spec (§10).
#[allow(clippy::too_many_lines)]
fn alternatives() -> Vec<Alternative> {
    use Change::{Allocator as A, Config as C};
    vec![
        alt!("default", "-", "the defaults", Change::Default),
        alt!(
            "Q1",
            "§3",
            "table D",
            A("FRTA", || frta_with(Capability::Fuzzy(
                presets::frta_table_d()
            )))
        ),
        alt!(
            "Q1",
            "§3",
            "5-term output, same blend",
            A("FRTA", || calibrated(cal(5, 0.85, false)))
        ),
        alt!(
            "Q1",
            "§3",
            "9-term output, same blend",
            A("FRTA", || calibrated(cal(9, 0.85, false)))
        ),
        alt!(
            "Q1",
            "§3",
            "blend distance weight 0.7",
            A("FRTA", || calibrated(cal(7, 0.7, false)))
        ),
        alt!(
            "Q1",
            "§3",
            "blend distance weight 0.8",
            A("FRTA", || calibrated(cal(7, 0.8, false)))
        ),
        alt!(
            "Q1",
            "§3",
            "blend distance weight 0.9",
            A("FRTA", || calibrated(cal(7, 0.9, false)))
        ),
        alt!(
            "Q1",
            "§3",
            "blend distance weight 1.0",
            A("FRTA", || calibrated(cal(7, 1.0, false)))
        ),
        alt!(
            "Q1",
            "§3",
            "full end triangles past [0, 1] (MATLAB)",
            A("FRTA", || calibrated(cal(7, 0.85, true)))
        ),
        alt!(
            "Q1",
            "§3",
            "linear surrogate FRTA-lin (0.8, 0.2)",
            A("FRTA", || frta_with(Capability::Linear { alpha: 0.8 }))
        ),
        alt!(
            "response",
            "§2, §4",
            "FRTA exponent n = 1",
            A("FRTA", || Ok(Box::new(
                Frta::builder().exponent(1.0).build()?
            )))
        ),
        alt!(
            "response",
            "§2, §4",
            "FRTA exponent n = 3",
            A("FRTA", || Ok(Box::new(
                Frta::builder().exponent(3.0).build()?
            )))
        ),
        alt!(
            "response",
            "§2, §4",
            "FRTA exponent n = 4",
            A("FRTA", || Ok(Box::new(
                Frta::builder().exponent(4.0).build()?
            )))
        ),
        alt!(
            "response",
            "§2, §4",
            "FRTA stimulus fixed at 0.8",
            A("FRTA", || Ok(Box::new(
                Frta::builder().fixed_stimulus(0.8).build()?
            )))
        ),
        alt!(
            "response",
            "§2, §4",
            "FRTA stimulus fixed at 1.0",
            A("FRTA", || Ok(Box::new(
                Frta::builder().fixed_stimulus(1.0).build()?
            )))
        ),
        alt!(
            "response",
            "§2, §4",
            "FRTA threshold θ = (1 - C)^2",
            A("FRTA", || Ok(Box::new(
                Frta::builder()
                    .threshold_map(ThresholdMap::Power {
                        scale: 1.0,
                        power: 2.0
                    })
                    .build()?
            )))
        ),
        alt!(
            "Q2",
            "§4",
            "FRTA evaluates once per visit",
            A("FRTA", || Ok(Box::new(
                Frta::builder().evaluate_once(true).build()?
            )))
        ),
        alt!(
            "Q2",
            "§6.5",
            "FIA re-evaluates after its first pick",
            A("FIA", || Ok(Box::new(
                Fia::builder().evaluation(Evaluation::PerPick).build()?
            )))
        ),
        alt!(
            "Q3",
            "§8",
            "instance 3: a seeded random 50 of the 100 robots",
            Change::Instance3Robots
        ),
        alt!(
            "Q4",
            "§8.1",
            "completion differences in percentage points",
            Change::Judging(CompletionReading::PercentagePoints)
        ),
        alt!(
            "Q5",
            "§2 Eq. 8",
            "h halved (75 000)",
            C(true, |c| c.failures =
                FailureModel::PerRobot { h: 75_000.0 })
        ),
        alt!(
            "Q5",
            "§2 Eq. 8",
            "h doubled (300 000)",
            C(true, |c| c.failures =
                FailureModel::PerRobot { h: 300_000.0 })
        ),
        alt!(
            "Q5",
            "§2 Eq. 8",
            "the p-divided form t / (h p)",
            C(true, |c| c.failures = FailureModel::PDivided {
                h: frta::sim::DEFAULT_H
            })
        ),
        alt!(
            "Q5",
            "§2 Eq. 8",
            "the event form (one robot at a time)",
            C(true, |c| c.failures = FailureModel::Event {
                h: frta::sim::DEFAULT_H
            })
        ),
        alt!(
            "Q5",
            "§2 Eq. 8",
            "failures stop when a robot's resource is spent",
            C(true, |c| c.failure_scope = FailureScope::UntilResourceSpent)
        ),
        alt!(
            "Q5",
            "§5",
            "a failed robot's partial task resumed",
            C(true, |c| c.partial_work = PartialWork::Resumed)
        ),
        alt!(
            "Q6",
            "§7",
            "reward: each algorithm's own capability (the default until 2026-12-16)",
            C(false, |c| c.reward = Reward::Own)
        ),
        alt!(
            "Q7",
            "§7",
            "utilisation: resource spent / (p x T_m)",
            C(true, |c| c.utilization = Utilization::ResourceSpent)
        ),
        alt!(
            "Q8",
            "§6.4",
            "FCFS greedy (resource test only)",
            A("FCFS", || Ok(Box::new(
                Fcfs::builder().acceptance(Acceptance::Greedy).build()?
            )))
        ),
        alt!(
            "Q9",
            "§5",
            "Algorithm 2: full reshuffle",
            C(true, |c| c.release = Release::FullReshuffle)
        ),
        alt!(
            "Q10",
            "§6.6",
            "IFIS λ = 0.5",
            A("IFIS", || ifis_with(presets::ifis().engine().clone(), 0.5))
        ),
        alt!(
            "Q10",
            "§6.6",
            "IFIS λ = 2",
            A("IFIS", || ifis_with(presets::ifis().engine().clone(), 2.0))
        ),
        alt!(
            "Q10",
            "§6.6",
            "IFIS with FIA's rule table",
            A("IFIS", || ifis_with(presets::fia(), 1.0))
        ),
        alt!(
            "Q10",
            "§6.5",
            "FIA greedy (the earlier reading)",
            A("FIA", || Ok(Box::new(
                Fia::builder()
                    .order(Order::Capability)
                    .acceptance(Acceptance::Greedy)
                    .build()?
            )))
        ),
        alt!(
            "Q10",
            "§6.6",
            "IFIS greedy (the earlier reading)",
            A("IFIS", || Ok(Box::new(
                Ifis::builder()
                    .order(Order::Capability)
                    .acceptance(Acceptance::Greedy)
                    .build()?
            )))
        ),
        alt!(
            "Q11",
            "§1",
            "the token pass after movement",
            C(false, |c| c.pass_timing = PassTiming::AfterMotion)
        ),
    ]
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("sensitivity");
    common::exit("sensitivity", run(&args))
}

fn command(a: &Args) -> String {
    common::rows::command("sensitivity", a.runs, a.seed, &a.doc)
}

fn run(a: &Args) -> Result<(), String> {
    common::prepare_out(&a.out)?;
    let started = Instant::now();
    let base = paper::experiment(
        &[1, 2, 3, 4],
        &["static", "dynamic"],
        &paper::ALGORITHMS,
        a.runs,
        a.seed,
        a.threads,
    )
    .map_err(|e| e.to_string())?;
    let claims = paper::claims().map_err(|e| e.to_string())?;
    let alts = alternatives();
    let mine: Vec<usize> = (0..alts.len())
        .filter(|k| a.shard.is_none_or(|s| s.contains(*k as u64)))
        .collect();
    let total = base.cells.len() * a.runs as usize;
    eprintln!(
        "sensitivity: the defaults ({} runs), then {} alternatives",
        total,
        mine.len()
    );
    let default =
        common::with_progress(total, "runs", |p| base.run(p)).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for &k in &mine {
        let alt = &alts[k];
        let (report, reading, rerun) = alternative(&base, &default, alt)?;
        let results = paper::check_claims_with(&report, &claims, reading);
        rows.push(Row::new(
            k,
            (alt.question, alt.section, alt.name, &rerun),
            &report,
            &results,
        ));
        eprintln!(
            "  {k:>2} {}: {} of {} ({:.0} s so far)",
            alt.name,
            rows.last().map_or(0, |r| r.claims_reproduced),
            claims.len(),
            started.elapsed().as_secs_f64()
        );
    }
    if let Some(shard) = a.shard {
        let study = Study {
            format: FORMAT,
            prefix: PREFIX,
            seed: a.seed,
            runs: a.runs,
            command: command(a),
        };
        study.write_shard(&a.out, shard, alts.iter().map(|x| x.name), rows)?;
        return Ok(());
    }
    let doc = &a.doc;
    common::sensitivity::write(&rows, a.runs, a.seed, &command(a), &a.out, doc)?;
    println!(
        "{} rows in {:.0} s; wrote {} and {}",
        rows.len(),
        started.elapsed().as_secs_f64(),
        a.out.join("sensitivity.json").display(),
        doc.display()
    );
    Ok(())
}

/// The report under one alternative: the defaults' cells, with the affected ones rerun.
fn alternative(
    base: &Experiment,
    default: &ExperimentReport,
    alt: &Alternative,
) -> Result<(ExperimentReport, CompletionReading, String), String> {
    let mut cells: Vec<(usize, Cell)> = Vec::new();
    let mut reading = CompletionReading::Relative;
    let rerun = match &alt.change {
        Change::Default => "nothing".to_owned(),
        Change::Judging(r) => {
            reading = *r;
            "nothing (judged again)".to_owned()
        }
        Change::Allocator(name, make) => {
            let alloc: Arc<dyn Allocator> = make().map_err(|e| e.to_string())?.into();
            for (k, c) in base.cells.iter().enumerate() {
                if c.algorithm.name() == *name {
                    cells.push((
                        k,
                        Cell {
                            algorithm: alloc.clone(),
                            ..c.clone()
                        },
                    ));
                }
            }
            format!("{name}'s cells")
        }
        Change::Config(dynamic_only, edit) => {
            for (k, c) in base.cells.iter().enumerate() {
                if !dynamic_only || c.condition == "dynamic" {
                    let mut config = c.config.clone();
                    edit(&mut config);
                    cells.push((
                        k,
                        Cell {
                            config,
                            ..c.clone()
                        },
                    ));
                }
            }
            if *dynamic_only {
                "the dynamic cells".into()
            } else {
                "every cell".into()
            }
        }
        Change::Instance3Robots => {
            let s = Arc::new(instance3_random_robots().map_err(|e| e.to_string())?);
            for (k, c) in base.cells.iter().enumerate() {
                if c.scenario.name == "instance3" {
                    cells.push((
                        k,
                        Cell {
                            scenario: s.clone(),
                            ..c.clone()
                        },
                    ));
                }
            }
            "instance 3's cells".into()
        }
    };
    let mut report = default.clone();
    if !cells.is_empty() {
        let exp = Experiment {
            cells: cells.iter().map(|(_, c)| c.clone()).collect(),
            runs: base.runs,
            seed: base.seed,
            threads: base.threads,
        };
        let total = exp.cells.len() * exp.runs as usize;
        let part =
            common::with_progress(total, "runs", |p| exp.run(p)).map_err(|e| e.to_string())?;
        for ((k, _), res) in cells.iter().zip(part.results) {
            report.results[*k] = res;
        }
    }
    Ok((report, reading, rerun))
}

/// Instance 3 with a seeded random 50 of instance 4's 100 robots (the source's 100-robot
/// list; the default takes its first 50), seed 3, in list order.
fn instance3_random_robots() -> Result<Scenario, frta::sim::SimError> {
    let mut s = Scenario::paper_instance(3)?;
    let all: Vec<RobotSpec> = Scenario::paper_instance(4)?.robots;
    let mut idx: Vec<usize> = (0..all.len()).collect();
    let mut state = 3u64;
    for k in 0..50.min(idx.len()) {
        state = frta_rng::splitmix64(state);
        let j = k + frta_rng::index_from_bits(state, (idx.len() - k) as u64) as usize;
        idx.swap(k, j);
    }
    let mut chosen: Vec<usize> = idx[..50.min(idx.len())].to_vec();
    chosen.sort_unstable();
    s.robots = chosen.into_iter().map(|k| all[k].clone()).collect();
    s.validate()?;
    Ok(s)
}
