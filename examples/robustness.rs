//! How each algorithm degrades when the radio is imperfect and when tasks arrive: instances 3
//! and 4, the six algorithms, 30 runs each, completion, messages and latency against the loss
//! of transmissions, the hand-over range and Poisson arrival rates.
//!
//! ```text
//! cargo run --release --example robustness -- [--runs N] [--seed S] [--out DIR] [--doc FILE]
//!     [--threads N] [--shard I/N]
//! ```
//!
//! Writes `DIR/robustness.json`, `robustness.csv` and one SVG per sweep (default folder
//! `target/frta-robustness`), and the page `--doc` (default `docs/robustness.md`, with the
//! figures beside it). With `--shard I/N` it runs the sweep points of shard I only; `merge`
//! rebuilds the files.

mod common;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use common::rows::Study;
use frta::lab::study::robustness::{self, FORMAT, PREFIX};

/// Measure how the algorithms degrade with loss, range and arriving tasks.
#[derive(clap::Parser, Debug)]
#[command(name = "robustness", version)]
struct Args {
    /// Runs per cell (1 to 1 000 000).
    #[arg(long, default_value_t = 30, value_parser = common::runs)]
    runs: u64,
    /// Master seed.
    #[arg(long, default_value_t = common::DEFAULT_SEED)]
    seed: u64,
    /// Output folder (created; checked before any run).
    #[arg(long, default_value = "target/frta-robustness", value_parser = common::out_dir)]
    out: PathBuf,
    /// Where to write the page (its figures are copied beside it).
    #[arg(long, default_value = "docs/robustness.md", value_parser = common::out_dir)]
    doc: PathBuf,
    #[command(flatten)]
    split: common::Split,
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("robustness");
    common::exit("robustness", run(&args))
}

fn command(a: &Args) -> String {
    common::rows::command("robustness", a.runs, a.seed, &a.doc)
}

fn run(a: &Args) -> Result<(), String> {
    common::prepare_out(&a.out)?;
    let started = Instant::now();
    let pts = robustness::points();
    let rows = common::shards::study_rows(
        &pts,
        a.split.shard,
        |k, point, p| robustness::row((a.runs, a.seed, a.split.threads), k, point, p),
        |p| format!("{} {}", p.sweep, p.label),
    )?;
    if let Some(shard) = a.split.shard {
        let study = Study {
            format: FORMAT,
            prefix: PREFIX,
            seed: a.seed,
            runs: a.runs,
            command: command(a),
        };
        study.write_shard(&a.out, shard, pts.iter().map(|p| p.label.as_str()), rows)?;
        return Ok(());
    }
    common::robustness::write(&rows, a.runs, a.seed, &command(a), &a.out, &a.doc)?;
    println!(
        "{} sweep points in {:.0} s; wrote {} and {}",
        rows.len(),
        started.elapsed().as_secs_f64(),
        a.out.join("robustness.json").display(),
        a.doc.display()
    );
    Ok(())
}
