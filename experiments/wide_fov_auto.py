"""Wide field of view (SPEC exp7): broadside sum vs 10-deg beams vs the automatic beam spacing (Eqs. 21-22).

One target (theta0, omega_e = 0, v_r = 3000 m/s, a_r = 0) at a per-sensor SNR of -30 dB, random amplitude
phase, theta0 swept over [-60, 60] deg without 0 (``--step``, default 2.5 deg: 48 angles, which include
the broadside-sum nulls near 30 deg and others within 0.2 deg), ``--trials`` CPIs per angle. The search grid
covers theta0 in [-60, 60] deg (0.5 deg) -- the field of view of the experiment, so that beams are laid over
the FOV as in the paper (10 deg -> 13 beams) and "auto" computes its worst-case gain over the FOV; the other
axes are the defaults. The estimator is the default engineered path (lossless block-sum decimation; the paper
decimates the data in Exp. 7, which costs SNR), ``n_targets=1``.

Per configuration: mean and worst (over the angles) success rates of the DOA (|dtheta| <= 1 deg and
|dv_r| <= 100 m/s), of the final v_r (|dv_r| <= 100 m/s) and of the Step-1 coarse v_r (grid cell within
100 m/s), the coverage (share of angles with DOA success >= 50 %), the beams used and their worst-case
normalised gain eta_min over the FOV (Eq. 22).

Acceptance 3 (issue 8): "auto" has a mean DOA success >= that of 10-deg beams, with no more beams than needed
for its eta_0 (every smaller equally spaced set has eta_min < eta_0).
Paper (Table 3, decimated data): broadside 9.9 % mean DOA success, 10-deg beams 69.0 % (worst 19.0 %).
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

PAPER = {"broadside": {"doa_mean": 0.099, "v_r_mean": 0.093}, "10 deg": {"doa_mean": 0.690, "doa_worst": 0.190,
                                                                       "v_r_mean": 0.824, "v_r_worst": 0.245}}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--trials", type=int, default=20, help="CPIs per angle (default 20)")
    p.add_argument("--step", type=float, default=2.5, help="theta0 sweep step [deg] (default 2.5)")
    p.add_argument("--snr", type=float, default=-30.0, help="per-sensor SNR [dB] (default -30)")
    p.add_argument("--min-beam-gain", type=float, default=None,
                   help="eta_0 of 'auto' (default: the estimator default)")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--threads", type=int, default=1, help="estimator n_threads (default 1)")
    p.add_argument("--out", type=Path, default=C.REPO / "experiments" / "results" / "wide_fov_auto.json")
    args = p.parse_args(argv)

    ula, sampling = scenarios.reference_array()
    fov = ds.Grid(-60.0, 60.0, 241)
    d = ds.SearchGrid()
    grid = ds.SearchGrid(fov, d.omega_e, d.v_r, d.a_r)
    auto = {"beam_spacing_deg": "auto"}
    if args.min_beam_gain is not None:
        auto["min_beam_gain"] = args.min_beam_gain
    configs = {"broadside": {}, "10 deg": {"beam_spacing_deg": 10.0}, "auto": auto}
    est = {k: ds.Estimator(ula, sampling, grid, n_threads=args.threads, **kw) for k, kw in configs.items()}
    eta0 = est["auto"].options.min_beam_gain

    angles = [a for a in np.arange(-60.0, 60.0 + 1e-9, args.step) if abs(a) > 1e-9]
    env = C.environment(args.threads)
    print(f"Wide FOV (SPEC exp7): one target (theta0, 0, 3000 m/s, 0), SNR {args.snr:g} dB per sensor, theta0 in"
          f" {len(angles)} angles over [-60, 60] deg without 0, {args.trials} CPIs each; grid theta0 [-60, 60] deg"
          f" (0.5 deg), decimation D = {est['auto'].decimation}, n_targets=1")
    C.print_environment(env)

    v_step = grid.v_r.step
    rng = np.random.default_rng(args.seed)
    succ = {k: {"doa": np.zeros((len(angles), args.trials), bool), "v_r": np.zeros((len(angles), args.trials), bool),
                "step1_v_r": np.zeros((len(angles), args.trials), bool)} for k in configs}
    times = {k: 0.0 for k in configs}
    t_start = time.perf_counter()
    for ia, th in enumerate(angles):
        for trial in range(args.trials):
            ph = float(rng.uniform(0, 2 * math.pi))
            truth = [ds.Target(float(th), 0.0, 3000.0, 0.0, scenarios.amplitude_for_snr(args.snr, 1.0, ph))]
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=C.new_seed(rng))
            for k, e in est.items():
                t0 = time.perf_counter()
                t = e.estimate(X, n_targets=1).targets[0]
                times[k] += time.perf_counter() - t0
                dv, dth = abs(t.v_r - 3000.0), abs(t.theta0_deg - th)
                succ[k]["doa"][ia, trial] = dth <= 1.0 and dv <= 100.0
                succ[k]["v_r"][ia, trial] = dv <= 100.0
                v_coarse = grid.v_r.lo + t.grid_index[2] * v_step
                succ[k]["step1_v_r"][ia, trial] = abs(v_coarse - 3000.0) <= 100.0
    wall = time.perf_counter() - t_start

    rows = {}
    n_cpi = len(angles) * args.trials
    for k, e in est.items():
        per_angle = {q: succ[k][q].mean(axis=1) for q in succ[k]}
        rows[k] = {
            "n_beams": int(len(e.beam_angles_deg)), "beams_deg": [float(b) for b in e.beam_angles_deg],
            "beam_gain": float(e.beam_gain),
            **{f"{q}_mean": float(per_angle[q].mean()) for q in per_angle},
            **{f"{q}_worst": float(per_angle[q].min()) for q in per_angle},
            "coverage": float(np.mean(per_angle["doa"] >= 0.5)),
            "worst_angles_deg": [float(angles[i]) for i in np.argsort(per_angle["doa"])[:3]],
            "ms_per_cpi": 1e3 * times[k] / n_cpi,
            "per_angle_doa": per_angle["doa"].tolist(),
        }
    hdr = (f"{'Step 1':>10} {'beams':>5} {'eta_min':>7} | {'DOA mean/worst':>15} {'v_r mean/worst':>15}"
           f" {'Step-1 v_r':>15} | {'coverage':>8} {'ms/CPI':>7}")
    print(hdr)
    print("-" * len(hdr))
    for k, r in rows.items():
        print(f"{k:>10} {r['n_beams']:5d} {r['beam_gain']:7.3f} | {100 * r['doa_mean']:6.1f} / {100 * r['doa_worst']:5.1f}"
              f"  {100 * r['v_r_mean']:6.1f} / {100 * r['v_r_worst']:5.1f}"
              f"  {100 * r['step1_v_r_mean']:6.1f} / {100 * r['step1_v_r_worst']:5.1f}"
              f" | {100 * r['coverage']:7.1f}% {r['ms_per_cpi']:7.1f}")
    print(f"success rates in % over {args.trials} CPIs per angle, mean / worst over the {len(angles)} angles; "
          f"eta_min over [-60, 60] deg (Eq. 22); auto: eta_0 = {eta0:g}")
    print("paper (Table 3, decimated data): broadside DOA 9.9 % mean; 10 deg DOA 69.0 / 19.0, v_r 82.4 / 24.5")
    print(f"loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    a, t10 = rows["auto"], rows["10 deg"]
    checks.add("auto: mean DOA success >= that of 10-deg beams", a["doa_mean"] >= t10["doa_mean"],
               f"{100 * a['doa_mean']:.1f} % vs {100 * t10['doa_mean']:.1f} %")
    smaller = [ds.worst_beam_gain(ula, np.linspace(-60.0, 60.0, k), fov) for k in range(2, a["n_beams"])]
    checks.add(f"auto: eta_min >= eta_0 = {eta0:g} with no more beams than needed",
               a["beam_gain"] >= eta0 and all(g < eta0 for g in smaller),
               f"{a['n_beams']} beams, eta_min {a['beam_gain']:.3f}; best of fewer beams "
               f"{max(smaller) if smaller else float('nan'):.3f}")
    rc = checks.report()
    C.write_json(args.out, {"name": "wide_fov_auto", "args": {k: str(v) if isinstance(v, Path) else v
                                                             for k, v in vars(args).items()},
                            "environment": env, "decimation": est["auto"].decimation, "angles_deg": angles,
                            "min_beam_gain": eta0, "paper": PAPER, "configs": rows, "checks": checks.items,
                            "passed": checks.passed})
    return rc


if __name__ == "__main__":
    sys.exit(main())
