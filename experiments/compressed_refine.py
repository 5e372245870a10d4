"""Compressed vs exact refinement (``refine_compression`` 0 vs 1, docs/algorithm.md Sec. 4) on the same CPIs.

Exp. 2 (two targets at 10 / 8 deg, 1500 / 4500 m/s, off grid at random, broadside sum; -20 and 0 dB per
sensor) and Table 1 (4 targets, 10-deg beams), ``--trials`` seeded trials each. Both estimators see the same
CPI in every trial. Printed per scenario and target: the theta0 and v_r RMSE of both, their ratio
(compressed / exact), the largest difference between the two estimates of one CPI in units of its CRB, and
the median over the CPIs of the fastest of 3 interleaved calls per CPI and configuration (1 thread), and its
ratio.

Acceptance: every RMSE ratio within [0.97, 1.03] (the compressed refinement is polished on the working data,
so it ends at the exact-cost optimum up to the LM stopping rule).

    python experiments/compressed_refine.py [--trials 50]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import dsrsic_cpp as ds
from dsrsic_cpp import scenarios


def _run(name, truth_fn, n_targets, kw, trials, seed0):
    ula, sampling = scenarios.reference_array()
    est = {c: ds.Estimator(ula, sampling, n_threads=1, refine_compression=c, **kw) for c in (1, 0)}
    err = {c: [] for c in est}
    times = {c: [] for c in est}
    worst_crb = 0.0
    for trial in range(trials):
        rng = np.random.default_rng(seed0 + trial)
        truth = truth_fn(rng)
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed0 + trial)
        res = {}
        best = {c: np.inf for c in est}
        for _rep in range(3):  # per CPI the fastest of 3 interleaved calls: a shared machine preempts calls
            for c, e in est.items():
                t0 = time.perf_counter()
                res[c] = e.estimate(X, n_targets)
                best[c] = min(best[c], time.perf_counter() - t0)
        for c in est:
            times[c].append(best[c])
        for c in est:
            # match each true target to its nearest estimate (sin-theta and Doppler cells)
            row = []
            for tg in truth:
                near = min(res[c].targets,
                           key=lambda r, tg=tg: ((np.sin(np.radians(r.theta0_deg)) - np.sin(np.radians(tg.theta0_deg)))
                                                 / 0.125) ** 2 + ((r.v_r - tg.v_r) / 200.0) ** 2)
                row.append((near.theta0_deg - tg.theta0_deg, near.v_r - tg.v_r))
            err[c].append(row)
        for a, b in zip(res[0].targets, res[1].targets):
            worst_crb = max(worst_crb, abs(a.theta0_deg - b.theta0_deg) / b.crb.theta0_deg,
                            abs(a.v_r - b.v_r) / b.crb.v_r)
    ok = True
    print(f"\n{name}: {trials} trials")
    print(f"  {'target':>6} {'theta RMSE exact':>17} {'compressed':>11} {'ratio':>7} {'v_r RMSE exact':>15} "
          f"{'compressed':>11} {'ratio':>7}")
    e1, e0 = np.array(err[1]), np.array(err[0])  # (trials, targets, 2)
    for p in range(e1.shape[1]):
        rt1, rt0 = np.sqrt(np.mean(e1[:, p, 0] ** 2)), np.sqrt(np.mean(e0[:, p, 0] ** 2))
        rv1, rv0 = np.sqrt(np.mean(e1[:, p, 1] ** 2)), np.sqrt(np.mean(e0[:, p, 1] ** 2))
        print(f"  {p:>6} {rt1:>13.5f} deg {rt0:>11.5f} {rt0 / rt1:>7.4f} {rv1:>11.4f} m/s {rv0:>11.4f} "
              f"{rv0 / rv1:>7.4f}")
        ok &= 0.97 <= rt0 / rt1 <= 1.03 and 0.97 <= rv0 / rv1 <= 1.03
    t1, t0 = 1e3 * np.median(times[1]), 1e3 * np.median(times[0])
    print(f"  largest |compressed - exact| of one CPI: {worst_crb:.4f} CRB")
    print(f"  median time per CPI (1 thread): exact {t1:.3f} ms, compressed {t0:.3f} ms, ratio {t0 / t1:.3f}")
    return ok


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--trials", type=int, default=50, help="seeded trials per scenario (default 50)")
    args = p.parse_args(argv)
    print(f"load average at the start: {os.getloadavg()[0]:.2f}")
    ok = True
    for snr in (-20.0, 0.0):
        ok &= _run(f"Exp. 2 at {snr:g} dB", lambda rng, s=snr: scenarios.exp2(s, 1.0, rng, offgrid=True), 2, {},
                   args.trials, 1000)
    ok &= _run("Table 1 (10-deg beams)", lambda rng: scenarios.table1(1.0, rng), 4, {"beam_spacing_deg": 10.0},
               args.trials, 2000)
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")
    print("PASS: every RMSE ratio within 3 %" if ok else "FAIL: an RMSE ratio outside [0.97, 1.03]")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
