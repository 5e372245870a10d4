"""Shared helpers (small setups, random targets) and tolerances of the Python test suite."""

from __future__ import annotations

import numpy as np

import dsrsic_cpp as ds

# Cross-validation tolerances, compiled vs NumPy reference, per quantity (see test_cross_validation.py).
# Refinement stops on a scaled step of 1e-3 in both implementations (the last Newton step is taken: the
# error left is ~1e-6), so parameters agree closely; omega_e and a_r are weakly observable, loosely.
TOL = {
    "theta0_deg": 1e-5,
    "v_r": 1e-3,
    "omega_e": 5e-3,
    "a_r": 5.0,
    "amplitude_rel": 1e-6,
    "energy_rel": 1e-6,  # the compiled Step-1 map is updated by a series truncated at 1e-4 of an atom
    "crb_rel": 1e-4,  # per-target CRB: working-axis cross moments (< 1e-6) at estimates agreeing to TOL
}


def small_setup(M: int = 8, K: int = 2000, fs: float = 2e6):
    """A small array/sampling (lambda = 0.2 m, d = lambda/2) for fast tests."""
    return ds.ULA(M, 0.1, 0.2), ds.Sampling(fs, K)


def small_grid(n_theta: int = 61, n_omega: int = 3, n_v: int = 41, n_a: int = 3) -> ds.SearchGrid:
    return ds.SearchGrid(ds.Grid(-60.0, 60.0, n_theta), ds.Grid(-0.5, 0.5, n_omega),
                         ds.Grid(-8000.0, 8000.0, n_v), ds.Grid(-100.0, 100.0, n_a))


def random_targets(rng: np.random.Generator, n: int, grid: ds.SearchGrid, snr_db=(-5.0, 5.0),
                   on_grid: bool = False) -> list[ds.Target]:
    """n targets with distinct v_r cells, random phases; on_grid snaps every parameter to the grid."""
    th, om, vr, ar = (np.asarray(g.points()) for g in (grid.theta0_deg, grid.omega_e, grid.v_r, grid.a_r))
    v_idx = rng.choice(np.arange(2, len(vr) - 2), size=n, replace=False)
    out = []
    for i in range(n):
        snr = rng.uniform(*snr_db)
        amp = 10 ** (snr / 20) * np.exp(2j * np.pi * rng.uniform())
        if on_grid:
            t = ds.Target(float(rng.choice(th[2:-2])), float(rng.choice(om)), float(vr[v_idx[i]]),
                          float(rng.choice(ar)), complex(amp))
        else:
            t = ds.Target(float(rng.uniform(th[2], th[-3])), float(rng.uniform(om[0], om[-1])),
                          float(vr[v_idx[i]] + rng.uniform(-0.5, 0.5) * grid.v_r.step),
                          float(rng.uniform(ar[0], ar[-1])), complex(amp))
        out.append(t)
    return out
