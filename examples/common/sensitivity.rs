//! The sensitivity study's rows, and the files written from them (by `sensitivity` and by
//! `merge` from its shards, identically).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use frta::sim::ExperimentReport;
use frta::sim::paper::ClaimResult;
use serde::{Deserialize, Serialize};

/// The format of a sensitivity shard file.
pub const FORMAT: &str = "frta-sensitivity/1";

/// The prefix of its shard files.
pub const PREFIX: &str = "sensitivity";

/// FRTA's completion rank (1 = most tasks) in one instance and condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rank {
    /// The instance.
    pub instance: String,
    /// The condition.
    pub condition: String,
    /// 1 for the most completed tasks of the six algorithms.
    pub rank: usize,
}

/// One alternative and what the paper's verdict became under it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Its place in the study (0: the defaults).
    pub index: usize,
    /// The open question of the spec's §10 it answers otherwise ("default" for row 0).
    pub question: String,
    /// The section of the spec it changes.
    pub section: String,
    /// The alternative.
    pub name: String,
    /// What was run again for it.
    pub rerun: String,
    /// Claims reproduced in every instance checked, of those checked.
    pub claims_reproduced: usize,
    /// Claims checked.
    pub claims: usize,
    /// Individual checks reproduced.
    pub checks_reproduced: usize,
    /// Individual checks.
    pub checks: usize,
    /// FRTA's completion rank per instance and condition.
    pub frta_rank: Vec<Rank>,
    /// Each claim's verdict (`None`: not checked).
    pub verdicts: BTreeMap<String, Option<bool>>,
}

impl Row {
    /// The row of one alternative's report, judged as `results`.
    pub fn new(
        index: usize,
        (question, section, name, rerun): (&str, &str, &str, &str),
        report: &ExperimentReport,
        results: &[ClaimResult],
    ) -> Row {
        let ran: Vec<bool> = results.iter().filter_map(ClaimResult::reproduced).collect();
        let checks: Vec<bool> = results
            .iter()
            .flat_map(|r| r.checks.iter().filter_map(|c| c.reproduced))
            .collect();
        Row {
            index,
            question: question.into(),
            section: section.into(),
            name: name.into(),
            rerun: rerun.into(),
            claims_reproduced: ran.iter().filter(|r| **r).count(),
            claims: ran.len(),
            checks_reproduced: checks.iter().filter(|c| **c).count(),
            checks: checks.len(),
            frta_rank: ranks(report),
            verdicts: results
                .iter()
                .map(|r| (r.claim.id.clone(), r.reproduced()))
                .collect(),
        }
    }

    /// The claims whose verdict differs from `default`'s.
    pub fn flips(&self, default: &Row) -> Vec<String> {
        self.verdicts
            .iter()
            .filter(|(id, v)| default.verdicts.get(*id) != Some(v))
            .map(|(id, v)| {
                let to = match v {
                    Some(true) => "now holds",
                    Some(false) => "now fails",
                    None => "not checked",
                };
                format!("{id} ({to})")
            })
            .collect()
    }
}

/// FRTA's completion rank in every instance and condition of `report`.
fn ranks(report: &ExperimentReport) -> Vec<Rank> {
    let mut out = Vec::new();
    let mut seen = Vec::new();
    for c in &report.results {
        let key = (c.scenario.clone(), c.condition.clone());
        if seen.contains(&key) {
            continue;
        }
        seen.push(key.clone());
        let cells: Vec<f64> = report
            .results
            .iter()
            .filter(|x| x.scenario == key.0 && x.condition == key.1)
            .map(|x| x.metrics.completed_pct.mean)
            .collect();
        if let Some(f) = report.cell(&key.0, &key.1, "FRTA") {
            let mine = f.metrics.completed_pct.mean;
            out.push(Rank {
                instance: key.0,
                condition: key.1,
                rank: 1 + cells.iter().filter(|m| **m > mine).count(),
            });
        }
    }
    out
}

impl super::rows::Indexed for Row {
    fn index(&self) -> usize {
        self.index
    }
}

/// `sensitivity.json` and the Markdown page, from every row (in index order).
pub fn write(
    rows: &[Row],
    runs: u64,
    seed: u64,
    command: &str,
    out: &Path,
    doc: &Path,
) -> Result<(), String> {
    let default = rows.first().ok_or("no rows")?;
    let json = serde_json::json!({
        "seed": seed,
        "runs": runs,
        "command": command,
        "rows": rows.iter().map(|r| {
            let mut v = serde_json::to_value(r).unwrap_or_default();
            v["flips"] = serde_json::json!(r.flips(default));
            v
        }).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
    super::write(out, "sensitivity.json", text)?;
    let page = markdown(rows, runs, seed, command);
    if let Some(dir) = doc.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(doc, page).map_err(|e| format!("cannot write {}: {e}", doc.display()))
}

/// The generated page: the table, and a reading of which claims survive every alternative.
fn markdown(rows: &[Row], runs: u64, seed: u64, command: &str) -> String {
    let d = &rows[0];
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# How much of the paper's verdict rests on what had to be reconstructed\n"
    );
    let _ = writeln!(
        s,
        "Generated by the `sensitivity` example (do not edit by hand):\n\n```sh\n{command}\n```\n"
    );
    let _ = writeln!(
        s,
        "The paper's full experiment (instances 1-4, static and dynamic, the six algorithms, {runs} runs per cell, master seed {seed}) once with the defaults and once per alternative, one reconstruction choice changed at a time. An alternative that changes one algorithm reruns only that algorithm's cells, one that changes the world reruns only the conditions it affects; the other cells are the defaults' (the same runs and seeds). Each row: the stated comparisons reproduced (of those checked) and the individual checks, FRTA's completion rank in each instance and condition (static I1-I4, then dynamic I1-I4; 1 = most tasks), and the claims whose verdict flips against the defaults. The one claim on wall time (S-T-slower) is measured anew by every process, so it can differ between runs of the study at few runs.\n"
    );
    let _ = writeln!(
        s,
        "Every row measures reward on one yardstick (spec §7, Q6): the FRTA system of `frta_fuzzy::presets::frta()` on the normalised inputs at the time of the claim, for every algorithm, also in the rows that give FRTA another capability system (table D, the calibrated outputs, FRTA-lin), so that reward sums compare decisions on one scale. The Q6 row reads each algorithm's own capability instead (the default until 2026-12-16).\n"
    );
    let _ = writeln!(
        s,
        "| # | question | section | alternative | claims | checks | FRTA rank (static / dynamic) | flips against the defaults |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for r in rows {
        let rank = |cond: &str| -> String {
            r.frta_rank
                .iter()
                .filter(|x| x.condition == cond)
                .map(|x| x.rank.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        let flips = r.flips(d);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} / {} | {} / {} | {} / {} | {} |",
            r.index,
            r.question,
            r.section,
            r.name,
            r.claims_reproduced,
            r.claims,
            r.checks_reproduced,
            r.checks,
            rank("static"),
            rank("dynamic"),
            if flips.is_empty() {
                "none".into()
            } else {
                flips.join(", ")
            }
        );
    }
    s.push_str(&reading(rows));
    s
}

/// Which claims hold under every alternative, which never, which depend on which choice.
fn reading(rows: &[Row]) -> String {
    let d = &rows[0];
    let mut s = String::from("\n## Reading\n\n");
    let ids: Vec<&String> = d.verdicts.keys().collect();
    let always: Vec<&str> = ids
        .iter()
        .filter(|id| {
            rows.iter()
                .all(|r| r.verdicts.get(**id) == Some(&Some(true)))
        })
        .map(|id| id.as_str())
        .collect();
    let never: Vec<&str> = ids
        .iter()
        .filter(|id| {
            rows.iter()
                .all(|r| r.verdicts.get(**id) != Some(&Some(true)))
        })
        .map(|id| id.as_str())
        .collect();
    let first_everywhere: Vec<&str> = rows
        .iter()
        .filter(|r| r.frta_rank.iter().all(|x| x.rank == 1))
        .map(|r| r.name.as_str())
        .collect();
    let (lo, hi) = rows.iter().fold((usize::MAX, 0), |(lo, hi), r| {
        (lo.min(r.claims_reproduced), hi.max(r.claims_reproduced))
    });
    let _ = writeln!(
        s,
        "* Across the {} alternatives, between {lo} and {hi} of the {} claims reproduce (defaults: {}).",
        rows.len() - 1,
        d.claims,
        d.claims_reproduced
    );
    let _ = writeln!(
        s,
        "* **Robust** (reproduced under the defaults and every alternative, {} claims): {}.",
        always.len(),
        if always.is_empty() {
            "none".into()
        } else {
            always.join(", ")
        }
    );
    let _ = writeln!(
        s,
        "* **Never reproduced** under any alternative tried ({} claims): {}.",
        never.len(),
        if never.is_empty() {
            "none".into()
        } else {
            never.join(", ")
        }
    );
    let _ = writeln!(
        s,
        "* **Dependent on a choice** (the rest): each with the alternatives that change its verdict:\n"
    );
    for id in &ids {
        if always.contains(&id.as_str()) || never.contains(&id.as_str()) {
            continue;
        }
        let base = d.verdicts.get(*id).cloned().flatten();
        let movers: Vec<String> = rows[1..]
            .iter()
            .filter(|r| r.verdicts.get(*id).cloned().flatten() != base)
            .map(|r| format!("{} ({})", r.name, r.question))
            .collect();
        let state = if base == Some(true) { "holds" } else { "fails" };
        let _ = writeln!(
            s,
            "  * {id}: {state} by default; changes under {}",
            movers.join(", ")
        );
    }
    let not: Vec<&str> = rows
        .iter()
        .filter(|r| !r.frta_rank.iter().all(|x| x.rank == 1))
        .map(|r| r.name.as_str())
        .collect();
    let _ = writeln!(
        s,
        "\n* FRTA completes the most tasks in all eight instance x condition cells under {} of the {} rows{}.",
        first_everywhere.len(),
        rows.len(),
        if not.is_empty() {
            String::new()
        } else {
            format!("; not under: {}", not.join(", "))
        }
    );
    s
}
