//! The scaling study of `docs/benchmarks.md`: one run per world size on random worlds like
//! instance 4 ([`super::worlds::like_instance_4`]), its wall time and counts, in six series
//! (robots and tasks together, robots alone, tasks alone; each with one token and with one
//! token per region), and the growth exponents fitted to them.
//!
//! ```
//! use frta_lab::study::scaling::{self, World};
//! use frta_sim::{SimConfig, Tokens};
//! let world = World { robots: 20, tasks: 200, ticks: 200, density: 500.0 / (750.0 * 750.0), seed: 1 };
//! let frta = frta_alloc::Frta::new();
//! let m = scaling::measure(&world, &frta, &SimConfig::default(), Tokens::One)?;
//! assert_eq!((m.robots, m.tasks, m.regions, m.grid), (20, 200, 1, (1, 1)));
//! assert!(m.report.completed > 0 && m.wall_s > 0.0);
//! # Ok::<(), frta_sim::SimError>(())
//! ```

use std::fmt::Write as _;
use std::time::Instant;

use frta_alloc::Allocator;

use super::worlds::{like_instance_4, scaling_exponent};
use frta_sim::{NoObserver, Partition, RunReport, SimConfig, SimError, Tokens, simulate};

/// The world of one scaling run (see [`like_instance_4`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct World {
    /// Robots.
    pub robots: u32,
    /// Tasks.
    pub tasks: u32,
    /// Mission ticks (every robot's resource).
    pub ticks: u32,
    /// Tasks per square pixel.
    pub density: f64,
    /// The seed of the world and of the run.
    pub seed: u64,
}

/// One measured run.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Robots.
    pub robots: u32,
    /// Tasks.
    pub tasks: u32,
    /// Tokens (regions) the run had.
    pub regions: usize,
    /// The regions' grid, columns and rows.
    pub grid: (u32, u32),
    /// Wall time of the whole run, seconds (measured, never used by the run).
    pub wall_s: f64,
    /// The run's report.
    pub report: RunReport,
}

/// One run of `world` with `allocator` under `config` with `tokens`, timed.
///
/// # Errors
/// As [`like_instance_4`], [`Partition::new`] and [`simulate`].
pub fn measure(
    world: &World,
    allocator: &dyn Allocator,
    config: &SimConfig,
    tokens: Tokens,
) -> Result<Measured, SimError> {
    let s = like_instance_4(
        world.robots,
        world.tasks,
        world.ticks,
        world.density,
        world.seed,
    )?;
    let partition = Partition::new(&s, tokens)?;
    let config = SimConfig {
        tokens,
        ..config.clone()
    };
    let t0 = Instant::now();
    let report = simulate(&s, allocator, &config, world.seed, 0, &mut NoObserver)?;
    Ok(Measured {
        robots: world.robots,
        tasks: world.tasks,
        regions: partition.len(),
        grid: partition.grid(),
        wall_s: t0.elapsed().as_secs_f64(),
        report,
    })
}

/// One series of the study: its name, its mode (`paper`: one token; `auto`: one per region),
/// and its `(robots, tasks)` points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// `joint`, `robots` or `tasks`.
    pub name: &'static str,
    /// `paper` or `auto`.
    pub mode: &'static str,
    /// The tokens of the mode.
    pub tokens: Tokens,
    /// `(robots, tasks)` per point.
    pub points: Vec<(u32, u32)>,
}

/// The six series of `docs/benchmarks.md`: robots and tasks together (ten tasks per robot,
/// 10 to 10 000 robots), robots alone (10 000 tasks), tasks alone (1 000 robots); each with
/// one token and with [`Tokens::Auto`].
#[must_use]
pub fn series() -> Vec<Series> {
    let joint: Vec<(u32, u32)> = [10, 30, 100, 300, 1_000, 3_000, 10_000]
        .iter()
        .map(|&n| (n, 10 * n))
        .collect();
    let robots: Vec<(u32, u32)> = [10, 100, 1_000, 10_000]
        .iter()
        .map(|&n| (n, 10_000))
        .collect();
    let tasks: Vec<(u32, u32)> = [100, 1_000, 10_000, 100_000]
        .iter()
        .map(|&m| (1_000, m))
        .collect();
    let mut all = Vec::new();
    for (mode, tokens) in [("paper", Tokens::One), ("auto", Tokens::Auto)] {
        for (name, points) in [("joint", &joint), ("robots", &robots), ("tasks", &tasks)] {
            all.push(Series {
                name,
                mode,
                tokens,
                points: points.clone(),
            });
        }
    }
    all
}

/// The study's CSV: one line per measured run, `series,mode,robots,tasks,tokens,wall_s,
/// passes,evaluations,completed_pct,passes_per_completed`.
#[must_use]
pub fn csv(results: &[(Series, Vec<Measured>)]) -> String {
    let mut csv = String::from(
        "series,mode,robots,tasks,tokens,wall_s,passes,evaluations,completed_pct,passes_per_completed\n",
    );
    for (s, runs) in results {
        for m in runs {
            let r = &m.report;
            let per_done = r.messages as f64 / f64::from(r.completed.max(1));
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{per_done}",
                s.name,
                s.mode,
                m.robots,
                m.tasks,
                m.regions,
                m.wall_s,
                r.messages,
                r.evaluations,
                r.completed_pct
            );
        }
    }
    csv
}

/// The header of the study's table ([`table_row`] gives its lines).
#[must_use]
pub fn table_header() -> String {
    format!(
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
    )
}

/// One line of the study's table: the run `m` of `series`.
#[must_use]
pub fn table_row(series: &Series, m: &Measured) -> String {
    let r = &m.report;
    format!(
        "{:<7} {:<6} {:>6} {:>7} {:>6} {:>8.3} {:>7} {:>10.0} {:>11} {:>7.2} {:>9.3}",
        series.name,
        series.mode,
        m.robots,
        m.tasks,
        m.regions,
        m.wall_s,
        r.messages,
        r.messages as f64 / m.wall_s,
        r.evaluations,
        r.completed_pct,
        r.messages as f64 / f64::from(r.completed.max(1))
    )
}

/// A run's summary, line by line: the world and its tokens, wall time, ticks, token passes,
/// evaluations, the radio's counts, completion (`algorithm` and `hops_per_tick` as run).
#[must_use]
pub fn summary(world: &World, m: &Measured, algorithm: &str, hops_per_tick: u32) -> String {
    let (r, wall) = (&m.report, m.wall_s);
    let (c, rows) = m.grid;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} robots, {} tasks, {} mission ticks, {algorithm}, seed {}",
        m.robots, m.tasks, world.ticks, world.seed
    );
    let _ = writeln!(
        s,
        "tokens              {} ({c} x {rows} grid), {hops_per_tick} hand-over(s) per tick each",
        m.regions
    );
    let _ = writeln!(
        s,
        "wall time           {wall:.3} s (allocation {:.3} s)",
        r.runtime_ms / 1e3
    );
    let _ = writeln!(s, "ticks               {}", r.ticks);
    let _ = writeln!(
        s,
        "token passes        {} ({:.0} per second, {:.3} per completed task)",
        r.messages,
        r.messages as f64 / wall,
        r.messages as f64 / f64::from(r.completed.max(1))
    );
    let _ = writeln!(s, "capability evals    {}", r.evaluations);
    let _ = writeln!(
        s,
        "retransmissions     {} (ticks in flight {}, stalled {})",
        r.retransmissions, r.ticks_in_flight, r.ticks_stalled
    );
    let _ = write!(
        s,
        "completed           {} of {} ({:.2} %)",
        r.completed, r.tasks, r.completed_pct
    );
    s
}

/// The fitted growth exponents (wall time ~ x^k).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponents {
    /// Robots and tasks together, by tasks from 1 000.
    pub joint: Option<f64>,
    /// Robots alone, by robots.
    pub robots: Option<f64>,
    /// Tasks alone, by tasks from 1 000.
    pub tasks: Option<f64>,
    /// Robots and tasks together in the scale-out mode, by tasks from 1 000.
    pub scale_out: Option<f64>,
}

impl std::fmt::Display for Exponents {
    /// The exponents as the study reports them, one per line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let k = |k: Option<f64>| k.map_or_else(|| "n/a".to_owned(), |k| format!("{k:.2}"));
        writeln!(f, "measured growth exponents (time ~ x^k):")?;
        writeln!(
            f,
            "  robots and tasks together, 1 000 to 100 000 tasks: k = {}",
            k(self.joint)
        )?;
        writeln!(
            f,
            "  robots alone (10 000 tasks), 10 to 10 000 robots:  k = {}",
            k(self.robots)
        )?;
        writeln!(
            f,
            "  tasks alone (1 000 robots), 1 000 to 100 000 tasks: k = {}",
            k(self.tasks)
        )?;
        write!(
            f,
            "  scale-out (--tokens auto), together, 1 000 to 100 000 tasks: k = {}",
            k(self.scale_out)
        )
    }
}

/// The points of `runs` as `(x, wall time)`, `x` the tasks or the robots.
fn xy(runs: &[Measured], by_tasks: bool) -> Vec<(f64, f64)> {
    runs.iter()
        .map(|m| {
            (
                f64::from(if by_tasks { m.tasks } else { m.robots }),
                m.wall_s,
            )
        })
        .collect()
}

/// The exponents of `results` (the series of [`series`], in its order).
#[must_use]
pub fn exponents(results: &[(Series, Vec<Measured>)]) -> Exponents {
    let fit = |name: &str, mode: &str, by_tasks: bool, from: f64| {
        let (_, runs) = results
            .iter()
            .find(|(s, _)| s.name == name && s.mode == mode)?;
        let pts: Vec<(f64, f64)> = xy(runs, by_tasks)
            .into_iter()
            .filter(|p| p.0 >= from)
            .collect();
        scaling_exponent(&pts)
    };
    Exponents {
        joint: fit("joint", "paper", true, 1_000.0),
        robots: fit("robots", "paper", false, 10.0),
        tasks: fit("tasks", "paper", true, 1_000.0),
        scale_out: fit("joint", "auto", true, 1_000.0),
    }
}

/// The study's two figures (SVG): wall time against tasks, and against robots.
#[must_use]
pub fn figures(results: &[(Series, Vec<Measured>)]) -> (String, String) {
    let k = exponents(results);
    let shown = |k: Option<f64>| k.map_or_else(|| "n/a".to_owned(), |k| format!("{k:.2}"));
    let get = |name: &str, mode: &str, by_tasks: bool| {
        results
            .iter()
            .find(|(s, _)| s.name == name && s.mode == mode)
            .map_or_else(Vec::new, |(_, runs)| xy(runs, by_tasks))
    };
    let tasks = crate::chart::log_log(
        "One FRTA run, 1 000 mission ticks: wall time against tasks",
        "tasks (log scale)",
        &[
            (
                format!("robots = tasks / 10 (k = {})", shown(k.joint)),
                get("joint", "paper", true),
            ),
            (
                format!("1 000 robots (k = {})", shown(k.tasks)),
                get("tasks", "paper", true),
            ),
            (
                format!(
                    "robots = tasks / 10, --tokens auto (k = {})",
                    shown(k.scale_out)
                ),
                get("joint", "auto", true),
            ),
        ],
    );
    let robots = crate::chart::log_log(
        "One FRTA run, 1 000 mission ticks, 10 000 tasks: wall time against robots",
        "robots (log scale)",
        &[(
            format!("10 000 tasks (k = {})", shown(k.robots)),
            get("robots", "paper", false),
        )],
    );
    (tasks, robots)
}
