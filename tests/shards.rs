//! The shard files and their merge (`frta::lab::study::shards`), on a shortened
//! `reproduce_paper`: 1, 2, 3 and 7 shards merge into the unsharded report; missing,
//! duplicated and foreign shards are refused with errors that name them.

#[path = "../examples/common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};

use frta::lab::{paper, study};
use frta::sim::{Experiment, ExperimentReport, Shard};

fn experiment(seed: u64) -> Experiment {
    paper::experiment(
        &[1, 2],
        &["static", "dynamic"],
        &paper::ALGORITHMS,
        3,
        seed,
        Some(2),
    )
    .expect("valid plan")
}

fn without_runtime(r: &ExperimentReport) -> String {
    let mut v: serde_json::Value = serde_json::from_str(&r.to_json()).expect("json");
    for c in v["results"].as_array_mut().expect("results") {
        c["metrics"]
            .as_object_mut()
            .expect("metrics")
            .remove("runtime_ms");
    }
    v.to_string()
}

/// A fresh folder under the target directory, for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("creates");
    dir
}

fn shards(exp: &Experiment, n: u32, root: &Path) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let dir = root.join(format!("s{i}"));
            common::prepare_out(&dir).expect("writable");
            let shard = Shard::new(i, n).expect("valid");
            study::shards::run_shard(
                exp,
                shard,
                "reproduce_paper",
                serde_json::json!({}),
                &dir,
                &|_, _| {},
            )
            .expect("runs");
            dir
        })
        .collect()
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    let exp = experiment(7);
    let whole = without_runtime(&exp.run(&|_, _| {}).expect("runs"));
    for n in [1u32, 2, 3, 7] {
        let root = scratch(&format!("merge-{n}"));
        let dirs = shards(&exp, n, &root);
        let (merged, manifest) = study::shards::merge(&dirs).expect("merges");
        assert_eq!(manifest.shard.count, n);
        assert_eq!(without_runtime(&merged), whole, "{n} shards");
    }
}

#[test]
fn missing_duplicate_and_foreign_shards_are_refused() {
    let root = scratch("merge-refusals");
    let exp = experiment(7);
    let dirs = shards(&exp, 3, &root);
    let err = |d: &[PathBuf]| study::shards::merge(d).expect_err("refused").to_string();
    let e = err(&dirs[..2]);
    assert!(e.contains("missing shard(s) 2/3"), "{e}");
    let e = err(&[
        dirs[0].clone(),
        dirs[1].clone(),
        dirs[2].clone(),
        dirs[1].clone(),
    ]);
    assert!(e.contains("shard 1/3 appears twice"), "{e}");
    // A shard of another seed.
    let other = shards(&experiment(8), 3, &root.join("other"));
    let e = err(&[dirs[0].clone(), dirs[1].clone(), other[2].clone()]);
    assert!(e.contains("seed 8 against 7"), "{e}");
    // A shard of another crate version.
    let m = other[2].join("manifest-2-of-3.json");
    let text = std::fs::read_to_string(dirs[2].join("manifest-2-of-3.json")).expect("reads");
    let text = text.replace(env!("CARGO_PKG_VERSION"), "9.9.9");
    std::fs::write(&m, text).expect("writes");
    std::fs::copy(
        dirs[2].join("runs-2-of-3.jsonl"),
        other[2].join("runs-2-of-3.jsonl"),
    )
    .expect("copies");
    let e = err(&[dirs[0].clone(), dirs[1].clone(), other[2].clone()]);
    assert!(e.contains("crate version 9.9.9"), "{e}");
    // A truncated runs file.
    let runs = dirs[1].join("runs-1-of-3.jsonl");
    let text = std::fs::read_to_string(&runs).expect("reads");
    let cut: String = text.lines().skip(1).map(|l| format!("{l}\n")).collect();
    std::fs::write(&runs, cut).expect("writes");
    let e = err(&dirs);
    assert!(
        e.contains("runs-1-of-3.jsonl") && e.contains("rerun shard 1/3"),
        "{e}"
    );
    // No manifest at all.
    let e = err(&[root.join("other")]);
    assert!(e.contains("no shard manifest"), "{e}");
}
