//! A scaling study: builds a random scenario with the task-type mix, robot make-up and task
//! density of the paper's instance 4 (unless told otherwise) and runs it once, reporting wall
//! time, token passes per second, capability evaluations and peak memory.
//!
//! ```text
//! cargo run --release --example scale -- --robots N --tasks M [--ticks T] [--algorithm FRTA]
//!     [--seed S] [--density D] [--range PX] [--loss P] [--tokens K|auto] [--hops-per-tick H]
//!     [--no-prune]
//! cargo run --release --example scale -- --sweep [--ticks T] [--algorithm FRTA] [--out DIR]
//! ```
//!
//! `--tokens` chooses the scale-out mode: one mission token per region of the world (a grid
//! of about K cells; `auto` is one per 50 robots), the regions run on all cores; 1, the
//! default, is the paper's single token. `--hops-per-tick` lets each token make H hand-overs
//! per tick (the paper: 1).
//!
//! `--ticks` is the mission length (every robot's resource; 500 as in instance 4 by default).
//! `--density` is tasks per square pixel (instance 4: 500 / 750²). `--sweep` runs the series
//! of `docs/benchmarks.md` (robots 10 to 10 000 with ten tasks per robot, i.e. tasks 100 to
//! 100 000; robots alone at 10 000 tasks; tasks alone at 1 000 robots; instance 4's density),
//! each in the paper's mode and with `--tokens auto`, prints a table with the fitted growth
//! exponents, and writes `scaling.csv`,
//! `scaling_tasks.svg` and `scaling_robots.svg` to `--out` (default `target/frta-scale`).

use std::path::PathBuf;
use std::process::ExitCode;

use frta::alloc::{Allocator, Frta};
use frta::lab::study::scaling::{self, Measured, World};
use frta::sim::{SimConfig, Tokens};

mod common;

/// The most robots a scale run may have.
const MAX_ROBOTS: u32 = 100_000;
/// The most tasks a scale run may have.
const MAX_TASKS: u32 = 1_000_000;
/// The longest mission a scale run may have, in ticks.
const MAX_TICKS: u32 = 1_000_000;

/// A scaling study on random scenarios with the make-up and density of the paper's instance 4.
#[derive(clap::Parser, Debug)]
#[command(name = "scale", version)]
struct Args {
    /// Robots (1 to 100 000); required without --sweep.
    #[arg(long, required_unless_present = "sweep", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_ROBOTS)))]
    robots: Option<u32>,
    /// Tasks (1 to 1 000 000); required without --sweep.
    #[arg(long, required_unless_present = "sweep", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_TASKS)))]
    tasks: Option<u32>,
    /// Mission length: every robot's resource, in ticks (1 to 1 000 000).
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_TICKS)))]
    ticks: u32,
    /// The algorithm, one of FCFS, SAL, LAL, FIA, IFIS, FRTA.
    #[arg(long, default_value = "FRTA", value_parser = common::algorithm)]
    algorithm: String,
    /// Seed of the scenario and the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Tasks per square pixel (instance 4: 500 / 750²).
    #[arg(long, default_value_t = 500.0 / (750.0 * 750.0), value_parser = common::density)]
    density: f64,
    /// Hand-over range in pixels (default: unlimited, the paper's).
    #[arg(long, value_parser = common::distance)]
    range: Option<f64>,
    /// Probability that a transmission of the token is lost, in [0, 1).
    #[arg(long, default_value_t = 0.0, value_parser = common::probability)]
    loss: f64,
    /// Mission tokens: 1 (the paper's model), a count of regions, or 'auto' (one region per
    /// 50 robots): the scale-out mode, one token per region of the world.
    #[arg(long, default_value = "1", value_parser = str::parse::<Tokens>)]
    tokens: Tokens,
    /// Hand-overs (with their visits) allowed in one tick, per token (the paper's: 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=i64::from(frta::sim::MAX_HOPS_PER_TICK)))]
    hops_per_tick: u32,
    /// Keep the unallocated tasks in a grid for the visits: auto (from 4 096 tasks), on or
    /// off (exact either way; a matter of speed).
    #[arg(long, default_value = "auto", value_parser = str::parse::<frta::sim::TaskIndexing>)]
    task_index: frta::sim::TaskIndexing,
    /// Evaluate every candidate (no pruning of unaffordable tasks; FRTA only).
    #[arg(long)]
    no_prune: bool,
    /// Run the series of docs/benchmarks.md and write its CSV and figures to --out.
    #[arg(long, conflicts_with_all = ["robots", "tasks"])]
    sweep: bool,
    /// Output folder of --sweep (created; checked before any run).
    #[arg(long, default_value = "target/frta-scale", value_parser = common::out_dir)]
    out: PathBuf,
}

fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn allocator(a: &Args) -> Result<Box<dyn Allocator>, String> {
    if a.algorithm == "FRTA" && a.no_prune {
        return Frta::builder()
            .prune(false)
            .build()
            .map(|f| Box::new(f) as Box<dyn Allocator>)
            .map_err(|e| e.to_string());
    }
    frta::alloc::by_name(&a.algorithm).ok_or_else(|| format!("unknown algorithm '{}'", a.algorithm))
}

/// The world of a run of `robots` and `tasks` under the arguments.
fn world(a: &Args, robots: u32, tasks: u32) -> World {
    World {
        robots,
        tasks,
        ticks: a.ticks,
        density: a.density,
        seed: a.seed,
    }
}

/// The configuration of the arguments (the tokens are the run's own).
fn config(a: &Args) -> SimConfig {
    SimConfig {
        measure_runtime: true,
        comm: frta::sim::Comm {
            range: a.range,
            loss: a.loss,
            hops_per_tick: a.hops_per_tick,
            ..frta::sim::Comm::default()
        },
        task_index: a.task_index,
        ..SimConfig::default()
    }
}

fn one(a: &Args, robots: u32, tasks: u32, tokens: Tokens) -> Result<Measured, String> {
    let alg = allocator(a)?;
    scaling::measure(&world(a, robots, tasks), alg.as_ref(), &config(a), tokens)
        .map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let a: Args = common::parse_args("scale");
    if a.sweep {
        if let Err(e) = common::prepare_out(&a.out) {
            eprintln!("scale: {e}");
            return ExitCode::from(1);
        }
        return sweep(&a);
    }
    let (robots, tasks) = (a.robots.unwrap_or(1), a.tasks.unwrap_or(1));
    match one(&a, robots, tasks, a.tokens) {
        Ok(m) => {
            println!(
                "{}",
                scaling::summary(&world(&a, robots, tasks), &m, &a.algorithm, a.hops_per_tick)
            );
            match peak_memory_mib() {
                Some(m) => println!("peak memory         {m:.1} MiB"),
                None => println!("peak memory         n/a"),
            }
            ExitCode::SUCCESS
        }
        Err(e) => common::exit("scale", Err(e)),
    }
}

fn sweep(a: &Args) -> ExitCode {
    println!("{}", scaling::table_header());
    let mut results = Vec::new();
    for series in scaling::series() {
        let mut runs = Vec::new();
        for &(n, m) in &series.points {
            match one(a, n, m, series.tokens) {
                Ok(r) => {
                    println!("{}", scaling::table_row(&series, &r));
                    runs.push(r);
                }
                Err(e) => return common::exit("scale", Err(e)),
            }
        }
        results.push((series, runs));
    }
    println!("\n{}", scaling::exponents(&results));
    let (tasks_svg, robots_svg) = scaling::figures(&results);
    let written = common::write(&a.out, "scaling.csv", scaling::csv(&results))
        .and_then(|()| common::write(&a.out, "scaling_tasks.svg", tasks_svg))
        .and_then(|()| common::write(&a.out, "scaling_robots.svg", robots_svg));
    if written.is_ok() {
        println!(
            "wrote scaling.csv, scaling_tasks.svg and scaling_robots.svg to {}",
            a.out.display()
        );
    }
    common::exit("scale", written)
}
