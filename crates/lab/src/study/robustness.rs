//! The robustness study: how each algorithm degrades when the radio is imperfect and when
//! tasks arrive. Instances 3 and 4, static, the six algorithms; completion, messages and
//! latency against the loss of transmissions, the hand-over range and Poisson arrival rates.
//!
//! ```
//! use frta_lab::study::robustness;
//! let points = robustness::points();
//! assert_eq!(points[0].label, "0");
//! let row = robustness::row((1, 7, Some(1)), 0, &points[0], &|_, _| {})?;
//! assert_eq!(row.measures.len(), 12); // 2 instances x 6 algorithms
//! let csv = robustness::csv(std::slice::from_ref(&row));
//! assert_eq!(csv.lines().count(), 13);
//! # Ok::<(), frta_sim::SimError>(())
//! ```

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::chart::{LinePanel, line_panels};
use crate::paper;
use frta_sim::{Arrivals, Comm, SimConfig, SimError};

/// The format of a robustness shard file.
pub const FORMAT: &str = "frta-robustness/1";

/// The prefix of its shard files.
pub const PREFIX: &str = "robustness";

/// One algorithm in one instance at one sweep point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measure {
    /// The instance.
    pub instance: String,
    /// The algorithm.
    pub algorithm: String,
    /// Completed tasks, % (mean over the runs).
    pub completed_pct: f64,
    /// Messages (every transmission).
    pub messages: f64,
    /// Retransmissions.
    pub retransmissions: f64,
    /// Mean ticks from arrival to completion.
    pub completion_latency: f64,
    /// Messages per completed task.
    pub messages_per_completed: f64,
}

/// One sweep point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Its place in the experiment.
    pub index: usize,
    /// The sweep: "loss", "range" or "arrivals".
    pub sweep: String,
    /// The point's label (e.g. "0.2", "50 px", "unlimited").
    pub label: String,
    /// The measures, instance by instance, algorithm by algorithm.
    pub measures: Vec<Measure>,
}

impl super::rows::Indexed for Row {
    fn index(&self) -> usize {
        self.index
    }
}

/// One sweep point: its sweep, its label, the configuration it runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// "loss", "range" or "arrivals".
    pub sweep: &'static str,
    /// The point's label (e.g. "0.2", "50 px", "unlimited").
    pub label: String,
    /// The simulator's configuration at the point.
    pub config: SimConfig,
}

/// Every sweep point, in the study's order: loss 0 to 0.4, range unlimited to 50 px,
/// arrivals all at start then Poisson at 4, 2 and 1 tasks per tick.
#[must_use]
pub fn points() -> Vec<Point> {
    let mut v = Vec::new();
    for loss in [0.0, 0.05, 0.1, 0.2, 0.4] {
        let comm = Comm {
            loss,
            ..Comm::default()
        };
        v.push(Point {
            sweep: "loss",
            label: format!("{loss}"),
            config: SimConfig {
                comm,
                ..SimConfig::default()
            },
        });
    }
    for range in [None, Some(200.0), Some(100.0), Some(50.0)] {
        let label = range.map_or("unlimited".to_owned(), |r| format!("{r} px"));
        let comm = Comm {
            range,
            ..Comm::default()
        };
        v.push(Point {
            sweep: "range",
            label,
            config: SimConfig {
                comm,
                ..SimConfig::default()
            },
        });
    }
    v.push(Point {
        sweep: "arrivals",
        label: "all at start".to_owned(),
        config: SimConfig::default(),
    });
    for rate in [4.0, 2.0, 1.0] {
        let arrivals = Arrivals::Poisson { rate };
        v.push(Point {
            sweep: "arrivals",
            label: format!("{rate} per tick"),
            config: SimConfig {
                arrivals,
                ..SimConfig::default()
            },
        });
    }
    v
}

/// The measures of one sweep point.
///
/// # Errors
/// As [`paper::experiment`] and [`frta_sim::Experiment::run`].
pub fn row(
    (runs, seed, threads): (u64, u64, Option<usize>),
    index: usize,
    point: &Point,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Row, SimError> {
    let mut exp = paper::experiment(
        &[3, 4],
        &["static"],
        &paper::ALGORITHMS,
        runs,
        seed,
        threads,
    )?;
    for c in &mut exp.cells {
        c.config = point.config.clone();
        c.condition = point.label.clone();
    }
    let report = exp.run(progress)?;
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
        sweep: point.sweep.into(),
        label: point.label.clone(),
        measures,
    })
}

/// `robustness.csv`: one line per sweep point, instance and algorithm.
#[must_use]
pub fn csv(rows: &[Row]) -> String {
    let mut csv = String::from(
        "sweep,point,instance,algorithm,completed_pct,messages,retransmissions,completion_latency,messages_per_completed\n",
    );
    for r in rows {
        for m in &r.measures {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{}",
                r.sweep,
                r.label,
                m.instance,
                m.algorithm,
                m.completed_pct,
                m.messages,
                m.retransmissions,
                m.completion_latency,
                m.messages_per_completed
            );
        }
    }
    csv
}

/// One figure per sweep that has points: `(file name, SVG)`.
#[must_use]
pub fn figures(rows: &[Row]) -> Vec<(String, String)> {
    let mut figures = Vec::new();
    for sweep in ["loss", "range", "arrivals"] {
        let pts: Vec<&Row> = rows.iter().filter(|r| r.sweep == sweep).collect();
        if !pts.is_empty() {
            figures.push((format!("robustness_{sweep}.svg"), figure(sweep, &pts)));
        }
    }
    figures
}

/// Instance 4, one panel per measure (completion, messages, latency), one line per
/// algorithm over the sweep's points ([`crate::chart::line_panels`]).
#[must_use]
pub fn figure(sweep: &str, pts: &[&Row]) -> String {
    let Some(first) = pts.first() else {
        return String::new();
    };
    let algos: Vec<String> = first
        .measures
        .iter()
        .filter(|m| m.instance == "instance4")
        .map(|m| m.algorithm.clone())
        .collect();
    type Of = fn(&Measure) -> f64;
    let measures: [(&str, Of); 3] = [
        ("completed %", |m| m.completed_pct),
        ("messages", |m| m.messages),
        ("completion latency (ticks)", |m| m.completion_latency),
    ];
    let panels: Vec<LinePanel<'_>> = measures
        .iter()
        .map(|&(title, f)| LinePanel {
            title,
            lines: algos
                .iter()
                .map(|a| {
                    pts.iter()
                        .map(|r| measure(r, "instance4", a).map(f))
                        .collect()
                })
                .collect(),
        })
        .collect();
    let labels: Vec<String> = pts.iter().map(|r| r.label.clone()).collect();
    line_panels(
        &format!("Instance 4 against {sweep}"),
        &labels,
        &algos,
        &panels,
    )
}

fn find<'a>(rows: &'a [Row], sweep: &str, label: &str) -> Option<&'a Row> {
    rows.iter().find(|r| r.sweep == sweep && r.label == label)
}

fn measure<'a>(r: &'a Row, instance: &str, algorithm: &str) -> Option<&'a Measure> {
    r.measures
        .iter()
        .find(|m| m.instance == instance && m.algorithm == algorithm)
}

/// The page: a table per sweep (linking the `figures` by name) and what it says.
#[must_use]
pub fn page(rows: &[Row], runs: u64, seed: u64, command: &str, figures: &[String]) -> String {
    let mut s =
        String::from("# How each algorithm degrades with the radio and with tasks that arrive\n\n");
    let _ = writeln!(
        s,
        "Generated by the `robustness` example (do not edit by hand):\n\n```sh\n{command}\n```\n"
    );
    let _ = writeln!(
        s,
        "Instances 3 and 4, static, the six algorithms, {runs} runs per cell (master seed {seed}). Each sweep changes one thing of the paper's world (`frta_sim::Comm`, `frta_sim::Arrivals`): the probability that a transmission of the token is lost (acknowledgement timeout 2 ticks, 3 attempts), the hand-over range, and Poisson arrivals of the tasks at a rate in tasks per tick (\"all at start\" is the paper). Means over the runs; messages count every transmission; latency is ticks from a task's arrival to its completion.\n"
    );
    for f in figures {
        let _ = writeln!(s, "![{f}]({f})\n");
    }
    for sweep in ["loss", "range", "arrivals"] {
        let pts: Vec<&Row> = rows.iter().filter(|r| r.sweep == sweep).collect();
        if pts.is_empty() {
            continue;
        }
        let _ = writeln!(s, "## Against {sweep}\n");
        let _ = write!(s, "| instance | algorithm |");
        for p in &pts {
            let _ = write!(s, " {} |", p.label);
        }
        let _ = writeln!(s, "\n|---|---|{}", "---|".repeat(pts.len()));
        for m0 in &pts[0].measures {
            let _ = write!(s, "| {} | {} |", m0.instance, m0.algorithm);
            for p in &pts {
                if let Some(m) = measure(p, &m0.instance, &m0.algorithm) {
                    let _ = write!(
                        s,
                        " {:.1} % / {:.0} msg / {:.0} t |",
                        m.completed_pct, m.messages, m.completion_latency
                    );
                }
            }
            s.push('\n');
        }
        s.push('\n');
    }
    s.push_str(&reading(rows));
    s
}

fn reading(rows: &[Row]) -> String {
    let mut s = String::from("## What they say\n\n");
    if let (Some(a), Some(b)) = (find(rows, "loss", "0"), find(rows, "loss", "0.2")) {
        for algo in ["FRTA", "SAL", "LAL"] {
            if let (Some(x), Some(y)) =
                (measure(a, "instance4", algo), measure(b, "instance4", algo))
            {
                let _ = writeln!(
                    s,
                    "* Loss 0.2 on instance 4, {algo}: completion {:.1} % -> {:.1} %, messages {:.0} -> {:.0} ({:.0} retransmissions).",
                    x.completed_pct, y.completed_pct, x.messages, y.messages, y.retransmissions
                );
            }
        }
    }
    if let Some(r) = find(rows, "range", "50 px") {
        let per: Vec<String> = r
            .measures
            .iter()
            .filter(|m| m.instance == "instance4")
            .map(|m| format!("{} {:.2}", m.algorithm, m.messages_per_completed))
            .collect();
        let _ = writeln!(
            s,
            "* Range 50 px on instance 4, messages per completed task: {}.",
            per.join(", ")
        );
    }
    let unlimited = find(rows, "range", "unlimited").and_then(|r| measure(r, "instance4", "FRTA"));
    let short = find(rows, "range", "50 px").and_then(|r| measure(r, "instance4", "FRTA"));
    if let (Some(x), Some(y)) = (unlimited, short) {
        let _ = writeln!(
            s,
            "* FRTA on instance 4 with a 50 px range completes {:.1} % (unlimited: {:.1} %): the holder stalls when no unvisited robot is in range.",
            y.completed_pct, x.completed_pct
        );
    }
    let arr: Vec<&Row> = rows.iter().filter(|r| r.sweep == "arrivals").collect();
    if let Some((last, m)) = arr
        .last()
        .and_then(|l| measure(l, "instance4", "FRTA").map(|m| (l, m)))
    {
        let _ = writeln!(
            s,
            "* With arrivals at {} on instance 4, FRTA completes {:.1} % with a mean latency of {:.0} ticks from arrival to completion.",
            last.label, m.completed_pct, m.completion_latency
        );
    }
    s
}
