//! Judging the claims against measured means (the rules are in the module docs).

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::{ALGORITHMS, Check, Claim, ClaimKind, ClaimResult, metric};
use frta_sim::{ExperimentReport, Scenario};

/// How a stated completion difference is read (spec Q4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum CompletionReading {
    /// Relative: `(FRTA - X) / X` in % (the default; the reward anchors support it).
    #[default]
    Relative,
    /// Percentage points: `FRTA - X`.
    PercentagePoints,
}

/// Judges every claim against `report` (see the module docs for the rules).
#[must_use]
pub fn check_claims(report: &ExperimentReport, claims: &[Claim]) -> Vec<ClaimResult> {
    check_claims_with(report, claims, CompletionReading::Relative)
}

/// [`check_claims`] with stated completion differences read as `reading` says.
#[must_use]
pub fn check_claims_with(
    report: &ExperimentReport,
    claims: &[Claim],
    reading: CompletionReading,
) -> Vec<ClaimResult> {
    claims
        .iter()
        .map(|claim| {
            let mut checks = Vec::new();
            for instance in &claim.instances {
                let at = At {
                    report,
                    claim,
                    instance,
                    reading,
                };
                at.judge(&mut checks);
            }
            ClaimResult {
                claim: claim.clone(),
                checks,
            }
        })
        .collect()
}

/// One claim in one instance.
struct At<'a> {
    report: &'a ExperimentReport,
    claim: &'a Claim,
    instance: &'a str,
    reading: CompletionReading,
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

impl At<'_> {
    fn judge(&self, out: &mut Vec<Check>) {
        match &self.claim.kind {
            ClaimKind::Relative { vs, value } => out.push(self.relative(vs, *value, false)),
            ClaimKind::RelativeAtLeast { vs, value } => out.push(self.relative(vs, *value, true)),
            ClaimKind::Absolute { algorithms, value } => self.absolute(algorithms, *value, out),
            ClaimKind::Lowest { algorithm } => out.push(self.extreme(algorithm, true)),
            ClaimKind::Highest { algorithm } => out.push(self.extreme(algorithm, false)),
            ClaimKind::RatioToCompleted { algorithms, value } => {
                self.ratio(algorithms, *value, true, out);
            }
            ClaimKind::RatioToRobots { algorithms, value } => {
                self.ratio(algorithms, *value, false, out);
            }
            ClaimKind::SlowerThan { algorithms, vs_all } => self.slower(algorithms, vs_all, out),
            ClaimKind::DynamicBelowStatic { algorithms } => self.dynamic(algorithms, true, out),
            ClaimKind::DynamicAboveStatic { algorithms } => self.dynamic(algorithms, false, out),
        }
    }

    /// The mean of `key` for `algo` under `condition` in this instance.
    fn mean_in(&self, condition: &str, algo: &str, key: &str) -> Option<f64> {
        self.report
            .cell(self.instance, condition, algo)
            .and_then(|c| metric(c, key))
            .map(|s| s.mean)
    }

    /// The mean of the claim's metric (or `key`) under the claim's condition.
    fn mean(&self, algo: &str, key: &str) -> Option<f64> {
        self.mean_in(&self.claim.condition, algo, key)
    }

    fn check(
        &self,
        algorithm: Option<&str>,
        stated: String,
        measured: String,
        ok: Option<bool>,
    ) -> Check {
        Check {
            claim: self.claim.id.clone(),
            instance: self.instance.to_owned(),
            algorithm: algorithm.map(str::to_owned),
            stated,
            measured,
            reproduced: ok,
        }
    }

    fn not_run(&self, algorithm: Option<&str>, stated: String) -> Check {
        self.check(algorithm, stated, "not run".into(), None)
    }

    /// FRTA against `vs`: within the tolerance of the stated figure, or (`at_least`)
    /// positive and no more than the tolerance short of it.
    fn relative(&self, vs: &str, stated: f64, at_least: bool) -> Check {
        let key = &self.claim.metric;
        let (Some(f), Some(x)) = (self.mean("FRTA", key), self.mean(vs, key)) else {
            return self.not_run(None, format!("vs {vs}"));
        };
        let pp = self.reading == CompletionReading::PercentagePoints
            && self.claim.metric == "completed_pct";
        let m = if pp { f - x } else { rel(f, x) };
        let ok = if !at_least {
            m.signum() == stated.signum() && (m - stated).abs() <= tolerance(stated)
        } else if stated == 0.0 {
            m > 0.0
        } else {
            m > 0.0 && m >= stated - tolerance(stated)
        };
        let s = if at_least {
            format!(">= {stated:+.2} % vs {vs}")
        } else {
            format!("{stated:+.2} % vs {vs}")
        };
        let measured = format!("{m:+.2} % (FRTA {f:.3}, {vs} {x:.3})");
        self.check(None, s, measured, Some(ok))
    }

    /// Each algorithm's mean within 1 point (completion) or 1 % (otherwise) of `stated`.
    fn absolute(&self, algorithms: &[String], stated: f64, out: &mut Vec<Check>) {
        let frta = ["FRTA".to_owned()];
        let algos = if algorithms.is_empty() {
            &frta[..]
        } else {
            algorithms
        };
        let key = &self.claim.metric;
        for a in algos {
            let c = match self.mean(a, key) {
                Some(m) => {
                    let tol = if key == "completed_pct" {
                        1.0
                    } else {
                        0.01 * stated.abs().max(1.0)
                    };
                    let ok = (m - stated).abs() <= tol;
                    self.check(Some(a), format!("{stated}"), format!("{m:.3}"), Some(ok))
                }
                None => self.not_run(Some(a), format!("{stated}")),
            };
            out.push(c);
        }
    }

    /// `who` has the lowest (or highest) mean of the paper's algorithms that ran.
    fn extreme(&self, who: &str, lowest: bool) -> Check {
        let kind = if lowest { "lowest" } else { "highest" };
        let key = &self.claim.metric;
        let all: Vec<(&str, f64)> = ALGORITHMS
            .iter()
            .filter_map(|a| self.mean(a, key).map(|m| (*a, m)))
            .collect();
        let mine = all.iter().find(|(a, _)| *a == who).map(|x| x.1);
        let (Some(m), true) = (mine, all.len() >= 2) else {
            return self.not_run(Some(who), format!("{who} {kind}"));
        };
        let others = all.iter().filter(|(a, _)| *a != who).map(|x| x.1);
        let (best, ok, other) = if lowest {
            let b = others.fold(f64::INFINITY, f64::min);
            (b, m < b, "next lowest")
        } else {
            let b = others.fold(f64::NEG_INFINITY, f64::max);
            (b, m > b, "next highest")
        };
        let measured = format!("{who} {m:.3}, {other} {best:.3}");
        self.check(Some(who), format!("{who} {kind}"), measured, Some(ok))
    }

    /// Messages per completed task (or per robot) within a factor of 1.5 of `stated`.
    fn ratio(&self, algorithms: &[String], stated: f64, to_completed: bool, out: &mut Vec<Check>) {
        for a in algorithms {
            let msgs = self.mean(a, "messages");
            let base = if to_completed {
                self.mean(a, "completed_pct")
                    .map(|p| p / 100.0 * self.tasks())
            } else {
                Some(self.robots())
            };
            let c = match (msgs, base) {
                (Some(mm), Some(b)) if b > 0.0 => {
                    let ratio = mm / b;
                    let ok = ratio <= stated * 1.5 && ratio >= stated / 1.5;
                    let what = if to_completed { "completed" } else { "robots" };
                    self.check(
                        Some(a),
                        format!("messages / {what} ≈ {stated}"),
                        format!("{ratio:.3} ({mm:.1} / {b:.1})"),
                        Some(ok),
                    )
                }
                _ => self.not_run(Some(a), format!("ratio ≈ {stated}")),
            };
            out.push(c);
        }
    }

    /// Each algorithm's mean above the largest of `vs_all`'s.
    fn slower(&self, algorithms: &[String], vs_all: &[String], out: &mut Vec<Check>) {
        let key = &self.claim.metric;
        let others: Vec<f64> = vs_all.iter().filter_map(|v| self.mean(v, key)).collect();
        for a in algorithms {
            let c = match self.mean(a, key) {
                Some(m) if !others.is_empty() => {
                    let fastest_other = others.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    self.check(
                        Some(a),
                        format!("slower than {}", vs_all.join(", ")),
                        format!("{m:.3} ms vs at most {fastest_other:.3} ms"),
                        Some(m > fastest_other),
                    )
                }
                _ => self.not_run(Some(a), "slower".into()),
            };
            out.push(c);
        }
    }

    /// Each algorithm's dynamic mean below (or above) its static one.
    fn dynamic(&self, algorithms: &[String], below: bool, out: &mut Vec<Check>) {
        let key = &self.claim.metric;
        for a in algorithms {
            let c = match (
                self.mean_in("static", a, key),
                self.mean_in("dynamic", a, key),
            ) {
                (Some(s), Some(d)) => self.check(
                    Some(a),
                    if below {
                        "dynamic < static".into()
                    } else {
                        "dynamic > static".into()
                    },
                    format!("static {s:.3}, dynamic {d:.3}"),
                    Some(if below { d < s } else { d > s }),
                ),
                _ => self.not_run(Some(a), "dynamic vs static".into()),
            };
            out.push(c);
        }
    }

    /// The paper instance's number, from a name such as `instance3`.
    fn paper_scenario(&self) -> Option<Scenario> {
        self.instance
            .strip_prefix("instance")
            .and_then(|n| n.parse().ok())
            .and_then(|n| Scenario::paper_instance(n).ok())
    }

    /// Tasks of this instance: from a run report, else from the shipped instance.
    fn tasks(&self) -> f64 {
        self.report
            .results
            .iter()
            .find(|c| c.scenario == self.instance)
            .map(|c| f64::from(c.tasks))
            .or_else(|| self.paper_scenario().map(|s| s.tasks.len() as f64))
            .unwrap_or(0.0)
    }

    /// Robots of this (paper) instance.
    fn robots(&self) -> f64 {
        self.paper_scenario().map_or(0.0, |s| s.robots.len() as f64)
    }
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
