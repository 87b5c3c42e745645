//! Merges the shards of an experiment run with `--shard I/N` (by `reproduce_paper`,
//! `run_scenario`, `sensitivity`, `robustness` or `compare`) into exactly what the unsharded command
//! writes.
//!
//! ```text
//! cargo run --release --example merge -- DIR... --out DIR
//! ```
//!
//! Checks that the manifests belong to one experiment (same example, crate version, seed,
//! runs, shard count and fingerprint of the scenarios, configurations and algorithms), that
//! every shard is there once and every run once, naming what is missing or repeated; then
//! folds the runs' reports in run order and writes the tables, claims, JSON, CSV and figures
//! of the unsharded run (`results.json` equal to it byte for byte apart from run times).

mod common;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use frta::lab::study::{comparison, robustness, sensitivity};

/// Aggregates experiment shards into the unsharded outputs.
#[derive(Parser, Debug)]
#[command(name = "merge", version)]
struct Args {
    /// Folders holding shards (manifest-I-of-N.json and runs-I-of-N.jsonl).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder (created; checked writable before reading the shards).
    #[arg(long, value_parser = common::out_dir)]
    out: PathBuf,
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("merge");
    common::exit("merge", run(&args))
}

fn run(a: &Args) -> Result<(), String> {
    common::prepare_out(&a.out)?;
    if let Some((rows, head)) =
        common::rows::merge::<sensitivity::Row>(&a.dirs, sensitivity::PREFIX)?
    {
        let doc = a.out.join("sensitivity.md");
        common::sensitivity::write(&rows, head.runs, head.seed, &head.command, &a.out, &doc)?;
        println!(
            "Merged {} shards of sensitivity ({} rows); wrote sensitivity.json and sensitivity.md to {}",
            head.shard.count,
            rows.len(),
            a.out.display()
        );
        return Ok(());
    }
    if let Some((rows, head)) = common::rows::merge::<robustness::Row>(&a.dirs, robustness::PREFIX)?
    {
        let doc = a.out.join("robustness.md");
        common::robustness::write(&rows, head.runs, head.seed, &head.command, &a.out, &doc)?;
        println!(
            "Merged {} shards of robustness ({} points); wrote robustness.json, robustness.csv, the figures and robustness.md to {}",
            head.shard.count,
            rows.len(),
            a.out.display()
        );
        return Ok(());
    }
    if let Some((rows, head)) = common::rows::merge::<comparison::Row>(&a.dirs, comparison::PREFIX)?
    {
        let doc = a.out.join("comparison.md");
        let runs = (head.runs, head.seed);
        let optimum = common::comparison::read_optimum(&a.dirs)?;
        let extras = (None, optimum.as_deref());
        common::comparison::write(&rows, runs, &head.command, &a.out, &doc, extras)?;
        println!(
            "Merged {} shards of compare ({} rows); wrote comparison.json, comparison.csv, the figures and comparison.md to {}",
            head.shard.count,
            rows.len(),
            a.out.display()
        );
        return Ok(());
    }
    let (report, manifest) = common::shards::merge(&a.dirs)?;
    println!(
        "Merged {} shards of {} (seed {}, {} runs per cell, {} cells)",
        manifest.shard.count,
        manifest.example,
        manifest.seed,
        manifest.runs,
        report.results.len()
    );
    match manifest.example.as_str() {
        "reproduce_paper" => common::outputs::paper(&report, &a.out)?,
        "run_scenario" => {
            let condition = manifest.settings["condition"].as_str().unwrap_or("static");
            common::outputs::scenario(&report, condition, Some(&a.out))?;
        }
        other => {
            return Err(format!(
                "shards of '{other}': merge knows reproduce_paper and run_scenario"
            ));
        }
    }
    println!("\nWrote the merged outputs to {}", a.out.display());
    Ok(())
}
