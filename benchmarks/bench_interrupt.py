"""Cost of the Ctrl-C polling (dsrsic/detail/interrupt.hpp) on the Table-1 CPI and on a direct 4-D search.

The library polls an interrupt hook at its outer loop boundaries; with the Python hook installed each poll
reads a steady clock and calls the hook (which runs the pending signal handlers with the GIL) at most every
20 ms per thread. This script times the same calls with the hook installed (the default) and removed
(``_core._set_interrupt_polling(False)``: every poll is then one atomic load), interleaved repeat by
repeat so that load changes hit both alike, and prints the median times and their ratio.

    .venv/bin/python benchmarks/bench_interrupt.py [--repeats 40]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import dsrsic_cpp as ds
from dsrsic_cpp import _core, scenarios


def _median_ratio(calls, repeats):
    times = {name: [] for name in calls}
    for _ in range(repeats):
        for name, (polling, fn) in calls.items():
            _core._set_interrupt_polling(polling)
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    _core._set_interrupt_polling(True)
    return {name: float(np.median(v)) for name, v in times.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=40)
    args = ap.parse_args()
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(1)
    X = ds.simulate(ula, sampling, scenarios.table1(rng=rng), noise_power=1.0, seed=2)
    est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=1)
    est.estimate(X, 4)
    grid = ds.SearchGrid(ds.Grid(-30, 30, 61), ds.Grid(-0.5, 0.5, 3), ds.Grid(-2000, 2000, 81), ds.Grid(-100, 100, 3))
    d4 = ds.Estimator(ula, sampling, grid, search="direct4d", n_threads=1, refine=False)
    d4.estimate(X, 1)
    rows = [("Table-1 CPI, 4 targets, 1 thread", 4, est, args.repeats),
            ("direct 4-D search, 44k points, 1 target", 1, d4, max(5, args.repeats // 4))]
    print(f"{'call':<42} {'hook on ms':>11} {'hook off ms':>12} {'on/off':>7}")
    for label, n, e, reps in rows:
        med = _median_ratio({"on": (True, lambda: e.estimate(X, n)), "off": (False, lambda: e.estimate(X, n))}, reps)
        print(f"{label:<42} {1e3 * med['on']:11.3f} {1e3 * med['off']:12.3f} {med['on'] / med['off']:7.3f}")


if __name__ == "__main__":
    main()
