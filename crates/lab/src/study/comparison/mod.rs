//! FRTA against the methods the field uses most: a sequential single-item auction, CBBA and
//! a central planner ([`frta_sim::market`]), beside the paper's five token algorithms and two of
//! FRTA's answers to a short radio (a token per region, a relayed token), on the paper's
//! instances 1 to 4, static and dynamic, over three radios: perfect, lossy (loss 0.2) and
//! short (range 50 px between robots and to the base station). Every contender runs at the
//! same claims budget ([`DEFAULT_BUDGET`] a tick unless a sweep asks for others) on the same
//! world draws; each comparison is a paired difference with its 95 % confidence interval
//! ([`paired`]); on small worlds every contender is measured against the exact optimum
//! ([`optimal`]).
//!
//! ```
//! use frta_lab::study::comparison;
//! let points = comparison::points();
//! assert_eq!(points.len(), 24); // 4 instances x 2 conditions x 3 radios
//! let row = comparison::row((2, 7, Some(1)), 0, &points[0], &|_, _| {})?;
//! assert_eq!(row.measures.len(), comparison::contenders().len());
//! let json = comparison::results(std::slice::from_ref(&row));
//! assert_eq!(json["results"].as_array().map(Vec::len), Some(11));
//! assert!(json["paired"].as_array().is_some_and(|p| !p.is_empty()));
//! # Ok::<(), frta_sim::SimError>(())
//! ```

pub mod large;
pub mod optimal;
mod page;
pub mod paired;

pub use page::{Extras, page};

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Arc;

use frta_alloc::Allocator;
use serde::{Deserialize, Serialize};

use crate::paper;
use frta_sim::market::Coordination;
use frta_sim::{Accumulator, Cell, Experiment};
use frta_sim::{Comm, RunReport, Scenario, SimConfig, SimError, Stat};

/// The format of a comparison shard file.
pub const FORMAT: &str = "frta-comparison/2";

/// The prefix of its shard files.
pub const PREFIX: &str = "comparison";

/// The metrics compared, by their names in `comparison.json`; whether more is better.
pub const METRICS: [(&str, bool); 11] = [
    ("completed_pct", true),
    ("reward_sum", true),
    ("messages", false),
    ("bytes", false),
    ("runtime_ms", false),
    ("ticks_to_90_allocated", false),
    ("makespan", false),
    ("travel", false),
    ("idle_pct", false),
    ("wasted_travel", false),
    ("conflicts", false),
];

/// Whether more of `metric` is better (`None` for a metric not in [`METRICS`]).
#[must_use]
pub fn higher_is_better(metric: &str) -> Option<bool> {
    METRICS.iter().find(|m| m.0 == metric).map(|m| m.1)
}

/// The lossy radio's loss, and the short radio's range in pixels.
pub const LOSSY: f64 = 0.2;
/// The short radio's range in pixels, between robots and between a robot and the base
/// station alike.
pub const SHORT_RANGE: f64 = 50.0;

/// The claims budget every contender runs at by default: the paper's token's (one visit a
/// tick, two picks).
pub const DEFAULT_BUDGET: u32 = 2;

/// The robots `FRTA-relay` may hand the token on through ([`frta_sim::Comm::relay_hops`]).
pub const RELAY_HOPS: u32 = 8;

/// How a token contender departs from the paper's single token.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The paper's: one token, handed to a robot in reach.
    Paper,
    /// The scale-out mode: a token per region ([`frta_sim::Tokens::Auto`]).
    Regions,
    /// The token handed on through robots in range when nobody unvisited is in reach.
    Relay,
}

/// One contender: how the robots coordinate, the allocator (the token's) and its name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contender {
    /// The protocol (the auction's rounds a tick unbounded: the budget bounds it).
    pub protocol: Coordination,
    /// The name in `comparison.json`'s `algorithm`: the allocator's, `FRTA-regions`,
    /// `FRTA-relay`, or for the market protocols the valuation's (`"C"`).
    pub algorithm: &'static str,
    /// The allocator it runs (the market protocols value with FRTA's `C` and use none).
    pub allocator: &'static str,
    /// For the token: the paper's, or one of FRTA's answers to a short radio.
    pub variant: Variant,
}

impl Contender {
    /// Its configuration from a cell's `base`.
    #[must_use]
    pub fn config(&self, base: &SimConfig) -> SimConfig {
        let mut c = SimConfig {
            coordination: self.protocol,
            ..base.clone()
        };
        match self.variant {
            Variant::Paper => {}
            Variant::Regions => c.tokens = frta_sim::Tokens::Auto,
            Variant::Relay => c.comm.relay_hops = RELAY_HOPS,
        }
        c
    }
}

/// The contenders, in the page's order: the paper's six on the token, FRTA's token per
/// region and relayed token, then the auction, CBBA and the planner, each valuing tasks with
/// FRTA's `C`.
#[must_use]
pub fn contenders() -> Vec<Contender> {
    let token = |algorithm, allocator, variant| Contender {
        protocol: Coordination::Token,
        algorithm,
        allocator,
        variant,
    };
    let mut v: Vec<Contender> = paper::ALGORITHMS
        .iter()
        .map(|&a| token(a, a, Variant::Paper))
        .collect();
    v.push(token("FRTA-regions", "FRTA", Variant::Regions));
    v.push(token("FRTA-relay", "FRTA", Variant::Relay));
    for protocol in [
        Coordination::Auction {
            rounds_per_tick: frta_sim::market::MAX_ROUNDS_PER_TICK,
        },
        Coordination::cbba(),
        Coordination::Assignment,
    ] {
        v.push(Contender {
            protocol,
            algorithm: "C",
            allocator: "FRTA",
            variant: Variant::Paper,
        });
    }
    v
}

/// One row of the study: an instance, a condition, a radio, a budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The instance, 1 to 4.
    pub instance: u32,
    /// `"static"` or `"dynamic"`.
    pub condition: &'static str,
    /// `"perfect"`, `"lossy"` or `"short"`.
    pub radio: &'static str,
    /// The configuration (messages' bytes counted, the budget set).
    pub config: SimConfig,
}

impl Point {
    /// The claims budget (`None`: unlimited).
    #[must_use]
    pub fn budget(&self) -> Option<u32> {
        self.config.claims_per_tick
    }

    /// Its name in shard files and progress lines.
    #[must_use]
    pub fn name(&self) -> String {
        format!(
            "instance{}/{}/{}/budget-{}",
            self.instance,
            self.condition,
            self.radio,
            budget_name(self.budget())
        )
    }
}

/// A budget's name: its count, or `unlimited`.
#[must_use]
pub fn budget_name(b: Option<u32>) -> String {
    b.map_or_else(|| "unlimited".to_owned(), |b| b.to_string())
}

/// Every row at the default budget ([`DEFAULT_BUDGET`]): instances 1 to 4, static then
/// dynamic, the perfect, lossy and short radios.
#[must_use]
pub fn points() -> Vec<Point> {
    points_at(&[Some(DEFAULT_BUDGET)])
}

/// Every row at each of `budgets` in turn (`None`: unlimited).
#[must_use]
pub fn points_at(budgets: &[Option<u32>]) -> Vec<Point> {
    let mut v = Vec::new();
    for &budget in budgets {
        for instance in 1..=4u32 {
            for (condition, base) in [
                ("static", SimConfig::static_scenario()),
                ("dynamic", SimConfig::dynamic_scenario()),
            ] {
                for (radio, comm) in radios() {
                    v.push(Point {
                        instance,
                        condition,
                        radio,
                        config: SimConfig {
                            comm,
                            count_bytes: true,
                            claims_per_tick: budget,
                            ..base.clone()
                        },
                    });
                }
            }
        }
    }
    v
}

/// The three radios: the paper's perfect one; a lossy one; a short one, whose range holds
/// between robots and between a robot and the base station alike.
fn radios() -> [(&'static str, Comm); 3] {
    [
        ("perfect", Comm::default()),
        (
            "lossy",
            Comm {
                loss: LOSSY,
                ..Comm::default()
            },
        ),
        (
            "short",
            Comm {
                range: Some(SHORT_RANGE),
                base_range: Some(SHORT_RANGE),
                ..Comm::default()
            },
        ),
    ]
}

/// A mean and a standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanSd {
    /// The mean over the runs.
    pub mean: f64,
    /// The sample standard deviation (0 for one run).
    pub sd: f64,
}

impl From<Stat> for MeanSd {
    fn from(s: Stat) -> Self {
        MeanSd {
            mean: s.mean,
            sd: s.sd,
        }
    }
}

/// One contender in one row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measure {
    /// `"token"`, `"auction"`, `"cbba"` or `"assignment"`.
    pub protocol: String,
    /// The allocator (token) or valuation (others).
    pub algorithm: String,
    /// Runs.
    pub runs: u64,
    /// Each metric of [`METRICS`]: `None` when no run had it (the ticks to 90 % when no run
    /// got there, the makespan when none completed a task; the mean is over the runs that
    /// had it).
    pub metrics: BTreeMap<String, Option<MeanSd>>,
    /// Runs that allocated 90 % of the tasks.
    pub reached_90: u64,
    /// Each metric's value in each run, in run order (`None` where a run had none): the
    /// paired comparisons' data.
    pub values: BTreeMap<String, Vec<Option<f64>>>,
}

impl Measure {
    /// The mean of `metric`, if any.
    #[must_use]
    pub fn mean(&self, metric: &str) -> Option<f64> {
        self.metrics.get(metric).copied().flatten().map(|m| m.mean)
    }
}

/// One row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Its place in the study.
    pub index: usize,
    /// The scenario's name.
    pub scenario: String,
    /// `"static"` or `"dynamic"`.
    pub condition: String,
    /// `"perfect"`, `"lossy"` or `"short"`.
    pub radio: String,
    /// The claims budget every contender ran at (`None`: unlimited).
    pub budget: Option<u32>,
    /// One per contender, in [`contenders`] order.
    pub measures: Vec<Measure>,
}

impl super::rows::Indexed for Row {
    fn index(&self) -> usize {
        self.index
    }
}

/// A run's value of each metric of [`METRICS`], in their order (`robots`: the team's size).
fn metric_values(r: &RunReport, robots: usize) -> [Option<f64>; METRICS.len()] {
    let robot_ticks = (robots as f64 * f64::from(r.ticks)).max(1.0);
    [
        Some(r.completed_pct),
        Some(r.reward_sum),
        Some(r.messages as f64),
        Some(r.bytes as f64),
        Some(r.runtime_ms),
        r.ticks_to_90_allocated.map(f64::from),
        r.last_completion_tick.map(f64::from),
        Some(r.distance_travelled),
        Some(100.0 * r.idle_ticks as f64 / robot_ticks),
        Some(r.wasted_travel),
        Some(r.conflicts as f64),
    ]
}

/// Per contender: each metric's value per run (by run index), and the runs that reached 90 %.
#[derive(Default, Clone)]
struct Sums {
    values: Vec<[Option<f64>; METRICS.len()]>,
    reached: u64,
}

impl Sums {
    fn add(&mut self, run: usize, r: &RunReport, robots: usize) {
        if self.values.len() <= run {
            self.values.resize(run + 1, [None; METRICS.len()]);
        }
        self.values[run] = metric_values(r, robots);
        self.reached += u64::from(r.ticks_to_90_allocated.is_some());
    }

    fn measure(&self, c: &Contender) -> Measure {
        let mut metrics = BTreeMap::new();
        let mut values = BTreeMap::new();
        for (k, (name, _)) in METRICS.iter().enumerate() {
            let column: Vec<Option<f64>> = self.values.iter().map(|v| v[k]).collect();
            let mut a = Accumulator::default();
            column.iter().flatten().for_each(|&x| a.add(x));
            let s = (a.count() > 0).then(|| MeanSd::from(a.stat()));
            metrics.insert((*name).to_owned(), s);
            values.insert((*name).to_owned(), column);
        }
        Measure {
            protocol: c.protocol.name().to_owned(),
            algorithm: c.algorithm.to_owned(),
            runs: self.values.len() as u64,
            metrics,
            reached_90: self.reached,
            values,
        }
    }
}

/// The allocator a contender's cell runs (the market protocols' runs ignore it).
fn allocator(c: &Contender) -> Result<Arc<dyn Allocator>, SimError> {
    frta_alloc::by_name(c.allocator)
        .map(Arc::from)
        .ok_or_else(|| SimError::InvalidParameter {
            name: "algorithm",
            reason: format!("unknown algorithm {}", c.allocator),
        })
}

/// Row `index` at `point`: every contender on the same runs (the same run seeds, so the same
/// world draws), `runs` runs from the master `seed` on `threads` threads (the same results
/// for any count), `progress(done, total)` as runs finish.
///
/// # Errors
/// As [`Experiment::run_with`].
pub fn row(
    (runs, seed, threads): (u64, u64, Option<usize>),
    index: usize,
    point: &Point,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Row, SimError> {
    let scenario = Arc::new(Scenario::paper_instance(point.instance)?);
    let all = contenders();
    let cells = all
        .iter()
        .map(|c| {
            Ok(Cell {
                scenario: scenario.clone(),
                condition: format!("{}/{}", point.condition, point.radio),
                config: c.config(&point.config),
                algorithm: allocator(c)?,
            })
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let exp = Experiment {
        cells,
        runs,
        seed,
        threads,
    };
    let robots = scenario.robots.len();
    let mut sums = vec![Sums::default(); all.len()];
    exp.run_with(None, progress, &mut |job, report| {
        sums[job.cell].add(job.run as usize, report, robots);
        Ok(())
    })?;
    Ok(Row {
        index,
        scenario: scenario.name.clone(),
        condition: point.condition.to_owned(),
        radio: point.radio.to_owned(),
        budget: point.budget(),
        measures: all.iter().zip(&sums).map(|(c, s)| s.measure(c)).collect(),
    })
}

/// `comparison.json`: `{"results": [{"scenario", "condition", "radio", "budget",
/// "protocol", "algorithm", "runs", "metrics": {name: {"mean", "sd"} or null}}], "paired":
/// [...]}` (see [`paired::paired`]), row by row; `budget` is `null` for unlimited.
#[must_use]
pub fn results(rows: &[Row]) -> serde_json::Value {
    let results: Vec<serde_json::Value> = rows
        .iter()
        .flat_map(|r| {
            r.measures.iter().map(move |m| {
                serde_json::json!({
                    "scenario": r.scenario, "condition": r.condition, "radio": r.radio,
                    "budget": r.budget, "protocol": m.protocol, "algorithm": m.algorithm,
                    "runs": m.runs, "metrics": m.metrics,
                })
            })
        })
        .collect();
    serde_json::json!({ "results": results, "paired": paired::paired(rows) })
}

/// `comparison.csv`: the results, flat (an empty field for a metric no run had, and for an
/// unlimited budget).
#[must_use]
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from("scenario,condition,radio,budget,protocol,algorithm,runs");
    for (name, _) in METRICS {
        let _ = write!(out, ",{name}_mean,{name}_sd");
    }
    out.push('\n');
    for r in rows {
        for m in &r.measures {
            let budget = r.budget.map(|b| b.to_string()).unwrap_or_default();
            let _ = write!(
                out,
                "{},{},{},{budget},{},{},{}",
                r.scenario, r.condition, r.radio, m.protocol, m.algorithm, m.runs
            );
            for (name, _) in METRICS {
                match m.metrics.get(name).copied().flatten() {
                    Some(s) => {
                        let _ = write!(out, ",{},{}", s.mean, s.sd);
                    }
                    None => out.push_str(",,"),
                }
            }
            out.push('\n');
        }
    }
    out
}

/// A contender's label in tables and figures: `"FRTA"`, `"SAL"`, ..., `"FRTA-relay"`,
/// `"auction"`, `"CBBA"`, `"planner"` (the protocol `assignment`).
#[must_use]
pub fn label(m: &Measure) -> String {
    label_of(&m.protocol, &m.algorithm)
}

/// The label of a contender by its protocol and algorithm names.
#[must_use]
pub fn label_of(protocol: &str, algorithm: &str) -> String {
    match protocol {
        "token" => algorithm.to_owned(),
        "cbba" => "CBBA".to_owned(),
        "assignment" => "planner".to_owned(),
        other => other.to_owned(),
    }
}

/// FRTA's rank (1 = best) among the row's contenders on `metric` (a missing value ranks
/// last; ties share the better rank); `None` when FRTA has no value (it never allocated 90 %
/// of the tasks, say).
#[must_use]
pub fn frta_rank(row: &Row, metric: &str) -> Option<usize> {
    let higher = higher_is_better(metric)?;
    let key = |m: &Measure| match m.mean(metric) {
        Some(v) if higher => -v,
        Some(v) => v,
        None => f64::INFINITY,
    };
    let frta = row
        .measures
        .iter()
        .find(|m| m.protocol == "token" && m.algorithm == "FRTA")?;
    frta.mean(metric)?;
    let mine = key(frta);
    Some(1 + row.measures.iter().filter(|m| key(m) < mine).count())
}

/// The rows at the study's main budget: [`DEFAULT_BUDGET`] if it was run, else the first
/// budget run.
#[must_use]
pub fn main_rows(rows: &[Row]) -> Vec<&Row> {
    let main = if rows.iter().any(|r| r.budget == Some(DEFAULT_BUDGET)) {
        Some(DEFAULT_BUDGET)
    } else {
        rows.first().and_then(|r| r.budget)
    };
    rows.iter().filter(|r| r.budget == main).collect()
}

/// The figures: completion and reward per contender (linear axes), messages and bytes (log
/// axes), one panel per radio, the instances as groups (static runs at the main budget; the
/// dynamic ones are in the tables); the frontier of completion against messages in every
/// cell; completion against the budget when several were run.
#[must_use]
pub fn figures(rows: &[Row]) -> Vec<(String, String)> {
    let main = main_rows(rows);
    let Some(first) = main.first() else {
        return Vec::new();
    };
    let radios: Vec<String> = radios().iter().map(|r| r.0.to_owned()).collect();
    let scenarios: Vec<String> = dedup(main.iter().map(|r| r.scenario.clone()));
    let names: Vec<String> = first.measures.iter().map(label).collect();
    let mut out = Vec::new();
    for (metric, title, log) in [
        ("completed_pct", "Completed tasks (%), static", false),
        ("reward_sum", "Reward (common yardstick), static", false),
        ("messages", "Messages (log scale), static", true),
        ("bytes", "Bytes (log scale), static", true),
    ] {
        let value = |p: usize, g: usize, s: usize| {
            let r = main.iter().find(|r| {
                r.condition == "static" && r.radio == radios[p] && r.scenario == scenarios[g]
            })?;
            let m = r.measures.get(s)?.metrics.get(metric).copied().flatten()?;
            Some(Stat {
                mean: m.mean,
                sd: m.sd,
                ci95: 0.0,
            })
        };
        let svg = if log {
            crate::chart::grouped_bars_log(title, &radios, &scenarios, &names, &value)
        } else {
            crate::chart::grouped_bars(title, &radios, &scenarios, &names, &value)
        };
        out.push((format!("comparison_{metric}.svg"), svg));
    }
    out.push((
        "comparison_frontier.svg".to_owned(),
        paired::frontier_figure(&main, &names),
    ));
    if let Some(svg) = paired::budget_figure(rows, &names) {
        out.push(("comparison_budgets.svg".to_owned(), svg));
    }
    out
}

fn dedup(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for s in it {
        if !v.contains(&s) {
            v.push(s);
        }
    }
    v
}
