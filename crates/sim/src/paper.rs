//! The paper's experiments: the plan, Tables 3 and 4, the stated comparisons and Figures 4-7.
//!
//! The comparisons the paper states are shipped as data (`data/paper-claims.json`, one entry
//! per checkable claim) and judged against measured means as the data file suggests:
//! directional claims (at least 0 %, lowest, highest, slower than, dynamic below / above
//! static) hold or not on the means; a stated relative magnitude is *reproduced* when the sign
//! matches and the measured figure is within half of the stated magnitude or 1 percentage
//! point of it, whichever is larger; an "at least X %" claim when the measured difference is
//! positive and at least X minus that tolerance; message ratios within a factor of 1.5; stated
//! absolute values within 1 percentage point (completion) or 1 % (utilisation).

use std::fmt::Write as _;
use std::sync::Arc;

use frta_alloc::{Allocator, by_name};
use serde::{Deserialize, Serialize};

use crate::{Cell, Experiment, ExperimentReport, Scenario, SimConfig, SimError};

/// The paper's algorithm names, in its order.
pub const ALGORITHMS: [&str; 6] = ["FCFS", "SAL", "LAL", "FIA", "IFIS", "FRTA"];

/// Parses a comma-separated list of the paper's algorithm names (case-insensitive) into their
/// canonical spelling, e.g. `"frta,sal"` into `["FRTA", "SAL"]`.
///
/// # Errors
/// [`SimError::InvalidParameter`] naming the first unknown name.
pub fn parse_algorithms(list: &str) -> Result<Vec<String>, SimError> {
    list.split(',')
        .map(|s| {
            let up = s.trim().to_ascii_uppercase();
            if ALGORITHMS.contains(&up.as_str()) {
                Ok(up)
            } else {
                Err(SimError::InvalidParameter {
                    name: "algorithm",
                    reason: format!(
                        "unknown algorithm '{}' (expected some of {})",
                        s.trim(),
                        ALGORITHMS.join(",")
                    ),
                })
            }
        })
        .collect()
}

/// The metrics of Tables 3 and 4: (key, column title).
pub const TABLE_METRICS: [(&str, &str); 6] = [
    ("completed_pct", "completed %"),
    ("normalized_affinity", "norm. affinity"),
    ("reward_sum", "reward sum"),
    ("resource_utilization", "resource util."),
    ("messages", "messages"),
    ("runtime_ms", "run time ms"),
];

/// The paper's experiment: `instances` (1-4) x `scenarios` ("static", "dynamic") x
/// `algorithms`, `runs` each.
///
/// # Errors
/// [`SimError::InvalidParameter`] for an unknown instance, scenario or algorithm name.
pub fn experiment(
    instances: &[u32],
    scenarios: &[&str],
    algorithms: &[&str],
    runs: u64,
    seed: u64,
    threads: Option<usize>,
) -> Result<Experiment, SimError> {
    let algos: Vec<Arc<dyn Allocator>> = algorithms
        .iter()
        .map(|n| {
            by_name(n)
                .map(Arc::from)
                .ok_or_else(|| SimError::InvalidParameter {
                    name: "algorithm",
                    reason: format!(
                        "unknown algorithm '{n}' (expected one of {})",
                        ALGORITHMS.join(", ")
                    ),
                })
        })
        .collect::<Result<_, _>>()?;
    let mut cells = Vec::new();
    for &i in instances {
        let s = Arc::new(Scenario::paper_instance(i)?);
        for &sc in scenarios {
            let config = match sc {
                "static" => SimConfig::static_scenario(),
                "dynamic" => SimConfig::dynamic_scenario(),
                other => {
                    return Err(SimError::InvalidParameter {
                        name: "scenario",
                        reason: format!("unknown scenario '{other}' (expected static or dynamic)"),
                    });
                }
            };
            for a in &algos {
                cells.push(Cell {
                    scenario: s.clone(),
                    condition: sc.to_owned(),
                    config: config.clone(),
                    algorithm: a.clone(),
                });
            }
        }
    }
    Ok(Experiment {
        cells,
        runs,
        seed,
        threads,
    })
}

fn metric(c: &crate::CellResult, key: &str) -> Option<crate::Stat> {
    c.metrics
        .named()
        .into_iter()
        .find(|(k, _)| *k == key)
        .map(|(_, s)| s)
}

/// The table of one scenario ("static" is the paper's Table 3, "dynamic" its Table 4): per
/// instance and algorithm, mean ± standard deviation of the six metrics.
#[must_use]
pub fn table(report: &ExperimentReport, scenario: &str) -> String {
    let mut out = String::new();
    let _ = write!(out, "{:<11} {:<6}", "instance", "algo");
    for (_, title) in TABLE_METRICS {
        let _ = write!(out, " {title:>19}");
    }
    out.push('\n');
    let mut last = String::new();
    for c in report.results.iter().filter(|c| c.condition == scenario) {
        if c.scenario != last && !last.is_empty() {
            out.push('\n');
        }
        last.clone_from(&c.scenario);
        let _ = write!(out, "{:<11} {:<6}", c.scenario, c.algorithm);
        for (key, _) in TABLE_METRICS {
            let s = metric(c, key).unwrap_or(crate::Stat {
                mean: 0.0,
                sd: 0.0,
                ci95: 0.0,
            });
            let cell = match key {
                "normalized_affinity" | "resource_utilization" => {
                    format!("{:.3} ± {:.3}", s.mean, s.sd)
                }
                "runtime_ms" => format!("{:.3} ± {:.3}", s.mean, s.sd),
                _ => format!("{:.2} ± {:.2}", s.mean, s.sd),
            };
            let _ = write!(out, " {cell:>19}");
        }
        out.push('\n');
    }
    out
}

/// One comparison the paper states (an entry of `data/paper-claims.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// Identifier, e.g. `S-C-LAL`.
    pub id: String,
    /// "static", "dynamic" or "both".
    pub scenario: String,
    /// The metric key.
    pub metric: String,
    /// The kind of comparison.
    pub kind: String,
    /// The paper's wording.
    pub text: String,
    /// The algorithm FRTA is compared with, for relative claims.
    #[serde(default)]
    pub vs: Option<String>,
    /// The algorithm a lowest / highest claim is about.
    #[serde(default)]
    pub algorithm: Option<String>,
    /// The algorithms a ratio / slower / dynamic claim is about.
    #[serde(default)]
    pub algorithms: Vec<String>,
    /// The algorithms a `slower_than` claim compares against.
    #[serde(default)]
    pub vs_all: Vec<String>,
    /// The instances the claim covers.
    pub instances: Vec<String>,
    /// The stated figure, where there is one.
    #[serde(default)]
    pub value: Option<f64>,
}

#[derive(Deserialize)]
struct ClaimsFile {
    claims: Vec<Claim>,
}

/// The paper's stated comparisons, shipped with the crate.
#[must_use]
pub fn claims() -> Vec<Claim> {
    serde_json::from_str::<ClaimsFile>(include_str!("../data/paper-claims.json"))
        .map(|f| f.claims)
        .unwrap_or_default()
}

/// The verdict on one claim in one instance (and for one algorithm, for claims about several).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The claim's id.
    pub claim: String,
    /// The instance.
    pub instance: String,
    /// The algorithm concerned, for claims about several.
    pub algorithm: Option<String>,
    /// What the paper states (a figure, or a direction such as "lowest").
    pub stated: String,
    /// What was measured.
    pub measured: String,
    /// `Some(true)` reproduced, `Some(false)` not, `None` not run (cells missing).
    pub reproduced: Option<bool>,
}

/// A claim and its checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClaimResult {
    /// The claim.
    pub claim: Claim,
    /// One check per instance (and algorithm).
    pub checks: Vec<Check>,
}

impl ClaimResult {
    /// Reproduced in every check that ran (`None` if none ran).
    #[must_use]
    pub fn reproduced(&self) -> Option<bool> {
        let ran: Vec<bool> = self.checks.iter().filter_map(|c| c.reproduced).collect();
        (!ran.is_empty()).then(|| ran.iter().all(|r| *r))
    }
}

fn mean(
    report: &ExperimentReport,
    instance: &str,
    scenario: &str,
    algo: &str,
    key: &str,
) -> Option<f64> {
    report
        .cell(instance, scenario, algo)
        .and_then(|c| metric(c, key))
        .map(|s| s.mean)
}

fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        if a == 0.0 { 0.0 } else { f64::INFINITY }
    } else {
        100.0 * (a - b) / b
    }
}

fn tolerance(stated: f64) -> f64 {
    (0.5 * stated.abs()).max(1.0)
}

/// Judges every claim against `report` (see the module docs for the rules).
#[must_use]
pub fn check_claims(report: &ExperimentReport, claims: &[Claim]) -> Vec<ClaimResult> {
    let tasks_of = |inst: &str| -> f64 {
        report
            .results
            .iter()
            .find(|c| c.scenario == inst)
            .and_then(|c| c.reports.first().map(|r| f64::from(r.tasks)))
            .or_else(|| {
                inst.strip_prefix("instance")
                    .and_then(|n| n.parse().ok())
                    .and_then(|n| Scenario::paper_instance(n).ok())
                    .map(|s| s.tasks.len() as f64)
            })
            .unwrap_or(0.0)
    };
    let robots_of = |inst: &str| -> f64 {
        inst.strip_prefix("instance")
            .and_then(|n| n.parse().ok())
            .and_then(|n| Scenario::paper_instance(n).ok())
            .map_or(0.0, |s| s.robots.len() as f64)
    };
    let mut out = Vec::new();
    for claim in claims {
        let mut checks = Vec::new();
        let sc = claim.scenario.as_str();
        let key = claim.metric.as_str();
        for inst in &claim.instances {
            let mut push =
                |algorithm: Option<String>, stated: String, measured: String, ok: Option<bool>| {
                    checks.push(Check {
                        claim: claim.id.clone(),
                        instance: inst.clone(),
                        algorithm,
                        stated,
                        measured,
                        reproduced: ok,
                    });
                };
            match claim.kind.as_str() {
                "relative" | "relative_at_least" => {
                    let vs = claim.vs.as_deref().unwrap_or("");
                    let stated = claim.value.unwrap_or(0.0);
                    match (
                        mean(report, inst, sc, "FRTA", key),
                        mean(report, inst, sc, vs, key),
                    ) {
                        (Some(f), Some(x)) => {
                            let m = rel(f, x);
                            let ok = if claim.kind == "relative" {
                                m.signum() == stated.signum()
                                    && (m - stated).abs() <= tolerance(stated)
                            } else if stated == 0.0 {
                                m > 0.0
                            } else {
                                m > 0.0 && m >= stated - tolerance(stated)
                            };
                            let s = if claim.kind == "relative" {
                                format!("{stated:+.2} % vs {vs}")
                            } else {
                                format!(">= {stated:+.2} % vs {vs}")
                            };
                            push(
                                None,
                                s,
                                format!("{m:+.2} % (FRTA {f:.3}, {vs} {x:.3})"),
                                Some(ok),
                            );
                        }
                        _ => push(None, format!("vs {vs}"), "not run".into(), None),
                    }
                }
                "absolute" => {
                    let stated = claim.value.unwrap_or(0.0);
                    let algos: Vec<String> = if claim.algorithms.is_empty() {
                        vec!["FRTA".into()]
                    } else {
                        claim.algorithms.clone()
                    };
                    for a in algos {
                        match mean(report, inst, sc, &a, key) {
                            Some(m) => {
                                let tol = if key == "completed_pct" {
                                    1.0
                                } else {
                                    0.01 * stated.abs().max(1.0)
                                };
                                push(
                                    Some(a.clone()),
                                    format!("{stated}"),
                                    format!("{m:.3}"),
                                    Some((m - stated).abs() <= tol),
                                );
                            }
                            None => {
                                push(Some(a.clone()), format!("{stated}"), "not run".into(), None)
                            }
                        }
                    }
                }
                "lowest" | "highest" => {
                    let who = claim.algorithm.as_deref().unwrap_or("FRTA");
                    let all: Vec<(String, f64)> = ALGORITHMS
                        .iter()
                        .filter_map(|a| {
                            mean(report, inst, sc, a, key).map(|m| ((*a).to_owned(), m))
                        })
                        .collect();
                    let mine = all.iter().find(|(a, _)| a == who).map(|x| x.1);
                    match (mine, all.len() >= 2) {
                        (Some(m), true) => {
                            let best = all.iter().filter(|(a, _)| a != who).map(|x| x.1).fold(
                                if claim.kind == "lowest" {
                                    f64::INFINITY
                                } else {
                                    f64::NEG_INFINITY
                                },
                                |acc, v| {
                                    if claim.kind == "lowest" {
                                        acc.min(v)
                                    } else {
                                        acc.max(v)
                                    }
                                },
                            );
                            let ok = if claim.kind == "lowest" {
                                m < best
                            } else {
                                m > best
                            };
                            let other = if claim.kind == "lowest" {
                                "next lowest"
                            } else {
                                "next highest"
                            };
                            push(
                                Some(who.to_owned()),
                                format!("{who} {}", claim.kind),
                                format!("{who} {m:.3}, {other} {best:.3}"),
                                Some(ok),
                            );
                        }
                        _ => push(
                            Some(who.to_owned()),
                            format!("{who} {}", claim.kind),
                            "not run".into(),
                            None,
                        ),
                    }
                }
                "ratio_to_completed" | "ratio_to_robots" => {
                    let stated = claim.value.unwrap_or(1.0);
                    for a in &claim.algorithms {
                        let msgs = mean(report, inst, sc, a, "messages");
                        let base = if claim.kind == "ratio_to_completed" {
                            mean(report, inst, sc, a, "completed_pct")
                                .map(|p| p / 100.0 * tasks_of(inst))
                        } else {
                            Some(robots_of(inst))
                        };
                        match (msgs, base) {
                            (Some(mm), Some(b)) if b > 0.0 => {
                                let ratio = mm / b;
                                let ok = ratio <= stated * 1.5 && ratio >= stated / 1.5;
                                let what = if claim.kind == "ratio_to_completed" {
                                    "completed"
                                } else {
                                    "robots"
                                };
                                push(
                                    Some(a.clone()),
                                    format!("messages / {what} ≈ {stated}"),
                                    format!("{ratio:.3} ({mm:.1} / {b:.1})"),
                                    Some(ok),
                                );
                            }
                            _ => push(
                                Some(a.clone()),
                                format!("ratio ≈ {stated}"),
                                "not run".into(),
                                None,
                            ),
                        }
                    }
                }
                "slower_than" => {
                    for a in &claim.algorithms {
                        let m = mean(report, inst, sc, a, key);
                        let others: Vec<(String, f64)> = claim
                            .vs_all
                            .iter()
                            .filter_map(|v| mean(report, inst, sc, v, key).map(|x| (v.clone(), x)))
                            .collect();
                        match m {
                            Some(m) if !others.is_empty() => {
                                let fastest_other =
                                    others.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
                                push(
                                    Some(a.clone()),
                                    format!("slower than {}", claim.vs_all.join(", ")),
                                    format!("{m:.3} ms vs at most {fastest_other:.3} ms"),
                                    Some(m > fastest_other),
                                );
                            }
                            _ => push(Some(a.clone()), "slower".into(), "not run".into(), None),
                        }
                    }
                }
                "dynamic_below_static" | "dynamic_above_static" => {
                    for a in &claim.algorithms {
                        match (
                            mean(report, inst, "static", a, key),
                            mean(report, inst, "dynamic", a, key),
                        ) {
                            (Some(s), Some(d)) => {
                                let below = claim.kind == "dynamic_below_static";
                                push(
                                    Some(a.clone()),
                                    if below {
                                        "dynamic < static".into()
                                    } else {
                                        "dynamic > static".into()
                                    },
                                    format!("static {s:.3}, dynamic {d:.3}"),
                                    Some(if below { d < s } else { d > s }),
                                );
                            }
                            _ => push(
                                Some(a.clone()),
                                "dynamic vs static".into(),
                                "not run".into(),
                                None,
                            ),
                        }
                    }
                }
                other => push(
                    None,
                    format!("unknown kind {other}"),
                    "not checked".into(),
                    None,
                ),
            }
        }
        out.push(ClaimResult {
            claim: claim.clone(),
            checks,
        });
    }
    out
}

/// The claims and their checks as text: one block per claim.
#[must_use]
pub fn format_claims(results: &[ClaimResult]) -> String {
    let mut out = String::new();
    let verdict = |r: Option<bool>| match r {
        Some(true) => "reproduced",
        Some(false) => "NOT reproduced",
        None => "not run",
    };
    for r in results {
        let _ = writeln!(
            out,
            "[{}] {}: {}",
            verdict(r.reproduced()),
            r.claim.id,
            r.claim.text
        );
        for c in &r.checks {
            let who = c
                .algorithm
                .as_deref()
                .map(|a| format!(" {a}"))
                .unwrap_or_default();
            let _ = writeln!(
                out,
                "    {}{}: stated {}; measured {} -> {}",
                c.instance,
                who,
                c.stated,
                c.measured,
                verdict(c.reproduced)
            );
        }
    }
    let ran: Vec<bool> = results.iter().filter_map(ClaimResult::reproduced).collect();
    let ok = ran.iter().filter(|r| **r).count();
    let checks: Vec<bool> = results
        .iter()
        .flat_map(|r| r.checks.iter().filter_map(|c| c.reproduced))
        .collect();
    let _ = writeln!(
        out,
        "\n{ok} of {} claims reproduced in every instance checked; {} of {} individual checks reproduced.",
        ran.len(),
        checks.iter().filter(|c| **c).count(),
        checks.len()
    );
    out
}

/// A figure in the layout of the paper's Figures 4-7: one panel per scenario, grouped bars per
/// instance (one bar per algorithm), error bars of one standard deviation. SVG text.
#[must_use]
pub fn figure_svg(report: &ExperimentReport, key: &str, title: &str) -> String {
    let scenarios: Vec<String> = dedup(report.results.iter().map(|c| c.condition.clone()));
    let instances: Vec<String> = dedup(report.results.iter().map(|c| c.scenario.clone()));
    let algos: Vec<String> = dedup(report.results.iter().map(|c| c.algorithm.clone()));
    let colours = [
        "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#9c755f",
    ];
    let (pw, ph, left, top, bottom) = (520.0, 320.0, 60.0, 50.0, 60.0);
    let width = left + scenarios.len().max(1) as f64 * (pw + 30.0) + 20.0;
    let height = top + ph + bottom + 30.0;
    let ymax = report
        .results
        .iter()
        .filter_map(|c| metric(c, key).map(|s| s.mean + s.sd))
        .fold(0.0_f64, f64::max)
        .max(1e-9);
    let ymax = nice(ymax);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{:.0}" y="22" font-size="16" text-anchor="middle">{}</text>"#,
        width / 2.0,
        xml(title)
    );
    for (pi, sc) in scenarios.iter().enumerate() {
        let x0 = left + pi as f64 * (pw + 30.0);
        let y0 = top;
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="14">{} scenario</text>"#,
            x0 + pw / 2.0,
            y0 - 8.0,
            xml(sc)
        );
        let _ = writeln!(
            s,
            r#"<rect x="{x0:.1}" y="{y0:.1}" width="{pw:.1}" height="{ph:.1}" fill="none" stroke="black"/>"#
        );
        for k in 0..=5 {
            let v = ymax * f64::from(k) / 5.0;
            let y = y0 + ph - ph * v / ymax;
            let _ = writeln!(
                s,
                r##"<line x1="{x0:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
                x0 + pw,
                x0 - 4.0,
                y + 4.0,
                fmt_tick(v)
            );
        }
        let gw = pw / instances.len().max(1) as f64;
        let bw = gw * 0.8 / algos.len().max(1) as f64;
        for (ii, inst) in instances.iter().enumerate() {
            let gx = x0 + ii as f64 * gw + gw * 0.1;
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                x0 + ii as f64 * gw + gw / 2.0,
                y0 + ph + 16.0,
                xml(inst)
            );
            for (ai, a) in algos.iter().enumerate() {
                let Some(st) = report.cell(inst, sc, a).and_then(|c| metric(c, key)) else {
                    continue;
                };
                let bx = gx + ai as f64 * bw;
                let bh = ph * (st.mean / ymax).max(0.0);
                let colour = colours[ai % colours.len()];
                let _ = writeln!(
                    s,
                    r#"<rect x="{bx:.1}" y="{:.1}" width="{:.1}" height="{bh:.1}" fill="{colour}"><title>{} {} {}: {:.4} ± {:.4}</title></rect>"#,
                    y0 + ph - bh,
                    bw * 0.9,
                    xml(inst),
                    xml(sc),
                    xml(a),
                    st.mean,
                    st.sd
                );
                let (lo, hi) = ((st.mean - st.sd).max(0.0), st.mean + st.sd);
                let cx = bx + bw * 0.45;
                let (ylo, yhi) = (y0 + ph - ph * lo / ymax, y0 + ph - ph * hi / ymax);
                let _ = writeln!(
                    s,
                    r#"<line x1="{cx:.1}" y1="{ylo:.1}" x2="{cx:.1}" y2="{yhi:.1}" stroke="black"/><line x1="{:.1}" y1="{yhi:.1}" x2="{:.1}" y2="{yhi:.1}" stroke="black"/><line x1="{:.1}" y1="{ylo:.1}" x2="{:.1}" y2="{ylo:.1}" stroke="black"/>"#,
                    cx - 3.0,
                    cx + 3.0,
                    cx - 3.0,
                    cx + 3.0
                );
            }
        }
    }
    for (ai, a) in algos.iter().enumerate() {
        let lx = left + ai as f64 * 90.0;
        let ly = top + ph + 36.0;
        let _ = writeln!(
            s,
            r#"<rect x="{lx:.1}" y="{:.1}" width="12" height="12" fill="{}"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            ly - 10.0,
            colours[ai % colours.len()],
            lx + 16.0,
            ly,
            xml(a)
        );
    }
    s.push_str("</svg>\n");
    s
}

fn dedup(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for x in it {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

fn nice(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if m * p >= v {
            return m * p;
        }
    }
    10.0 * p
}

fn fmt_tick(v: f64) -> String {
    if v >= 10.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
