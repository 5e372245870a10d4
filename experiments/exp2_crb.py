"""Paper Experiment 2 against the Cramer-Rao bound: theta0 and v_r RMSE / CRB per target per SNR.

Targets at 10 and 8 deg (omega_0 = 0.1 and 0.15 rad/s, v_r = 1500 and 4500 m/s, a_r = 0), both at the same
per-sensor SNR, moved off-grid at random in every trial (``scenarios.exp2(snr, rng=rng, offgrid=True)``).
Default estimator (broadside sensor sum, default grid and refinement), ``n_targets=2``. RMSE over all trials
(no outlier removal). The CRB (``dsrsic_cpp.crb``, exact deterministic bound) is evaluated at every trial's
true parameters, with all four parameters unknown ("all unknown") and with omega_e and a_r known; reported is
the root mean CRB variance over the trials, and the ratio RMSE / CRB.

Acceptance (accuracy issue): at -20 dB RMSE <= 1.25 x CRB(omega_e, a_r known) for theta0 and v_r, both
targets; at every SNR RMSE <= 1.1 x CRB(all unknown) for theta0 and v_r, both targets.

``--reference centre`` reports the estimates, the truth and the CRB at the CPI centre (mean sample time
(K-1)/(2 fs)) and the array phase centre ((M-1)/2) instead of t = 0 and sensor 0 (tracker issue 4 (b));
acceptance there: at every SNR RMSE <= --ratio-centre (1.25) x CRB(all unknown, same reference) for theta
and v_r, both targets. Output: results/exp2_crb_centre.json unless --out is given.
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
KNOWN, REPORTED = C.KNOWN, C.REPORTED


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "exp2_crb", trials=200, trials_help="trials per SNR")
    p.add_argument("--snr", type=float, nargs="+", default=[-20.0, -15.0, -10.0, -5.0, 0.0],
                   help="per-sensor SNRs [dB] (default -20 -15 -10 -5 0)")
    p.add_argument("--accept-snr", type=float, default=-20.0, help="SNR of the known-CRB check [dB]")
    p.add_argument("--ratio-known", type=float, default=1.25, help="bound on RMSE / CRB(omega_e, a_r known)")
    p.add_argument("--ratio-all", type=float, default=1.1, help="bound on RMSE / CRB(all unknown)")
    p.add_argument("--reference", choices=("paper", "centre"), default="paper",
                   help="reference of estimates, truth and CRB: paper (t = 0, sensor 0; default) or centre"
                        " (CPI centre, array phase centre)")
    p.add_argument("--ratio-centre", type=float, default=1.25,
                   help="--reference centre: bound on RMSE / CRB(all unknown) at every SNR")
    args = p.parse_args(argv)
    centre = args.reference == "centre"
    ref = {"reference_epoch": "centre", "reference_element": "centre"} if centre else {}
    if centre and args.out == C.REPO / "experiments" / "results" / "exp2_crb.json":
        args.out = C.REPO / "experiments" / "results" / "exp2_crb_centre.json"

    ula, sampling, est = C.reference_estimator(args, **ref)
    o = est.options
    env = C.environment(args.threads)
    step1 = C.step1_text(est)
    print(f"Experiment 2 vs CRB: 2 targets (10 and 8 deg) off-grid, K = {args.snapshots}, Step 1 on {step1},"
          f" default grid, refine={o.refine}, backfit_cycles={o.backfit_cycles}, decimation D = {est.decimation}")
    if centre:
        print(f"reference: epoch t_ref = {o.reference_epoch * 1e3:.6f} ms (CPI centre), element m_ref ="
              f" {o.reference_element:g} (phase centre); estimates, truth and CRB all at this reference")
    C.print_environment(env)

    rng = np.random.default_rng(args.seed)
    n_t = 2
    per_snr, raw = [], []
    t_start = time.perf_counter()
    for snr in args.snr:
        err = {p_: np.full((args.trials, n_t), np.nan) for p_ in C.PARAMS}
        bound = {kn: {p_: np.full((args.trials, n_t), np.nan) for p_ in REPORTED} for kn in KNOWN}
        times = []
        for trial in range(args.trials):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            seed = C.new_seed(rng)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
            truth_ref = [ds.to_reference(ula, t, sampling=sampling, **ref) for t in truth] if centre else truth
            res, e = C.estimate_trial(est, X, truth_ref, n_t, err, trial, times)
            rec = {"snr_db": snr, "trial": trial, "sim_seed": seed, "status": res.status,
                   "truth": C.params_record(truth_ref), "errors": e,
                   "crb": C.record_crb(bound, trial, ula, sampling, truth, **ref)}
            if centre:
                rec["truth_paper"] = C.params_record(truth)
            raw.append(rec)
        ok = (np.abs(err["theta0_deg"]) <= 1.0) & (np.abs(err["v_r"]) <= 100.0)
        row = {"snr_db": snr, "success_rate": float(np.mean(np.all(ok, axis=1))),
               "time_per_cpi_median_s": float(np.median(times)), "targets": []}
        for i in range(n_t):
            t = {"success_rate": float(np.mean(ok[:, i]))}
            for p_ in REPORTED:
                r = C.rmse(err[p_][:, i])
                crbs = {kn: float(np.sqrt(np.mean(bound[kn][p_][:, i] ** 2))) for kn in KNOWN}
                t[p_] = {"rmse": r, "crb": crbs, "ratio": {kn: r / c for kn, c in crbs.items()},
                         "max_abs": C.max_abs(err[p_][:, i])}
            row["targets"].append(t)
        per_snr.append(row)
    wall = time.perf_counter() - t_start

    print(f"{args.trials} trials per SNR; RMSE over all trials; CRB = root mean CRB variance over the trials"
          " (A: all four unknown, K: omega_e and a_r known); ratio = RMSE / CRB")
    hdr = (f"{'SNR dB':>6} {'tgt':>3} {'param':>6} | {'RMSE':>9} {'CRB A':>9} {'CRB K':>9} | {'/CRB A':>6}"
           f" {'/CRB K':>6} | {'max|e|':>8} | {'success':>7}")
    print(hdr)
    print("-" * len(hdr))
    for r in per_snr:
        for i, t in enumerate(r["targets"]):
            for p_ in REPORTED:
                x = t[p_]
                print(f"{r['snr_db']:6.1f} {i + 1:3d} {'theta0' if p_ == 'theta0_deg' else 'v_r':>6} |"
                      f" {x['rmse']:9.5f} {x['crb']['all unknown']:9.5f} {x['crb']['omega_e, a_r known']:9.5f} |"
                      f" {x['ratio']['all unknown']:6.3f} {x['ratio']['omega_e, a_r known']:6.3f} |"
                      f" {x['max_abs']:8.4f} | {t['success_rate']:7.3f}")
    print("units: theta0 deg, v_r m/s; target 1 = 10 deg / 1500 m/s, target 2 = 8 deg / 4500 m/s;"
          f" median {1e3 * np.median([r['time_per_cpi_median_s'] for r in per_snr]):.1f} ms/CPI")
    print(f"loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    if centre:
        for r in per_snr:
            for i, t in enumerate(r["targets"]):
                for p_ in REPORTED:
                    q = t[p_]["ratio"]["all unknown"]
                    checks.add(f"target {i + 1} {p_} RMSE at {r['snr_db']:g} dB <= {args.ratio_centre:g} x"
                               " CRB(all unknown, centre reference)", q <= args.ratio_centre,
                               f"ratio {q:.3f}; RMSE {t[p_]['rmse']:.5f}, CRB {t[p_]['crb']['all unknown']:.5f}")
    else:
        acc = [r for r in per_snr if r["snr_db"] == args.accept_snr]
        if not acc:
            checks.add(f"acceptance SNR {args.accept_snr:g} dB is in --snr", False, "not run")
        else:
            for i, t in enumerate(acc[0]["targets"]):
                for p_ in REPORTED:
                    q = t[p_]["ratio"]["omega_e, a_r known"]
                    checks.add(f"target {i + 1} {p_} RMSE at {args.accept_snr:g} dB <= {args.ratio_known:g} x"
                               " CRB(omega_e, a_r known)", q <= args.ratio_known,
                               f"ratio {q:.3f}; RMSE {t[p_]['rmse']:.5f}, CRB {t[p_]['crb']['omega_e, a_r known']:.5f}")
        for r in per_snr:
            for i, t in enumerate(r["targets"]):
                for p_ in REPORTED:
                    q = t[p_]["ratio"]["all unknown"]
                    checks.add(f"target {i + 1} {p_} RMSE at {r['snr_db']:g} dB <= {args.ratio_all:g} x"
                               " CRB(all unknown)", q <= args.ratio_all,
                               f"ratio {q:.3f}; RMSE {t[p_]['rmse']:.5f}, CRB {t[p_]['crb']['all unknown']:.5f}")
    rc = checks.report()
    C.write_json(args.out, {"name": "exp2_crb", "args": {k: str(v) if isinstance(v, Path) else v
                                                        for k, v in vars(args).items()},
                            "environment": env, "decimation": est.decimation, "step1": step1,
                            "backfit_cycles": o.backfit_cycles, "reference": args.reference,
                            "reference_epoch": o.reference_epoch, "reference_element": o.reference_element,
                            "per_snr": per_snr,
                            "checks": checks.items, "passed": checks.passed, "trials": raw})
    return rc


if __name__ == "__main__":
    sys.exit(main())
