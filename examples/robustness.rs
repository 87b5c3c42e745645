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

use common::robustness::{FORMAT, Measure, PREFIX, Row};
use common::rows::Study;
use frta::sim::paper;
use frta::sim::{Arrivals, Comm, Shard, SimConfig};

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
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = common::threads)]
    threads: Option<usize>,
    /// Run only shard I (from 0) of N of the sweep points; `merge` rebuilds the files.
    #[arg(long, value_parser = common::shard, value_name = "I/N")]
    shard: Option<Shard>,
}

/// Every sweep point: (sweep, label, configuration).
fn points() -> Vec<(&'static str, String, SimConfig)> {
    let mut v = Vec::new();
    for loss in [0.0, 0.05, 0.1, 0.2, 0.4] {
        let comm = Comm {
            loss,
            ..Comm::default()
        };
        v.push((
            "loss",
            format!("{loss}"),
            SimConfig {
                comm,
                ..SimConfig::default()
            },
        ));
    }
    for range in [None, Some(200.0), Some(100.0), Some(50.0)] {
        let label = range.map_or("unlimited".to_owned(), |r| format!("{r} px"));
        let comm = Comm {
            range,
            ..Comm::default()
        };
        v.push((
            "range",
            label,
            SimConfig {
                comm,
                ..SimConfig::default()
            },
        ));
    }
    v.push(("arrivals", "all at start".to_owned(), SimConfig::default()));
    for rate in [4.0, 2.0, 1.0] {
        let arrivals = Arrivals::Poisson { rate };
        v.push((
            "arrivals",
            format!("{rate} per tick"),
            SimConfig {
                arrivals,
                ..SimConfig::default()
            },
        ));
    }
    v
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("robustness");
    common::exit("robustness", run(&args))
}

fn command(a: &Args) -> String {
    common::rows::command("robustness", a.runs, a.seed, &a.doc)
}

/// The measures of one sweep point.
fn row(
    a: &Args,
    index: usize,
    sweep: &str,
    label: &str,
    config: &SimConfig,
) -> Result<Row, String> {
    let mut exp = paper::experiment(
        &[3, 4],
        &["static"],
        &paper::ALGORITHMS,
        a.runs,
        a.seed,
        a.threads,
    )
    .map_err(|e| e.to_string())?;
    for c in &mut exp.cells {
        c.config = config.clone();
        c.condition = label.to_owned();
    }
    let total = exp.cells.len() * a.runs as usize;
    let report = common::with_progress(total, "runs", |p| exp.run(p)).map_err(|e| e.to_string())?;
    let measures = report
        .results
        .iter()
        .map(|c| {
            let completed = c.metrics.completed_pct.mean / 100.0 * f64::from(c.tasks);
            Measure {
                instance: c.scenario.clone(),
                algorithm: c.algorithm.clone(),
                completed_pct: c.metrics.completed_pct.mean,
                messages: c.metrics.messages.mean,
                retransmissions: c.metrics.retransmissions.mean,
                completion_latency: c.metrics.completion_latency_mean.mean,
                messages_per_completed: if completed > 0.0 {
                    c.metrics.messages.mean / completed
                } else {
                    0.0
                },
            }
        })
        .collect();
    Ok(Row {
        index,
        sweep: sweep.into(),
        label: label.into(),
        measures,
    })
}

fn run(a: &Args) -> Result<(), String> {
    common::prepare_out(&a.out)?;
    let started = Instant::now();
    let pts = points();
    let mut rows = Vec::new();
    for (k, (sweep, label, config)) in pts.iter().enumerate() {
        if a.shard.is_some_and(|s| !s.contains(k as u64)) {
            continue;
        }
        rows.push(row(a, k, sweep, label, config)?);
        eprintln!(
            "  {sweep} {label} ({:.0} s so far)",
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
        study.write_shard(&a.out, shard, pts.iter().map(|p| p.1.as_str()), rows)?;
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
