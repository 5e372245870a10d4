"""Compressed refinement (docs/algorithm.md Sec. 4, ``refine_compression``): the compressed + polished estimate
is the exact-cost optimum again (equal to the exact refinement's within a small fraction of the CRB), a start
several cells away still converges, the option is validated by name (and fixed by ``profile="paper"``), and
1 and 2 threads give the same bits."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import reference, scenarios

IMPLEMENTATIONS = {"cpp": ds.Estimator, "reference": reference.Estimator}


def _pairs(a: ds.Result, b: ds.Result):
    assert len(a.targets) == len(b.targets)
    return list(zip(a.targets, b.targets))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_table1_compressed_equals_exact_within_a_fraction_of_the_crb(seed):
    """Table-1 CPIs (4 targets, noise): compressed and exact refinement stop on 1e-3-width steps around the
    same optimum, so they differ by ~1e-3 curvature widths: below 10 % of each target's CRB (the largest
    difference, ~7 %, is along the nearly flat omega_e direction coupled to theta0, where one stops at the
    omega_e bound and the other just inside)."""
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(100 + seed)
    X = ds.simulate(ula, sampling, scenarios.table1(1.0, rng), noise_power=1.0, seed=seed)
    comp = ds.Estimator(ula, sampling, beam_spacing_deg=10.0).estimate(X, 4)
    exact = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, refine_compression=1).estimate(X, 4)
    for c, e in _pairs(comp, exact):
        assert c.grid_index == e.grid_index
        assert abs(c.theta0_deg - e.theta0_deg) <= 0.1 * e.crb.theta0_deg
        assert abs(c.v_r - e.v_r) <= 0.1 * e.crb.v_r
        np.testing.assert_allclose(c.amplitude, e.amplitude, rtol=1e-3)
        assert c.refine_status == "converged"
    # the residual energy is stationary at the optimum: ~1e-3-width differences change it by ~1e-6 of a target
    np.testing.assert_allclose(comp.residual_energy, exact.residual_energy, rtol=1e-6)


@pytest.mark.parametrize("snr_db", [-20.0, 0.0])
def test_exp2_pair_compressed_equals_exact(snr_db):
    ula, sampling = scenarios.reference_array()
    for seed in range(3):
        rng = np.random.default_rng(200 + seed)
        X = ds.simulate(ula, sampling, scenarios.exp2(snr_db, 1.0, rng, offgrid=True), noise_power=1.0, seed=seed)
        comp = ds.Estimator(ula, sampling).estimate(X, 2)
        exact = ds.Estimator(ula, sampling, refine_compression=1).estimate(X, 2)
        for c, e in _pairs(comp, exact):
            assert abs(c.theta0_deg - e.theta0_deg) <= 0.1 * e.crb.theta0_deg
            assert abs(c.v_r - e.v_r) <= 0.1 * e.crb.v_r


@pytest.mark.parametrize("v_start", [1090.0, 1500.0])
def test_far_start_still_converges(v_start):
    """The mirror's compressed refinement from a start 1.5 deg and 0.45 (90 m/s) or 2.5 (500 m/s) Doppler cells
    away: the polishing runs (it is never skipped) and ends where the exact LM ends, within the 1e-6-width
    stopping rule: the target's optimum from inside the main lobe, the same sidelobe maximum from beyond it
    (both are local maximisers)."""
    ula, sampling = small_setup()
    grid = small_grid()
    truth = ds.Target(5.0, 0.0, 1000.0, 0.0, 2.0)
    X = ds.simulate(ula, sampling, [truth], noise_power=1.0, seed=9)
    est = reference.Estimator(ula, sampling, grid, decimation=1, refine_step_tol=1e-6)
    assert est._compression_block == 50  # K' = 2000: 40 blocks of 50 samples
    Y, t = reference.decimate(X, 1, sampling.fs)
    far = np.array([np.sin(np.radians(6.5)), 0.0, v_start, 0.0])
    u_exact, _, _ = est._refine(Y, t, np.array([np.sin(np.radians(5.0)), 0.0, 1000.0, 0.0]) if v_start < 1200 else far)
    u, c, status, iterations = est._refine_compressed(Y, t, far, 0.0)
    assert status == "converged" and iterations >= 3
    np.testing.assert_allclose(np.degrees(np.arcsin(u[0])), np.degrees(np.arcsin(u_exact[0])), atol=1e-4)
    np.testing.assert_allclose(u[2], u_exact[2], atol=2e-3)
    A = np.exp(-1j * reference.engineered._psi(est._k0, est._d, est._M, *u, t))
    np.testing.assert_allclose(c, np.vdot(A, Y), rtol=1e-8)  # Taylor amplitude == the correlation


@pytest.mark.parametrize("module", list(IMPLEMENTATIONS))
@pytest.mark.parametrize(("value", "exc", "match"), [
    (-1, ValueError, "refine_compression"),
    (7, ValueError, "refine_compression: a forced block length must divide"),  # K' = 1000 (decimation 2)
    (500, ValueError, "K' / D_c >= 4"),
    (2.5, TypeError, "refine_compression"),
    ("auto", TypeError, "refine_compression"),
    (True, TypeError, "refine_compression"),
])
def test_bad_refine_compression_is_refused_by_name(module, value, exc, match):
    ula, sampling = small_setup()
    with pytest.raises(exc, match=match):
        IMPLEMENTATIONS[module](ula, sampling, small_grid(), decimation=2, refine_compression=value)


@pytest.mark.parametrize("module", list(IMPLEMENTATIONS))
def test_paper_profile_keeps_the_exact_refinement(module):
    ula, sampling = small_setup()
    with pytest.raises(ValueError, match="refine_compression.*paper"):
        IMPLEMENTATIONS[module](ula, sampling, small_grid(), profile="paper", refine_compression=0)
    IMPLEMENTATIONS[module](ula, sampling, small_grid(), profile="paper", refine_compression=1)  # its own value


@pytest.mark.parametrize("compression", [0, 1, 20])
def test_forced_and_off_agree_with_the_mirror(compression):
    ula, sampling = small_setup()
    grid = small_grid()
    truth = [ds.Target(8.0, 0.1, 1200.0, 20.0, 3.0), ds.Target(-15.0, -0.2, -1400.0, 0.0, 2.0j)]
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=4)
    kw = dict(decimation=2, refine_compression=compression, refine_step_tol=1e-9, uncertainty=False)
    got = ds.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    want = reference.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    for g, w in _pairs(got, want):
        assert g.grid_index == w.grid_index
        np.testing.assert_allclose(g.theta0_deg, w.theta0_deg, atol=1e-8)
        np.testing.assert_allclose(g.v_r, w.v_r, atol=1e-6)
        np.testing.assert_allclose(g.amplitude, w.amplitude, rtol=1e-8)
        assert g.refine_iterations == w.refine_iterations
    np.testing.assert_allclose(got.residual_energy, want.residual_energy, rtol=1e-9)


def test_one_and_two_threads_bit_identical():
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(7)
    X = ds.simulate(ula, sampling, scenarios.table1(1.0, rng), noise_power=1.0, seed=7)
    a = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=1).estimate(X, 4)
    b = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=2).estimate(X, 4)
    assert a == b
