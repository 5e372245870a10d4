"""Per-target uncertainty in every estimate (tracker issue 4 (c)): TargetEstimate.crb and .unobservable.

The compiled estimator evaluates the cross-target FIM blocks on the working samples (block-sum rule and a
drift series, docs/algorithm.md section 8); it is checked here against the exact crb() at the same
estimates (tolerance 1e-5 relative; the approximation error measured on these scenarios is < 1e-6) and
against the NumPy reference, which uses the explicit full-rate Jacobian.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_targets, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import reference, scenarios

CENTRE = {"reference_epoch": "centre", "reference_element": "centre"}
NAMES = ("theta0_deg", "omega_e", "v_r", "a_r")
RTOL_APPROX = 1e-5


def _paper_targets(res, ula, sampling):
    out = []
    for t in res.targets:
        tgt = ds.Target(t.theta0_deg, t.omega_e, t.v_r, t.a_r, t.amplitude)
        if res.reference_epoch != 0.0 or res.reference_element != 0.0:
            tgt = ds.from_reference(ula, tgt, reference_epoch=res.reference_epoch,
                                    reference_element=res.reference_element)
        out.append(tgt)
    return out


def _std(b):
    return np.array([getattr(b, n) for n in NAMES])


@pytest.mark.parametrize("ref", [{}, CENTRE])
@pytest.mark.parametrize("decimation", [0, 1])
@pytest.mark.parametrize("seed", [0, 1])
def test_matches_exact_crb_at_estimates(ref, decimation, seed):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = random_targets(rng, 3, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
    res = ds.Estimator(ula, sampling, grid, decimation=decimation, **ref).estimate(X, 3)
    exact = ds.crb(ula, sampling, _paper_targets(res, ula, sampling), noise_power=res.noise_power,
                   reference_epoch=res.reference_epoch, reference_element=res.reference_element)
    for t, b in zip(res.targets, exact):
        np.testing.assert_allclose(_std(t.crb), _std(b), rtol=RTOL_APPROX)


@pytest.mark.parametrize("ref", [{}, CENTRE])
def test_table1_cpi_matches_exact_crb(ref):
    """Default Table-1 CPI (4 targets incl. the close -10/-12 deg pair, D = 25)."""
    ula, sampling = scenarios.reference_array()
    X = ds.simulate(ula, sampling, scenarios.table1(), noise_power=1.0, seed=8)
    res = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, **ref).estimate(X, 4)
    exact = ds.crb(ula, sampling, _paper_targets(res, ula, sampling), noise_power=res.noise_power,
                   reference_epoch=res.reference_epoch, reference_element=res.reference_element)
    for t, b in zip(res.targets, exact):
        np.testing.assert_allclose(_std(t.crb), _std(b), rtol=RTOL_APPROX)
        assert (t.crb.reference_epoch, t.crb.reference_element) == (b.reference_epoch, b.reference_element)
        # the documented rule, per parameter
        widths = (180.0, 1.0, 16000.0, 200.0)
        assert t.unobservable == tuple(bool(not s < w) for s, w in zip(_std(t.crb), widths))
    # over 1 ms the drift and acceleration of these targets are not observable, the DOA and v_r are
    assert all(t.unobservable[3] for t in res.targets)
    assert not any(t.unobservable[0] or t.unobservable[2] for t in res.targets)


def test_neighbours_are_accounted_for():
    """Two targets in one resolution cell: the joint bound is larger than each target's bound alone."""
    ula, sampling = small_setup()
    grid = small_grid()
    truth = [ds.Target(10.0, 0.0, 1500.0, 0.0, 3.0), ds.Target(14.0, 0.0, 1650.0, 0.0, 3.0j)]
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=4)
    res = ds.Estimator(ula, sampling, grid).estimate(X, 2)
    for t, p in zip(res.targets, _paper_targets(res, ula, sampling)):
        alone = ds.crb(ula, sampling, [p], noise_power=res.noise_power)[0]
        assert t.crb.theta0_deg > 1.05 * alone.theta0_deg


def test_compiled_matches_reference():
    rng = np.random.default_rng(21)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = random_targets(rng, 2, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=21)
    kw = {"refine_step_tol": 1e-9, **CENTRE}
    got = ds.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    want = reference.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    for g, w in zip(got.targets, want.targets):
        np.testing.assert_allclose(_std(g.crb), _std(w.crb), rtol=RTOL_APPROX)
        assert g.unobservable == w.unobservable


@pytest.mark.parametrize("cls", [ds.Estimator, reference.Estimator])
def test_pinned_dimensions_are_known(cls):
    """A one-point grid pins the parameter: std 0, not flagged, and the others' bound is the one with it known."""
    ula, sampling = small_setup()
    grid = ds.SearchGrid(ds.Grid(-60.0, 60.0, 61), ds.Grid(0.0, 0.0, 1), ds.Grid(-8000.0, 8000.0, 41),
                         ds.Grid(0.0, 0.0, 1))
    truth = [ds.Target(20.0, 0.0, 1000.0, 0.0, 2.0)]
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=2)
    res = cls(ula, sampling, grid).estimate(X, 1)
    t = res.targets[0]
    assert t.crb.omega_e == 0.0
    assert t.crb.a_r == 0.0
    assert t.unobservable == (False, False, False, False)
    want = ds.crb(ula, sampling, _paper_targets(res, ula, sampling), noise_power=res.noise_power,
                  known=("omega_e", "a_r"))[0]
    np.testing.assert_allclose(_std(t.crb), _std(want), rtol=RTOL_APPROX)


@pytest.mark.parametrize("cls", [ds.Estimator, reference.Estimator])
def test_uncertainty_off_and_noise_free(cls):
    ula, sampling = small_setup()
    grid = small_grid()
    X = ds.simulate(ula, sampling, [ds.Target(5.0, 0.0, 2000.0, 0.0)], noise_power=0.0, seed=1)
    off = cls(ula, sampling, grid, uncertainty=False).estimate(X, 1).targets[0]
    assert _std(off.crb).tolist() == [0.0] * 4
    assert off.unobservable == (False,) * 4
    # noise-free data: the estimated noise power (residual of a 1e-3 curvature-width refinement) and so
    # the bound are tiny (the bound at unit noise is ~1e-2 deg / 1e1 m/s here)
    on = cls(ula, sampling, grid).estimate(X, 1)
    assert on.noise_power < 1e-10
    assert np.all(_std(on.targets[0].crb)[[0, 2]] < 1e-4)


def test_uncertainty_does_not_change_estimates_and_is_thread_invariant():
    ula, sampling = scenarios.reference_array()
    X = ds.simulate(ula, sampling, scenarios.table1(), noise_power=1.0, seed=9)
    runs = [ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=n, uncertainty=u, **CENTRE).estimate(X, 4)
            for n, u in ((1, True), (2, True), (1, False))]
    for a, b, c in zip(*(r.targets for r in runs)):
        assert a.crb == b.crb
        assert a.unobservable == b.unobservable
        assert (a.theta0_deg, a.v_r, a.amplitude) == (c.theta0_deg, c.v_r, c.amplitude)
