#!/usr/bin/env python3
"""Cycles of `crate::` imports among the top-level modules of each crate.

    python3 .ci/import_cycles.py [CRATE_SRC ...]   (default: crates/*/src)

A module's file (or folder) uses another when it names `crate::other...`, directly or
through a name the crate root re-exports (`pub use other::{Name}` in lib.rs). Prints every
cycle found and exits 1 if there is one. Test modules count too: a test that imports its
caller closes a circle as well as library code does.
"""

import pathlib
import re
import sys

USE_BLOCK = re.compile(r"\buse\s+crate::(\{[^;]*\}|[^;]*);", re.S)
PATH = re.compile(r"\bcrate::([a-z_][a-z0-9_]*)")
REEXPORT = re.compile(r"pub\s+use\s+([a-z_][a-z0-9_]*)::(\{[^;]*\}|[A-Za-z0-9_]+)\s*;", re.S)
NAME = re.compile(r"\b([A-Za-z_][A-Za-z0-9_]*)\b")


def top_modules(src):
    mods = {}
    for f in sorted(src.rglob("*.rs")):
        rel = f.relative_to(src).parts
        if rel == ("lib.rs",) or rel == ("main.rs",):
            continue
        name = rel[0][:-3] if len(rel) == 1 else rel[0]
        mods.setdefault(name, []).append(f)
    return mods


def reexports(src):
    lib = src / "lib.rs"
    names = {}
    if lib.exists():
        for m in REEXPORT.finditer(lib.read_text()):
            for n in NAME.findall(m.group(2)):
                names.setdefault(n, m.group(1))
    return names


def strip_comments(text):
    return re.sub(r"//[^\n]*", "", text)


def edges(src):
    mods = top_modules(src)
    names = reexports(src)
    out = {m: set() for m in mods}
    for m, files in mods.items():
        for f in files:
            text = strip_comments(f.read_text())
            targets = set(PATH.findall(text))
            for block in USE_BLOCK.finditer(text):
                body = block.group(1)
                # `use crate::{A, b::C}`: the first segment of each item.
                for item in re.split(r"[,{}]", body):
                    item = item.strip()
                    if not item:
                        continue
                    first = item.split("::")[0].strip()
                    targets.add(first)
            for t in targets:
                t = names.get(t, t)
                if t in mods and t != m:
                    out[m].add(t)
    return out


def cycles(graph):
    found, seen = [], set()
    for start in sorted(graph):
        stack = [(start, [start])]
        while stack:
            node, path = stack.pop()
            for nxt in sorted(graph[node]):
                if nxt == start:
                    cyc = path[:]
                    key = frozenset(cyc)
                    if key not in seen:
                        seen.add(key)
                        found.append(cyc + [start])
                elif nxt not in path and nxt > start:
                    stack.append((nxt, path + [nxt]))
    return found


def main():
    roots = [pathlib.Path(a) for a in sys.argv[1:]] or sorted(pathlib.Path("crates").glob("*/src"))
    bad = False
    for src in roots:
        for cyc in cycles(edges(src)):
            bad = True
            print(f"{src}: {' -> '.join(cyc)}")
    if not bad:
        print(f"no import cycle among the modules of {len(roots)} crates")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
