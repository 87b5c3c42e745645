//! The robustness study's files (by `robustness`, and by `merge` from its shards,
//! identically): the library's rows, CSV, figures and page (`frta::lab::study::robustness`)
//! written out.

use std::path::Path;

use frta::lab::study::robustness::{self, Row};

/// `robustness.json`, `robustness.csv`, one SVG per sweep, and the page.
pub fn write(
    rows: &[Row],
    runs: u64,
    seed: u64,
    command: &str,
    out: &Path,
    doc: &Path,
) -> Result<(), String> {
    let json = serde_json::json!({ "seed": seed, "runs": runs, "command": command, "rows": rows });
    super::write(
        out,
        "robustness.json",
        serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?,
    )?;
    super::write(out, "robustness.csv", robustness::csv(rows))?;
    let figures = robustness::figures(rows);
    for (name, svg) in &figures {
        super::write(out, name, svg)?;
    }
    let names: Vec<String> = figures.iter().map(|f| f.0.clone()).collect();
    let page = robustness::page(rows, runs, seed, command, &names);
    let dir = doc.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(dir) = dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        // The page links its figures beside it. Written from memory, not copied: with the
        // page in the output folder a copy would be a file onto itself, which empties it.
        if !same_dir(dir, out) {
            for (name, svg) in &figures {
                super::write(dir, name, svg)?;
            }
        }
    }
    std::fs::write(doc, page).map_err(|e| format!("cannot write {}: {e}", doc.display()))
}

/// Whether two existing folders are the same one.
pub fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}
