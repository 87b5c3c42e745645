//! The comparison's files (by `compare`, and by `merge` from its shards, identically): the
//! library's rows, JSON, CSV, figures and page (`frta::lab::study::comparison`) written out.

use std::path::{Path, PathBuf};

use frta::lab::study::comparison::optimal::OptimumEntry;
use frta::lab::study::comparison::{self, Extras, Row, large::LargeEntry};

/// The file in which shard 0 of a sharded `compare` keeps the small worlds' entries.
pub const OPTIMUM_FILE: &str = "comparison-optimum.json";

/// The small worlds' entries of a sharded run, in `dir`.
pub fn write_optimum(dir: &Path, entries: &[OptimumEntry]) -> Result<(), String> {
    let text = serde_json::to_string_pretty(entries).map_err(|e| e.to_string())?;
    super::write(dir, OPTIMUM_FILE, text)
}

/// The small worlds' entries a sharded run left in one of `dirs`, if any.
pub fn read_optimum(dirs: &[PathBuf]) -> Result<Option<Vec<OptimumEntry>>, String> {
    for d in dirs {
        let path = d.join(OPTIMUM_FILE);
        if path.exists() {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            let entries = serde_json::from_str(&text).map_err(|e| {
                format!("{} is not a comparison's optimum file: {e}", path.display())
            })?;
            return Ok(Some(entries));
        }
    }
    Ok(None)
}

/// `comparison.json`, `comparison.csv`, the figures, and the page `doc` (its figures beside
/// it); with the large world's entries and the small worlds' against the optimum when they
/// were run.
pub fn write(
    rows: &[Row],
    (runs, seed): (u64, u64),
    command: &str,
    out: &Path,
    doc: &Path,
    (large, optimum): (Option<&[LargeEntry]>, Option<&[OptimumEntry]>),
) -> Result<(), String> {
    let mut json = comparison::results(rows);
    if let Some(l) = large {
        json["large"] = serde_json::to_value(l).map_err(|e| e.to_string())?;
    }
    if let Some(o) = optimum {
        json["optimum"] = serde_json::to_value(o).map_err(|e| e.to_string())?;
        json["optimum_gaps"] =
            serde_json::to_value(comparison::optimal::gaps(o)).map_err(|e| e.to_string())?;
    }
    json["runs"] = runs.into();
    json["seed"] = seed.into();
    json["command"] = command.into();
    super::write(
        out,
        "comparison.json",
        serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?,
    )?;
    super::write(out, "comparison.csv", comparison::csv(rows))?;
    let figures = comparison::figures(rows);
    for (name, svg) in &figures {
        super::write(out, name, svg)?;
    }
    let names: Vec<String> = figures.iter().map(|f| f.0.clone()).collect();
    let extras = Extras {
        figures: &names,
        large,
        optimum,
    };
    let page = comparison::page(rows, (runs, seed), command, &extras);
    if let Some(dir) = doc.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        if !super::robustness::same_dir(dir, out) {
            for (name, svg) in &figures {
                super::write(dir, name, svg)?;
            }
        }
    }
    std::fs::write(doc, page).map_err(|e| format!("cannot write {}: {e}", doc.display()))
}
