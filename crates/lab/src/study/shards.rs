//! Experiments split over a scheduler's jobs (docs/cluster.md): what a shard writes (a
//! manifest and its runs' reports, `manifest-I-of-N.json` and `runs-I-of-N.jsonl`) and how
//! its files are merged back into the unsharded experiment's report, bit for bit.
//!
//! ```
//! use frta_lab::paper;
//! use frta_lab::study::shards::{merge, run_shard};
//! use frta_sim::Shard;
//!
//! let exp = paper::experiment(&[1], &["static"], &paper::ALGORITHMS, 3, 7, Some(1))?;
//! let dir = std::env::temp_dir().join(format!("frta-shards-doc-{}", std::process::id()));
//! let dirs: Vec<_> = (0..2).map(|i| dir.join(format!("s{i}"))).collect();
//! for (i, d) in dirs.iter().enumerate() {
//!     std::fs::create_dir_all(d).map_err(|e| e.to_string())?;
//!     let shard = Shard::new(i as u32, 2)?;
//!     run_shard(&exp, shard, "reproduce_paper", serde_json::Value::Null, d, &|_, _| {})?;
//! }
//! let (merged, manifest) = merge(&dirs)?;
//! let whole = exp.run(&|_, _| {})?;
//! assert_eq!(manifest.shard.count, 2);
//! assert_eq!(merged.results[0].metrics.reward_sum, whole.results[0].metrics.reward_sum);
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::BTreeMap;
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use frta_sim::{
    Aggregates, CellResult, CellRun, Experiment, ExperimentReport, RunReport, Shard, SimError,
};

/// The manifest format this code writes and reads.
pub const FORMAT: &str = "frta-shard/1";

/// What can go wrong with a study's shard files.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ShardError {
    /// The simulator refused something (a run, a shard's bounds).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file is not what it should be (not JSON, not a manifest, a bad line).
    #[error("{path}: {reason}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// No shard file in the folders given.
    #[error("no {what} in {dirs}")]
    NoShards {
        /// What was looked for.
        what: String,
        /// The folders, comma-separated.
        dirs: String,
    },
    /// Two files are not shards of one experiment or study (`what`: the setting and both
    /// values).
    #[error("{a} and {b} are not shards of one experiment: {what}")]
    NotOne {
        /// One file (and its shard).
        a: String,
        /// The other.
        b: String,
        /// What differs.
        what: String,
    },
    /// A shard is there twice.
    #[error("shard {shard} appears twice: in {first} and in {second}")]
    Twice {
        /// The shard.
        shard: Shard,
        /// Where it was first.
        first: PathBuf,
        /// Where again.
        second: PathBuf,
    },
    /// Shards are missing.
    #[error("missing shard(s) {0} (rerun them with --shard and the same settings)")]
    Missing(String),
    /// A shard's files hold fewer (or more) runs or rows than they should.
    #[error("{0}")]
    Incomplete(String),
}

impl ShardError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        ShardError::Io {
            path: path.to_owned(),
            source,
        }
    }

    fn malformed(path: &Path, reason: impl std::fmt::Display) -> Self {
        ShardError::Malformed {
            path: path.to_owned(),
            reason: reason.to_string(),
        }
    }
}

/// What one shard of an experiment is: enough to check that shards belong together and to
/// rebuild the unsharded outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: String,
    /// The program that ran it (`reproduce_paper`, `run_scenario`).
    pub example: String,
    /// The crate version that ran it.
    pub version: String,
    /// The master seed.
    pub seed: u64,
    /// Runs per cell of the whole experiment.
    pub runs: u64,
    /// This shard.
    pub shard: Shard,
    /// The experiment's fingerprint ([`Experiment::fingerprint`]).
    pub fingerprint: String,
    /// The cells, in experiment order (their metrics are the shard's own).
    pub cells: Vec<CellResult>,
    /// What the program needs to write its outputs again (its own settings).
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

/// The runs file of shard `s`.
#[must_use]
pub fn runs_name(s: Shard) -> String {
    format!("runs-{}-of-{}.jsonl", s.index, s.count)
}

/// The manifest of shard `s`.
#[must_use]
pub fn manifest_name(s: Shard) -> String {
    format!("manifest-{}-of-{}.json", s.index, s.count)
}

/// Runs shard `shard` of `exp`, streaming each run's report to `dir` (which must exist), then
/// writes the manifest (last, so that a manifest means a complete shard); `example` and
/// `settings` say what made it. Returns the number of runs.
///
/// # Errors
/// [`ShardError::Io`] for a file that cannot be written; as [`Experiment::run_with`].
pub fn run_shard(
    exp: &Experiment,
    shard: Shard,
    example: &str,
    settings: serde_json::Value,
    dir: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<u64, ShardError> {
    let path = dir.join(runs_name(shard));
    let file = std::fs::File::create(&path).map_err(|e| ShardError::io(&path, e))?;
    let mut w = BufWriter::new(file);
    let mut jobs = 0u64;
    let sim_io = |e: &dyn std::fmt::Display| SimError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let report = exp.run_with(Some(shard), progress, &mut |job, rep| {
        let line = Line {
            cell: job.cell,
            run: job.run,
            report: rep.clone(),
        };
        let text = serde_json::to_string(&line).map_err(|e| sim_io(&e))?;
        writeln!(w, "{text}").map_err(|e| sim_io(&e))?;
        jobs += 1;
        Ok(())
    })?;
    w.flush().map_err(|e| ShardError::io(&path, e))?;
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
    let out = dir.join(manifest_name(shard));
    let text =
        serde_json::to_string_pretty(&manifest).map_err(|e| ShardError::malformed(&out, e))?;
    std::fs::write(&out, text).map_err(|e| ShardError::io(&out, e))?;
    Ok(jobs)
}

/// The files in `dir` whose names start with `start` and end with `end`, sorted.
pub(crate) fn files_named(dir: &Path, start: &str, end: &str) -> Result<Vec<PathBuf>, ShardError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ShardError::io(dir, e))?;
    let mut names: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(start) && n.ends_with(end))
        })
        .collect();
    names.sort();
    Ok(names)
}

/// The folders, for a message.
pub(crate) fn listed(dirs: &[PathBuf]) -> String {
    let names: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    names.join(", ")
}

/// The manifests found in `dirs` (every `manifest-*.json`), with their folders.
fn manifests(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, Manifest)>, ShardError> {
    let mut out = Vec::new();
    for dir in dirs {
        for path in files_named(dir, "manifest-", ".json")? {
            let text = std::fs::read_to_string(&path).map_err(|e| ShardError::io(&path, e))?;
            let m: Manifest = serde_json::from_str(&text)
                .map_err(|e| ShardError::malformed(&path, format!("not a shard manifest: {e}")))?;
            out.push((dir.clone(), m));
        }
    }
    if out.is_empty() {
        return Err(ShardError::NoShards {
            what: "shard manifest (manifest-I-of-N.json)".into(),
            dirs: listed(dirs),
        });
    }
    Ok(out)
}

/// Checks that every shard of `count` is in `seen` once.
pub(crate) fn all_there(seen: &BTreeMap<u32, PathBuf>, count: u32) -> Result<(), ShardError> {
    let missing: Vec<String> = (0..count)
        .filter(|i| !seen.contains_key(i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(ShardError::Missing(missing.join(", ")))
    }
}

/// Checks that the manifests are the shards of one experiment, each once, all there.
fn check(ms: &[(PathBuf, Manifest)]) -> Result<(), ShardError> {
    let (d0, m0) = &ms[0];
    let at = |d: &Path, m: &Manifest| format!("{} (shard {})", d.display(), m.shard);
    let mut seen: BTreeMap<u32, PathBuf> = BTreeMap::new();
    for (d, m) in ms {
        let pair =
            |a: &dyn std::fmt::Display, b: &dyn std::fmt::Display| format!("{a} against {b}");
        let differs = [
            ("format", m.format != FORMAT, pair(&m.format, &FORMAT)),
            ("seed", m.seed != m0.seed, pair(&m.seed, &m0.seed)),
            ("runs", m.runs != m0.runs, pair(&m.runs, &m0.runs)),
            (
                "shard count",
                m.shard.count != m0.shard.count,
                pair(&m.shard.count, &m0.shard.count),
            ),
            (
                "example",
                m.example != m0.example,
                pair(&m.example, &m0.example),
            ),
            (
                "crate version",
                m.version != m0.version,
                pair(&m.version, &m0.version),
            ),
            (
                "fingerprint (scenarios, configurations, algorithms)",
                m.fingerprint != m0.fingerprint,
                pair(&m.fingerprint, &m0.fingerprint),
            ),
        ];
        if let Some((what, _, values)) = differs.iter().find(|(_, d, _)| *d) {
            return Err(ShardError::NotOne {
                a: at(d, m),
                b: at(d0, m0),
                what: format!("{what} {values}"),
            });
        }
        if let Some(first) = seen.insert(m.shard.index, d.clone()) {
            return Err(ShardError::Twice {
                shard: m.shard,
                first,
                second: d.clone(),
            });
        }
    }
    all_there(&seen, m0.shard.count)
}

/// The runs of shard `m` in `dir`, checked against its manifest's count.
fn runs_of(dir: &Path, m: &Manifest) -> Result<Vec<(CellRun, RunReport)>, ShardError> {
    let path = dir.join(runs_name(m.shard));
    let file = std::fs::File::open(&path).map_err(|e| ShardError::io(&path, e))?;
    let mut out = Vec::new();
    for (k, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|e| ShardError::io(&path, e))?;
        let l: Line = serde_json::from_str(&line)
            .map_err(|e| ShardError::malformed(&path, format!("line {}: {e}", k + 1)))?;
        out.push((
            CellRun {
                cell: l.cell,
                run: l.run,
            },
            l.report,
        ));
    }
    if out.len() as u64 != m.jobs {
        return Err(ShardError::Incomplete(format!(
            "{} has {} runs, its manifest says {}: rerun shard {}",
            path.display(),
            out.len(),
            m.jobs,
            m.shard
        )));
    }
    Ok(out)
}

/// The experiment's report rebuilt from its shards in `dirs`, and the first manifest (for the
/// program's settings).
///
/// # Errors
/// [`ShardError`] naming what is missing, repeated, incomplete or foreign.
pub fn merge(dirs: &[PathBuf]) -> Result<(ExperimentReport, Manifest), ShardError> {
    let ms = manifests(dirs)?;
    check(&ms)?;
    let m0 = ms[0].1.clone();
    let mut all: Vec<(CellRun, RunReport)> = Vec::new();
    for (dir, m) in &ms {
        all.extend(runs_of(dir, m)?);
    }
    all.sort_by_key(|(j, _)| (j.cell, j.run));
    if let Some(w) = all.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(ShardError::Incomplete(format!(
            "cell {} run {} appears twice among the shards",
            w[0].0.cell, w[0].0.run
        )));
    }
    let mut aggregates = Aggregates::with_cells(m0.seed, m0.runs, m0.cells.clone());
    for (job, rep) in &all {
        aggregates.add(*job, rep)?;
    }
    if let Some((cell, have)) = aggregates.missing().first() {
        return Err(ShardError::Incomplete(format!(
            "cell {cell} has {have} of {} runs: a shard's runs file is incomplete",
            m0.runs
        )));
    }
    Ok((aggregates.finish(), m0))
}
