//! Studies made of independent rows (the sensitivity study's alternatives, the robustness
//! study's sweep points) split into shards: each shard writes its rows in one file,
//! `PREFIX-rows-I-of-N.json`, at its end; [`merge`] reads them back and checks that they are
//! one study, each shard once and every row there.
//!
//! ```
//! use frta_sim::Shard;
//! use frta_lab::study::rows::{self, Indexed, ShardFile};
//!
//! #[derive(serde::Serialize, serde::Deserialize)]
//! struct Row { index: usize, value: f64 }
//! impl Indexed for Row { fn index(&self) -> usize { self.index } }
//!
//! let dir = std::env::temp_dir().join(format!("frta-rows-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
//! let names = ["a", "b", "c"];
//! for i in 0..2 {
//!     let shard = Shard::new(i, 2)?;
//!     let mine = (0..3).filter(|k| shard.contains(*k as u64)).map(|index| Row { index, value: 1.0 });
//!     let file = ShardFile::new("demo/1", 7, 10, shard, names.iter().copied(), "demo", mine.collect());
//!     rows::write(&dir, "demo", &file)?;
//! }
//! let (all, head) = rows::merge::<Row>(&[dir.clone()], "demo")?.expect("shards found");
//! assert_eq!((all.len(), head.seed, head.shard.count), (3, 7, 2));
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::shards::{ShardError, all_there, files_named};
use frta_sim::{Fingerprint, Shard};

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

impl<R> ShardFile<R> {
    /// The file of `shard`'s `rows` in a study of `format` with `seed` and `runs`, whose rows
    /// are named `names` in order, made by `command`; this crate's version.
    #[must_use]
    pub fn new<'n>(
        format: &str,
        seed: u64,
        runs: u64,
        shard: Shard,
        names: impl ExactSizeIterator<Item = &'n str>,
        command: &str,
        rows: Vec<R>,
    ) -> Self {
        ShardFile {
            format: format.to_owned(),
            version: env!("CARGO_PKG_VERSION").into(),
            seed,
            runs,
            shard,
            total_rows: names.len(),
            fingerprint: fingerprint(names),
            command: command.to_owned(),
            rows,
        }
    }

    /// The header alone (its rows emptied).
    fn head(&self) -> ShardFile<()> {
        ShardFile {
            format: self.format.clone(),
            version: self.version.clone(),
            seed: self.seed,
            runs: self.runs,
            shard: self.shard,
            total_rows: self.total_rows,
            fingerprint: self.fingerprint.clone(),
            command: self.command.clone(),
            rows: Vec::new(),
        }
    }
}

/// The file of shard `s` of a study whose files start with `prefix`.
#[must_use]
pub fn name(prefix: &str, s: Shard) -> String {
    format!("{prefix}-rows-{}-of-{}.json", s.index, s.count)
}

/// The fingerprint of the rows' names, in order.
#[must_use]
pub fn fingerprint<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let mut h = Fingerprint::default();
    for n in names {
        h.add(n.as_bytes());
    }
    h.hex()
}

/// Writes a shard's file in `dir` (which must exist).
///
/// # Errors
/// [`ShardError::Io`] if it cannot be written.
pub fn write<R: Serialize>(
    dir: &Path,
    prefix: &str,
    file: &ShardFile<R>,
) -> Result<(), ShardError> {
    let path = dir.join(name(prefix, file.shard));
    let text = serde_json::to_string_pretty(file).map_err(|e| ShardError::Malformed {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    std::fs::write(&path, text).map_err(|source| ShardError::Io { path, source })
}

/// A merged study: every row, in order, and the first shard's header with its rows emptied.
pub type Merged<R> = (Vec<R>, ShardFile<()>);

/// The shard files of `prefix` in `dirs` (folders that cannot be read are skipped: they hold
/// none).
fn files<R: DeserializeOwned>(
    dirs: &[PathBuf],
    prefix: &str,
) -> Result<Vec<(PathBuf, ShardFile<R>)>, ShardError> {
    let mut files = Vec::new();
    for dir in dirs {
        let Ok(paths) = files_named(dir, &format!("{prefix}-rows-"), ".json") else {
            continue;
        };
        for path in paths {
            let text = std::fs::read_to_string(&path).map_err(|source| ShardError::Io {
                path: path.clone(),
                source,
            })?;
            let f: ShardFile<R> =
                serde_json::from_str(&text).map_err(|e| ShardError::Malformed {
                    path: path.clone(),
                    reason: format!("not a {prefix} shard: {e}"),
                })?;
            files.push((path, f));
        }
    }
    Ok(files)
}

/// Every row of a study in shard files `PREFIX-rows-I-of-N.json` in `dirs`, in order, with
/// the first file's header (its rows emptied); `None` when there is no such file.
///
/// # Errors
/// [`ShardError`] naming the shards that are foreign, repeated or missing, or a row count
/// that does not add up.
pub fn merge<R: DeserializeOwned + Indexed>(
    dirs: &[PathBuf],
    prefix: &str,
) -> Result<Option<Merged<R>>, ShardError> {
    let files: Vec<(PathBuf, ShardFile<R>)> = files(dirs, prefix)?;
    let Some((p0, f0)) = files.first() else {
        return Ok(None);
    };
    let head = f0.head();
    let at = |p: &Path, f: &ShardFile<R>| {
        format!(
            "{} (version {}, seed {}, {} runs, {} shards)",
            p.display(),
            f.version,
            f.seed,
            f.runs,
            f.shard.count
        )
    };
    let mut seen: BTreeMap<u32, PathBuf> = BTreeMap::new();
    for (p, f) in &files {
        // The same study: all but the shard (and the command line, which may differ in
        // where it writes).
        let same = ShardFile {
            shard: f.shard,
            command: f.command.clone(),
            ..head.clone()
        };
        if f.head() != same {
            return Err(ShardError::NotOne {
                a: at(p, f),
                b: at(p0, f0),
                what: "the study (format, version, seed, runs, shards, rows)".into(),
            });
        }
        if let Some(first) = seen.insert(f.shard.index, p.clone()) {
            return Err(ShardError::Twice {
                shard: f.shard,
                first,
                second: p.clone(),
            });
        }
    }
    all_there(&seen, head.shard.count)?;
    let mut rows: Vec<R> = files.into_iter().flat_map(|(_, f)| f.rows).collect();
    rows.sort_by_key(Indexed::index);
    if rows.len() != head.total_rows || rows.iter().enumerate().any(|(k, r)| r.index() != k) {
        return Err(ShardError::Incomplete(format!(
            "the shards hold {} rows of {}: one is incomplete",
            rows.len(),
            head.total_rows
        )));
    }
    Ok(Some((rows, head)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Serialize, Deserialize)]
    struct Row {
        index: usize,
    }

    impl Indexed for Row {
        fn index(&self) -> usize {
            self.index
        }
    }

    fn shard_in(dir: &Path, seed: u64, i: u32, n: u32, rows: usize) {
        std::fs::create_dir_all(dir).expect("folder");
        let shard = Shard::new(i, n).expect("shard");
        let names: Vec<String> = (0..rows).map(|k| format!("row {k}")).collect();
        let mine = (0..rows)
            .filter(|k| shard.contains(*k as u64))
            .map(|index| Row { index })
            .collect();
        let file = ShardFile::new(
            "t/1",
            seed,
            2,
            shard,
            names.iter().map(String::as_str),
            "c",
            mine,
        );
        write(dir, "t", &file).expect("written");
    }

    #[test]
    fn missing_repeated_and_foreign_shards_are_refused() {
        let root = std::env::temp_dir().join(format!("frta-rows-test-{}", std::process::id()));
        let (a, b, c) = (root.join("a"), root.join("b"), root.join("c"));
        shard_in(&a, 7, 0, 2, 5);
        shard_in(&b, 7, 1, 2, 5);
        shard_in(&c, 8, 1, 2, 5);
        let (rows, _) = merge::<Row>(&[a.clone(), b.clone()], "t")
            .expect("merges")
            .expect("found");
        assert_eq!(rows.len(), 5);
        let err = |dirs: &[PathBuf]| merge::<Row>(dirs, "t").expect_err("refused").to_string();
        assert!(err(std::slice::from_ref(&a)).contains("missing shard(s) 1/2"));
        assert!(err(&[a.clone(), b.clone(), b.clone()]).contains("appears twice"));
        assert!(err(&[a.clone(), c.clone()]).contains("seed 8"));
        assert!(
            merge::<Row>(&[root.join("none")], "t")
                .expect("no error")
                .is_none()
        );
        std::fs::remove_dir_all(&root).ok();
    }
}
