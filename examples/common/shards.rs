//! Experiments split over a scheduler's jobs: the library's shard files
//! (`frta::lab::study::shards`) with the examples' progress and error lines.

use std::path::{Path, PathBuf};

use frta::lab::study::shards::{self, Manifest};
use frta::sim::{Experiment, ExperimentReport, Shard};

/// Runs shard `shard` of `exp` into `dir` (a progress bar on a terminal), returns its runs.
pub fn run_shard(
    exp: &Experiment,
    shard: Shard,
    example: &str,
    settings: serde_json::Value,
    dir: &Path,
) -> Result<u64, String> {
    super::with_progress("runs", |p| {
        shards::run_shard(exp, shard, example, settings, dir, p)
    })
    .map_err(|e| e.to_string())
}

/// The experiment's report rebuilt from its shards in `dirs`, and the first manifest.
pub fn merge(dirs: &[PathBuf]) -> Result<(ExperimentReport, Manifest), String> {
    shards::merge(dirs).map_err(|e| e.to_string())
}

/// The progress callback a study's row takes: runs done, runs in all.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// The rows of a study's points in `shard` (every point without one), in order: each point's
/// row by `row` (its index, the point, the progress), under a progress bar, then a line on
/// standard error with `label` and the time so far.
pub fn study_rows<P, R, E: std::fmt::Display>(
    points: &[P],
    shard: Option<Shard>,
    row: impl Fn(usize, &P, Progress<'_>) -> Result<R, E>,
    label: impl Fn(&P) -> String,
) -> Result<Vec<R>, String> {
    let started = std::time::Instant::now();
    let mut rows = Vec::new();
    for (k, point) in points.iter().enumerate() {
        if shard.is_some_and(|s| !s.contains(k as u64)) {
            continue;
        }
        let r = super::with_progress("runs", |p| row(k, point, p)).map_err(|e| e.to_string())?;
        eprintln!(
            "  {} ({:.0} s so far)",
            label(point),
            started.elapsed().as_secs_f64()
        );
        rows.push(r);
    }
    Ok(rows)
}
