//! Every contender against the exact optimum ([`crate::study::optimum`]) on small worlds
//! from the paper's generator (3 or 4 robots, 8 to 12 tasks; static, every task known, no
//! failure, the perfect radio, the study's claims budget): its value on each of the
//! optimum's two objectives (tasks completed; reward on the static yardstick) and its gap,
//! `(optimum - value) / optimum` (0: optimal).
//!
//! ```
//! use frta_lab::study::comparison::optimal;
//! let entries = optimal::entries(3, 7)?;
//! assert!(entries.iter().all(|e| e.value <= e.optimum + 1e-9 && e.gap >= -1e-12));
//! let gaps = optimal::gaps(&entries);
//! assert_eq!(gaps.len(), 2 * frta_lab::study::comparison::contenders().len());
//! # Ok::<(), frta_sim::SimError>(())
//! ```

use std::fmt::Write as _;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Contender, DEFAULT_BUDGET, contenders, label_of};
use crate::study::optimum::{self, Optimum};
use frta_sim::{Scenario, SimConfig, SimError, Stat, World};

/// The small worlds of the default study.
pub const WORLDS: usize = 50;

/// One contender's value on one small world, under one objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimumEntry {
    /// The world's name.
    pub world: String,
    /// The contender, as on the page.
    pub contender: String,
    /// `"completed"` (tasks) or `"reward"` (the static yardstick).
    pub metric: String,
    /// What the contender achieved.
    pub value: f64,
    /// The optimum.
    pub optimum: f64,
    /// `(optimum - value) / optimum`, 0 when the optimum is 0.
    pub gap: f64,
}

/// One contender's gaps under one objective, over the worlds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gap {
    /// The contender, as on the page.
    pub contender: String,
    /// `"completed"` or `"reward"`.
    pub metric: String,
    /// The mean gap.
    pub mean: f64,
    /// The largest.
    pub worst: f64,
    /// The 95 % confidence interval of the mean.
    pub ci95: [f64; 2],
    /// The worlds where the contender was optimal.
    pub optimal: u64,
    /// The worlds.
    pub worlds: u64,
}

/// One run of `c` on `world` with run seed `seed`: what it achieved.
fn achieved(world: &Scenario, c: &Contender, seed: u64) -> Result<Optimum, SimError> {
    let base = SimConfig {
        claims_per_tick: Some(DEFAULT_BUDGET),
        measure_runtime: false,
        ..SimConfig::static_scenario()
    };
    let config = c.config(&base);
    let alloc = frta_alloc::by_name(c.allocator).ok_or_else(|| SimError::InvalidParameter {
        name: "algorithm",
        reason: format!("unknown algorithm {}", c.allocator),
    })?;
    // As `simulate` runs it: a partition of one region is the one-token run itself.
    if config.tokens != frta_sim::Tokens::One {
        let part = frta_sim::Partition::new(world, config.tokens)?;
        if part.len() > 1 {
            let mut run = frta_sim::Regions::new(world, &part, alloc.as_ref(), &config, seed, 0)?;
            run.run()?;
            return optimum::achieved(world, &run.task_status());
        }
    }
    let mut w = World::new(world, alloc.as_ref(), &config, seed, 0)?;
    while !w.is_done() {
        w.step()?;
    }
    optimum::achieved(world, w.task_status())
}

/// Every contender on `count` small worlds drawn from `seed` (world `k`'s runs seeded from
/// `seed` and `k`), both objectives; the worlds on all cores, the same entries for any count.
///
/// # Errors
/// As [`optimum::small_worlds`], [`optimum::solve`] and the runs.
pub fn entries(count: usize, seed: u64) -> Result<Vec<OptimumEntry>, SimError> {
    let worlds = optimum::small_worlds(count, seed)?;
    let all = contenders();
    let per_world: Vec<Result<Vec<OptimumEntry>, SimError>> = worlds
        .par_iter()
        .enumerate()
        .map(|(k, world)| {
            let best = optimum::solve(world)?;
            let run_seed = frta_sim::rng::run_seed(seed, k as u64);
            let mut out = Vec::new();
            for c in &all {
                let got = achieved(world, c, run_seed)?;
                let name = label_of(c.protocol.name(), c.algorithm);
                for (metric, value, opt) in [
                    (
                        "completed",
                        f64::from(got.completed),
                        f64::from(best.completed),
                    ),
                    ("reward", got.reward, best.reward),
                ] {
                    out.push(OptimumEntry {
                        world: world.name.clone(),
                        contender: name.clone(),
                        metric: metric.to_owned(),
                        value,
                        optimum: opt,
                        gap: if opt > 0.0 { (opt - value) / opt } else { 0.0 },
                    });
                }
            }
            Ok(out)
        })
        .collect();
    let mut out = Vec::new();
    for w in per_world {
        out.extend(w?);
    }
    Ok(out)
}

/// Each contender's gaps per objective, in the contenders' order.
#[must_use]
pub fn gaps(entries: &[OptimumEntry]) -> Vec<Gap> {
    let mut out = Vec::new();
    for c in contenders() {
        let name = label_of(c.protocol.name(), c.algorithm);
        for metric in ["completed", "reward"] {
            let g: Vec<f64> = entries
                .iter()
                .filter(|e| e.contender == name && e.metric == metric)
                .map(|e| e.gap)
                .collect();
            let s = Stat::of(&g);
            out.push(Gap {
                contender: name.clone(),
                metric: metric.to_owned(),
                mean: s.mean,
                worst: g.iter().copied().fold(0.0, f64::max),
                ci95: [s.mean - s.ci95, s.mean + s.ci95],
                optimal: g.iter().filter(|&&x| x <= 1e-12).count() as u64,
                worlds: g.len() as u64,
            });
        }
    }
    out
}

/// The page's section: the gap table.
#[must_use]
pub fn section(entries: &[OptimumEntry]) -> String {
    let worlds = entries
        .iter()
        .map(|e| e.world.as_str())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let mut s = format!(
        "## Against the true optimum\n\n\
         {worlds} small worlds from the paper's generator (instance 4's robots, tasks and \
         density; 3 or 4 robots, 8 to 12 tasks, a {}-tick mission), static, every task known, \
         no failure, the perfect radio, each contender at the study's budget, one run each. \
         The optimum is solved exactly (`frta_lab::study::optimum`: every split of the tasks \
         among the robots and every order of each robot's tasks, as the simulator moves \
         robots; brute force checks the solver): the most tasks completed, and, separately, \
         the largest reward on a static yardstick (FRTA's `C` on Eq. 9's inputs normalised \
         over all the world's tasks, along each robot's tour). The gap is `(optimum - value) \
         / optimum`; no contender is above the optimum on any world (a test).\n\n\
         | contender | completed: mean gap [95 % CI] | worst | optimal in | reward: mean gap [95 % CI] | worst | optimal in |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
        optimum::SMALL_HORIZON
    );
    let g = gaps(entries);
    for pair in g.chunks(2) {
        let [c, r] = pair else { continue };
        let _ = writeln!(
            s,
            "| {} | {:.1} % [{:.1}, {:.1}] | {:.1} % | {} of {} | {:.1} % [{:.1}, {:.1}] | {:.1} % | {} of {} |",
            c.contender,
            100.0 * c.mean,
            100.0 * c.ci95[0],
            100.0 * c.ci95[1],
            100.0 * c.worst,
            c.optimal,
            c.worlds,
            100.0 * r.mean,
            100.0 * r.ci95[0],
            100.0 * r.ci95[1],
            100.0 * r.worst,
            r.optimal,
            r.worlds
        );
    }
    s.push('\n');
    s
}
