"""Paper Table 1 / Experiment 1: four targets (strong dynamic interferer, 2-deg pair, weak wide-angle target).

Reference array (M = 16, lambda = 0.2 m, fs = 25 MHz, K = 25000, T = 1 ms), multi-beam pre-screening every
10 deg, default grid and refinement, random amplitude phases per trial. Per target: detection rate (matched
estimate within 0.2 deg and 10 m/s), RMSE and maximum error of theta0 and v_r (omega_e and a_r for
information: they are barely observable in 1 ms).

Acceptance: every target found in every trial within 0.2 deg and 10 m/s.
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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "table1", trials=20, trials_help="seeded CPIs", beam_spacing=10.0)
    p.add_argument("--theta-tol", type=float, default=0.2, help="detection tolerance on theta0 [deg]")
    p.add_argument("--v-tol", type=float, default=10.0, help="detection tolerance on v_r [m/s]")
    args = p.parse_args(argv)

    ula, sampling, est = C.reference_estimator(args)
    o = est.options
    env = C.environment(args.threads)
    print("Table 1 (paper Exp. 1): 4 targets, K = %d, multi-beam %g deg (%d beams), default grid, refine=%s,"
          " backfit_cycles=%d, decimation D = %d" % (args.snapshots, args.beam_spacing,
                                                    len(est.beam_angles_deg), o.refine, o.backfit_cycles,
                                                    est.decimation))
    C.print_environment(env)

    truth0 = scenarios.TABLE1
    n_t = len(truth0)
    rng = np.random.default_rng(args.seed)
    err = {p_: np.full((args.trials, n_t), np.nan) for p_ in C.PARAMS}
    trials, times = [], []
    t_start = time.perf_counter()
    for trial in range(args.trials):
        truth = scenarios.table1(rng=rng)
        seed = C.new_seed(rng)
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
        res, e = C.estimate_trial(est, X, truth, n_t, err, trial, times)
        trials.append({"trial": trial, "sim_seed": seed, "time_s": times[-1], "status": res.status,
                       "phases_rad": [float(np.angle(t.amplitude)) for t in truth],
                       "errors": e,
                       "estimates": C.params_record(res.targets)})
    wall = time.perf_counter() - t_start

    detected = (np.abs(err["theta0_deg"]) <= args.theta_tol) & (np.abs(err["v_r"]) <= args.v_tol)
    summary = []
    hdr = (f"{'target':<34} {'det. rate':>9} {'th RMSE':>9} {'th max':>8} {'v RMSE':>8} {'v max':>8}"
           f" {'om RMSE':>8} {'a RMSE':>7}")
    print(f"{args.trials} trials; errors in deg, m/s, 1/s, m/s^2; detection: |dtheta| <= {args.theta_tol:g}"
          f" deg and |dv_r| <= {args.v_tol:g} m/s")
    print(hdr)
    print("-" * len(hdr))
    for i, (th, w, v, a, snr) in enumerate(truth0):
        row = {"target": i + 1, "theta0_deg": th, "omega_e": w, "v_r": v, "a_r": a, "snr_db": snr,
               "detection_rate": float(np.mean(detected[:, i])),
               "theta0_rmse_deg": C.rmse(err["theta0_deg"][:, i]),
               "theta0_max_abs_deg": C.max_abs(err["theta0_deg"][:, i]),
               "v_r_rmse": C.rmse(err["v_r"][:, i]), "v_r_max_abs": C.max_abs(err["v_r"][:, i]),
               "omega_e_rmse": C.rmse(err["omega_e"][:, i]), "a_r_rmse": C.rmse(err["a_r"][:, i])}
        summary.append(row)
        label = f"T{i + 1} ({th:g} deg, {v:g} m/s, {snr:g} dB)"
        print(f"{label:<34} {row['detection_rate']:9.3f} {row['theta0_rmse_deg']:9.4f}"
              f" {row['theta0_max_abs_deg']:8.4f} {row['v_r_rmse']:8.3f} {row['v_r_max_abs']:8.3f}"
              f" {row['omega_e_rmse']:8.3f} {row['a_r_rmse']:7.1f}")
    print(f"\nestimate() time per CPI: median {np.median(times) * 1e3:.1f} ms, max {max(times) * 1e3:.1f} ms;"
          f" loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    n_all = int(np.sum(np.all(detected, axis=1)))
    checks.add(f"all {n_t} targets within {args.theta_tol:g} deg and {args.v_tol:g} m/s in every trial",
               n_all == args.trials, f"{n_all}/{args.trials} trials complete; worst |dtheta| = "
               f"{np.nanmax(np.abs(err['theta0_deg'])):.4f} deg, worst |dv_r| = "
               f"{np.nanmax(np.abs(err['v_r'])):.3f} m/s")
    rc = checks.report()
    C.write_json(args.out, {"name": "table1", "args": {k: str(v) if isinstance(v, Path) else v
                                                      for k, v in vars(args).items()},
                            "environment": env, "decimation": est.decimation,
                            "n_beams": len(est.beam_angles_deg), "backfit_cycles": o.backfit_cycles,
                            "summary": summary, "time_per_cpi_s": {"median": float(np.median(times)),
                                                                   "max": float(max(times))},
                            "checks": checks.items, "passed": checks.passed, "trials": trials})
    return rc


if __name__ == "__main__":
    sys.exit(main())
