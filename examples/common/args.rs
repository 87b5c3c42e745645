//! The parsers of the examples' arguments: each value checked against its range, the
//! error naming the value and the range.

use std::path::PathBuf;

use frta::sim::{MAX_THREADS, Shard};

use super::{MAX_RUNS, cut};

/// A whole number from 1 to `max`.
fn whole<T>(s: &str, max: T) -> Result<T, String>
where
    T: std::str::FromStr + PartialOrd + From<u8> + std::fmt::Display,
{
    let n: T = s
        .parse()
        .map_err(|_| format!("'{}' is not a whole number", cut(s)))?;
    if n >= T::from(1) && n <= max {
        Ok(n)
    } else {
        Err(format!("{n} is outside 1 to {max}"))
    }
}

/// `--runs`: a whole number from 1 to [`MAX_RUNS`].
pub fn runs(s: &str) -> Result<u64, String> {
    whole(s, MAX_RUNS)
}

/// `--threads`: from 1 to [`MAX_THREADS`].
pub fn threads(s: &str) -> Result<usize, String> {
    whole(s, MAX_THREADS)
}

/// `--shard I/N`: shard I (from 0) of N.
pub fn shard(s: &str) -> Result<Shard, String> {
    Shard::parse(s).map_err(|e| e.to_string())
}

/// `--algorithms`: one of the paper's algorithm names (case-insensitive), canonical spelling.
pub fn algorithm(s: &str) -> Result<String, String> {
    frta::lab::paper::parse_algorithms(s)
        .map_err(|_| {
            format!(
                "unknown algorithm '{}' (expected one of {})",
                cut(s),
                frta::lab::paper::ALGORITHMS.join(", ")
            )
        })
        .map(|mut v| v.remove(0))
}

/// An output folder: not empty.
pub fn out_dir(s: &str) -> Result<PathBuf, String> {
    if s.trim().is_empty() {
        Err("an empty path; name a folder".into())
    } else {
        Ok(PathBuf::from(s))
    }
}

/// A number that `ok` accepts, else an error saying it is not `what`.
fn number(s: &str, ok: fn(f64) -> bool, what: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if ok(v) => Ok(v),
        _ => Err(format!("'{}' is not {what}", cut(s))),
    }
}

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    number(s, |v| v.is_finite() && v > 0.0, "a finite number > 0")
}

/// A distance in pixels: finite and >= 0.
pub fn distance(s: &str) -> Result<f64, String> {
    number(s, |v| v.is_finite() && v >= 0.0, "a distance >= 0")
}

/// A probability in [0, 1).
pub fn probability(s: &str) -> Result<f64, String> {
    number(s, |v| (0.0..1.0).contains(&v), "a probability in [0, 1)")
}

/// A task density: tasks per square pixel, in (0, 1].
pub fn density(s: &str) -> Result<f64, String> {
    number(
        s,
        |v| v.is_finite() && v > 0.0 && v <= 1.0,
        "a density in (0, 1] tasks per square pixel",
    )
}

/// The arguments that split a study's work, the same in every study example: its worker
/// threads and the shard it runs (flattened into each example's own arguments).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct Split {
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = threads)]
    pub threads: Option<usize>,
    /// Run only shard I (from 0) of N of the study's rows; `merge` rebuilds the files.
    #[arg(long, value_parser = shard, value_name = "I/N")]
    pub shard: Option<Shard>,
}
