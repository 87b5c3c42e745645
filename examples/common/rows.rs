//! Studies made of independent rows (`sensitivity`, `robustness`) split into shards: each
//! shard writes its rows in one file at its end; `merge` reads them back, checks that they
//! are one study, each shard once and every row there.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use frta::sim::Shard;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// A row of a study: it knows its place.
pub trait Indexed {
    /// Its place in the study, from 0.
    fn index(&self) -> usize;
}

/// A shard's rows and what identifies the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardFile<R> {
    /// The study's format (`frta-sensitivity/1`, `frta-robustness/1`).
    pub format: String,
    /// The crate version.
    pub version: String,
    /// The master seed.
    pub seed: u64,
    /// Runs per cell.
    pub runs: u64,
    /// This shard.
    pub shard: Shard,
    /// Rows in the whole study.
    pub total_rows: usize,
    /// A fingerprint of the study's rows (their names, in order).
    pub fingerprint: String,
    /// The command that made the study, for its page.
    pub command: String,
    /// This shard's rows.
    pub rows: Vec<R>,
}

/// The file of shard `s` of a study whose files start with `prefix`.
pub fn name(prefix: &str, s: Shard) -> String {
    format!("{prefix}-rows-{}-of-{}.json", s.index, s.count)
}

/// The fingerprint of the rows' names, in order (`frta::sim::Fingerprint`).
pub fn fingerprint<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let mut h = frta::sim::Fingerprint::default();
    for n in names {
        h.add(n.as_bytes());
    }
    h.hex()
}

/// Writes a shard's file in `dir`.
pub fn write<R: Serialize>(dir: &Path, prefix: &str, file: &ShardFile<R>) -> Result<(), String> {
    let text = serde_json::to_string_pretty(file).map_err(|e| e.to_string())?;
    super::write(dir, &name(prefix, file.shard), text)
}

/// A merged study: every row, in order, and the first shard's header with its rows emptied.
pub type Merged<R> = (Vec<R>, ShardFile<()>);

/// Every row of a study in shard files `PREFIX-rows-I-of-N.json` in `dirs`, in order, with
/// the first file's header (its rows emptied); `None` when there is no such file.
pub fn merge<R: DeserializeOwned + Indexed>(
    dirs: &[PathBuf],
    prefix: &str,
) -> Result<Option<Merged<R>>, String> {
    let start = format!("{prefix}-rows-");
    let mut files: Vec<(PathBuf, ShardFile<R>)> = Vec::new();
    for dir in dirs {
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        let mut paths: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(&start) && n.ends_with(".json"))
            })
            .collect();
        paths.sort();
        for path in paths {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            let f: ShardFile<R> = serde_json::from_str(&text)
                .map_err(|e| format!("{}: not a {prefix} shard: {e}", path.display()))?;
            files.push((path, f));
        }
    }
    let Some((p0, f0)) = files.first() else {
        return Ok(None);
    };
    let key = |f: &ShardFile<R>| {
        (
            f.format.clone(),
            f.version.clone(),
            f.seed,
            f.runs,
            f.shard.count,
            f.total_rows,
            f.fingerprint.clone(),
        )
    };
    let mut seen: BTreeMap<u32, PathBuf> = BTreeMap::new();
    for (p, f) in &files {
        if key(f) != key(f0) {
            return Err(format!(
                "{} (version {}, seed {}, {} runs, {} shards) and {} (version {}, seed {}, {} runs, {} shards) are not shards of one study",
                p.display(),
                f.version,
                f.seed,
                f.runs,
                f.shard.count,
                p0.display(),
                f0.version,
                f0.seed,
                f0.runs,
                f0.shard.count
            ));
        }
        if let Some(first) = seen.insert(f.shard.index, p.clone()) {
            return Err(format!(
                "shard {} appears twice: {} and {}",
                f.shard,
                first.display(),
                p.display()
            ));
        }
    }
    let missing: Vec<String> = (0..f0.shard.count)
        .filter(|i| !seen.contains_key(i))
        .map(|i| format!("{i}/{}", f0.shard.count))
        .collect();
    if !missing.is_empty() {
        return Err(format!("missing shard(s) {}", missing.join(", ")));
    }
    let head = ShardFile {
        format: f0.format.clone(),
        version: f0.version.clone(),
        seed: f0.seed,
        runs: f0.runs,
        shard: f0.shard,
        total_rows: f0.total_rows,
        fingerprint: f0.fingerprint.clone(),
        command: f0.command.clone(),
        rows: Vec::new(),
    };
    let mut rows: Vec<R> = files.into_iter().flat_map(|(_, f)| f.rows).collect();
    rows.sort_by_key(Indexed::index);
    if rows.len() != head.total_rows || rows.iter().enumerate().any(|(k, r)| r.index() != k) {
        return Err(format!(
            "the shards hold {} rows of {}: one is incomplete",
            rows.len(),
            head.total_rows
        ));
    }
    Ok(Some((rows, head)))
}

/// The command that reproduces a study (`cargo run --release --example NAME -- --runs R`,
/// with `--seed` and `--doc` when they are not the defaults), for its page.
pub fn command(example: &str, runs: u64, seed: u64, doc: &Path) -> String {
    let mut c = format!("cargo run --release --example {example} -- --runs {runs}");
    if seed != super::DEFAULT_SEED {
        c.push_str(&format!(" --seed {seed}"));
    }
    if doc != Path::new(&format!("docs/{example}.md")) {
        c.push_str(&format!(" --doc {}", doc.display()));
    }
    c
}

/// What identifies a study's shards: its format, file prefix, seed, runs and command line.
#[derive(Debug, Clone)]
pub struct Study<'a> {
    /// The format (`frta-sensitivity/1`, ...).
    pub format: &'a str,
    /// The shard files' prefix.
    pub prefix: &'a str,
    /// The master seed.
    pub seed: u64,
    /// Runs per cell.
    pub runs: u64,
    /// The command that makes the whole study.
    pub command: String,
}

impl Study<'_> {
    /// Writes shard `shard`'s `rows` in `dir`, the study's rows being named `names` in order,
    /// and says so on stdout.
    pub fn write_shard<'n, R: Serialize>(
        &self,
        dir: &Path,
        shard: Shard,
        names: impl ExactSizeIterator<Item = &'n str>,
        rows: Vec<R>,
    ) -> Result<(), String> {
        let file = ShardFile {
            format: self.format.to_owned(),
            version: env!("CARGO_PKG_VERSION").into(),
            seed: self.seed,
            runs: self.runs,
            shard,
            total_rows: names.len(),
            fingerprint: fingerprint(names),
            command: self.command.clone(),
            rows,
        };
        write(dir, self.prefix, &file)?;
        println!(
            "Shard {shard}: {} rows in {}",
            file.rows.len(),
            dir.display()
        );
        Ok(())
    }
}
