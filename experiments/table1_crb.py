"""Paper Table 1 / Experiment 1 against the Cramer-Rao bound: theta0 RMSE per target / CRB(omega_e, a_r known).

Reference array, the four targets of Table 1 with random amplitude phases per trial, multi-beam
pre-screening every 10 deg, default grid and refinement, ``n_targets=4``. Per target: detection rate (matched
estimate within 0.2 deg and 10 m/s), theta0 and v_r RMSE over all trials, the CRB with omega_e and a_r known
and with all four parameters unknown (root mean CRB variance over the trials' true parameters, evaluated per trial because the
cross terms depend on the random phases) and RMSE / CRB.

Acceptance (accuracy issue): every target's theta0 RMSE <= 1.5 x CRB(omega_e, a_r known), and all four
targets found (0.2 deg / 10 m/s) in 100 % of trials.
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
    C.add_common_args(p, "table1_crb", trials=100, trials_help="seeded CPIs", beam_spacing=10.0)
    p.add_argument("--theta-tol", type=float, default=0.2, help="detection tolerance on theta0 [deg]")
    p.add_argument("--v-tol", type=float, default=10.0, help="detection tolerance on v_r [m/s]")
    p.add_argument("--ratio", type=float, default=1.5, help="bound on theta0 RMSE / CRB(omega_e, a_r known)")
    args = p.parse_args(argv)

    ula, sampling, est = C.reference_estimator(args)
    o = est.options
    env = C.environment(args.threads)
    print("Table 1 vs CRB: 4 targets, K = %d, multi-beam %g deg (%d beams), default grid, refine=%s,"
          " backfit_cycles=%d, decimation D = %d" % (args.snapshots, args.beam_spacing,
                                                    len(est.beam_angles_deg), o.refine, o.backfit_cycles,
                                                    est.decimation))
    C.print_environment(env)

    truth0 = scenarios.TABLE1
    n_t = len(truth0)
    rng = np.random.default_rng(args.seed)
    err = {p_: np.full((args.trials, n_t), np.nan) for p_ in C.PARAMS}
    bound = {kn: {p_: np.full((args.trials, n_t), np.nan) for p_ in REPORTED} for kn in KNOWN}
    trials, times = [], []
    t_start = time.perf_counter()
    for trial in range(args.trials):
        truth = scenarios.table1(rng=rng)
        seed = C.new_seed(rng)
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
        res, e = C.estimate_trial(est, X, truth, n_t, err, trial, times)
        crb_rec = C.record_crb(bound, trial, ula, sampling, truth)
        trials.append({"trial": trial, "sim_seed": seed, "time_s": times[-1], "status": res.status,
                       "phases_rad": [float(np.angle(t.amplitude)) for t in truth], "errors": e,
                       "crb": crb_rec,
                       "estimates": C.params_record(res.targets)})
    wall = time.perf_counter() - t_start

    detected = (np.abs(err["theta0_deg"]) <= args.theta_tol) & (np.abs(err["v_r"]) <= args.v_tol)
    summary = []
    print(f"{args.trials} trials; RMSE over all trials; CRB = root mean CRB variance over the trials (A: all four"
          " unknown, K: omega_e and a_r known); detection: |dtheta| <= %g deg and |dv_r| <= %g m/s"
          % (args.theta_tol, args.v_tol))
    hdr = (f"{'target':<30} {'det.':>5} | {'th RMSE':>8} {'CRB A':>8} {'CRB K':>8} {'/CRB A':>6} {'/CRB K':>6} |"
           f" {'v RMSE':>7} {'CRB A':>7} {'CRB K':>7} {'/CRB A':>6} {'/CRB K':>6}")
    print(hdr)
    print("-" * len(hdr))
    for i, (th, w, v, a, snr) in enumerate(truth0):
        row = {"target": i + 1, "theta0_deg": th, "omega_e": w, "v_r": v, "a_r": a, "snr_db": snr,
               "detection_rate": float(np.mean(detected[:, i]))}
        for p_ in REPORTED:
            r = C.rmse(err[p_][:, i])
            crbs = {kn: float(np.sqrt(np.mean(bound[kn][p_][:, i] ** 2))) for kn in KNOWN}
            row[p_] = {"rmse": r, "max_abs": C.max_abs(err[p_][:, i]), "crb": crbs,
                       "ratio": {kn: r / c for kn, c in crbs.items()}}
        summary.append(row)
        label = f"T{i + 1} ({th:g} deg, {v:g} m/s, {snr:g} dB)"
        t_, v_ = row["theta0_deg"], row["v_r"]
        print(f"{label:<30} {row['detection_rate']:5.3f} | {t_['rmse']:8.5f} {t_['crb']['all unknown']:8.5f}"
              f" {t_['crb']['omega_e, a_r known']:8.5f} {t_['ratio']['all unknown']:6.3f}"
              f" {t_['ratio']['omega_e, a_r known']:6.3f} | {v_['rmse']:7.3f} {v_['crb']['all unknown']:7.3f}"
              f" {v_['crb']['omega_e, a_r known']:7.3f} {v_['ratio']['all unknown']:6.3f}"
              f" {v_['ratio']['omega_e, a_r known']:6.3f}")
    print(f"units: theta0 deg, v_r m/s; estimate() median {np.median(times) * 1e3:.1f} ms/CPI;"
          f" loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    for row in summary:
        q = row["theta0_deg"]["ratio"]["omega_e, a_r known"]
        checks.add(f"target {row['target']} theta0 RMSE <= {args.ratio:g} x CRB(omega_e, a_r known)",
                   q <= args.ratio, f"ratio {q:.3f}; RMSE {row['theta0_deg']['rmse']:.5f} deg, CRB"
                   f" {row['theta0_deg']['crb']['omega_e, a_r known']:.5f} deg")
    n_all = int(np.sum(np.all(detected, axis=1)))
    checks.add(f"all {n_t} targets within {args.theta_tol:g} deg and {args.v_tol:g} m/s in every trial",
               n_all == args.trials, f"{n_all}/{args.trials} trials complete")
    rc = checks.report()
    C.write_json(args.out, {"name": "table1_crb", "args": {k: str(v) if isinstance(v, Path) else v
                                                          for k, v in vars(args).items()},
                            "environment": env, "decimation": est.decimation,
                            "n_beams": len(est.beam_angles_deg), "backfit_cycles": o.backfit_cycles,
                            "summary": summary, "time_per_cpi_s": {"median": float(np.median(times)),
                                                                   "max": float(max(times))},
                            "checks": checks.items, "passed": checks.passed, "trials": trials})
    return rc


if __name__ == "__main__":
    sys.exit(main())
