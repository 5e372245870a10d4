"""Fast path vs exact path on paper Experiment 2 (off-grid targets): RMSE, CRB and per-trial differences.

Data: ``scenarios.exp2(snr, rng=rng, offgrid=True)`` (targets at 10 and 8 deg, omega_0 = 0.1 and 0.15 rad/s,
v_r = 1500 and 4500 m/s, a_r = 0, moved off-grid by U(+-0.25 deg) and U(+-25 m/s), random phases), reference
array (M = 16, K = 25000, T = 1 ms), the same simulated CPI for both paths in every trial. Step 1 on the
broadside sensor sum (``--beam-spacing`` selects multi-beam), default grid and refinement.

* fast path : ``Estimator(...)`` with the default options (automatic decimation D = 25, grid thinning
  0.01 dB, FFT Step 1);
* exact path: ``Estimator(..., decimation=1, max_thinning_loss_db=0.0, use_fft=False, search_decimation=1)`` (full rate, every
  grid point, direct correlation).

Per SNR and target: theta0 and v_r RMSE of both paths over all trials (estimates matched to the truth as in
``_common.match``), their relative difference ``fast/exact - 1``, the CRB standard deviation (root mean
CRB variance over the trials' true parameters) with all four parameters unknown (``known=()``) and with
omega_e and a_r known, and the largest per-trial ``|fast - exact|`` in units of that trial's CRB. The two
paths run alternately (fast first in even trials) and their median time per CPI is printed.

Acceptance (issue "Fast path"): fast RMSE within 3 % of the exact RMSE (``|fast/exact - 1| <= 0.03``) for
both targets, theta0 and v_r, at every SNR.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import scenarios  # noqa: E402

HERE = Path(__file__).resolve().parent

EXACT = {"decimation": 1, "max_thinning_loss_db": 0.0, "use_fft": False, "search_decimation": 1}
KNOWN, REPORTED = C.KNOWN, C.REPORTED
PATHS = ("fast", "exact")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "fast_vs_exact", trials=50, trials_help="trials per SNR")
    p.add_argument("--snr", type=float, nargs="+", default=[-20.0, 0.0],
                   help="per-sensor SNRs [dB] (default -20 0)")
    p.add_argument("--max-rel", type=float, default=0.03, help="acceptance: |fast/exact - 1| of the RMSE")
    args = p.parse_args(argv)

    ula, sampling, fast = C.reference_estimator(args)
    est = {"fast": fast, "exact": C.reference_estimator(args, **EXACT)[2]}
    env = C.environment(args.threads)
    step1 = C.step1_text(fast)
    o = est["fast"].options
    print(f"fast vs exact path, Experiment 2 off-grid (2 targets, 10 / 8 deg), K = {args.snapshots}, Step 1 on"
          f" {step1}, default grid, refine={o.refine}, backfit_cycles={o.backfit_cycles}")
    print(f"fast : default options (decimation D = {est['fast'].decimation}, max_thinning_loss_db ="
          f" {o.max_thinning_loss_db:g}, use_fft = {o.use_fft})")
    print(f"exact: {', '.join(f'{k}={v!r}' for k, v in EXACT.items())} (D = {est['exact'].decimation})")
    C.print_environment(env)

    rng = np.random.default_rng(args.seed)
    n_t = 2
    per_snr, raw = [], []
    t_start = time.perf_counter()
    for snr in args.snr:
        err = {q: {p_: np.full((args.trials, n_t), np.nan) for p_ in C.PARAMS} for q in PATHS}
        bound = {kn: {p_: np.full((args.trials, n_t), np.nan) for p_ in REPORTED} for kn in KNOWN}
        times = {q: [] for q in PATHS}
        for trial in range(args.trials):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            seed = C.new_seed(rng)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
            rec = {"snr_db": snr, "trial": trial, "sim_seed": seed,
                   "truth": C.params_record(truth)}
            for q in (PATHS if trial % 2 == 0 else PATHS[::-1]):
                res, e = C.estimate_trial(est[q], X, truth, n_t, err[q], trial, times[q])
                rec[q] = {"status": res.status, "errors": e}
            rec["crb"] = C.record_crb(bound, trial, ula, sampling, truth)
            raw.append(rec)
        row = {"snr_db": snr, "time_per_cpi_median_s": {q: float(np.median(times[q])) for q in PATHS},
               "targets": []}
        for i in range(n_t):
            tr = {}
            for p_ in REPORTED:
                diff = err["fast"][p_][:, i] - err["exact"][p_][:, i]
                r_f, r_e = C.rmse(err["fast"][p_][:, i]), C.rmse(err["exact"][p_][:, i])
                tr[p_] = {
                    "rmse_fast": r_f, "rmse_exact": r_e,
                    "rel_diff": r_f / r_e - 1.0 if r_e > 0 else math.nan,
                    "crb": {kn: float(np.sqrt(np.mean(bound[kn][p_][:, i] ** 2))) for kn in KNOWN},
                    "max_abs_diff": C.max_abs(diff),
                    "max_abs_diff_in_crb": {kn: C.max_abs(diff / bound[kn][p_][:, i]) for kn in KNOWN},
                    "median_abs_diff_in_crb": {kn: float(np.median(np.abs(diff / bound[kn][p_][:, i])))
                                               for kn in KNOWN},
                }
            row["targets"].append(tr)
        per_snr.append(row)
    wall = time.perf_counter() - t_start

    units = {"theta0_deg": "deg", "v_r": "m/s"}
    label = {"theta0_deg": "th0 [deg]", "v_r": "v_r [m/s]"}
    print(f"{args.trials} trials per SNR, identical data for both paths; RMSE over all trials; CRB = root mean"
          " CRB variance over the trials (A: all four unknown, K: omega_e and a_r known); max|f-e| = largest"
          " per-trial |fast - exact|, in units of that trial's CRB")
    hdr = (f"{'SNR dB':>6} {'tgt':>3} {'param':<10} | {'RMSE fast':>10} {'RMSE exact':>10} {'fast/ex-1':>9} |"
           f" {'CRB A':>8} {'CRB K':>8} | {'max|f-e|':>9} {'/CRB A':>7} {'/CRB K':>7}")
    print(hdr)
    print("-" * len(hdr))
    for r in per_snr:
        for i, tr in enumerate(r["targets"]):
            for p_ in REPORTED:
                x = tr[p_]
                print(f"{r['snr_db']:6.1f} {i + 1:3d} {label[p_]:<10} | {x['rmse_fast']:10.4f}"
                      f" {x['rmse_exact']:10.4f} {x['rel_diff']:+9.4f} | {x['crb']['all unknown']:8.4f}"
                      f" {x['crb']['omega_e, a_r known']:8.4f} | {x['max_abs_diff']:9.2e}"
                      f" {x['max_abs_diff_in_crb']['all unknown']:7.3f}"
                      f" {x['max_abs_diff_in_crb']['omega_e, a_r known']:7.3f}")
    print("target 1 = 10 deg / 1500 m/s, target 2 = 8 deg / 4500 m/s (before the off-grid offsets)")
    print("median time per CPI:", "; ".join(
        f"{r['snr_db']:g} dB: fast {r['time_per_cpi_median_s']['fast'] * 1e3:.2f} ms, exact"
        f" {r['time_per_cpi_median_s']['exact'] * 1e3:.1f} ms (exact/fast"
        f" {r['time_per_cpi_median_s']['exact'] / r['time_per_cpi_median_s']['fast']:.0f})" for r in per_snr))
    print(f"loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    for r in per_snr:
        for i, tr in enumerate(r["targets"]):
            for p_ in REPORTED:
                x = tr[p_]
                checks.add(f"{r['snr_db']:g} dB target {i + 1} {label[p_].split()[0]} RMSE: fast within"
                           f" {args.max_rel:.0%} of exact",
                           abs(x["rel_diff"]) <= args.max_rel,
                           f"{x['rmse_fast']:.4f} vs {x['rmse_exact']:.4f} {units[p_]}, {x['rel_diff']:+.2%}")
    rc = checks.report()
    C.write_json(args.out, {"name": "fast_vs_exact", "args": {k: str(v) if isinstance(v, Path) else v
                                                             for k, v in vars(args).items()},
                            "environment": env, "step1": step1, "exact_options": EXACT,
                            "decimation": {q: est[q].decimation for q in PATHS},
                            "backfit_cycles": o.backfit_cycles, "known_sets": KNOWN, "per_snr": per_snr,
                            "loop_wall_s": wall, "checks": checks.items, "passed": checks.passed,
                            "trials": raw})
    return rc


if __name__ == "__main__":
    sys.exit(main())
