//! Experiments split over a scheduler's jobs: the library's shard files
//! (`frta::sim::study::shards`) with the examples' progress and error lines.

use std::path::{Path, PathBuf};

use frta::sim::study::shards::{self, Manifest};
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
