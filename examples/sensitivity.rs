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
use std::time::Instant;

use clap::Parser;
use common::rows::Study;
use frta::lab::paper;
use frta::lab::study::sensitivity::{self, ALTERNATIVES};
use frta::lab::study::sensitivity::{FORMAT, PREFIX, Row};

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
    #[command(flatten)]
    split: common::Split,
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
        a.split.threads,
    )
    .map_err(|e| e.to_string())?;
    let claims = paper::claims().map_err(|e| e.to_string())?;
    let alts = &ALTERNATIVES;
    let mine: Vec<usize> = (0..alts.len())
        .filter(|k| a.split.shard.is_none_or(|s| s.contains(*k as u64)))
        .collect();
    let total = base.cells.len() * a.runs as usize;
    eprintln!(
        "sensitivity: the defaults ({} runs), then {} alternatives",
        total,
        mine.len()
    );
    let default = common::with_progress("runs", |p| base.run(p)).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for &k in &mine {
        let alt = &alts[k];
        let out = common::with_progress("runs", |p| sensitivity::rerun(&base, &default, alt, p))
            .map_err(|e| e.to_string())?;
        let results = paper::check_claims_with(&out.report, &claims, out.reading);
        rows.push(Row::new(
            k,
            (alt.question, alt.section, alt.name, &out.rerun),
            &out.report,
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
    if let Some(shard) = a.split.shard {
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
