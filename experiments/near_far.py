"""Near-far: a weak target 4.3 deg below a strong one, weak-target success rate and RMSE versus power gap.

Strong target at 10 deg (omega_e 0.05 1/s, v_r 3000 m/s, a_r 20 m/s^2, SNR 10 dB), weak target at 5.7 deg
(omega_e 0, v_r 1750 m/s, a_r 0, SNR 10 - gap dB; SPEC section 3 "exp6"), both moved off-grid at random in
every trial (theta0 + U(+-0.25) deg, v_r + U(+-25) m/s), random amplitude phases. Default estimator with
Step 1 on the broadside sensor sum (``beam_spacing_deg=None``), ``n_targets=2``. Estimates are matched to the
truth by ``_common.match``; weak-target success is |dtheta| <= 1 deg and |dv_r| <= 100 m/s (paper
criterion). RMSE over all trials and over the successful trials.

Note: SPEC section 3 lists the strong target as (10, 0, 3000, 0, 10); the accuracy issue gives it omega_e
0.05 and a_r 20 (default here; ``--strong-omega``, ``--strong-a`` change them).

Acceptance (accuracy issue): weak-target success >= 99 % at a 40 dB gap, >= 95 % at 45 dB, >= 80 % at 50 dB.
Paper (Sec. 4, Exp. 6): 68 % at 30 dB, 2 % at 40 dB.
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
PAPER = {"weak_success_rate": {"30": 0.68, "40": 0.02}}
ACCEPT = {40.0: 0.99, 45.0: 0.95, 50.0: 0.80}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "near_far", trials=200, trials_help="trials per gap", beam_spacing=5.0,
                      beam_help="multi-beam spacing [deg] (default 5; 0 = broadside sensor sum, which attenuates"
                                " the 5.7-deg weak target by 12 dB in Step 1 and loses it beyond a ~40 dB gap)")
    p.add_argument("--gap", type=float, nargs="+", default=[20.0, 30.0, 40.0, 45.0, 50.0],
                   help="power gaps [dB] (default 20 30 40 45 50)")
    p.add_argument("--strong-snr", type=float, default=10.0, help="strong-target SNR [dB] (default 10)")
    p.add_argument("--strong-omega", type=float, default=0.05, help="strong-target omega_e [1/s]")
    p.add_argument("--strong-a", type=float, default=20.0, help="strong-target a_r [m/s^2]")
    args = p.parse_args(argv)

    ula, sampling, est = C.reference_estimator(args)
    o = est.options
    env = C.environment(args.threads)
    step1 = C.step1_text(est)
    print(f"Near-far (SPEC exp6): strong (10 deg, {args.strong_omega:g}, 3000 m/s, {args.strong_a:g}, "
          f"{args.strong_snr:g} dB), weak (5.7 deg, 0, 1750 m/s, 0, {args.strong_snr:g} - gap dB), both off-grid;"
          f" K = {args.snapshots}, Step 1 on {step1}, n_targets=2, refine={o.refine},"
          f" backfit_cycles={o.backfit_cycles}, decimation D = {est.decimation}")
    C.print_environment(env)

    rng = np.random.default_rng(args.seed)
    rows, raw = [], []
    t_start = time.perf_counter()
    for gap in args.gap:
        err = {p_: np.full((args.trials, 2), np.nan) for p_ in C.PARAMS}
        for trial in range(args.trials):
            truth = []
            for th, w, v, a, snr in ((10.0, args.strong_omega, 3000.0, args.strong_a, args.strong_snr),
                                     (5.7, 0.0, 1750.0, 0.0, args.strong_snr - gap)):
                th += float(rng.uniform(-0.25, 0.25))
                v += float(rng.uniform(-25.0, 25.0))
                ph = float(rng.uniform(0, 2 * math.pi))
                truth.append(ds.Target(th, w, v, a, scenarios.amplitude_for_snr(snr, 1.0, ph)))
            seed = C.new_seed(rng)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
            res, e = C.estimate_trial(est, X, truth, 2, err, trial)
            raw.append({"gap_db": gap, "trial": trial, "sim_seed": seed, "status": res.status,
                        "truth": C.params_record(truth), "errors": e,
                        "estimates": C.params_record(res.targets)})
        ok = (np.abs(err["theta0_deg"]) <= 1.0) & (np.abs(err["v_r"]) <= 100.0)
        w = 1
        rows.append({
            "gap_db": gap, "weak_snr_db": args.strong_snr - gap,
            "weak_success_rate": float(np.mean(ok[:, w])), "strong_success_rate": float(np.mean(ok[:, 0])),
            "weak_theta0_rmse_deg": C.rmse(err["theta0_deg"][:, w]), "weak_v_r_rmse": C.rmse(err["v_r"][:, w]),
            "weak_theta0_rmse_success_deg": C.rmse(err["theta0_deg"][ok[:, w], w]),
            "weak_v_r_rmse_success": C.rmse(err["v_r"][ok[:, w], w]),
            "strong_theta0_rmse_deg": C.rmse(err["theta0_deg"][:, 0]), "strong_v_r_rmse": C.rmse(err["v_r"][:, 0]),
        })
    wall = time.perf_counter() - t_start

    print(f"{args.trials} trials per gap; success: |dtheta| <= 1 deg and |dv_r| <= 100 m/s; RMSE 'all' over"
          " all trials, 'succ' over the weak target's successful trials")
    hdr = (f"{'gap dB':>6} {'weak SNR':>8} | {'weak succ':>9} {'paper':>6} | {'th RMSE all':>11} {'th RMSE succ':>12}"
           f" {'v RMSE all':>10} {'v RMSE succ':>11} | {'strong succ':>11} {'strong th':>9} {'strong v':>8}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        paper = PAPER["weak_success_rate"].get(f"{r['gap_db']:g}")
        print(f"{r['gap_db']:6.1f} {r['weak_snr_db']:8.1f} | {r['weak_success_rate']:9.3f}"
              f" {'-' if paper is None else format(paper, '.2f'):>6} | {r['weak_theta0_rmse_deg']:11.4f}"
              f" {C.fmt(r['weak_theta0_rmse_success_deg']):>12} {r['weak_v_r_rmse']:10.3f}"
              f" {C.fmt(r['weak_v_r_rmse_success'], '.3f'):>11} | {r['strong_success_rate']:11.3f}"
              f" {r['strong_theta0_rmse_deg']:9.5f} {r['strong_v_r_rmse']:8.3f}")
    print("units: theta0 deg, v_r m/s; paper (Exp. 6): weak-target success 68 % at 30 dB, 2 % at 40 dB")
    print(f"loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    for gap, need in ACCEPT.items():
        r = [x for x in rows if x["gap_db"] == gap]
        if not r:
            checks.add(f"gap {gap:g} dB is in --gap", False, "not run")
            continue
        s = r[0]["weak_success_rate"]
        checks.add(f"weak-target success at {gap:g} dB gap >= {100 * need:g} %", s >= need,
                   f"{100 * s:.1f} %")
    rc = checks.report()
    C.write_json(args.out, {"name": "near_far", "args": {k: str(v) if isinstance(v, Path) else v
                                                        for k, v in vars(args).items()},
                            "environment": env, "decimation": est.decimation, "step1": step1,
                            "backfit_cycles": o.backfit_cycles, "paper": PAPER, "per_gap": rows,
                            "checks": checks.items, "passed": checks.passed, "trials": raw})
    return rc


if __name__ == "__main__":
    sys.exit(main())
