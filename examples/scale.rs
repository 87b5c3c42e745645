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
use std::time::Instant;

use frta::alloc::{Allocator, Frta};
use frta::sim::{
    NoObserver, RobotSpec, RunReport, Scenario, SimConfig, TaskSpec, Tokens, WorldSize, simulate,
};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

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
    #[arg(long, default_value_t = 500.0 / (750.0 * 750.0), value_parser = density)]
    density: f64,
    /// Hand-over range in pixels (default: unlimited, the paper's).
    #[arg(long, value_parser = density_free)]
    range: Option<f64>,
    /// Probability that a transmission of the token is lost, in [0, 1).
    #[arg(long, default_value_t = 0.0, value_parser = loss)]
    loss: f64,
    /// Mission tokens: 1 (the paper's model), a count of regions, or 'auto' (one region per
    /// 50 robots): the scale-out mode, one token per region of the world.
    #[arg(long, default_value = "1", value_parser = tokens)]
    tokens: Tokens,
    /// Hand-overs (with their visits) allowed in one tick, per token (the paper's: 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=i64::from(frta::sim::MAX_HOPS_PER_TICK)))]
    hops_per_tick: u32,
    /// Keep the unallocated tasks in a grid for the visits: auto (from 4 096 tasks), on or
    /// off (exact either way; a matter of speed).
    #[arg(long, default_value = "auto", value_parser = task_index)]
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

fn task_index(s: &str) -> Result<frta::sim::TaskIndexing, String> {
    match s {
        "auto" => Ok(frta::sim::TaskIndexing::Auto),
        "on" => Ok(frta::sim::TaskIndexing::On),
        "off" => Ok(frta::sim::TaskIndexing::Off),
        _ => Err(format!("'{}' is not one of auto, on, off", common::cut(s))),
    }
}

fn tokens(s: &str) -> Result<Tokens, String> {
    s.parse::<Tokens>().map_err(|e| e.to_string())
}

fn density_free(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("'{}' is not a distance >= 0", common::cut(s))),
    }
}

fn loss(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..1.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "'{}' is not a probability in [0, 1)",
            common::cut(s)
        )),
    }
}

fn density(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1.0 => Ok(v),
        _ => Err(format!(
            "'{}' is not a density in (0, 1] tasks per square pixel",
            common::cut(s)
        )),
    }
}

/// A random scenario like instance 4: its robots' AS combinations and its task-type mix,
/// sampled; positions uniform in a square world of the given task density.
fn scenario(
    robots: u32,
    tasks: u32,
    ticks: u32,
    density: f64,
    seed: u64,
) -> Result<Scenario, frta::sim::SimError> {
    let base = Scenario::paper_instance(4)?;
    let side = (f64::from(tasks) / density).sqrt().round().max(1.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pick = |n: usize| frta_rng::uniform_index(n, &mut rng);
    let coord = |rng_val: usize| (rng_val as f64 / 1e6 * side).round();
    let robots = (0..robots)
        .map(|k| {
            let like = &base.robots[pick(base.robots.len())];
            RobotSpec {
                id: k,
                as_combinations: like.as_combinations.clone(),
                x: coord(pick(1_000_001)),
                y: coord(pick(1_000_001)),
                speed: None,
                fail_at: None,
            }
        })
        .collect();
    let tasks = (0..tasks)
        .map(|k| {
            let like = &base.tasks[pick(base.tasks.len())];
            TaskSpec {
                id: k,
                target_type: like.target_type,
                x: coord(pick(1_000_001)),
                y: coord(pick(1_000_001)),
                execution_ticks: like.execution_ticks,
                stimulus: like.stimulus,
                arrival_tick: None,
                deadline_tick: None,
            }
        })
        .collect();
    Ok(Scenario {
        name: format!("random-{}x{}", base.robots.len(), base.tasks.len()),
        description: Some("random scenario with instance 4's mix and density".into()),
        source: None,
        world: WorldSize {
            width: side,
            height: side,
        },
        mission_ticks: ticks,
        affinity: base.affinity,
        robots,
        tasks,
    })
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

fn one(a: &Args, robots: u32, tasks: u32, tokens: Tokens) -> Result<(RunReport, f64), String> {
    let s = scenario(robots, tasks, a.ticks, a.density, a.seed).map_err(|e| e.to_string())?;
    let alg = allocator(a)?;
    let cfg = SimConfig {
        measure_runtime: true,
        comm: frta::sim::Comm {
            range: a.range,
            loss: a.loss,
            hops_per_tick: a.hops_per_tick,
            ..frta::sim::Comm::default()
        },
        tokens,
        task_index: a.task_index,
        ..SimConfig::default()
    };
    let t0 = Instant::now();
    let r =
        simulate(&s, alg.as_ref(), &cfg, a.seed, 0, &mut NoObserver).map_err(|e| e.to_string())?;
    Ok((r, t0.elapsed().as_secs_f64()))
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
        Ok((r, wall)) => {
            println!(
                "{robots} robots, {tasks} tasks, {} mission ticks, {}, seed {}",
                a.ticks, a.algorithm, a.seed
            );
            let scenario = scenario(robots, tasks, a.ticks, a.density, a.seed);
            if let Ok(part) = scenario.and_then(|s| frta::sim::Partition::new(&s, a.tokens)) {
                let (c, rows) = part.grid();
                println!(
                    "tokens              {} ({c} x {rows} grid), {} hand-over(s) per tick each",
                    part.len(),
                    a.hops_per_tick
                );
            }
            println!(
                "wall time           {wall:.3} s (allocation {:.3} s)",
                r.runtime_ms / 1e3
            );
            println!("ticks               {}", r.ticks);
            println!(
                "token passes        {} ({:.0} per second, {:.3} per completed task)",
                r.messages,
                r.messages as f64 / wall,
                r.messages as f64 / f64::from(r.completed.max(1))
            );
            println!("capability evals    {}", r.evaluations);
            println!(
                "retransmissions     {} (ticks in flight {}, stalled {})",
                r.retransmissions, r.ticks_in_flight, r.ticks_stalled
            );
            println!(
                "completed           {} of {} ({:.2} %)",
                r.completed, r.tasks, r.completed_pct
            );
            match peak_memory_mib() {
                Some(m) => println!("peak memory         {m:.1} MiB"),
                None => println!("peak memory         n/a"),
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("scale: {e}");
            ExitCode::from(1)
        }
    }
}

/// Least-squares slope of log(y) on log(x).
fn exponent(pts: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = pts.iter().map(|p| (p.0.ln(), p.1.max(1e-6).ln())).collect();
    let k = pts.len() as f64;
    let (sx, sy) = pts
        .iter()
        .fold((0.0, 0.0), |acc, p| (acc.0 + p.0, acc.1 + p.1));
    let (mx, my) = (sx / k, sy / k);
    pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
}

fn sweep(a: &Args) -> ExitCode {
    // Three series: robots and tasks together (ten tasks per robot), robots alone (10 000
    // tasks), tasks alone (1 000 robots); all at instance 4's task density.
    let joint: Vec<(u32, u32)> = [10u32, 30, 100, 300, 1_000, 3_000, 10_000]
        .iter()
        .map(|&n| (n, 10 * n))
        .collect();
    let by_robots: Vec<(u32, u32)> = [10u32, 100, 1_000, 10_000]
        .iter()
        .map(|&n| (n, 10_000))
        .collect();
    let by_tasks: Vec<(u32, u32)> = [100u32, 1_000, 10_000, 100_000]
        .iter()
        .map(|&m| (1_000, m))
        .collect();
    let mut csv = String::from(
        "series,mode,robots,tasks,tokens,wall_s,passes,evaluations,completed_pct,passes_per_completed\n",
    );
    let mut results: Vec<Vec<(u32, u32, f64)>> = Vec::new();
    println!(
        "{:<7} {:<6} {:>6} {:>7} {:>6} {:>8} {:>7} {:>10} {:>11} {:>7} {:>9}",
        "series",
        "mode",
        "robots",
        "tasks",
        "tokens",
        "wall s",
        "passes",
        "passes/s",
        "evaluations",
        "done %",
        "pass/done"
    );
    // Every series in the paper's mode (one token) and the scale-out mode (--tokens auto).
    for (name, series, mode, tokens) in [
        ("joint", &joint, "paper", Tokens::One),
        ("robots", &by_robots, "paper", Tokens::One),
        ("tasks", &by_tasks, "paper", Tokens::One),
        ("joint", &joint, "auto", Tokens::Auto),
        ("robots", &by_robots, "auto", Tokens::Auto),
        ("tasks", &by_tasks, "auto", Tokens::Auto),
    ] {
        let mut out = Vec::new();
        for &(n, m) in series {
            let regions = scenario(n, m, a.ticks, a.density, a.seed)
                .and_then(|s| frta::sim::Partition::new(&s, tokens))
                .map_or(0, |p| p.len());
            match one(a, n, m, tokens) {
                Ok((r, wall)) => {
                    let per_done = r.messages as f64 / f64::from(r.completed.max(1));
                    println!(
                        "{name:<7} {mode:<6} {n:>6} {m:>7} {regions:>6} {wall:>8.3} {:>7} {:>10.0} {:>11} {:>7.2} {per_done:>9.3}",
                        r.messages,
                        r.messages as f64 / wall,
                        r.evaluations,
                        r.completed_pct
                    );
                    csv.push_str(&format!(
                        "{name},{mode},{n},{m},{regions},{wall},{},{},{},{per_done}\n",
                        r.messages, r.evaluations, r.completed_pct
                    ));
                    out.push((n, m, wall));
                }
                Err(e) => {
                    eprintln!("scale: {e}");
                    return ExitCode::from(1);
                }
            }
        }
        results.push(out);
    }
    let fit = |rows: &[(u32, u32, f64)], by_tasks: bool, from: u32| {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| (if by_tasks { r.1 } else { r.0 }) >= from)
            .map(|r| (f64::from(if by_tasks { r.1 } else { r.0 }), r.2))
            .collect();
        exponent(&pts)
    };
    let k_joint = fit(&results[0], true, 1_000);
    let k_robots = fit(&results[1], false, 10);
    let k_tasks = fit(&results[2], true, 1_000);
    let k_auto = fit(&results[3], true, 1_000);
    println!("\nmeasured growth exponents (time ~ x^k):");
    println!("  robots and tasks together, 1 000 to 100 000 tasks: k = {k_joint:.2}");
    println!("  robots alone (10 000 tasks), 10 to 10 000 robots:  k = {k_robots:.2}");
    println!("  tasks alone (1 000 robots), 1 000 to 100 000 tasks: k = {k_tasks:.2}");
    println!("  scale-out (--tokens auto), together, 1 000 to 100 000 tasks: k = {k_auto:.2}");
    let as_xy = |rows: &[(u32, u32, f64)], by_tasks: bool| -> Vec<(f64, f64)> {
        rows.iter()
            .map(|r| (f64::from(if by_tasks { r.1 } else { r.0 }), r.2))
            .collect()
    };
    let tasks_svg = plot(
        "One FRTA run, 1 000 mission ticks: wall time against tasks",
        "tasks (log scale)",
        &[
            (
                format!("robots = tasks / 10 (k = {k_joint:.2})"),
                as_xy(&results[0], true),
            ),
            (
                format!("1 000 robots (k = {k_tasks:.2})"),
                as_xy(&results[2], true),
            ),
            (
                format!("robots = tasks / 10, --tokens auto (k = {k_auto:.2})"),
                as_xy(&results[3], true),
            ),
        ],
    );
    let robots_svg = plot(
        "One FRTA run, 1 000 mission ticks, 10 000 tasks: wall time against robots",
        "robots (log scale)",
        &[(
            format!("10 000 tasks (k = {k_robots:.2})"),
            as_xy(&results[1], false),
        )],
    );
    let written = std::fs::create_dir_all(&a.out)
        .and_then(|()| std::fs::write(a.out.join("scaling.csv"), csv))
        .and_then(|()| std::fs::write(a.out.join("scaling_tasks.svg"), tasks_svg))
        .and_then(|()| std::fs::write(a.out.join("scaling_robots.svg"), robots_svg));
    if let Err(e) = written {
        eprintln!("scale: cannot write to {}: {e}", a.out.display());
        return ExitCode::from(1);
    }
    println!(
        "wrote scaling.csv, scaling_tasks.svg and scaling_robots.svg to {}",
        a.out.display()
    );
    ExitCode::SUCCESS
}

/// A log-log plot of several series, with an `n log n` guide through the last point of the
/// first series.
fn plot(title: &str, xlabel: &str, series: &[(String, Vec<(f64, f64)>)]) -> String {
    let (w, h, l, t, pw, ph) = (680.0, 440.0, 70.0, 40.0, 560.0, 320.0);
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let lx: Vec<f64> = all.iter().map(|p| p.0.log10()).collect();
    let ly: Vec<f64> = all.iter().map(|p| p.1.max(1e-4).log10()).collect();
    let (x0, x1) = (
        lx.iter().copied().fold(f64::INFINITY, f64::min).floor(),
        lx.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let (y0, y1) = (
        ly.iter().copied().fold(f64::INFINITY, f64::min).floor(),
        ly.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let px = |v: f64| l + (v - x0) / (x1 - x0).max(1e-9) * pw;
    let py = |v: f64| t + ph - (v - y0) / (y1 - y0).max(1e-9) * ph;
    let colours = ["#4e79a7", "#f28e2b", "#59a14f"];
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    s.push_str(&format!(
        r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{title}</text>"#,
        w / 2.0
    ));
    s.push_str(&format!(
        r#"<rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
    ));
    let mut e = x0;
    while e <= x1 + 1e-9 {
        let x = px(e);
        s.push_str(&format!(r##"<line x1="{x:.1}" y1="{t}" x2="{x:.1}" y2="{}" stroke="#ddd"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"##, t + ph, t + ph + 16.0, 10f64.powf(e)));
        e += 1.0;
    }
    let mut e = y0;
    while e <= y1 + 1e-9 {
        let y = py(e);
        s.push_str(&format!(r##"<line x1="{l}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{} s</text>"##, l + pw, l - 4.0, y + 4.0, 10f64.powf(e)));
        e += 1.0;
    }
    for (k, (label, pts)) in series.iter().enumerate() {
        let c = colours[k % colours.len()];
        let coords: Vec<String> = pts
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p.0.log10()), py(p.1.max(1e-4).log10())))
            .collect();
        s.push_str(&format!(
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/>"#,
            coords.join(" ")
        ));
        for p in pts {
            s.push_str(&format!(
                r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{c}"/>"#,
                px(p.0.log10()),
                py(p.1.max(1e-4).log10())
            ));
        }
        s.push_str(&format!(r#"<rect x="{}" y="{}" width="12" height="12" fill="{c}"/><text x="{}" y="{}">{label}</text>"#, l + 10.0, t + 10.0 + 18.0 * k as f64, l + 26.0, t + 20.0 + 18.0 * k as f64));
    }
    if let Some((_, pts)) = series.first()
        && let Some(&(xm, ym)) = pts.last()
    {
        let c = ym / (xm * xm.ln());
        let guide: Vec<String> = (0..=40)
            .filter_map(|k| {
                let v = x0 + (x1 - x0) * f64::from(k) / 40.0;
                let n = 10f64.powf(v);
                let y = py((c * n * n.ln().max(1e-9)).max(1e-9).log10());
                (y >= t && y <= t + ph).then(|| format!("{:.1},{y:.1}", px(v)))
            })
            .collect();
        s.push_str(&format!(r##"<polyline points="{}" fill="none" stroke="#e15759" stroke-dasharray="5,4"/><text x="{}" y="{}" fill="#e15759">n log n (dashed)</text>"##, guide.join(" "), l + 10.0, t + 20.0 + 18.0 * series.len() as f64));
    }
    s.push_str(&format!(
        r#"<text x="{}" y="{}" text-anchor="middle">{xlabel}</text></svg>"#,
        l + pw / 2.0,
        h - 8.0
    ));
    s
}
