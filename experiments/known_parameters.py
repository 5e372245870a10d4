"""Known or narrowed omega_e / a_r (issue "Accuracy", well-posed parameters, item a): Exp 2 with the search box
narrowed from navigation / ephemeris knowledge, against the default box and the CRBs.

Over a 1 ms CPI omega_e and a_r are nearly unobservable, and with the paper's reference (t = 0, sensor 0)
theta0 and v_r are correlated with them, so the all-unknown bound is about twice the bound with omega_e and
a_r known. The estimator accepts prior knowledge through its SearchGrid: a one-point grid
``Grid(a, a, 1)`` fixes a parameter (the refinement then never moves it), a narrower grid bounds it.
Exp 2 targets (10 / 8 deg, 1500 / 4500 m/s, omega_e = omega_0 cos theta0 with omega_0 = 0.1 / 0.15 1/s,
a_r = 0), off-grid, both at the same SNR. Configurations:

* ``default``: the default box (omega_e in [-0.5, 0.5] 1/s, a_r in [-100, 100] m/s^2);
* ``a_r known``: a_r fixed at its true value 0 (``Grid(0, 0, 1)``), omega_e default;
* ``a_r known, omega_e narrowed``: a_r fixed, omega_e in [0.08, 0.17] 1/s (a navigation-grade prior on the
  platform's rotation that covers both targets).

Printed per SNR and target: RMSE of theta0 and v_r, the CRB with all unknown (A), with a_r known (a) and with
omega_e and a_r known (K), and RMSE / CRB. Checks: with a_r fixed, RMSE <= 1.25 x CRB(a_r known) at every SNR
(the estimator uses what it is told); narrowing omega_e never costs more than 5 % of RMSE against
``a_r known`` and brings theta0 to <= 1.25 x CRB(omega_e, a_r known) at -20 dB.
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

BOUNDS = {"A": (), "a": ("a_r",), "K": ("omega_e", "a_r")}
CONFIGS = {
    "default": ds.SearchGrid(),
    "a_r known": ds.SearchGrid(a_r=ds.Grid(0.0, 0.0, 1)),
    "a_r known, omega_e narrowed": ds.SearchGrid(omega_e=ds.Grid(0.08, 0.17, 3), a_r=ds.Grid(0.0, 0.0, 1)),
}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    C.add_common_args(p, "known_parameters", trials=100, trials_help="trials per SNR")
    p.add_argument("--snr", type=float, nargs="+", default=[-20.0, -10.0, 0.0], help="per-sensor SNRs [dB]")
    args = p.parse_args(argv)

    ula, sampling = scenarios.reference_array(args.snapshots)
    ests = {name: ds.Estimator(ula, sampling, g, beam_spacing_deg=args.beam_spacing or None,
                               n_threads=args.threads) for name, g in CONFIGS.items()}
    env = C.environment(args.threads)
    print(f"Known / narrowed omega_e and a_r: Exp 2 (2 targets, 10 / 8 deg) off-grid, K = {args.snapshots},"
          f" Step 1 on {C.step1_text(ests['default'])}, default refinement, {args.trials} trials per SNR")
    C.print_environment(env)
    for name, g in CONFIGS.items():
        print(f"  {name:<28}: omega_e {g.omega_e.lo:g} .. {g.omega_e.hi:g} ({g.omega_e.n} points),"
              f" a_r {g.a_r.lo:g} .. {g.a_r.hi:g} ({g.a_r.n} points)")

    rng = np.random.default_rng(args.seed)
    n_t = 2
    rows, t_start = [], time.perf_counter()
    for snr in args.snr:
        err = {c: {p_: np.full((args.trials, n_t), np.nan) for p_ in C.PARAMS} for c in CONFIGS}
        var = {b: {p_: np.zeros(n_t) for p_ in C.REPORTED} for b in BOUNDS}
        for trial in range(args.trials):
            truth = scenarios.exp2(snr, rng=rng, offgrid=True)
            X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=C.new_seed(rng))
            for c, est in ests.items():
                C.estimate_trial(est, X, truth, n_t, err[c], trial)
            for b, known in BOUNDS.items():
                for i, bi in enumerate(ds.crb(ula, sampling, truth, noise_power=1.0, known=known)):
                    for p_ in C.REPORTED:
                        var[b][p_][i] += getattr(bi, p_) ** 2 / args.trials
        crb = {b: {p_: np.sqrt(var[b][p_]) for p_ in C.REPORTED} for b in BOUNDS}
        for i in range(n_t):
            for p_ in C.REPORTED:
                rows.append({"snr_db": snr, "target": i + 1, "param": p_,
                             "crb": {b: float(crb[b][p_][i]) for b in BOUNDS},
                             "rmse": {c: C.rmse(err[c][p_][:, i]) for c in CONFIGS},
                             "omega_e_rmse": {c: C.rmse(err[c]["omega_e"][:, i]) for c in CONFIGS}})
    wall = time.perf_counter() - t_start

    names = list(CONFIGS)
    print("\nRMSE and RMSE / CRB (A: all unknown, a: a_r known, K: omega_e and a_r known); theta0 deg, v_r m/s")
    hdr = (f"{'SNR':>5} {'t':>1} {'param':>6} | {'CRB A':>8} {'CRB a':>8} {'CRB K':>8} | "
           + " | ".join(f"{n[:28]:>28}" for n in names))
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        cells = []
        for n in names:
            ref = "a" if "a_r known" in n else "A"
            cells.append(f"{r['rmse'][n]:8.5f} /{ref} {r['rmse'][n] / r['crb'][ref]:5.2f} /K"
                         f" {r['rmse'][n] / r['crb']['K']:5.2f}")
        print(f"{r['snr_db']:5.0f} {r['target']:1d} {'theta0' if r['param'] == 'theta0_deg' else 'v_r':>6} |"
              f" {r['crb']['A']:8.5f} {r['crb']['a']:8.5f} {r['crb']['K']:8.5f} | " + " | ".join(cells))
    print(f"loop wall time {wall:.1f} s\n")

    checks = C.Checks()
    for r in rows:
        tag = f"SNR {r['snr_db']:g} dB target {r['target']} {r['param']}"
        q = r["rmse"]["a_r known"] / r["crb"]["a"]
        checks.add(f"{tag}: a_r fixed, RMSE <= 1.25 x CRB(a_r known)", q <= 1.25, f"ratio {q:.3f}")
        q = r["rmse"]["a_r known, omega_e narrowed"] / r["rmse"]["a_r known"]
        checks.add(f"{tag}: omega_e narrowed costs <= 5 % of RMSE", q <= 1.05, f"ratio {q:.3f}")
        if r["snr_db"] == -20.0 and r["param"] == "theta0_deg":
            q = r["rmse"]["a_r known, omega_e narrowed"] / r["crb"]["K"]
            checks.add(f"{tag}: omega_e narrowed, RMSE <= 1.25 x CRB(omega_e, a_r known)", q <= 1.25,
                       f"ratio {q:.3f}")
    rc = checks.report()
    C.write_json(args.out, {"name": "known_parameters",
                            "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
                            "environment": env,
                            "configs": {n: {"omega_e": [g.omega_e.lo, g.omega_e.hi, g.omega_e.n],
                                            "a_r": [g.a_r.lo, g.a_r.hi, g.a_r.n]} for n, g in CONFIGS.items()},
                            "rows": rows, "checks": checks.items, "passed": checks.passed})
    return rc


if __name__ == "__main__":
    sys.exit(main())
