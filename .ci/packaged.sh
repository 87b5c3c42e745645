#!/usr/bin/env bash
# The crates as the registry will hold them: `cargo package --workspace`, then every .crate
# unpacked into a workspace of its own, the crates resolving one another through [patch.crates-io] (nothing is on the registry
# yet), and each crate's own tests run from there. Left out of the packages, so not run here:
# the allocation-counting tests (crates/{fuzzy,alloc,sim}/tests/no_alloc.rs, which need the
# unpublished frta-testkit) and tests/fresh_crate.rs (which builds the workspace's other
# packages from this checkout). The unpacked workspace shares the checkout's target folder and
# profiles, so no dependency is built again.
#
# `--verify` (or FRTA_PACKAGE_VERIFY=1) also lets `cargo package` build each package from its
# .crate with all its features, as it does by default. CI leaves that to the unpacked build,
# which compiles every packaged crate from the same files (and its tests, examples and doc
# tests besides) against the dependencies the test step built: the verification's own build
# (zenoh among them, with the features of one package alone) costs about 2 min more.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

verify=--no-verify
if [ "${1:-}" = --verify ] || [ "${FRTA_PACKAGE_VERIFY:-0}" = 1 ]; then
    verify=--all-features
fi
rm -f target/package/*.crate
cargo package --workspace --locked "$verify"
out=target/packaged
rm -rf "$out"
mkdir -p "$out"
members=""
patches=""
echo "package sizes (.crate, compressed):"
for f in target/package/*.crate; do
    dir=$(basename "$f" .crate)
    name=${dir%-*}
    printf '  %-16s %8d bytes, %3d files\n' "$name" "$(stat -c %s "$f")" "$(tar tzf "$f" | wc -l)"
    case "$name" in frta-testkit|frta-py) continue ;; esac   # publish = false: not packages of the registry
    # --touch: a .crate stores one fixed time for every file, which would let cargo take an
    # earlier unpacking's build (in the shared target folder) for this one.
    tar xzf "$f" --touch -C "$out"
    members="$members    \"$dir\",
"
    patches="$patches$name = { path = \"$dir\" }
"
done
cat > "$out/Cargo.toml" <<TOML
# Made by .ci/packaged.sh: the unpacked .crate files as one workspace.
[workspace]
resolver = "3"
members = [
$members]

[patch.crates-io]
$patches
[profile.dev]
opt-level = 1
debug = "line-tables-only"

[profile.test]
opt-level = 1
TOML
cp Cargo.lock "$out/Cargo.lock"
# The network crate's long runs (every case of the team of processes, `lockstep_*` and
# `free_*`; the simulation test's searches; the TLS handshakes that must time out) are built
# here from the packaged files and run in the test step, from the same files: running them
# twice costs two minutes of CI.
CARGO_TARGET_DIR="$root/target" cargo test --manifest-path "$out/Cargo.toml" --workspace --all-features \
    -- --skip lockstep_ --skip free_ --skip every_schedule_holds \
    --skip every_state_of_a_small_team --skip only_a_peer_of_the_same_authority
