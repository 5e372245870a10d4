"""Super-resolution: resolution rate of two equal-power targets versus DOA separation and v_r separation.

Two targets at SNR 10 dB each, theta0 = 10 -+ dtheta/2 deg, v_r = 2500 -+ dv_r/2 m/s (2000 and 3000 m/s for
dv_r = 1000), omega_e = 0, a_r = 0, random amplitude phases; the pair centre is moved off-grid at random in
every trial (U(+-0.25) deg, U(+-25) m/s; the separations stay exact). Default estimator (default grid,
refinement, backfitting and joint refinement) with Step 1 on 10-deg multi-beams (the Table-1 setting),
``n_targets=2``. The broadside sensor sum (``--beam-spacing 0``) has its first null at
sin(theta) = lambda / (M d), theta = 7.18 deg, where the lower target of the 6-deg pairs lies: Step 1 then
misses it in a few % of trials, whatever the resolution. Sweeps: (a) dtheta in {0.5, 1, 2, 3, 4, 6} deg at dv_r = 1000
and at dv_r = 200 m/s; (b) dtheta = 3 deg with dv_r in {0, 50, 100, 200, 400} m/s. A trial resolves the pair
when both matched DOA errors are below min(1 deg, dtheta/2) (paper rule); for information also the rate of
trials with both targets within 0.1 deg and 10 m/s ("tight"), since the paper rule allows 1 deg errors.

Acceptance (accuracy issue): 100 % resolution at every point with dv_r >= 200 m/s, down to dtheta = 0.5 deg.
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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "super_resolution", trials=100, trials_help="trials per point", beam_spacing=10.0,
                      beam_help="multi-beam spacing [deg] (default 10; 0 = broadside sensor sum, blind near its"
                                " first null at 7.18 deg)")
    p.add_argument("--snr", type=float, default=10.0, help="per-sensor SNR of both targets [dB] (default 10)")
    p.add_argument("--dtheta", type=float, nargs="+", default=[0.5, 1.0, 2.0, 3.0, 4.0, 6.0],
                   help="sweep (a) DOA separations [deg]")
    p.add_argument("--dv-a", type=float, nargs="+", default=[1000.0, 200.0],
                   help="v_r separations of sweep (a) [m/s] (default 1000 200)")
    p.add_argument("--dtheta-b", type=float, default=3.0, help="DOA separation of sweep (b) [deg]")
    p.add_argument("--dv-b", type=float, nargs="+", default=[0.0, 50.0, 100.0, 200.0, 400.0],
                   help="sweep (b) v_r separations [m/s]")
    p.add_argument("--accept-dv", type=float, default=200.0,
                   help="points with dv_r >= this must be resolved in 100 %% of trials [m/s]")
    args = p.parse_args(argv)

    ula, sampling, est = C.reference_estimator(args)
    o = est.options
    env = C.environment(args.threads)
    step1 = C.step1_text(est)
    print(f"Super-resolution: 2 targets at {args.snr:g} dB around 10 deg / 2500 m/s, K = {args.snapshots},"
          f" Step 1 on {step1}, n_targets=2, refine={o.refine}, backfit_cycles={o.backfit_cycles},"
          f" decimation D = {est.decimation}")
    C.print_environment(env)

    points = [("a", dt, dv) for dv in args.dv_a for dt in args.dtheta]
    points += [("b", args.dtheta_b, dv) for dv in args.dv_b]
    rng = np.random.default_rng(args.seed)
    rows, raw = [], []
    t_start = time.perf_counter()
    for sweep, dt, dv in points:
        tol = min(1.0, dt / 2)
        err = {p_: np.full((args.trials, 2), np.nan) for p_ in C.PARAMS}
        for trial in range(args.trials):
            c_th = 10.0 + float(rng.uniform(-0.25, 0.25))
            c_v = 2500.0 + float(rng.uniform(-25.0, 25.0))
            truth = [ds.Target(c_th + s * dt / 2, 0.0, c_v + s * dv / 2, 0.0,
                               scenarios.amplitude_for_snr(args.snr, 1.0, float(rng.uniform(0, 2 * math.pi))))
                     for s in (-1, 1)]
            seed = C.new_seed(rng)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
            res, e = C.estimate_trial(est, X, truth, 2, err, trial)
            raw.append({"sweep": sweep, "dtheta_deg": dt, "dv_r": dv, "trial": trial, "sim_seed": seed,
                        "status": res.status, "truth": C.params_record(truth),
                        "errors": e})
        resolved = np.all(np.abs(err["theta0_deg"]) < tol, axis=1)
        tight = np.all((np.abs(err["theta0_deg"]) <= 0.1) & (np.abs(err["v_r"]) <= 10.0), axis=1)
        rows.append({"sweep": sweep, "dtheta_deg": dt, "dv_r": dv, "tolerance_deg": tol,
                     "resolution_rate": float(np.mean(resolved)),
                     "tight_rate": float(np.mean(tight)),
                     "theta0_rmse_deg": [C.rmse(err["theta0_deg"][:, i]) for i in range(2)],
                     "v_r_rmse": [C.rmse(err["v_r"][:, i]) for i in range(2)],
                     "theta0_rmse_resolved_deg": [C.rmse(err["theta0_deg"][resolved, i]) for i in range(2)]})
    wall = time.perf_counter() - t_start

    print(f"{args.trials} trials per point; resolved: both |dtheta| < min(1 deg, dtheta/2); tight: both within 0.1 deg"
          " and 10 m/s; RMSE over all trials (target 1 = lower angle / lower v_r)")
    hdr = (f"{'sweep':>5} {'dtheta':>6} {'dv_r':>6} | {'resolved':>8} {'tight':>6} | {'th1 RMSE':>8} {'th2 RMSE':>8} |"
           f" {'v1 RMSE':>8} {'v2 RMSE':>8}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        print(f"{r['sweep']:>5} {r['dtheta_deg']:6.2f} {r['dv_r']:6.0f} | {r['resolution_rate']:8.3f} {r['tight_rate']:6.3f} |"
              f" {r['theta0_rmse_deg'][0]:8.4f} {r['theta0_rmse_deg'][1]:8.4f} | {r['v_r_rmse'][0]:8.3f}"
              f" {r['v_r_rmse'][1]:8.3f}")
    print("units: dtheta and theta0 deg, dv_r and v_r m/s")
    print(f"loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    for r in rows:
        if r["dv_r"] >= args.accept_dv:
            checks.add(f"({r['sweep']}) dtheta {r['dtheta_deg']:g} deg, dv_r {r['dv_r']:g} m/s resolved in 100 %"
                       " of trials", r["resolution_rate"] >= 1.0, f"{100 * r['resolution_rate']:.1f} %")
    rc = checks.report()
    C.write_json(args.out, {"name": "super_resolution", "args": {k: str(v) if isinstance(v, Path) else v
                                                                for k, v in vars(args).items()},
                            "environment": env, "decimation": est.decimation, "step1": step1,
                            "backfit_cycles": o.backfit_cycles, "points": rows,
                            "checks": checks.items, "passed": checks.passed, "trials": raw})
    return rc


if __name__ == "__main__":
    sys.exit(main())
