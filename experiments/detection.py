"""Automatic target count (``n_targets=None``): correct-count rate on Table 1 and Exp. 2, false alarms on noise.

(a) Table 1 (four targets, random phases, multi-beam 10 deg): rate of CPIs with exactly 4 targets reported,
and of those whose 4 estimates also match the truth within 0.2 deg and 10 m/s. (b) Noise-only CPIs of the
reference array (M = 16, K = 25000), broadside sum: rate of CPIs with any target reported (the stopping rule
is designed for a per-CPI false-alarm probability ``false_alarm``, default 1e-3). (c) Exp. 2 off-grid
(``scenarios.exp2(snr, rng=rng, offgrid=True)``, broadside sum) versus SNR: rate of exactly 2 targets
reported, and of exactly 2 that also meet the paper criterion (|dtheta| <= 1 deg, |dv_r| <= 100 m/s).
CPIs are processed in batches by ``Estimator.estimate_batch`` (identical to ``estimate`` per CPI).

Acceptance (accuracy issue): (a) exactly 4 targets, all matched, in >= 99 % of trials; (b) any target reported
in <= 1 % of noise-only CPIs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import scenarios  # noqa: E402

HERE = Path(__file__).resolve().parent


def run_batched(est, ula, sampling, make_truth, n_trials, batch, rng, threads):
    """Simulate ``n_trials`` CPIs (truth from ``make_truth()``) and estimate them in batches; returns a list
    of (truth, seed, Result)."""
    out = []
    M, K = ula.n_sensors, sampling.n_snapshots
    buf = np.empty((batch, M, K), dtype=np.complex128)
    for start in range(0, n_trials, batch):
        n = min(batch, n_trials - start)
        truths, seeds = [], []
        for b in range(n):
            truth = make_truth()
            seed = C.new_seed(rng)
            buf[b] = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed, n_threads=threads)
            truths.append(truth)
            seeds.append(seed)
        res = est.estimate_batch(buf[:n], n_targets=None)
        out.extend(zip(truths, seeds, res))
    return out


def all_matched(truth, targets, th_tol, v_tol) -> bool:
    e = C.matched_errors(truth, targets)
    return all(abs(x["theta0_deg"]) <= th_tol and abs(x["v_r"]) <= v_tol for x in e)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--trials-table1", type=int, default=200, help="(a) Table 1 CPIs (default 200)")
    p.add_argument("--trials-noise", type=int, default=1000, help="(b) noise-only CPIs (default 1000)")
    p.add_argument("--trials-exp2", type=int, default=100, help="(c) Exp. 2 CPIs per SNR (default 100)")
    p.add_argument("--snr", type=float, nargs="+", default=[-25.0, -20.0, -15.0, -10.0, -5.0, 0.0],
                   help="(c) per-sensor SNRs [dB] (default -25 -20 -15 -10 -5 0)")
    p.add_argument("--batch", type=int, default=50, help="CPIs per estimate_batch call (default 50)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--snapshots", type=int, default=25000, help="K (default 25000)")
    p.add_argument("--threads", type=int, default=2, help="n_threads of estimate_batch and simulate (default 2)")
    p.add_argument("--accept-table1", type=float, default=0.99, help="(a) minimum correct-count rate")
    p.add_argument("--accept-fa", type=float, default=0.01, help="(b) maximum false-alarm rate")
    p.add_argument("--out", type=Path, default=HERE / "results" / "detection.json", help="JSON output")
    args = p.parse_args(argv)

    ula, sampling = scenarios.reference_array(args.snapshots)
    est_mb = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=args.threads)
    est_bs = ds.Estimator(ula, sampling, beam_spacing_deg=None, n_threads=args.threads)
    o = est_bs.options
    env = C.environment(args.threads)
    print(f"Automatic target count: K = {args.snapshots}, false_alarm = {o.false_alarm:g}, max_targets ="
          f" {o.max_targets}, refine={o.refine}, backfit_cycles={o.backfit_cycles}, decimation D ="
          f" {est_bs.decimation}; estimate_batch, {args.batch} CPIs per call")
    C.print_environment(env)
    rng = np.random.default_rng(args.seed)
    raw = {"table1": [], "noise": [], "exp2": []}
    wall = {}

    # (a) Table 1
    t0 = time.perf_counter()
    res_a = run_batched(est_mb, ula, sampling, lambda: scenarios.table1(rng=rng), args.trials_table1,
                        args.batch, rng, args.threads)
    wall["table1"] = time.perf_counter() - t0
    counts_a = np.array([len(r.targets) for _, _, r in res_a])
    ok_a = np.array([len(r.targets) == 4 and all_matched(t, r.targets, 0.2, 10.0) for t, _, r in res_a])
    for (t, s, r), ok in zip(res_a, ok_a):
        raw["table1"].append({"sim_seed": s, "n_reported": len(r.targets), "all_matched": bool(ok),
                              "estimates": [{p_: getattr(x, p_) for p_ in C.PARAMS} | {
                                  "detection_statistic": x.detection_statistic} for x in r.targets],
                              "threshold": r.threshold})
    a = {"trials": args.trials_table1, "count4_rate": float(np.mean(counts_a == 4)),
         "count4_matched_rate": float(np.mean(ok_a)),
         "count_histogram": {int(k): int(v) for k, v in zip(*np.unique(counts_a, return_counts=True))}}

    # (b) noise only
    t0 = time.perf_counter()
    res_b = run_batched(est_bs, ula, sampling, lambda: [], args.trials_noise, args.batch, rng, args.threads)
    wall["noise"] = time.perf_counter() - t0
    counts_b = np.array([len(r.targets) for _, _, r in res_b])
    for _, s, r in res_b:
        raw["noise"].append({"sim_seed": s, "n_reported": len(r.targets), "noise_power": r.noise_power,
                             "threshold": r.threshold,
                             "estimates": [{p_: getattr(x, p_) for p_ in C.PARAMS} | {
                                 "detection_statistic": x.detection_statistic} for x in r.targets]})
    b = {"trials": args.trials_noise, "false_alarm_rate": float(np.mean(counts_b > 0)),
         "count_histogram": {int(k): int(v) for k, v in zip(*np.unique(counts_b, return_counts=True))},
         "noise_power_mean": float(np.mean([r.noise_power for _, _, r in res_b])),
         "threshold_mean": float(np.mean([r.threshold for _, _, r in res_b]))}

    # (c) Exp. 2 versus SNR
    c = []
    t0 = time.perf_counter()
    for snr in args.snr:
        res_c = run_batched(est_bs, ula, sampling, lambda: scenarios.exp2(snr, rng=rng, offgrid=True),
                            args.trials_exp2, args.batch, rng, args.threads)
        counts = np.array([len(r.targets) for _, _, r in res_c])
        ok = np.array([len(r.targets) == 2 and all_matched(t, r.targets, 1.0, 100.0) for t, _, r in res_c])
        for (t, s, r), k in zip(res_c, ok):
            raw["exp2"].append({"snr_db": snr, "sim_seed": s, "n_reported": len(r.targets), "success": bool(k),
                                "estimates": [{p_: getattr(x, p_) for p_ in C.PARAMS} | {
                                    "detection_statistic": x.detection_statistic} for x in r.targets]})
        c.append({"snr_db": snr, "count2_rate": float(np.mean(counts == 2)),
                  "count2_success_rate": float(np.mean(ok)), "under_rate": float(np.mean(counts < 2)),
                  "over_rate": float(np.mean(counts > 2)),
                  "count_histogram": {int(k): int(v) for k, v in zip(*np.unique(counts, return_counts=True))}})
    wall["exp2"] = time.perf_counter() - t0

    print(f"(a) Table 1, multi-beam 10 deg, {a['trials']} CPIs: exactly 4 reported {a['count4_rate']:.3f},"
          f" exactly 4 and all within 0.2 deg / 10 m/s {a['count4_matched_rate']:.3f};"
          f" reported-count histogram {a['count_histogram']}")
    print(f"(b) noise only, broadside sum, {b['trials']} CPIs: any target reported {b['false_alarm_rate']:.4f}"
          f" (design false_alarm {o.false_alarm:g}); histogram {b['count_histogram']}; mean noise-power"
          f" estimate {b['noise_power_mean']:.4f} (true 1), mean threshold {b['threshold_mean']:.3f}")
    print(f"(c) Exp. 2 off-grid, broadside sum, {args.trials_exp2} CPIs per SNR:")
    hdr = f"{'SNR dB':>6} | {'exactly 2':>9} {'2 + succ':>8} | {'fewer':>6} {'more':>6} | histogram"
    print(hdr)
    print("-" * len(hdr))
    for r in c:
        print(f"{r['snr_db']:6.1f} | {r['count2_rate']:9.3f} {r['count2_success_rate']:8.3f} |"
              f" {r['under_rate']:6.3f} {r['over_rate']:6.3f} | {r['count_histogram']}")
    print("2 + succ: exactly 2 reported and both within 1 deg / 100 m/s")
    print("wall times: " + ", ".join(f"{k} {v:.1f} s" for k, v in wall.items()) + "\n")

    checks = C.Checks()
    checks.add(f"(a) Table 1: exactly 4 targets, all within 0.2 deg / 10 m/s, in >= {100 * args.accept_table1:g} %"
               " of trials", a["count4_matched_rate"] >= args.accept_table1,
               f"{100 * a['count4_matched_rate']:.1f} %; exactly 4 reported {100 * a['count4_rate']:.1f} %")
    checks.add(f"(b) noise only: any target reported in <= {100 * args.accept_fa:g} % of CPIs",
               b["false_alarm_rate"] <= args.accept_fa, f"{100 * b['false_alarm_rate']:.2f} %")
    rc = checks.report()
    C.write_json(args.out, {"name": "detection", "args": {k: str(v) if isinstance(v, Path) else v
                                                         for k, v in vars(args).items()},
                            "environment": env, "decimation": est_bs.decimation, "false_alarm": o.false_alarm,
                            "max_targets": o.max_targets, "table1": a, "noise_only": b, "exp2": c,
                            "wall_s": wall, "checks": checks.items, "passed": checks.passed, "trials": raw})
    return rc


if __name__ == "__main__":
    sys.exit(main())
