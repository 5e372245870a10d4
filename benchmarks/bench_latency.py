"""Latency of back-to-back ``Estimator.estimate`` calls on Table-1 CPIs, 1 vs 2 threads: mean, median, tail.

A live array delivers one CPI per millisecond; what matters beside the median is how often a call takes
much longer. This script makes ``--calls`` consecutive calls per configuration (n_threads = 1, then 2; one
untimed warm-up call each) on a ring of ``--ring`` simulated Table-1 CPIs larger than the last-level cache
(so that every call reads its CPI from memory), and prints per configuration the mean, median, 99th
percentile and largest call time and how many calls exceeded ``--slow-ms`` (default 3 ms, about twice a
normal call). The 2-thread run uses the estimator exactly as a user does: the team's locality probe and its
fallback (docs/algorithm.md section 7) act on their own; nothing is forced.

Typical use: on an idle machine, and with both threads pinned to one CPU (an oversubscribed machine, where
a 2-thread team cannot help and must not hurt):

    .venv/bin/python benchmarks/bench_latency.py [--calls 2000]
    taskset -c 0 .venv/bin/python benchmarks/bench_latency.py

Printed only (no acceptance): the issue asks for 2-thread speed, not for a latency bound.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "experiments"))
import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import scenarios  # noqa: E402


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--calls", type=int, default=2000, help="timed calls per configuration (default 2000)")
    p.add_argument("--ring", type=int, default=0,
                   help="distinct CPIs cycled through (default 0: enough for twice the last-level cache)")
    p.add_argument("--slow-ms", type=float, default=3.0, help="a call above this many ms counts as slow (3)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    args = p.parse_args(argv)
    if args.calls < 10:
        p.error(f"--calls: expected an integer >= 10, got {args.calls}")
    if args.ring < 0 or args.ring > 256:
        p.error(f"--ring: expected 0 (automatic) or an integer in [1, 256], got {args.ring}")
    if not args.slow_ms > 0:
        p.error(f"--slow-ms: expected a positive number of milliseconds, got {args.slow_ms}")
    return args


def main(argv=None) -> int:
    args = parse(argv)
    C.pin_malloc()
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(args.seed)
    cpi_bytes = ula.n_sensors * sampling.n_snapshots * 16
    ring = args.ring or max(2, -(-2 * C.last_level_cache_bytes() // cpi_bytes) + 1)
    cpis = [ds.simulate(ula, sampling, scenarios.table1(rng=rng), noise_power=1.0, seed=C.new_seed(rng))
            for _ in range(ring)]
    env = C.environment(0)
    C.print_environment(env)
    print(f"bench_latency: {args.calls} back-to-back calls per configuration, Table-1 CPIs (4 targets,"
          f" multi-beam 10 deg) from a ring of {ring} ({ring * cpi_bytes / 2**20:.0f} MiB)")
    print(f"{'configuration':<14} {'mean ms':>9} {'median ms':>10} {'p99 ms':>8} {'max ms':>8}"
          f" {'calls > ' + format(args.slow_ms, 'g') + ' ms':>16}")
    stats = {}
    for n in (1, 2):
        est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=n)
        est.estimate(cpis[0], n_targets=4)  # warm-up
        t = np.empty(args.calls)
        for i in range(args.calls):
            X = cpis[i % ring]
            t0 = time.perf_counter()
            est.estimate(X, n_targets=4)
            t[i] = time.perf_counter() - t0
        t *= 1e3
        stats[n] = t
        print(f"{str(n) + ' thread(s)':<14} {t.mean():9.3f} {np.median(t):10.3f} {np.percentile(t, 99):8.2f}"
              f" {t.max():8.2f} {int((t > args.slow_ms).sum()):16d}")
    print(f"2 threads / 1 thread: mean {stats[2].mean() / stats[1].mean():.3f},"
          f" median {np.median(stats[2]) / np.median(stats[1]):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
