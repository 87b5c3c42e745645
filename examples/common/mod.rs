//! What the examples share: argument limits and parsers, output folders checked before any
//! work, progress, and the files every experiment writes.
#![allow(dead_code, unreachable_pub)]

use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

/// The most runs per configuration an example accepts: the library's.
pub const MAX_RUNS: u64 = frta::sim::MAX_RUNS;

/// The master seed of every experiment unless `--seed` says otherwise (the paper's DOI
/// number): the library's, which the Python package uses too.
pub const DEFAULT_SEED: u64 = frta::lab::paper::DEFAULT_SEED;

/// The exit status of an example's `run`: success, or its error on one line (`NAME: ...`)
/// and status 1.
pub fn exit(name: &str, result: Result<(), String>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: {e}");
            std::process::ExitCode::from(1)
        }
    }
}

mod args;
// Each example uses some of them.
#[allow(unused_imports)]
pub use args::{
    Split, algorithm, density, distance, out_dir, positive, probability, runs, shard, threads,
};

/// Text cut to 60 characters with an ellipsis, for messages.
pub fn cut(s: &str) -> String {
    match s.char_indices().nth(60) {
        Some((at, _)) => format!("{}…", &s[..at]),
        None => s.to_owned(),
    }
}

/// `s` with every character but letters, digits, `-` and `_` replaced by `_` (a file name).
pub fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Creates `dir` and proves it writable, before any work, naming it in the error.
pub fn prepare_out(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create the output folder {}: {e}", dir.display()))?;
    let probe = dir.join(".frta-write-test");
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| format!("cannot write in the output folder {}: {e}", dir.display()))
}

/// Writes `name` in `dir`, naming the file in the error.
pub fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> Result<(), String> {
    let path = dir.join(name);
    std::fs::write(&path, contents).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Runs `work` with a progress callback: a bar on a terminal once the work has taken a
/// second, else a line every tenth (after the first second) on standard error; the bar's
/// length is the total the callback is given.
pub fn with_progress<R>(what: &str, work: impl FnOnce(&(dyn Fn(usize, usize) + Sync)) -> R) -> R {
    let started = Instant::now();
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::hidden();
        if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {what} ({{eta}} left)"
        )) {
            bar.set_style(style.progress_chars("=> "));
        }
        let shown = std::sync::atomic::AtomicBool::new(false);
        let r = work(&|done, total| {
            bar.set_length(total as u64);
            if !shown.load(std::sync::atomic::Ordering::Relaxed)
                && started.elapsed().as_secs_f64() > 1.0
            {
                shown.store(true, std::sync::atomic::Ordering::Relaxed);
                bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            }
            bar.set_position(done as u64);
        });
        bar.finish_and_clear();
        r
    } else {
        work(&|done, total| {
            let step = (total / 10).max(1);
            if (done % step == 0 || done == total) && started.elapsed().as_secs_f64() > 1.0 {
                eprintln!("progress: {done}/{total} {what}");
            }
        })
    }
}

pub mod outputs;
pub mod shards;

/// Parses the command line: `--help` and `--version` print and exit 0; a bad flag prints one
/// line naming it (`NAME: error: ...`) and exits 1.
pub fn parse_args<T: clap::Parser>(name: &str) -> T {
    match T::try_parse() {
        Ok(a) => a,
        Err(e) => {
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) {
                let _ = e.print();
                std::process::exit(0);
            }
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("bad arguments");
            eprintln!("{name}: {} (see --help)", cut_long(first));
            std::process::exit(1);
        }
    }
}

/// A message line cut to 200 characters with an ellipsis.
fn cut_long(s: &str) -> String {
    match s.char_indices().nth(200) {
        Some((at, _)) => format!("{}…", &s[..at]),
        None => s.to_owned(),
    }
}
pub mod comparison;
pub mod robustness;
pub mod rows;
pub mod sensitivity;
