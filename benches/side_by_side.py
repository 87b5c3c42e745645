#!/usr/bin/env python3
"""CPU time of reproduce_paper binaries run side by side: each binary in turn, ROUNDS rounds,
the median CPU (user + system) of each and its ratio to the first's.

    python3 benches/side_by_side.py [--rounds 3] NAME=BINARY[,ARG...] NAME=BINARY[,ARG...] ...

Each binary runs as `BINARY --out <temporary folder> ARG...` (the full reproduction by default),
its output discarded. The binaries alternate (A B C A B C ...), so that a slow spell of the
machine falls on all of them alike.
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile


def cpu_of(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("runs", nargs="+", help="NAME=BINARY[,ARG...]")
    args = ap.parse_args()
    runs = []
    for spec in args.runs:
        name, _, rest = spec.partition("=")
        parts = rest.split(",")
        if not name or not parts[0] or not os.access(parts[0], os.X_OK):
            sys.exit(f"not NAME=BINARY[,ARG...] with an executable binary: {spec}")
        runs.append((name, parts[0], parts[1:]))
    cpu = {name: [] for name, _, _ in runs}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for name, binary, extra in runs:
                t = cpu_of([binary, "--out", os.path.join(tmp, name)] + extra)
                cpu[name].append(t)
                print(f"round {r + 1}: {name} {t:.2f} s CPU", file=sys.stderr)
    base = statistics.median(cpu[runs[0][0]])
    print(f"| binary | CPU per run, s | median | ratio to {runs[0][0]} |")
    print("|---|---|---|---|")
    for name, _, _ in runs:
        med = statistics.median(cpu[name])
        each = ", ".join(f"{t:.2f}" for t in cpu[name])
        print(f"| {name} | {each} | {med:.2f} | {med / base:.3f} |")


if __name__ == "__main__":
    main()
