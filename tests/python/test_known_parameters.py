"""Prior knowledge of omega_e and a_r through the search grid (docs/algorithm.md section 3): a one-point grid
fixes the parameter (reported exactly, never moved by the refinement), a narrower grid bounds it."""

from __future__ import annotations

import numpy as np
import pytest

import dsrsic_cpp as ds
from dsrsic_cpp import reference, scenarios


@pytest.mark.parametrize("module", [ds, reference])
def test_one_point_grids_fix_omega_e_and_a_r(module):
    ula, smp = scenarios.reference_array(n_snapshots=5000)
    truth = [ds.Target(12.0, 0.3, 2100.0, 40.0, 1.0 + 0.5j), ds.Target(-31.0, 0.3, -3300.0, 40.0, 0.8j)]
    X = ds.simulate(ula, smp, truth, noise_power=0.01, seed=3)
    grid = ds.SearchGrid(omega_e=ds.Grid(0.3, 0.3, 1), a_r=ds.Grid(40.0, 40.0, 1))
    res = module.Estimator(ula, smp, grid).estimate(X, 2)
    got = sorted(res.targets, key=lambda t: t.v_r)
    want = sorted(truth, key=lambda t: t.v_r)
    for g, w in zip(got, want):
        assert g.omega_e == 0.3 and g.a_r == 40.0  # exactly the prior, not a refined value
        assert abs(g.theta0_deg - w.theta0_deg) < 0.01 and abs(g.v_r - w.v_r) < 1.0
        assert g.refine_status == "converged"


def test_narrowed_box_bounds_the_refinement():
    """omega_e and a_r stay inside a narrowed box even when the truth lies outside it; theta0 and v_r are
    still found (the box only removes freedom the CPI cannot resolve)."""
    ula, smp = scenarios.reference_array(n_snapshots=5000)
    truth = [ds.Target(20.0, 0.45, 1500.0, 90.0, 2.0)]
    X = ds.simulate(ula, smp, truth, noise_power=1.0, seed=4)
    grid = ds.SearchGrid(omega_e=ds.Grid(-0.1, 0.2, 3), a_r=ds.Grid(-20.0, 20.0, 3))
    for module in (ds, reference):
        (t,) = module.Estimator(ula, smp, grid).estimate(X, 1).targets
        assert -0.1 <= t.omega_e <= 0.2 and -20.0 <= t.a_r <= 20.0
        assert abs(t.theta0_deg - 20.0) < 0.2 and abs(t.v_r - 1500.0) < 5.0


def test_fixing_a_known_parameter_lowers_the_doa_error_towards_its_bound():
    """Monte Carlo (40 seeded trials, -10 dB, one Exp-2-like target): with omega_e and a_r fixed at the truth,
    the theta0 RMSE is within 1.4x CRB(omega_e, a_r known) and below the default box's RMSE."""
    ula, smp = scenarios.reference_array()
    rng = np.random.default_rng(12)
    w0 = 0.1 * np.cos(np.radians(10.0))
    fixed = ds.Estimator(ula, smp, ds.SearchGrid(omega_e=ds.Grid(w0, w0, 1), a_r=ds.Grid(0.0, 0.0, 1)))
    free = ds.Estimator(ula, smp)
    e_fixed, e_free = [], []
    for _ in range(40):
        th = 10.0 + rng.uniform(-0.25, 0.25)
        truth = [ds.Target(th, w0, 1500.0 + rng.uniform(-25, 25), 0.0, scenarios.amplitude_for_snr(-10.0))]
        X = ds.simulate(ula, smp, truth, seed=int(rng.integers(2**32)))
        e_fixed.append(fixed.estimate(X, 1).targets[0].theta0_deg - th)
        e_free.append(free.estimate(X, 1).targets[0].theta0_deg - th)
    bound = ds.crb(ula, smp, truth, known=("omega_e", "a_r"))[0].theta0_deg
    rmse_fixed, rmse_free = np.sqrt(np.mean(np.square(e_fixed))), np.sqrt(np.mean(np.square(e_free)))
    assert rmse_fixed <= 1.4 * bound
    assert rmse_fixed < rmse_free
