"""Default grid vs the fixed 1 ms grid on long CPIs (issue 12): one target at 0 dB per sample.

For a 10 ms and a 40 ms CPI (M = 16, d = 0.1 m, lambda = 0.2 m; fs chosen so that K stays <= 5e4), 20
seeded trials with a random target (theta0 in [-60, 60] deg, omega_e in [-0.4, 0.4] 1/s, v_r in
[-7000, 7000] m/s, a_r in [-80, 80] m/s^2), automatic target count, 10-deg beams, estimated with the
default grid of the CPI (``default_grid(ula, sampling)``) and with ``SearchGrid()`` (the 1 ms steps, the
old default). Printed per CPI and grid: the reported target counts, and the errors of theta0 and v_r in
units of their CRB standard deviation (max |z|, RMS z, number of |z| > 2 among the 20 trials).

    .venv/bin/python experiments/default_grid_long_cpi.py
"""

from __future__ import annotations

import warnings

import numpy as np

import dsrsic_cpp as ds


def main() -> None:
    print(f"{'CPI':>6} {'grid':<14} {'counts':<40} {'max|z| th, v':>14} {'rms z th, v':>12} {'|z|>2':>6}")
    for T, fs in ((10e-3, 1e6), (40e-3, 1.25e6)):
        ula, smp = ds.ULA(16, 0.1, 0.2), ds.Sampling(fs, int(round(T * fs)))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ds.CoarseGridWarning)  # the 1 ms grid is coarse here, on purpose
            grids = {"default_grid": ds.Estimator(ula, smp, beam_spacing_deg=10.0),
                     "SearchGrid()": ds.Estimator(ula, smp, ds.SearchGrid(), beam_spacing_deg=10.0)}
        rng = np.random.default_rng(20261216)  # the seed of tests/python/test_default_grid.py
        cases = []
        for _ in range(20):
            t = ds.Target(rng.uniform(-60, 60), rng.uniform(-0.4, 0.4), rng.uniform(-7000, 7000),
                          rng.uniform(-80, 80), np.exp(2j * np.pi * rng.uniform()))
            cases.append((t, ds.simulate(ula, smp, [t], noise_power=1.0, seed=int(rng.integers(2**63)))))
        for name, est in grids.items():
            counts, z = [], []
            for t, X in cases:
                r = est.estimate(X)
                counts.append(len(r.targets))
                b = ds.crb(ula, smp, [t], noise_power=1.0)[0]
                e = r.targets[0]
                z.append(((e.theta0_deg - t.theta0_deg) / b.theta0_deg, (e.v_r - t.v_r) / b.v_r))
            z = np.abs(np.asarray(z))
            mx, rms = z.max(axis=0), np.sqrt((z**2).mean(axis=0))
            print(f"{1e3 * T:4.0f}ms {name:<14} {' '.join(map(str, counts)):<40} {mx[0]:6.3g} {mx[1]:6.3g} "
                  f"{rms[0]:5.3g} {rms[1]:5.3g} {int((z > 2).sum()):6d}")


if __name__ == "__main__":
    main()
