"""Two builds of ``bench_stages`` against each other on one stage: paired ratios from alternating runs.

The shared host's speed drifts by up to ~1.6x within minutes, so "before" and "after" timings taken a few
minutes apart do not compare. This script runs the two binaries alternately, ``--pairs`` times, each with
``--only STAGE --repeats R``, reads the stage's median and minimum from each run, and prints the median of
the medians, the minimum of the minima and the median (and quartiles) of the paired ratios B / A. Build the
"before" binary in a worktree of the old commit (or copy ``build/.../bench_stages`` aside before a change).

    .venv/bin/python benchmarks/ab_stages.py OLD/bench_stages NEW/bench_stages --stage "whole CPI" [--pairs 14]

Exit status 2 on bad arguments (a missing binary, a stage no run printed).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
from pathlib import Path


def _run(binary: str, stage: str, repeats: int) -> tuple[float, float]:
    """(median us, minimum us) of the first output line whose stage name contains ``stage``."""
    out = subprocess.run([binary, "--repeats", str(repeats), "--only", stage], capture_output=True, text=True,
                         check=True, timeout=600).stdout
    for line in out.splitlines():
        if stage in line:
            fields = line.split()
            try:  # ... <us / call> <min us> <calls> <us per CPI>
                return float(fields[-4]), float(fields[-3])
            except (IndexError, ValueError):
                continue
    raise LookupError(stage)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("a", help="bench_stages binary A (before)")
    p.add_argument("b", help="bench_stages binary B (after)")
    p.add_argument("--stage", required=True, help='text of the stage line, e.g. "whole CPI", "cancellation"')
    p.add_argument("--pairs", type=int, default=14, help="alternating runs of A then B (default 14)")
    p.add_argument("--repeats", type=int, default=61, help="bench_stages --repeats per run (default 61)")
    args = p.parse_args(argv)
    for name in (args.a, args.b):
        if not Path(name).is_file():
            p.error(f"{name}: no such binary")
    if not 2 <= args.pairs <= 1000 or not 1 <= args.repeats <= 100000:
        p.error("--pairs: expected 2 .. 1000; --repeats: expected 1 .. 100000")
    runs: dict[str, list[tuple[float, float]]] = {"A": [], "B": []}
    try:
        for _ in range(args.pairs):
            runs["A"].append(_run(args.a, args.stage, args.repeats))
            runs["B"].append(_run(args.b, args.stage, args.repeats))
    except LookupError:
        p.error(f"--stage: no line of bench_stages --only {args.stage!r} names that stage")
    for key, name in (("A", args.a), ("B", args.b)):
        r = runs[key]
        print(f"{key} ({name}): median of medians {statistics.median(m for m, _ in r):.1f} us, "
              f"min of mins {min(x for _, x in r):.1f} us")
    ratios = [b[0] / a[0] for a, b in zip(runs["A"], runs["B"])]
    q1, _, q3 = statistics.quantiles(ratios, n=4)
    print(f"paired B / A ({args.stage}, {args.pairs} pairs): median {statistics.median(ratios):.3f} "
          f"(quartiles {q1:.3f}, {q3:.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
