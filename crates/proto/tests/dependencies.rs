//! This crate's promise, checked on what it is built from: its normal dependencies (every
//! crate it pulls in to build, dev-dependencies aside) hold no networking, no runtime, no
//! process or signal handling and no operating-system randomness. It reads `cargo metadata`
//! (the resolved graph, for the features this build resolves) and fails naming any such
//! crate and the path by which it comes in.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// Crates whose presence means I/O below the protocol, with why.
const BANNED: &[(&str, &str)] = &[
    ("zenoh", "a network transport"),
    ("tokio", "an async runtime with sockets and timers"),
    ("async-std", "an async runtime"),
    ("mio", "sockets and polling"),
    ("socket2", "sockets"),
    ("openraft", "a consensus engine with its own runtime"),
    ("signal-hook", "process signals"),
    ("nix", "system calls"),
    ("getrandom", "the operating system's randomness"),
    ("quinn", "a network transport"),
    ("rustls", "a TLS stack"),
];

/// The packages reachable from `root` through normal dependencies, each with the path by
/// which it is first reached.
fn normal_closure(meta: &serde_json::Value, root: &str) -> BTreeMap<String, Vec<String>> {
    let nodes = meta["resolve"]["nodes"]
        .as_array()
        .expect("a resolved graph");
    let by_id: BTreeMap<&str, &serde_json::Value> = nodes
        .iter()
        .map(|n| (n["id"].as_str().expect("an id"), n))
        .collect();
    let name_of = |id: &str| -> String {
        meta["packages"]
            .as_array()
            .expect("packages")
            .iter()
            .find(|p| p["id"] == id)
            .and_then(|p| p["name"].as_str())
            .unwrap_or(id)
            .to_owned()
    };
    let mut paths: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut seen = BTreeSet::new();
    let mut stack = vec![(root.to_owned(), vec![name_of(root)])];
    while let Some((id, path)) = stack.pop() {
        if !seen.insert(id.clone()) {
            continue;
        }
        paths.entry(name_of(&id)).or_insert_with(|| path.clone());
        for dep in by_id[id.as_str()]["deps"].as_array().into_iter().flatten() {
            let normal = dep["dep_kinds"]
                .as_array()
                .into_iter()
                .flatten()
                .any(|k| k["kind"].is_null());
            if normal {
                let next = dep["pkg"].as_str().expect("a package id").to_owned();
                let mut p = path.clone();
                p.push(name_of(&next));
                stack.push((next, p));
            }
        }
    }
    paths
}

/// The crates of `closure` on the banned list, each as `name (why): a -> b -> name`.
fn banned_in(closure: &BTreeMap<String, Vec<String>>) -> Vec<String> {
    BANNED
        .iter()
        .filter_map(|(name, why)| {
            closure
                .get(*name)
                .map(|path| format!("{name} ({why}): {}", path.join(" -> ")))
        })
        .collect()
}

/// The host's target triple (`rustc -vV`), so that the graph is this platform's: the
/// packages of other platforms are never downloaded, and the test runs offline.
fn host() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(rustc)
        .arg("-vV")
        .output()
        .expect("rustc -vV runs");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .expect("rustc names its host")
        .to_owned()
}

fn metadata() -> serde_json::Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let host = host();
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--offline"])
        .args(["--filter-platform", &host, "--manifest-path", manifest])
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("cargo metadata's JSON")
}

fn package_id(meta: &serde_json::Value, name: &str) -> String {
    meta["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .find(|p| p["name"] == name)
        .and_then(|p| p["id"].as_str())
        .expect("the package in the workspace")
        .to_owned()
}

#[test]
fn the_protocol_pulls_in_no_io() {
    let meta = metadata();
    let closure = normal_closure(&meta, &package_id(&meta, "frta-proto"));
    assert!(
        closure.contains_key("frta-sim"),
        "the closure is read: {closure:?}"
    );
    let banned = banned_in(&closure);
    assert!(
        banned.is_empty(),
        "frta-proto's dependencies reach I/O:\n{}",
        banned.join("\n")
    );
}

/// The check has teeth: the networked crate's own closure is refused, naming zenoh and the
/// runtime.
#[test]
fn the_check_refuses_the_networked_crate() {
    let meta = metadata();
    let closure = normal_closure(&meta, &package_id(&meta, "frta-net"));
    let banned = banned_in(&closure);
    for name in ["zenoh", "tokio", "openraft", "signal-hook", "getrandom"] {
        assert!(
            banned.iter().any(|b| b.starts_with(name)),
            "{name} not found in frta-net's closure: {banned:?}"
        );
    }
}
