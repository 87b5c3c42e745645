//! The sensitivity study's files (by `sensitivity` and by `merge` from its shards,
//! identically): the library's rows and page (`frta::lab::study::sensitivity`) written out.

use std::path::Path;

use frta::lab::study::sensitivity::Row;
use frta::lab::study::sensitivity::{json, page};

/// `sensitivity.json` in `out` and the Markdown page `doc`, from every row (in index order).
pub fn write(
    rows: &[Row],
    runs: u64,
    seed: u64,
    command: &str,
    out: &Path,
    doc: &Path,
) -> Result<(), String> {
    if rows.is_empty() {
        return Err("no rows".into());
    }
    let text = serde_json::to_string_pretty(&json(rows, runs, seed, command))
        .map_err(|e| e.to_string())?;
    super::write(out, "sensitivity.json", text)?;
    if let Some(dir) = doc.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(doc, page(rows, runs, seed, command))
        .map_err(|e| format!("cannot write {}: {e}", doc.display()))
}
