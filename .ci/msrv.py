#!/usr/bin/env python3
"""The workspace's rust-version is true: at least the highest rust-version of any package in
its dependency graph (every feature, every platform), and the same for every member.

usage: python3 .ci/msrv.py   (from the checkout; runs `cargo metadata`)
Exit 1, naming the packages, when a dependency needs a newer Rust than the workspace states."""
import json
import subprocess
import sys


def version(v):
    parts = [int(p) for p in v.split(".")]
    return tuple(parts + [0] * (3 - len(parts)))


meta = json.loads(
    subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--all-features", "--locked"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
)
members = set(meta["workspace_members"])
reachable = {node["id"] for node in meta["resolve"]["nodes"]}
packages = [p for p in meta["packages"] if p["id"] in reachable]
stated = {p["name"]: p.get("rust_version") for p in packages if p["id"] in members}
missing = sorted(n for n, v in stated.items() if not v)
if missing:
    sys.exit(f"msrv: members without rust-version: {', '.join(missing)}")
workspace = min(version(v) for v in stated.values())
if len({version(v) for v in stated.values()}) != 1:
    sys.exit(f"msrv: members state different rust-versions: {stated}")
needs = sorted(
    ((version(p["rust_version"]), p["name"], p["version"])
     for p in packages
     if p["id"] not in members and p.get("rust_version")),
    reverse=True,
)
too_new = [n for n in needs if n[0] > workspace]
fmt = lambda v: ".".join(map(str, v))
if too_new:
    listed = ", ".join(f"{n} {v} (rust {fmt(r)})" for r, n, v in too_new[:10])
    sys.exit(f"msrv: the workspace states rust {fmt(workspace)} but {listed} need more")
highest = needs[0] if needs else ((0, 0, 0), "none", "")
print(
    f"msrv: rust-version {fmt(workspace)} for all {len(stated)} members; the highest a "
    f"dependency needs is {fmt(highest[0])} ({highest[1]} {highest[2]}; "
    f"{len(needs)} of {len(packages) - len(stated)} dependencies state one)"
)
