//! Experiments split over a scheduler's jobs: what a shard writes (a manifest and its runs'
//! reports) and how `merge` reads them back.

use std::collections::BTreeMap;
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

use frta::sim::{Aggregates, CellResult, CellRun, Experiment, ExperimentReport, RunReport, Shard};
use serde::{Deserialize, Serialize};

/// The manifest format this code writes and reads.
pub const FORMAT: &str = "frta-shard/1";

/// What one shard of an experiment is: enough to check that shards belong together and to
/// rebuild the unsharded outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: String,
    /// The example that ran it (`reproduce_paper`, `run_scenario`).
    pub example: String,
    /// The crate version that ran it.
    pub version: String,
    /// The master seed.
    pub seed: u64,
    /// Runs per cell of the whole experiment.
    pub runs: u64,
    /// This shard.
    pub shard: Shard,
    /// The experiment's fingerprint (`Experiment::fingerprint`).
    pub fingerprint: String,
    /// The cells, in experiment order (their metrics are empty).
    pub cells: Vec<CellResult>,
    /// What the example needs to write its outputs again (its own settings).
    pub settings: serde_json::Value,
    /// Jobs this shard ran.
    pub jobs: u64,
}

/// One line of a shard's runs file.
#[derive(Debug, Serialize, Deserialize)]
struct Line {
    cell: usize,
    run: u64,
    report: RunReport,
}

fn runs_name(s: Shard) -> String {
    format!("runs-{}-of-{}.jsonl", s.index, s.count)
}

fn manifest_name(s: Shard) -> String {
    format!("manifest-{}-of-{}.json", s.index, s.count)
}

/// Runs shard `shard` of `exp`, streaming each run's report to `dir`, then writes the
/// manifest (last, so that a manifest means a complete shard).
pub fn run_shard(
    exp: &Experiment,
    shard: Shard,
    example: &str,
    settings: serde_json::Value,
    dir: &Path,
) -> Result<u64, String> {
    let path = dir.join(runs_name(shard));
    let file = std::fs::File::create(&path)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let mut w = BufWriter::new(file);
    let mut jobs = 0u64;
    let total = exp.jobs(Some(shard)).len();
    let report = super::with_progress(total, "runs", |progress| {
        exp.run_with(Some(shard), progress, &mut |job, rep| {
            let line = serde_json::to_string(&Line {
                cell: job.cell,
                run: job.run,
                report: rep.clone(),
            })
            .map_err(|e| io_err(&path, &e.to_string()))?;
            writeln!(w, "{line}").map_err(|e| io_err(&path, &e.to_string()))?;
            jobs += 1;
            Ok(())
        })
    })
    .map_err(|e| e.to_string())?;
    w.flush()
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let manifest = Manifest {
        format: FORMAT.into(),
        example: example.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        seed: exp.seed,
        runs: exp.runs,
        shard,
        fingerprint: exp.fingerprint(),
        cells: report.results,
        settings,
        jobs,
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| e.to_string())?;
    super::write(dir, &manifest_name(shard), text)?;
    Ok(jobs)
}

fn io_err(path: &Path, e: &str) -> frta::sim::SimError {
    frta::sim::SimError::Io {
        path: path.display().to_string(),
        reason: e.to_owned(),
    }
}

/// The manifests found in `dirs` (every `manifest-*.json`), with their folders.
fn manifests(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, Manifest)>, String> {
    let mut out = Vec::new();
    for dir in dirs {
        let entries = std::fs::read_dir(dir)
            .map_err(|e| format!("cannot read the shard folder {}: {e}", dir.display()))?;
        let mut names: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("manifest-") && n.ends_with(".json"))
            })
            .collect();
        names.sort();
        for path in names {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            let m: Manifest = serde_json::from_str(&text)
                .map_err(|e| format!("{}: not a shard manifest: {e}", path.display()))?;
            out.push((dir.clone(), m));
        }
    }
    if out.is_empty() {
        return Err(format!(
            "no shard manifest (manifest-I-of-N.json) in {}",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(out)
}

/// Checks that the manifests are the shards of one experiment, each once, all there.
fn check(ms: &[(PathBuf, Manifest)]) -> Result<(), String> {
    let (d0, m0) = &ms[0];
    let at = |d: &Path, m: &Manifest| format!("{} (shard {})", d.display(), m.shard);
    for (d, m) in ms {
        if m.format != FORMAT {
            return Err(format!(
                "{}: format {} (this merge reads {FORMAT})",
                at(d, m),
                m.format
            ));
        }
        if (m.seed, m.runs, m.shard.count) != (m0.seed, m0.runs, m0.shard.count) {
            return Err(format!(
                "{} has seed {}, {} runs, {} shards; {} has seed {}, {} runs, {} shards: not shards of one experiment",
                at(d, m),
                m.seed,
                m.runs,
                m.shard.count,
                at(d0, m0),
                m0.seed,
                m0.runs,
                m0.shard.count
            ));
        }
        for (what, a, b) in [
            ("example", &m.example, &m0.example),
            ("crate version", &m.version, &m0.version),
            (
                "fingerprint (scenarios, configurations, algorithms)",
                &m.fingerprint,
                &m0.fingerprint,
            ),
        ] {
            if a != b {
                return Err(format!(
                    "{} has {what} {a}, {} has {b}: not shards of one experiment",
                    at(d, m),
                    at(d0, m0)
                ));
            }
        }
    }
    let mut seen: BTreeMap<u32, &Path> = BTreeMap::new();
    for (d, m) in ms {
        if let Some(first) = seen.insert(m.shard.index, d) {
            return Err(format!(
                "shard {} appears twice: in {} and in {}",
                m.shard,
                first.display(),
                d.display()
            ));
        }
    }
    let missing: Vec<String> = (0..m0.shard.count)
        .filter(|i| !seen.contains_key(i))
        .map(|i| format!("{i}/{}", m0.shard.count))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "missing shard(s) {} (rerun them with --shard and the same settings)",
            missing.join(", ")
        ));
    }
    Ok(())
}

/// The experiment's report rebuilt from its shards in `dirs`, and the first manifest (for the
/// example's settings).
pub fn merge(dirs: &[PathBuf]) -> Result<(ExperimentReport, Manifest), String> {
    let ms = manifests(dirs)?;
    check(&ms)?;
    let m0 = ms[0].1.clone();
    let mut all: Vec<(CellRun, RunReport)> = Vec::new();
    for (dir, m) in &ms {
        let path = dir.join(runs_name(m.shard));
        let file = std::fs::File::open(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let mut n = 0u64;
        for (k, line) in std::io::BufReader::new(file).lines().enumerate() {
            let line = line.map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            let l: Line = serde_json::from_str(&line)
                .map_err(|e| format!("{} line {}: {e}", path.display(), k + 1))?;
            all.push((
                CellRun {
                    cell: l.cell,
                    run: l.run,
                },
                l.report,
            ));
            n += 1;
        }
        if n != m.jobs {
            return Err(format!(
                "{} has {n} runs, its manifest says {}: rerun shard {}",
                path.display(),
                m.jobs,
                m.shard
            ));
        }
    }
    all.sort_by_key(|(j, _)| (j.cell, j.run));
    let mut merge = Aggregates::with_cells(m0.seed, m0.runs, m0.cells.clone());
    for w in all.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(format!(
                "cell {} run {} appears twice among the shards",
                w[0].0.cell, w[0].0.run
            ));
        }
    }
    for (job, rep) in &all {
        merge.add(*job, rep).map_err(|e| e.to_string())?;
    }
    if let Some((cell, have)) = merge.missing().first() {
        return Err(format!(
            "cell {cell} has {have} of {} runs: a shard's runs file is incomplete",
            m0.runs
        ));
    }
    Ok((merge.finish(), m0))
}
