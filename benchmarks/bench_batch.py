"""Throughput of ``Estimator.estimate_batch``: B Table-1 CPIs as one (B, M, K) array, 1 vs 2 threads.

Scenario: paper Table 1 (4 targets, M = 16, K = 25000, T = 1 ms, random phases), multi-beam 10 deg, default
options (the fast path). Every repeat simulates a fresh batch of B CPIs into one preallocated C-contiguous
(B, M, K) array (complex128, or complex64 with ``--dtype complex64``; simulation outside the timer), then
times, interleaved on that same batch:

* ``estimate_batch`` at n_threads = 1 and 2 (OpenMP over CPIs, GIL released), and
* a Python loop of one-by-one ``estimate()`` calls at n_threads = 1 (for context, and for the equality
  check).

One untimed warm-up call per configuration on the first batch; medians over ``--repeats``. Reported: CPIs
per second, the 2-thread speed-up, the real-time factor for a 1 ms CPI (CPIs/s / 1000: > 1 keeps up with a
continuous stream), the load average before and after (the machine is shared: another busy process costs
the 2-thread run most), the input size and the peak resident set size (``getrusage(RUSAGE_SELF).ru_maxrss``,
a high-water mark) before the batch array exists, after it is filled, and after the runs.

Acceptance (issue "Fast path"): speed-up 2 vs 1 thread >= 1.7; on every batch the results at 1 and 2
threads are identical and equal to the one-by-one ``estimate()`` results (dataclass equality: bit-identical
floats); every CPI finds all four targets within 0.2 deg and 10 m/s.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "experiments"))
import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import scenarios  # noqa: E402


def maxrss_mib() -> float:
    """Peak resident set size of this process so far [MiB] (Linux reports ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def loadavg() -> tuple[float, float, float]:
    return tuple(round(x, 2) for x in os.getloadavg())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--batch", type=int, default=32, help="CPIs per batch B (default 32)")
    p.add_argument("--repeats", type=int, default=5, help="timed batches (default 5, at least 3)")
    p.add_argument("--dtype", choices=("complex128", "complex64"), default="complex128",
                   help="dtype of the batch array (default complex128)")
    p.add_argument("--beam-spacing", type=float, default=10.0, help="multi-beam spacing [deg] (default 10)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--min-speedup", type=float, default=1.7, help="acceptance: 2-thread speed-up")
    p.add_argument("--theta-tol", type=float, default=0.2, help="detection tolerance on theta0 [deg]")
    p.add_argument("--v-tol", type=float, default=10.0, help="detection tolerance on v_r [m/s]")
    p.add_argument("--malloc-default", action="store_true",
                   help="keep glibc's dynamic mmap/trim thresholds (default: pinned, _common.pin_malloc)")
    p.add_argument("--out", type=Path, default=None,
                   help="JSON output (default results/bench_batch.json; complex64:"
                        " results/bench_batch_complex64.json)")
    args = p.parse_args(argv)
    if args.repeats < 3:
        p.error("--repeats: expected at least 3")
    if args.out is None:
        args.out = HERE / "results" / ("bench_batch.json" if args.dtype == "complex128"
                                       else f"bench_batch_{args.dtype}.json")

    malloc = "glibc default (dynamic)" if args.malloc_default else C.pin_malloc()
    ula, sampling = scenarios.reference_array()
    M, K = ula.n_sensors, sampling.n_snapshots
    B, P = args.batch, len(scenarios.TABLE1)
    dtype = np.dtype(args.dtype)
    est = {n: ds.Estimator(ula, sampling, beam_spacing_deg=args.beam_spacing, n_threads=n) for n in (1, 2)}
    configs = {
        "estimate_batch 1 thread": lambda X: est[1].estimate_batch(X, P),
        "estimate_batch 2 threads": lambda X: est[2].estimate_batch(X, P),
        "estimate() loop 1 thread": lambda X: [est[1].estimate(x, P) for x in X],
    }
    env = C.environment("1 and 2", malloc=malloc)
    load_before = loadavg()
    print(f"bench_batch: {B} Table-1 CPIs per batch (M = {M}, K = {K}, {P} targets), {args.dtype}, multi-beam"
          f" {args.beam_spacing:g} deg, default options, decimation D = {est[1].decimation}")
    C.print_environment(env)

    rng = np.random.default_rng(args.seed)
    rss = {"start_mib": maxrss_mib()}
    X = np.empty((B, M, K), dtype=dtype)
    input_mib = X.nbytes / 2**20

    times = {k: [] for k in configs}
    meter = C.CpuMeter()
    identical_threads, identical_single, n_complete, n_cpi = [], [], 0, 0
    worst = [0.0, 0.0]
    t_loop = time.perf_counter()
    for rep in range(args.repeats + 1):  # rep 0: warm-up
        truths = []
        for b in range(B):  # fresh batch, outside the timer
            truth = scenarios.table1(rng=rng)
            X[b] = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=C.new_seed(rng))
            truths.append(truth)
        if rep == 0:
            rss["batch_filled_mib"] = maxrss_mib()
        out = {}
        for name, f in configs.items():
            with meter.section(name if rep > 0 else "warm-up"):
                t0 = time.perf_counter()
                out[name] = f(X)
                dt = time.perf_counter() - t0
            if rep > 0:
                times[name].append(dt)
            if rep == 0:
                rss[f"after_{name.replace(' ', '_').replace('()', '')}_mib"] = maxrss_mib()
        if rep == 0:
            continue
        r1, r2 = out["estimate_batch 1 thread"], out["estimate_batch 2 threads"]
        rs = out["estimate() loop 1 thread"]
        identical_threads.append(len(r1) == len(r2) == B and all(a == b for a, b in zip(r1, r2)))
        identical_single.append(len(rs) == B and all(a == b for a, b in zip(r1, rs)))
        for truth, r in zip(truths, r1):
            e = C.matched_errors(truth, r.targets)
            th, vv = [abs(x["theta0_deg"]) for x in e], [abs(x["v_r"]) for x in e]
            n_complete += all(a <= args.theta_tol and b <= args.v_tol for a, b in zip(th, vv))
            n_cpi += 1
            worst = [max(worst[0], *th), max(worst[1], *vv)]
    wall = time.perf_counter() - t_loop
    rss["end_mib"] = maxrss_mib()
    load_after = loadavg()

    med = {k: float(np.median(v)) for k, v in times.items()}
    cpu = meter.summary()
    rate = {k: B / v for k, v in med.items()}
    print(f"{args.repeats} timed batches of B = {B} (interleaved; medians); input {input_mib:.1f} MiB"
          f" ({args.dtype}, {X.nbytes / B / 2**20:.2f} MiB per CPI)")
    hdr = (f"{'configuration':<26} {'median s':>9} {'min s':>8} {'max s':>8} {'ms/CPI':>7} {'CPIs/s':>8}"
           f" {'real-time x':>11} {'own cores':>9} {'others':>6}")
    print(hdr)
    print("-" * len(hdr))
    for k, v in times.items():
        print(f"{k:<26} {med[k]:9.3f} {min(v):8.3f} {max(v):8.3f} {med[k] / B * 1e3:7.2f} {rate[k]:8.1f}"
              f" {rate[k] / 1000:11.3f} {cpu[k]['own_cores']:9.2f} {cpu[k]['other_cores']:6.2f}")
    print("real-time x = CPIs/s / 1000 (a CPI is 1 ms of data; > 1 keeps up with a continuous stream)")
    print("own cores = this process's CPU time / wall time during the timed calls; others = busy time of all"
          " other processes / wall time (from /proc/stat): the load they put on the 2 cores meanwhile")
    speedup = med["estimate_batch 1 thread"] / med["estimate_batch 2 threads"]
    per_rep = [a / b for a, b in zip(times["estimate_batch 1 thread"], times["estimate_batch 2 threads"])]
    print(f"speed-up estimate_batch 2 vs 1 thread: {speedup:.2f} (median times; per repeat"
          f" {', '.join(f'{x:.2f}' for x in per_rep)})")
    loop_ratio = med["estimate() loop 1 thread"] / med["estimate_batch 1 thread"]
    print(f"estimate() loop / estimate_batch, 1 thread: {loop_ratio:.3f}")
    print(f"load average (1, 5, 15 min): before {load_before}, after {load_after} (2 logical cores)")
    print(f"peak RSS (ru_maxrss) [MiB]: start {rss['start_mib']:.1f}, batch filled"
          f" {rss['batch_filled_mib']:.1f} (+{rss['batch_filled_mib'] - rss['start_mib']:.1f}; input"
          f" {input_mib:.1f}), after first estimate_batch 1 thread"
          f" {rss['after_estimate_batch_1_thread_mib']:.1f}, 2 threads"
          f" {rss['after_estimate_batch_2_threads_mib']:.1f}, end {rss['end_mib']:.1f}"
          f" (+{rss['end_mib'] - rss['batch_filled_mib']:.1f} over the filled batch)")
    print(f"loop wall time {wall:.1f} s (simulation included)\n")

    checks = C.Checks()
    checks.add(f"speed-up estimate_batch 2 vs 1 thread >= {args.min_speedup:g}", speedup >= args.min_speedup,
               f"{speedup:.2f}; load {load_before[0]:.2f} before, {load_after[0]:.2f} after; other processes"
               f" {cpu['estimate_batch 2 threads']['other_cores']:.2f} cores busy during the 2-thread calls")
    checks.add("estimate_batch results identical at 1 and 2 threads", all(identical_threads),
               f"{sum(identical_threads)}/{len(identical_threads)} batches")
    checks.add("estimate_batch results equal one-by-one estimate()", all(identical_single),
               f"{sum(identical_single)}/{len(identical_single)} batches")
    checks.add(f"every CPI: all {P} targets within {args.theta_tol:g} deg and {args.v_tol:g} m/s",
               n_complete == n_cpi, f"{n_complete}/{n_cpi} CPIs; worst |dtheta| {worst[0]:.4f} deg, worst"
                                    f" |dv_r| {worst[1]:.3f} m/s")
    rc = checks.report()
    C.write_json(args.out, {
        "name": "bench_batch",
        "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
        "environment": env, "decimation": est[1].decimation, "loadavg_before": load_before,
        "loadavg_after": load_after, "input_mib": input_mib, "maxrss_mib": rss,
        "times_s": times, "median_s": med, "cpu": cpu, "cpis_per_s": rate,
        "real_time_factor": {k: v / 1000 for k, v in rate.items()}, "speedup_2_vs_1": speedup,
        "speedup_per_repeat": per_rep, "identical_threads": identical_threads,
        "identical_one_by_one": identical_single, "detection": {"complete": n_complete, "cpis": n_cpi,
                                                                 "worst_abs_dtheta_deg": worst[0],
                                                                 "worst_abs_dv_r": worst[1]},
        "checks": checks.items, "passed": checks.passed,
    })
    return rc


if __name__ == "__main__":
    sys.exit(main())
