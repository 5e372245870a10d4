"""Automatic target count (n_targets=None): the stopping rule of docs/algorithm.md section 5."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_targets, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import reference, scenarios


def test_threshold_is_the_bonferroni_bound():
    ula, sampling = small_setup()
    grid = small_grid()
    r = ds.Estimator(ula, sampling, grid, beam_spacing_deg=20.0, false_alarm=1e-2).estimate(
        np.zeros((8, 2000), complex) + 1e-3, None)
    n_cells = 7 * 1 * grid.v_r.n  # 7 beams over [-60, 60], a_r thinned to 1 point, the v_r grid
    assert r.threshold == pytest.approx(np.log(n_cells / 1e-2), rel=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_matches_reference(seed):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    X = ds.simulate(ula, sampling, random_targets(rng, 3, grid, snr_db=(-8.0, 0.0)), seed=seed)
    got = ds.Estimator(ula, sampling, grid, beam_spacing_deg=20.0).estimate(X, None)
    want = reference.Estimator(ula, sampling, grid, beam_spacing_deg=20.0).estimate(X, None)
    assert len(got.targets) == len(want.targets) == 3
    np.testing.assert_allclose(got.threshold, want.threshold, rtol=1e-12)
    np.testing.assert_allclose(got.noise_power, want.noise_power, rtol=1e-6)
    for g, w in zip(got.targets, want.targets):
        assert g.grid_index == w.grid_index
        # the compiled map is updated by a series truncated at 1e-6 of the cancelled atom
        np.testing.assert_allclose(g.detection_statistic, w.detection_statistic, rtol=1e-4)


def test_noise_only_cpis_rarely_give_a_target():
    """P_FA = 1e-3 per CPI by the Bonferroni bound (conservative: the map cells are correlated): no target in
    200 noise-only CPIs (the chance of one or more at the nominal rate is 18%; observed rates are lower)."""
    ula, sampling = small_setup(M=8, K=2000)
    est = ds.Estimator(ula, sampling, small_grid(), beam_spacing_deg=20.0)
    X = np.stack([ds.simulate(ula, sampling, [], noise_power=2.0, seed=s) for s in range(200)])
    results = est.estimate_batch(X, None)
    assert sum(len(r.targets) for r in results) <= 1
    # with no target the residual is the data: ||Y||^2 / (D M K') estimates sigma^2 (block sums of D samples
    # have variance D sigma^2); 200 CPIs of 8 x 1000 working samples: relative std 0.08%, allow 1%
    noise = np.array([r.noise_power for r in results])
    np.testing.assert_allclose(np.mean(noise), 2.0, rtol=0.01)


def test_noise_estimate_is_unbiased_after_cancellation():
    ula, sampling = small_setup(M=8, K=2000)
    grid = small_grid()
    rng = np.random.default_rng(5)
    est = ds.Estimator(ula, sampling, grid, beam_spacing_deg=20.0)
    noise = []
    for s in range(20):
        X = ds.simulate(ula, sampling, random_targets(rng, 2, grid, snr_db=(0.0, 5.0)), noise_power=0.5, seed=s)
        r = est.estimate(X, None)
        assert len(r.targets) == 2
        noise.append(r.noise_power)
    # ||R||^2/(D (M K' - 6P)) estimates sigma^2 (20 CPIs x 8000 working samples: relative std 0.2%)
    np.testing.assert_allclose(np.mean(noise), 0.5, rtol=0.02)


@pytest.mark.slow
def test_table1_count_is_found():
    ula, sampling = scenarios.reference_array()
    est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
    for seed in range(6):
        truth = scenarios.table1(rng=np.random.default_rng(seed))
        r = est.estimate(ds.simulate(ula, sampling, truth, seed=seed), None)
        assert len(r.targets) == 4
        assert all(t.detection_statistic >= r.threshold for t in r.targets)


def test_max_targets_caps_the_count():
    ula, sampling = small_setup()
    grid = small_grid()
    rng = np.random.default_rng(11)
    X = ds.simulate(ula, sampling, random_targets(rng, 4, grid, snr_db=(0.0, 5.0)), seed=11)
    r = ds.Estimator(ula, sampling, grid, beam_spacing_deg=20.0, max_targets=2).estimate(X, None)
    assert len(r.targets) == 2 and r.automatic_count


def test_joint_refinement_keeps_close_pair_from_spawning_false_targets():
    """A close pair (1.5-4 deg, 180-260 m/s apart, 10 dB): SIC fits both with one atom and one RELAX cycle
    leaves a residual that the stopping rule takes for further targets; the default joint refinement
    (after every extraction) reaches the joint optimum and exactly two targets are reported."""
    ula, sampling = small_setup()
    grid = small_grid(n_v=81)
    extra = 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        dth, dv = rng.uniform(1.5, 4.0), rng.uniform(180.0, 260.0)
        truth = [ds.Target(5.0, 0.1, 1000.0, 20.0, 3.0),
                 ds.Target(5.0 + dth, -0.2, 1000.0 + dv, -30.0, 3 * np.exp(2j * np.pi * rng.uniform()))]
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
        auto = ds.Estimator(ula, sampling, grid).estimate(X, None)
        assert len(auto.targets) == 2, seed
        assert auto.joint_targets == 2 and auto.joint_status == "converged"
        extra += len(ds.Estimator(ula, sampling, grid, joint_refine="off").estimate(X, None).targets) - 2
    assert extra >= 3  # without it: 4 false targets over these 6 CPIs
