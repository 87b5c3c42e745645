//! The comparison's large world (`compare --large`): 1 000 robots and 10 000 tasks like
//! instance 4, one run of each contender, the paper's five and FRTA with one token, FRTA with
//! one token per region (`Tokens::Auto`), and the market protocols. A contender that cannot
//! finish within the time limit is stopped; its cost growth is measured instead, on worlds of
//! 100 x 1 000 and 300 x 3 000 and on the ticks the large one ran.

use std::fmt::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::study::worlds::like_instance_4;
use frta_sim::market::Coordination;
use frta_sim::{NoObserver, Scenario, SimConfig, SimError, Tokens, World, simulate};

/// The large world's robots and tasks.
pub const LARGE: (u32, u32) = (1_000, 10_000);

/// Its mission, ticks.
pub const LARGE_TICKS: u32 = 1_000;

/// The smaller worlds a stopped contender's growth is measured on.
pub const GROWTH: [(u32, u32); 2] = [(100, 1_000), (300, 3_000)];

/// Ticks a growth world is timed over.
pub const GROWTH_TICKS: u32 = 20;

/// Instance 4's density of tasks per square pixel.
const DENSITY: f64 = 500.0 / (750.0 * 750.0);

/// One contender's large run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LargeEntry {
    /// The contender's label (`FRTA`, `FRTA, tokens auto`, `auction`, ...).
    pub label: String,
    /// Whether it finished within the limit.
    pub finished: bool,
    /// Ticks it simulated.
    pub ticks: u32,
    /// Wall time, seconds.
    pub wall_s: f64,
    /// Completed tasks, % (at the stop when it did not finish).
    pub completed_pct: f64,
    /// Reward sum.
    pub reward_sum: f64,
    /// Messages.
    pub messages: u64,
    /// Their bytes.
    pub bytes: u64,
    /// Its cost per tick on the growth worlds and on the large one, `(robots, tasks, ms a
    /// tick)`, when it was stopped.
    pub growth: Vec<(u32, u32, f64)>,
}

/// What a large run can be.
#[derive(Debug, Clone, Copy)]
struct Plan {
    label: &'static str,
    algorithm: &'static str,
    coordination: Coordination,
    tokens: Tokens,
}

fn plans() -> Vec<Plan> {
    let token = |label, algorithm| Plan {
        label,
        algorithm,
        coordination: Coordination::Token,
        tokens: Tokens::One,
    };
    let market = |label, coordination| Plan {
        label,
        algorithm: "FRTA",
        coordination,
        tokens: Tokens::One,
    };
    vec![
        token("FCFS", "FCFS"),
        token("SAL", "SAL"),
        token("LAL", "LAL"),
        token("FIA", "FIA"),
        token("IFIS", "IFIS"),
        token("FRTA", "FRTA"),
        Plan {
            tokens: Tokens::Auto,
            ..token("FRTA, tokens auto", "FRTA")
        },
        market("auction", Coordination::auction()),
        market("CBBA", Coordination::cbba()),
        market("planner", Coordination::Assignment),
    ]
}

/// Every contender on the large world, each stopped after `limit_s` seconds, seeded with
/// `seed`; `progress(label)` before each.
///
/// # Errors
/// As [`like_instance_4`], [`World::new`] and [`World::step`].
pub fn run(limit_s: f64, seed: u64, progress: &dyn Fn(&str)) -> Result<Vec<LargeEntry>, SimError> {
    let world = like_instance_4(LARGE.0, LARGE.1, LARGE_TICKS, DENSITY, seed)?;
    let mut out = Vec::new();
    for plan in plans() {
        progress(plan.label);
        let config = SimConfig {
            coordination: plan.coordination,
            tokens: plan.tokens,
            count_bytes: true,
            ..SimConfig::static_scenario()
        };
        out.push(entry(&world, &plan, &config, limit_s, seed)?);
    }
    Ok(out)
}

/// One contender's run, stopped at the limit, with its growth when stopped.
fn entry(
    world: &Scenario,
    plan: &Plan,
    config: &SimConfig,
    limit_s: f64,
    seed: u64,
) -> Result<LargeEntry, SimError> {
    let alloc = frta_alloc::by_name(plan.algorithm).ok_or_else(|| SimError::InvalidParameter {
        name: "algorithm",
        reason: plan.algorithm.to_owned(),
    })?;
    let started = Instant::now();
    if plan.tokens != Tokens::One {
        let r = simulate(world, alloc.as_ref(), config, seed, 0, &mut NoObserver)?;
        return Ok(LargeEntry {
            label: plan.label.to_owned(),
            finished: true,
            ticks: r.ticks,
            wall_s: started.elapsed().as_secs_f64(),
            completed_pct: r.completed_pct,
            reward_sum: r.reward_sum,
            messages: r.messages,
            bytes: r.bytes,
            growth: Vec::new(),
        });
    }
    let stop = Arc::new(AtomicBool::new(false));
    let (finished, report) = timed_run(world, alloc.as_ref(), config, seed, limit_s, &stop)?;
    let wall_s = started.elapsed().as_secs_f64();
    let mut growth = Vec::new();
    if !finished {
        for (robots, tasks) in GROWTH {
            let w = like_instance_4(robots, tasks, LARGE_TICKS, DENSITY, seed)?;
            growth.push((
                robots,
                tasks,
                ms_per_tick(&w, alloc.as_ref(), config, seed)?,
            ));
        }
        let ticks = report.ticks.max(1);
        growth.push((LARGE.0, LARGE.1, 1e3 * wall_s / f64::from(ticks)));
    }
    Ok(LargeEntry {
        label: plan.label.to_owned(),
        finished,
        ticks: report.ticks,
        wall_s,
        completed_pct: report.completed_pct,
        reward_sum: report.reward_sum,
        messages: report.messages,
        bytes: report.bytes,
        growth,
    })
}

/// The run stepped until it ends or `limit_s` passes (a watchdog sets `stop`, which the
/// market protocols also read within a tick); whether it ended, and its report.
fn timed_run(
    world: &Scenario,
    alloc: &dyn frta_alloc::Allocator,
    config: &SimConfig,
    seed: u64,
    limit_s: f64,
    stop: &Arc<AtomicBool>,
) -> Result<(bool, frta_sim::RunReport), SimError> {
    let mut w = World::new(world, alloc, config, seed, 0)?;
    w.stop_when(stop.clone());
    let watchdog = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let end = Instant::now() + std::time::Duration::from_secs_f64(limit_s);
            while Instant::now() < end && !stop.load(Ordering::Relaxed) {
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
            stop.store(true, Ordering::Relaxed);
        })
    };
    let mut result = Ok(());
    while !w.is_done() {
        match w.step() {
            Ok(_) => {}
            Err(SimError::Cancelled { .. }) => break,
            Err(e) => {
                result = Err(e);
                break;
            }
        }
        if stop.load(Ordering::Relaxed) {
            break;
        }
    }
    let finished = w.is_done();
    stop.store(true, Ordering::Relaxed);
    let _ = watchdog.join();
    result?;
    Ok((finished, w.report()))
}

/// Milliseconds a tick over the first [`GROWTH_TICKS`] ticks of `world`.
fn ms_per_tick(
    world: &Scenario,
    alloc: &dyn frta_alloc::Allocator,
    config: &SimConfig,
    seed: u64,
) -> Result<f64, SimError> {
    let mut w = World::new(world, alloc, config, seed, 0)?;
    let t0 = Instant::now();
    let mut ticks = 0u32;
    while !w.is_done() && ticks < GROWTH_TICKS {
        w.step()?;
        ticks += 1;
    }
    Ok(1e3 * t0.elapsed().as_secs_f64() / f64::from(ticks.max(1)))
}

/// The page's section on the large world.
#[must_use]
pub fn section(entries: &[LargeEntry]) -> String {
    let mut s = format!(
        "\n## The large world: {} robots, {} tasks\n\n\
         One run each, stopped after the time limit when it has not finished. \
         Wall time includes the whole simulation. These runs take no claims budget (each \
         protocol's own rounds a tick: the auction one, CBBA one, the token one visit), \
         unlike the cells above.\n\n\
         | contender | finished | ticks | wall s | completed % | reward | messages | bytes |\n\
         |---|---|---:|---:|---:|---:|---:|---:|\n",
        LARGE.0, LARGE.1
    );
    for e in entries {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} | {:.1} | {:.1} | {} | {} |",
            e.label,
            if e.finished { "yes" } else { "stopped" },
            e.ticks,
            e.wall_s,
            e.completed_pct,
            e.reward_sum,
            e.messages,
            e.bytes
        );
    }
    let stopped: Vec<&LargeEntry> = entries.iter().filter(|e| !e.finished).collect();
    if !stopped.is_empty() {
        s.push_str("\nThe cost growth of those stopped, milliseconds a tick:\n\n| contender |");
        for (r, t) in GROWTH.iter().chain(std::iter::once(&LARGE)) {
            let _ = write!(s, " {r} x {t} |");
        }
        s.push_str(" growth a 10x step |\n|---|");
        s.push_str(&"---:|".repeat(GROWTH.len() + 2));
        s.push('\n');
        for e in stopped {
            let _ = write!(s, "| {} |", e.label);
            for (_, _, ms) in &e.growth {
                let _ = write!(s, " {ms:.2} |");
            }
            let g = match (e.growth.first(), e.growth.last()) {
                (Some(a), Some(b)) if a.2 > 0.0 => format!("{:.0}x", b.2 / a.2),
                _ => "–".into(),
            };
            let _ = writeln!(s, " {g} |");
        }
    }
    s
}
