//! Reproduces the paper's experiments: instances 1-4, the static and the dynamic condition,
//! FCFS, SAL, LAL, FIA, IFIS and FRTA, 100 runs each by default.
//!
//! ```text
//! cargo run --release --example reproduce_paper -- [--runs N] [--seed S] [--out DIR]
//!     [--instances 1,2,3,4] [--conditions static,dynamic] [--algorithms FRTA,SAL,...]
//!     [--threads N] [--shard I/N] [--reward common|own]
//! ```
//!
//! Prints Tables 3 and 4 (mean ± sd), checks every comparison the paper states, and writes
//! `results.json`, `results.csv`, `claims.txt`, `claims.json` and Figures 4-7 as SVG to
//! `--out` (default `target/frta-paper`). With `--shard I/N` it runs only shard I (from 0) of
//! N and writes that shard's run reports and manifest instead; `merge` rebuilds the outputs.
//! `--reward own` measures each algorithm's reward with its own capability instead of the
//! common yardstick (spec §7, Q6; `frta::sim::Reward`).

mod common;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use frta::lab::paper;
use frta::sim::{Reward, Shard};

/// Run the FRTA paper's experiments and check its stated comparisons.
#[derive(Parser, Debug)]
#[command(name = "reproduce_paper", version)]
struct Args {
    /// Runs per configuration (1 to 1 000 000).
    #[arg(long, default_value_t = 100, value_parser = common::runs)]
    runs: u64,
    /// Master seed: every run's streams derive from it and the run index.
    #[arg(long, default_value_t = common::DEFAULT_SEED)]
    seed: u64,
    /// Output folder (created; checked writable before any run).
    #[arg(long, default_value = "target/frta-paper", value_parser = common::out_dir)]
    out: PathBuf,
    /// The paper's instances, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4", value_parser = clap::value_parser!(u32).range(1..=4))]
    instances: Vec<u32>,
    /// Conditions, comma-separated: static, dynamic (robot failures, Eq. 8).
    #[arg(long, alias = "scenarios", value_delimiter = ',', default_value = "static,dynamic", value_parser = ["static", "dynamic"])]
    conditions: Vec<String>,
    /// Algorithms, comma-separated, of FCFS, SAL, LAL, FIA, IFIS, FRTA.
    #[arg(long, value_delimiter = ',', default_value = "FCFS,SAL,LAL,FIA,IFIS,FRTA", value_parser = common::algorithm)]
    algorithms: Vec<String>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = common::threads)]
    threads: Option<usize>,
    /// Run only shard I (from 0) of N and write its run reports and manifest to --out.
    #[arg(long, value_parser = common::shard, value_name = "I/N")]
    shard: Option<Shard>,
    /// The reward's capability: common (the FRTA system for every algorithm, spec §7) or own
    /// (each algorithm's own capability).
    #[arg(long, default_value = "common", value_parser = str::parse::<Reward>, value_name = "common|own")]
    reward: Reward,
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("reproduce_paper");
    common::exit("reproduce_paper", run(&args))
}

fn run(a: &Args) -> Result<(), String> {
    common::prepare_out(&a.out)?;
    let conditions: Vec<&str> = a.conditions.iter().map(String::as_str).collect();
    let algorithms: Vec<&str> = a.algorithms.iter().map(String::as_str).collect();
    let mut exp = paper::experiment(
        &a.instances,
        &conditions,
        &algorithms,
        a.runs,
        a.seed,
        a.threads,
    )
    .map_err(|e| e.to_string())?;
    for cell in &mut exp.cells {
        cell.config.reward = a.reward;
    }
    if let Some(shard) = a.shard {
        let settings = serde_json::json!({
            "instances": a.instances,
            "conditions": a.conditions,
            "algorithms": a.algorithms,
        });
        let started = Instant::now();
        let jobs = common::shards::run_shard(&exp, shard, "reproduce_paper", settings, &a.out)?;
        println!(
            "Shard {shard}: {jobs} runs in {:.1} s; run reports and manifest in {}",
            started.elapsed().as_secs_f64(),
            a.out.display()
        );
        return Ok(());
    }
    let total = exp.cells.len() as u64 * a.runs;
    println!(
        "FRTA paper reproduction: instances {:?}, conditions {}, algorithms {}, {} runs each, seed {}, reward {} ({} runs in all)",
        a.instances,
        a.conditions.join(","),
        a.algorithms.join(","),
        a.runs,
        a.seed,
        a.reward,
        total
    );
    let started = Instant::now();
    let report = common::with_progress("runs", |p| exp.run(p)).map_err(|e| e.to_string())?;
    let elapsed = started.elapsed().as_secs_f64();
    common::outputs::paper(&report, &a.out)?;
    println!(
        "\nWrote results.json, results.csv, claims.txt, claims.json and figure4-7 SVGs to {} ({elapsed:.1} s for the runs).",
        a.out.display()
    );
    Ok(())
}
