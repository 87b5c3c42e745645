//! Studies made of independent rows (`sensitivity`, `robustness`) split into shards: the
//! library's row files (`frta::lab::study::rows`) with the examples' command line and
//! messages.

use std::path::{Path, PathBuf};

use frta::lab::study::rows::{self, ShardFile};
use frta::sim::Shard;
use serde::Serialize;
use serde::de::DeserializeOwned;

pub use frta::lab::study::rows::Indexed;

/// A merged study: every row, in order, and the first shard's header.
pub type Merged<R> = frta::lab::study::rows::Merged<R>;

/// Every row of a study in shard files `PREFIX-rows-I-of-N.json` in `dirs`
/// (`frta::lab::study::rows::merge`).
pub fn merge<R: DeserializeOwned + Indexed>(
    dirs: &[PathBuf],
    prefix: &str,
) -> Result<Option<Merged<R>>, String> {
    rows::merge(dirs, prefix).map_err(|e| e.to_string())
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
        let file = ShardFile::new(
            self.format,
            self.seed,
            self.runs,
            shard,
            names,
            &self.command,
            rows,
        );
        rows::write(dir, self.prefix, &file).map_err(|e| e.to_string())?;
        println!(
            "Shard {shard}: {} rows in {}",
            file.rows.len(),
            dir.display()
        );
        Ok(())
    }
}
