//! Runs a user's scenario file with the paper's algorithms and prints the same table as
//! `reproduce_paper`.
//!
//! ```text
//! cargo run --release --example run_scenario -- FILE.json [--algorithms FRTA,SAL] [--runs N]
//!     [--seed S] [--dynamic] [--h H] [--arrivals RATE] [--out DIR] [--threads N] [--shard I/N]
//!     [--reward common|own]
//! ```
//!
//! `--dynamic` adds robot failures with the per-robot model of Eq. (8) (`--h`, default
//! 150000). `--out DIR` writes `results.json` and `results.csv`. A bad file or flag prints one
//! line naming what is wrong and where, and exits with status 1. With
//! `--shard I/N` (and `--out`) it runs shard I of N only; `merge` rebuilds the outputs.

mod common;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use clap::Parser;
use frta::sim::{Arrivals, Cell, Experiment, FailureModel, Reward, Scenario, Shard, SimConfig};

/// Run a scenario file with the paper's algorithms.
#[derive(Parser, Debug)]
#[command(name = "run_scenario", version)]
struct Args {
    /// The scenario file (JSON; see docs/scenario-format.md).
    file: PathBuf,
    /// Algorithms, comma-separated, of FCFS, SAL, LAL, FIA, IFIS, FRTA.
    #[arg(long, value_delimiter = ',', default_value = "FCFS,SAL,LAL,FIA,IFIS,FRTA", value_parser = common::algorithm)]
    algorithms: Vec<String>,
    /// Runs per algorithm (1 to 1 000 000).
    #[arg(long, default_value_t = 10, value_parser = common::runs)]
    runs: u64,
    /// Master seed.
    #[arg(long, default_value_t = common::DEFAULT_SEED)]
    seed: u64,
    /// Random robot failures (the paper's dynamic condition, Eq. 8).
    #[arg(long)]
    dynamic: bool,
    /// The failure rate parameter h of Eq. (8), with --dynamic.
    #[arg(long, default_value_t = frta::sim::DEFAULT_H, value_parser = common::positive)]
    h: f64,
    /// Tasks arrive as a Poisson process of RATE tasks per tick (file order), instead of at
    /// the ticks the file gives.
    #[arg(long, value_name = "RATE", value_parser = common::positive)]
    arrivals: Option<f64>,
    /// Mission tokens: 1 (the paper's model), a count of regions or 'auto' (one region per
    /// 50 robots): the scale-out mode, one token per region of the world.
    #[arg(long, default_value = "1", value_parser = str::parse::<frta::sim::Tokens>)]
    tokens: frta::sim::Tokens,
    /// Hand-overs (with their visits) allowed in one tick, per token (the paper's: 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=i64::from(frta::sim::MAX_HOPS_PER_TICK)))]
    hops_per_tick: u32,
    /// Also write each run's trace (JSON Lines, `frta_lab::trace`) to this folder, one file
    /// per cell and run: `SCENARIO-CONDITION-ALGORITHM-runI.jsonl` (I from 0).
    #[arg(long, value_name = "DIR", value_parser = common::out_dir, conflicts_with = "shard")]
    trace: Option<PathBuf>,
    /// Output folder for results.json and results.csv (created; checked before any run).
    #[arg(long, value_parser = common::out_dir)]
    out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = common::threads)]
    threads: Option<usize>,
    /// Run only shard I (from 0) of N; needs --out.
    #[arg(long, value_parser = common::shard, value_name = "I/N", requires = "out")]
    shard: Option<Shard>,
    /// The reward's capability: common (the FRTA system for every algorithm, spec §7) or own
    /// (each algorithm's own capability).
    #[arg(long, default_value = "common", value_parser = str::parse::<Reward>, value_name = "common|own")]
    reward: Reward,
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("run_scenario");
    common::exit("run_scenario", run(&args))
}

/// The experiment of a scenario, its condition's name and the settings a shard records.
fn experiment(a: &Args, scenario: Arc<Scenario>) -> (Experiment, &'static str) {
    let (condition, config) = if a.dynamic {
        let config = SimConfig {
            failures: FailureModel::PerRobot { h: a.h },
            ..SimConfig::default()
        };
        ("dynamic", config)
    } else {
        ("static", SimConfig::default())
    };
    let config = SimConfig {
        arrivals: a
            .arrivals
            .map_or(Arrivals::Scenario, |rate| Arrivals::Poisson { rate }),
        tokens: a.tokens,
        reward: a.reward,
        comm: frta::sim::Comm {
            hops_per_tick: a.hops_per_tick,
            ..frta::sim::Comm::default()
        },
        ..config
    };
    let cells = a
        .algorithms
        .iter()
        .filter_map(|n| frta::alloc::by_name(n))
        .map(|alg| Cell {
            scenario: scenario.clone(),
            condition: condition.into(),
            config: config.clone(),
            algorithm: alg.into(),
        })
        .collect();
    let exp = Experiment {
        cells,
        runs: a.runs,
        seed: a.seed,
        threads: a.threads,
    };
    (exp, condition)
}

fn run(a: &Args) -> Result<(), String> {
    if let Some(dir) = &a.out {
        common::prepare_out(dir)?;
    }
    let scenario = Arc::new(Scenario::from_path(&a.file).map_err(|e| e.to_string())?);
    let (exp, condition) = experiment(a, scenario.clone());
    if let (Some(shard), Some(dir)) = (a.shard, &a.out) {
        let mut settings = serde_json::json!({ "condition": condition });
        // Recorded only when not the paper's, so that earlier shard files still merge.
        if a.tokens != frta::sim::Tokens::One {
            settings["tokens"] = serde_json::to_value(a.tokens).map_err(|e| e.to_string())?;
        }
        if a.hops_per_tick != 1 {
            settings["hops_per_tick"] = a.hops_per_tick.into();
        }
        let jobs = common::shards::run_shard(&exp, shard, "run_scenario", settings, dir)?;
        println!(
            "Shard {shard}: {jobs} runs; run reports and manifest in {}",
            dir.display()
        );
        return Ok(());
    }
    let report = common::with_progress("runs", |p| exp.run(p)).map_err(|e| e.to_string())?;
    println!(
        "{} ({} robots, {} tasks, {} mission ticks), {condition} scenario, {} runs, seed {}\n",
        scenario.name,
        scenario.robots.len(),
        scenario.tasks.len(),
        scenario.mission_ticks,
        a.runs,
        a.seed
    );
    common::outputs::scenario(&report, condition, a.out.as_deref())?;
    if let Some(dir) = &a.trace {
        let n = traces(&exp, condition, dir)?;
        println!("{n} traces in {}", dir.display());
    }
    Ok(())
}

/// Every run of every cell again, traced (the runs are deterministic, so each trace is of the
/// run the results hold), written to `dir`.
fn traces(exp: &Experiment, condition: &str, dir: &std::path::Path) -> Result<usize, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut n = 0;
    for cell in &exp.cells {
        for run in 0..exp.runs {
            let alg = cell.algorithm.as_ref();
            let records =
                frta::lab::trace::traced_run(&cell.scenario, alg, &cell.config, exp.seed, run)
                    .map_err(|e| e.to_string())?;
            let name = format!(
                "{}-{condition}-{}-run{run}.jsonl",
                common::file_part(&cell.scenario.name),
                alg.name()
            );
            let path = dir.join(name);
            let file = std::fs::File::create(&path)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            frta::lab::trace::write_jsonl(&records, &mut std::io::BufWriter::new(file))
                .map_err(|e| e.to_string())?;
            n += 1;
        }
    }
    Ok(n)
}
