"""The compiled estimator against the NumPy reference (the oracle) on seeded random scenarios.

Grid indices must be identical; continuous outputs agree within the tolerances of conftest.TOL (both
implementations stop the same Levenberg-Marquardt iteration on a 1e-3 scaled step, so they agree to far
better than any statistical error; omega_e and a_r are weakly observable and agree only loosely).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import TOL, random_targets, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import reference, scenarios


def assert_results_agree(got: ds.Result, want: ds.Result, *, refined: bool):
    assert got.decimation == want.decimation
    assert len(got.targets) == len(want.targets)
    np.testing.assert_allclose(got.input_energy, want.input_energy, rtol=1e-12)
    np.testing.assert_allclose(got.residual_energy, want.residual_energy, rtol=TOL["energy_rel"])
    for g, w in zip(got.targets, want.targets):
        assert g.grid_index == w.grid_index
        assert g.beam_theta_deg == pytest.approx(w.beam_theta_deg, abs=1e-12)
        scale = 1.0 if refined else 1e-6  # unrefined: both report the same grid point
        np.testing.assert_allclose(g.theta0_deg, w.theta0_deg, rtol=0, atol=TOL["theta0_deg"] * scale)
        np.testing.assert_allclose(g.v_r, w.v_r, rtol=0, atol=TOL["v_r"] * scale)
        np.testing.assert_allclose(g.omega_e, w.omega_e, rtol=0, atol=TOL["omega_e"] * scale)
        np.testing.assert_allclose(g.a_r, w.a_r, rtol=0, atol=TOL["a_r"] * scale)
        np.testing.assert_allclose(g.amplitude, w.amplitude, rtol=TOL["amplitude_rel"])
        np.testing.assert_allclose(g.residual_energy, w.residual_energy, rtol=TOL["energy_rel"])
        np.testing.assert_allclose(g.peak, w.peak, rtol=1e-6)
        assert g.refine_status == w.refine_status
        # per-target CRB: working-axis cross blocks (compiled) vs explicit full-rate Jacobian (reference), at
        # estimates that agree to TOL; the flags compare the same bounds with the grid widths
        np.testing.assert_allclose([g.crb.theta0_deg, g.crb.omega_e, g.crb.v_r, g.crb.a_r],
                                   [w.crb.theta0_deg, w.crb.omega_e, w.crb.v_r, w.crb.a_r], rtol=TOL["crb_rel"])
        assert g.unobservable == w.unobservable
    assert (got.reference_epoch, got.reference_element) == (want.reference_epoch, want.reference_element)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("decimation", [1, 0])
@pytest.mark.parametrize("beam_spacing_deg", [None, 15.0])
@pytest.mark.parametrize("refine", [False, True])
def test_decomposed_matches_reference(seed, decimation, beam_spacing_deg, refine):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = random_targets(rng, 3, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
    # tight stopping rule: the two implementations then agree to ~1e-9 (at the default 1e-3 they agree to
    # ~1e-3 curvature widths, see test_table1_matches_reference)
    kw = dict(decimation=decimation, beam_spacing_deg=beam_spacing_deg, refine=refine, backfit_cycles=1,
              refine_step_tol=1e-9)
    got = ds.Estimator(ula, sampling, grid, **kw).estimate(X, 3)
    want = reference.Estimator(ula, sampling, grid, **kw).estimate(X, 3)
    assert_results_agree(got, want, refined=refine)


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("joint_refine", ["auto", "on"])
def test_joint_refinement_matches_reference(seed, joint_refine):
    """A pair 0.27 array cells and one Doppler cell apart (the joint refinement acts in both policies) plus,
    for "on", a distant third target in the same cluster. The joint Levenberg-Marquardt path is the same in
    both implementations up to rounding (the compiled one forms every inner product from atom moments,
    the reference from explicit atoms and lstsq); at a 1e-9 stopping rule the estimates agree far inside
    TOL. The iteration counts may differ by the last few rounding-level steps and are not compared."""
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = [ds.Target(10.0, 0.0, 1500.0, 0.0, 3 * np.exp(2j * np.pi * rng.uniform())),
             ds.Target(14.0, 0.0, 1700.0, 0.0, 3 * np.exp(2j * np.pi * rng.uniform()))]
    n = 2
    if joint_refine == "on":
        truth.append(ds.Target(-30.0, 0.2, -4000.0, 50.0, 2.0))
        n = 3
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
    # the exact refinement before the joint step (refine_compression=1): the pair's merged main lobe makes the
    # joint iteration's path sensitive to its start at the 1e-4 deg level, and this test is about the joint
    # step; the compressed refinement is cross-validated by test_decomposed_matches_reference
    kw = dict(joint_refine=joint_refine, refine_step_tol=1e-9, joint_step_tol=1e-9, refine_compression=1)
    got = ds.Estimator(ula, sampling, grid, **kw).estimate(X, n)
    want = reference.Estimator(ula, sampling, grid, **kw).estimate(X, n)
    assert got.joint_status == want.joint_status == "converged"
    assert got.joint_targets == want.joint_targets == n
    assert_results_agree(got, want, refined=True)
    off = ds.Estimator(ula, sampling, grid, joint_refine="off", refine_step_tol=1e-9).estimate(X, n)
    assert got.residual_energy < off.residual_energy  # the joint refinement changed the answer


@pytest.mark.parametrize("seed", [5, 6])
def test_unthinned_grids_match_reference(seed):
    """max_thinning_loss_db=0: Steps 1 and 2 over every a_r and omega_e point (paper-literal)."""
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    X = ds.simulate(ula, sampling, random_targets(rng, 3, grid), noise_power=1.0, seed=seed)
    for refine in (False, True):
        kw = dict(max_thinning_loss_db=0.0, refine=refine, beam_spacing_deg=20.0, refine_step_tol=1e-9)
        got = ds.Estimator(ula, sampling, grid, **kw).estimate(X, 3)
        want = reference.Estimator(ula, sampling, grid, **kw).estimate(X, 3)
        assert_results_agree(got, want, refined=refine)


@pytest.mark.parametrize("seed", [3, 4])
@pytest.mark.parametrize("refine", [False, True])
def test_direct4d_matches_reference(seed, refine):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup(M=6, K=600, fs=6e5)
    grid = ds.SearchGrid(ds.Grid(-40, 40, 9), ds.Grid(-0.5, 0.5, 3), ds.Grid(-4000, 4000, 11),
                         ds.Grid(-100, 100, 3))
    truth = random_targets(rng, 2, grid, snr_db=(5.0, 10.0))
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
    kw = dict(search="direct4d", refine=refine, decimation=1, refine_step_tol=1e-9)
    got = ds.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    want = reference.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    assert_results_agree(got, want, refined=refine)


@pytest.mark.parametrize("M", [1, 2, 3])
def test_tiny_arrays_match_reference(M):
    ula, sampling = small_setup(M=M, K=501, fs=5e5)
    grid = small_grid(n_theta=13, n_v=41)
    X = ds.simulate(ula, sampling, [ds.Target(20.0, 0.0, 1500.0, 0.0, 3.0)], noise_power=1.0, seed=M)
    for refine in (False, True):
        got = ds.Estimator(ula, sampling, grid, refine=refine).estimate(X, 1)
        want = reference.Estimator(ula, sampling, grid, refine=refine).estimate(X, 1)
        assert got.targets[0].grid_index == want.targets[0].grid_index
        np.testing.assert_allclose(got.targets[0].v_r, want.targets[0].v_r, atol=TOL["v_r"])
        if M > 1:
            np.testing.assert_allclose(got.targets[0].theta0_deg, want.targets[0].theta0_deg,
                                       atol=TOL["theta0_deg"])


def test_complex64_input_matches_reference():
    rng = np.random.default_rng(9)
    ula, sampling = small_setup()
    grid = small_grid()
    X = ds.simulate(ula, sampling, random_targets(rng, 2, grid), noise_power=1.0, seed=9).astype(np.complex64)
    got = ds.Estimator(ula, sampling, grid).estimate(X, 2)
    want = reference.Estimator(ula, sampling, grid).estimate(X, 2)
    for g, w in zip(got.targets, want.targets):
        assert g.grid_index == w.grid_index
        np.testing.assert_allclose(g.theta0_deg, w.theta0_deg, atol=TOL["theta0_deg"])
        np.testing.assert_allclose(g.v_r, w.v_r, atol=TOL["v_r"])


@pytest.mark.slow
def test_table1_matches_reference():
    """Acceptance 4 of the core issue: Table 1 CPI, multi-beam 10 deg, default grid and refinement:
    compiled and reference agree to 0.01 deg and 0.5 m/s (in practice ~1e-9)."""
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(2026)
    truth = scenarios.table1(rng=rng)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=2026)
    got = ds.Estimator(ula, sampling, beam_spacing_deg=10.0).estimate(X, 4)
    want = reference.Estimator(ula, sampling, beam_spacing_deg=10.0).estimate(X, 4)
    for g, w in zip(got.targets, want.targets):
        assert g.grid_index == w.grid_index
        np.testing.assert_allclose(g.theta0_deg, w.theta0_deg, atol=0.01)
        np.testing.assert_allclose(g.v_r, w.v_r, atol=0.5)
    for g, w in zip(got.targets, want.targets):  # default stopping rule: agreement ~1e-3 curvature widths
        np.testing.assert_allclose(g.amplitude, w.amplitude, rtol=1e-4)
        np.testing.assert_allclose(g.residual_energy, w.residual_energy, rtol=1e-6)


@pytest.mark.parametrize("seed", [3, 4])
@pytest.mark.parametrize(("reference_epoch", "reference_element"), [("centre", "centre"), (2.5e-4, 6.0)])
def test_reported_reference_matches_reference(seed, reference_epoch, reference_element):
    """Estimates reported at another epoch / element (and their per-target CRB) agree as well."""
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = random_targets(rng, 2, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
    kw = {"refine_step_tol": 1e-9, "reference_epoch": reference_epoch, "reference_element": reference_element}
    got = ds.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    want = reference.Estimator(ula, sampling, grid, **kw).estimate(X, 2)
    assert_results_agree(got, want, refined=True)
