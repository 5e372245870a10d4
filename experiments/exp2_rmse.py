"""Paper Experiment 2: RMSE of theta0, omega_e and v_r versus SNR, two closely spaced dynamic targets.

Targets at 10 and 8 deg (omega_0 = 0.1 and 0.15 rad/s, v_r = 1500 and 4500 m/s, a_r = 0), both at the same
per-sensor SNR, moved off-grid at random in every trial (theta0 +- 0.25 deg, v_r +- 25 m/s, random phases;
``scenarios.exp2(snr, rng=rng, offgrid=True)``). Default estimator: broadside sensor sum for Step 1
(``beam_spacing_deg=None``; ``--beam-spacing`` selects multi-beam), default grid and refinement.

RMSE is over all trials (no outlier removal); the RMSE over successful trials only and the success rate
(paper criterion |dtheta| <= 1 deg and |dv_r| <= 100 m/s) are reported next to it.

Acceptance: at -20 dB, theta0 RMSE <= 0.06 deg and v_r RMSE <= 3 m/s for both targets (the paper reports
about 0.11 deg DOA RMSE at -20 dB).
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

#: Paper numbers (Sec. 4, Experiment 2, Figs. 4-6).
PAPER = {
    "theta0_rmse_deg_at_m20db": 0.11,  # "about 0.11 deg across the two targets" at -20 dB
    "theta0_rmse_deg_max_any_snr": 0.13,  # "the RMSE of each target remains below 0.13 deg"
    "v_r_rmse_note": "sub-5 m/s for SNR >= -12 dB (Fig. 6)",
    "trials_per_snr": 100,
}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "exp2_rmse", trials=50, trials_help="trials per SNR (paper 100)")
    p.add_argument("--snr", type=float, nargs="+", default=[-20.0, -15.0, -10.0, -5.0, 0.0],
                   help="per-sensor SNRs [dB] (default -20 -15 -10 -5 0)")
    p.add_argument("--accept-snr", type=float, default=-20.0, help="SNR of the acceptance check [dB]")
    p.add_argument("--accept-theta", type=float, default=0.06, help="theta0 RMSE bound [deg]")
    p.add_argument("--accept-v", type=float, default=3.0, help="v_r RMSE bound [m/s]")
    args = p.parse_args(argv)

    ula, sampling, est = C.reference_estimator(args)
    o = est.options
    env = C.environment(args.threads)
    step1 = C.step1_text(est)
    print(f"Experiment 2 (paper Figs. 4-6): 2 targets (10 and 8 deg) off-grid, K = {args.snapshots}, Step 1 on"
          f" {step1}, default grid, refine={o.refine}, backfit_cycles={o.backfit_cycles},"
          f" decimation D = {est.decimation}")
    C.print_environment(env)

    rng = np.random.default_rng(args.seed)
    n_t = 2
    per_snr, raw = [], []
    t_start = time.perf_counter()
    for snr in args.snr:
        err = {p_: np.full((args.trials, n_t), np.nan) for p_ in C.PARAMS}
        times = []
        for trial in range(args.trials):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            seed = C.new_seed(rng)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
            res, e = C.estimate_trial(est, X, truth, n_t, err, trial, times)
            raw.append({"snr_db": snr, "trial": trial, "sim_seed": seed, "status": res.status,
                        "truth": C.params_record(truth), "errors": e})
        ok = (np.abs(err["theta0_deg"]) <= 1.0) & (np.abs(err["v_r"]) <= 100.0)
        row = {"snr_db": snr, "success_rate": float(np.mean(np.all(ok, axis=1))),
               "time_per_cpi_median_s": float(np.median(times)), "targets": []}
        for i in range(n_t):
            row["targets"].append({
                "success_rate": float(np.mean(ok[:, i])),
                "theta0_rmse_deg": C.rmse(err["theta0_deg"][:, i]),
                "omega_e_rmse": C.rmse(err["omega_e"][:, i]),
                "v_r_rmse": C.rmse(err["v_r"][:, i]),
                "theta0_rmse_success_deg": C.rmse(err["theta0_deg"][ok[:, i], i]),
                "v_r_rmse_success": C.rmse(err["v_r"][ok[:, i], i]),
                "theta0_max_abs_deg": C.max_abs(err["theta0_deg"][:, i]),
                "v_r_max_abs": C.max_abs(err["v_r"][:, i]),
            })
        per_snr.append(row)
    wall = time.perf_counter() - t_start

    print(f"{args.trials} trials per SNR; RMSE over all trials; success: |dtheta| <= 1 deg and |dv_r| <= 100"
          " m/s (both targets)")
    hdr = (f"{'SNR dB':>6} | {'th1 RMSE':>8} {'th2 RMSE':>8} | {'v1 RMSE':>8} {'v2 RMSE':>8} |"
           f" {'om1 RMSE':>8} {'om2 RMSE':>8} | {'th1 max':>7} {'th2 max':>7} | {'success':>7} | {'ms/CPI':>6}")
    print(hdr)
    print("-" * len(hdr))
    for r in per_snr:
        t1, t2 = r["targets"]
        print(f"{r['snr_db']:6.1f} | {t1['theta0_rmse_deg']:8.4f} {t2['theta0_rmse_deg']:8.4f} |"
              f" {t1['v_r_rmse']:8.3f} {t2['v_r_rmse']:8.3f} | {t1['omega_e_rmse']:8.4f}"
              f" {t2['omega_e_rmse']:8.4f} | {t1['theta0_max_abs_deg']:7.4f} {t2['theta0_max_abs_deg']:7.4f} |"
              f" {r['success_rate']:7.3f} | {r['time_per_cpi_median_s'] * 1e3:6.1f}")
    print("units: theta0 deg, v_r m/s, omega_e 1/s; target 1 = 10 deg / 1500 m/s, target 2 = 8 deg / 4500 m/s")
    print(f"paper (100 trials/SNR): DOA RMSE about {PAPER['theta0_rmse_deg_at_m20db']} deg at -20 dB across the"
          f" two targets, below {PAPER['theta0_rmse_deg_max_any_snr']} deg per target over -20..0 dB;"
          f" v_r RMSE {PAPER['v_r_rmse_note']}")
    print(f"loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    acc = [r for r in per_snr if r["snr_db"] == args.accept_snr]
    if not acc:
        checks.add(f"acceptance SNR {args.accept_snr:g} dB is in --snr", False, "not run")
    else:
        for i, t in enumerate(acc[0]["targets"]):
            checks.add(f"target {i + 1} theta0 RMSE at {args.accept_snr:g} dB <= {args.accept_theta:g} deg",
                       t["theta0_rmse_deg"] <= args.accept_theta,
                       f"{t['theta0_rmse_deg']:.4f} deg; paper ~{PAPER['theta0_rmse_deg_at_m20db']} deg")
            checks.add(f"target {i + 1} v_r RMSE at {args.accept_snr:g} dB <= {args.accept_v:g} m/s",
                       t["v_r_rmse"] <= args.accept_v, f"{t['v_r_rmse']:.3f} m/s")
    rc = checks.report()
    C.write_json(args.out, {"name": "exp2_rmse", "args": {k: str(v) if isinstance(v, Path) else v
                                                         for k, v in vars(args).items()},
                            "environment": env, "decimation": est.decimation, "step1": step1,
                            "backfit_cycles": o.backfit_cycles, "paper": PAPER, "per_snr": per_snr,
                            "checks": checks.items, "passed": checks.passed, "trials": raw})
    return rc


if __name__ == "__main__":
    sys.exit(main())
