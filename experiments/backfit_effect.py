"""Exp. 2: what separates the default estimator from the paper's algorithm — RMSE of target 1 (10 deg,
extracted first) for the default, ``profile="paper"`` (Algorithm 1 as written; per CPI within 1e-4 CRB of the
literal NumPy oracle, experiments/literal_vs_compiled.py), the paper path plus one RELAX backfitting cycle, and
the default without backfitting and joint refinement; theta0 at the paper reference (t = 0) and at the CPI
centre, v_r and omega_e. Same CPIs for all four (seeded, off-grid as scenarios.exp2).

Shows: the default equals the paper path + backfitting (within ~1 %), and the paper's SIC leaves target 1's
v_r biased by the still-uncancelled target 2 (RMSE ~2.5 m/s at any SNR).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import scenarios  # noqa: E402

PAPER_PLUS_BACKFIT = dict(decimation=1, max_thinning_loss_db=0, search_decimation=1, map_series=False,
                          joint_refine="off", backfit_cycles=1)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--trials", type=int, default=100, help="trials per SNR (default 100)")
    p.add_argument("--snr", type=float, nargs="+", default=[-20.0, 0.0], help="per-sensor SNRs [dB]")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--out", type=Path, default=C.REPO / "experiments" / "results" / "backfit_effect.json")
    args = p.parse_args(argv)
    ula, smp = scenarios.reference_array()
    ests = {"default": ds.Estimator(ula, smp, n_threads=1),
            "paper": ds.Estimator(ula, smp, profile="paper", n_threads=1),
            "paper + 1 backfit": ds.Estimator(ula, smp, n_threads=1, **PAPER_PLUS_BACKFIT),
            "default, no backfit/joint": ds.Estimator(ula, smp, backfit_cycles=0, joint_refine="off", n_threads=1)}
    tc = ds.cpi_centre(smp)
    env = C.environment(1)
    print(f"backfit_effect: Exp. 2 target 1, {args.trials} trials per SNR, seed {args.seed}")
    C.print_environment(env)
    rng = np.random.default_rng(args.seed)
    out = {}
    for snr in args.snr:
        err = {k: {"theta0_t0": [], "theta0_centre": [], "v_r": [], "omega_e": []} for k in ests}
        for _ in range(args.trials):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            X = ds.simulate(ula, smp, truth, noise_power=1.0, seed=C.new_seed(rng))
            t = truth[0]
            t_c = ds.to_reference(ula, t, reference_epoch=tc)
            for k, e in ests.items():
                r = e.estimate(X, n_targets=2)
                est = r.targets[C.match(truth, r.targets)[0]]
                e_c = ds.to_reference(ula, ds.Target(est.theta0_deg, est.omega_e, est.v_r, est.a_r),
                                      reference_epoch=tc)
                err[k]["theta0_t0"].append(est.theta0_deg - t.theta0_deg)
                err[k]["theta0_centre"].append(e_c.theta0_deg - t_c.theta0_deg)
                err[k]["v_r"].append(est.v_r - t.v_r)
                err[k]["omega_e"].append(est.omega_e - t.omega_e)
        out[str(snr)] = {k: {q: C.rmse(v) for q, v in d.items()} for k, d in err.items()}
        print(f"\nSNR {snr:g} dB, target 1 RMSE: theta0 at t = 0 [deg], theta0 at the CPI centre [deg], v_r [m/s],"
              " omega_e [1/s]")
        for k, d in out[str(snr)].items():
            print(f"  {k:28s} {d['theta0_t0']:.5f}  {d['theta0_centre']:.5f}  {d['v_r']:.4f}  {d['omega_e']:.4f}")
        ref = out[str(snr)]["paper"]
        for k in ("default", "paper + 1 backfit"):
            print(f"  {k} / paper: " + ", ".join(f"{q} {out[str(snr)][k][q] / ref[q]:.3f}" for q in ref))
    C.write_json(args.out, {"name": "backfit_effect", "args": {k: str(v) for k, v in vars(args).items()},
                            "environment": env, "rmse_target1": out})
    return 0


if __name__ == "__main__":
    sys.exit(main())
