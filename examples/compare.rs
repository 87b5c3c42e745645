//! FRTA against a sequential single-item auction, CBBA and a central planner, beside the
//! paper's five token algorithms and FRTA's token per region and relayed token: instances 1
//! to 4, static and dynamic, over a perfect, a lossy (loss 0.2) and a short (range 50 px)
//! radio, every contender at the same claims budget; and every contender against the exact
//! optimum on small worlds.
//!
//! ```text
//! cargo run --release --example compare -- [--runs N] [--seed S] [--out DIR] [--doc FILE]
//!     [--threads N] [--budgets 1,2,4,unlimited] [--optimum-worlds N] [--large]
//!     [--limit-s S] [--shard I/N]
//! ```
//!
//! Writes `DIR/comparison.json` (`{"results": [{"scenario", "condition", "radio", "budget",
//! "protocol", "algorithm", "runs", "metrics": {name: {"mean", "sd"}}}], "paired": [...],
//! "optimum": [...]}`, a metric `null` where no run had it), `comparison.csv`, the SVG
//! figures (default folder `target/frta-compare`), and the page `--doc` (default
//! `docs/comparison.md`, the figures beside it). `--budgets` runs every cell at each budget
//! (default 2, the paper's token's); `--optimum-worlds` the small worlds against the exact
//! optimum (default 50; 0 leaves them out). `--large` adds one run of every contender on a
//! world of 1 000 robots and 10 000 tasks, each stopped after `--limit-s` seconds (60) with
//! its cost growth measured instead. With `--shard I/N` it runs the rows of shard I only
//! (shard 0 also the small worlds); `merge` rebuilds the files.

mod common;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use common::rows::Study;
use frta::lab::study::comparison::{self, FORMAT, PREFIX, large};

/// The most seconds `--limit-s` allows.
const MAX_LIMIT_S: f64 = 3_600.0;

/// The most small worlds `--optimum-worlds` allows.
const MAX_OPTIMUM_WORLDS: usize = 10_000;

/// The most budgets `--budgets` takes.
const MAX_BUDGETS: usize = 16;

/// Compare FRTA with the auction, CBBA, a central planner and the exact optimum.
#[derive(clap::Parser, Debug)]
#[command(name = "compare", version)]
struct Args {
    /// Runs per cell (1 to 1 000 000; the default keeps the whole study within 3 minutes on
    /// 2 cores).
    #[arg(long, default_value_t = 10, value_parser = common::runs)]
    runs: u64,
    /// Master seed.
    #[arg(long, default_value_t = common::DEFAULT_SEED)]
    seed: u64,
    /// Output folder (created; checked before any run).
    #[arg(long, default_value = "target/frta-compare", value_parser = common::out_dir)]
    out: PathBuf,
    /// Where to write the page (its figures are written beside it).
    #[arg(long, default_value = "docs/comparison.md", value_parser = common::out_dir)]
    doc: PathBuf,
    /// Claims budgets a tick, comma-separated (`unlimited` for none): every cell at each.
    #[arg(long, default_value = "2", value_parser = budgets)]
    budgets: Budgets,
    /// Small worlds on which every contender is measured against the exact optimum (0: none).
    #[arg(long, default_value_t = comparison::optimal::WORLDS, value_parser = optimum_worlds)]
    optimum_worlds: usize,
    /// Also the world of 1 000 robots and 10 000 tasks (one run of each contender).
    #[arg(long)]
    large: bool,
    /// Seconds after which a contender's large run is stopped.
    #[arg(long, default_value_t = 60.0, value_parser = limit)]
    limit_s: f64,
    #[command(flatten)]
    split: common::Split,
}

/// The budgets of `--budgets`, in its order.
#[derive(Debug, Clone, PartialEq)]
struct Budgets(Vec<Option<u32>>);

fn budgets(s: &str) -> Result<Budgets, String> {
    let mut v = Vec::new();
    for part in s.split(',') {
        let b = match part.trim() {
            "unlimited" => None,
            n => {
                let b: u32 = n.parse().map_err(|_| {
                    format!("'{}' is neither a count nor 'unlimited'", common::cut(n))
                })?;
                if !(1..=frta::sim::MAX_CLAIMS_PER_TICK).contains(&b) {
                    return Err(format!(
                        "a budget must be from 1 to {}, got {b}",
                        frta::sim::MAX_CLAIMS_PER_TICK
                    ));
                }
                Some(b)
            }
        };
        if v.contains(&b) {
            return Err(format!("budget {} given twice", part.trim()));
        }
        v.push(b);
    }
    if v.len() > MAX_BUDGETS {
        return Err(format!("at most {MAX_BUDGETS} budgets, got {}", v.len()));
    }
    Ok(Budgets(v))
}

fn optimum_worlds(s: &str) -> Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("'{}' is not a count", common::cut(s)))?;
    if n > MAX_OPTIMUM_WORLDS {
        return Err(format!("at most {MAX_OPTIMUM_WORLDS}, got {n}"));
    }
    Ok(n)
}

fn limit(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|_| format!("'{}' is not a number", common::cut(s)))?;
    if v.is_finite() && v > 0.0 && v <= MAX_LIMIT_S {
        Ok(v)
    } else {
        Err(format!(
            "must be above 0 and at most {MAX_LIMIT_S}, got {v}"
        ))
    }
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("compare");
    common::exit("compare", run(&args))
}

fn command(a: &Args) -> String {
    let mut c = common::rows::command("compare", a.runs, a.seed, &a.doc);
    if a.budgets.0 != [Some(comparison::DEFAULT_BUDGET)] {
        let names: Vec<String> = a
            .budgets
            .0
            .iter()
            .map(|&b| comparison::budget_name(b))
            .collect();
        c.push_str(&format!(" --budgets {}", names.join(",")));
    }
    if a.optimum_worlds != comparison::optimal::WORLDS {
        c.push_str(&format!(" --optimum-worlds {}", a.optimum_worlds));
    }
    if a.large {
        c.push_str(" --large");
    }
    c
}

fn run(a: &Args) -> Result<(), String> {
    common::prepare_out(&a.out)?;
    if a.large && a.split.shard.is_some() {
        return Err("--large runs whole: give it without --shard".into());
    }
    let started = Instant::now();
    let pts = comparison::points_at(&a.budgets.0);
    let rows = common::shards::study_rows(
        &pts,
        a.split.shard,
        |k, point, p| comparison::row((a.runs, a.seed, a.split.threads), k, point, p),
        comparison::Point::name,
    )?;
    let names: Vec<String> = pts.iter().map(comparison::Point::name).collect();
    let optimum = if a.optimum_worlds > 0 && a.split.shard.is_none_or(|s| s.index == 0) {
        eprintln!("  the optimum: {} small worlds", a.optimum_worlds);
        let e =
            comparison::optimal::entries(a.optimum_worlds, a.seed).map_err(|e| e.to_string())?;
        Some(e)
    } else {
        None
    };
    if let Some(shard) = a.split.shard {
        let study = Study {
            format: FORMAT,
            prefix: PREFIX,
            seed: a.seed,
            runs: a.runs,
            command: command(a),
        };
        if let Some(e) = &optimum {
            common::comparison::write_optimum(&a.out, e)?;
        }
        study.write_shard(&a.out, shard, names.iter().map(String::as_str), rows)?;
        return Ok(());
    }
    let big = if a.large {
        let entries = large::run(a.limit_s, a.seed, &|label| eprintln!("  large: {label}"))
            .map_err(|e| e.to_string())?;
        Some(entries)
    } else {
        None
    };
    common::comparison::write(
        &rows,
        (a.runs, a.seed),
        &command(a),
        &a.out,
        &a.doc,
        (big.as_deref(), optimum.as_deref()),
    )?;
    println!(
        "{} cells in {:.0} s; wrote {} and {}",
        rows.len() * comparison::contenders().len(),
        started.elapsed().as_secs_f64(),
        a.out.join("comparison.json").display(),
        a.doc.display()
    );
    Ok(())
}
