"""The ``dsrsic`` command line. ``dsrsic demo`` runs the Table-1 scenario and prints truth vs estimate."""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def _demo(args) -> int:
    import dsrsic_cpp as ds
    from dsrsic_cpp import scenarios

    ula, sampling = scenarios.reference_array()
    est = ds.Estimator(ula, sampling, beam_spacing_deg=args.beam_spacing)
    print("dsrsic demo: paper Table 1 (M = 16, lambda = 0.2 m, fs = 25 MHz, K = 25000, T = 1 ms)")
    print(f"  estimator: default grid, multi-beam {args.beam_spacing:g} deg "
          f"({len(est.beam_angles_deg)} beams), refinement on, decimation D = {est.decimation}")
    worst_th = worst_v = 0.0
    for trial in range(args.trials):
        rng = np.random.default_rng(args.seed + trial)
        truth = scenarios.table1(rng=rng)
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=args.seed + trial)
        t0 = time.perf_counter()
        res = est.estimate(X, n_targets=len(truth))
        dt = time.perf_counter() - t0
        print(f"\ntrial {trial} (seed {args.seed + trial}): estimate() took {dt * 1e3:.1f} ms")
        print(f"  {'':>6} {'theta0 deg':>22} {'omega_e 1/s':>16} {'v_r m/s':>22} {'a_r m/s^2':>16}"
              f" {'SNR dB':>14}")
        used = set()
        for i, t in enumerate(truth):
            # match each true target to the nearest unused estimate in (theta, v_r)
            cand = [(abs(e.theta0_deg - t.theta0_deg) + abs(e.v_r - t.v_r) / 100.0, j)
                    for j, e in enumerate(res.targets) if j not in used]
            _, j = min(cand)
            used.add(j)
            e = res.targets[j]
            snr_t = 20 * np.log10(abs(t.amplitude))
            snr_e = 20 * np.log10(max(abs(e.amplitude), 1e-300))
            worst_th = max(worst_th, abs(e.theta0_deg - t.theta0_deg))
            worst_v = max(worst_v, abs(e.v_r - t.v_r))
            print(f"  T{i + 1} true {t.theta0_deg:10.3f} {t.omega_e:16.3f} {t.v_r:22.2f} {t.a_r:16.1f}"
                  f" {snr_t:14.2f}")
            print(f"     est  {e.theta0_deg:10.3f} {e.omega_e:16.3f} {e.v_r:22.2f} {e.a_r:16.1f}"
                  f" {snr_e:14.2f}   (extracted #{j + 1})")
            b, flag = e.crb, e.unobservable
            cells = [f"{'n/o' if f else '+-'} {v:.3g}" for v, f in
                     zip((b.theta0_deg, b.omega_e, b.v_r, b.a_r), flag)]
            print(f"     CRB  {cells[0]:>10} {cells[1]:>16} {cells[2]:>22} {cells[3]:>16}")
    print(f"\nworst |theta0 error| = {worst_th:.3f} deg, worst |v_r error| = {worst_v:.2f} m/s "
          f"over {args.trials} trial(s)")
    print("CRB: standard deviation of each estimate (Cramer-Rao bound at the joint final estimates, estimated"
          " noise power); n/o: the bound exceeds the search range, not observable in this CPI.")
    print("note: omega_e and a_r are barely observable in a 1 ms CPI; their estimates stay inside the "
          "search box.")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="dsrsic", description="Dynamic DOA estimation by D-SR-SIC.")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="run the paper's Table-1 scenario and print truth vs estimate")
    demo.add_argument("--trials", type=int, default=3, help="number of seeded CPIs (default 3)")
    demo.add_argument("--seed", type=int, default=1, help="first seed (default 1)")
    demo.add_argument("--beam-spacing", type=float, default=10.0, help="multi-beam spacing [deg]")
    args = parser.parse_args(argv)
    if args.command == "demo":
        return _demo(args)
    parser.error(f"unknown command {args.command}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
