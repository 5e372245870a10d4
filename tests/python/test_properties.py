"""Properties of the compiled estimator: planted targets, monotone residual, multi-beam, 4-D vs decomposed,
off-grid refinement, the Table-1 scenario."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_targets, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import scenarios


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("decimation", [1, 0])
def test_noise_free_on_grid_targets_recovered_exactly(seed, decimation):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = ds.SearchGrid(ds.Grid(-60, 60, 61), ds.Grid(0.0, 0.0, 1), ds.Grid(-8000, 8000, 41),
                         ds.Grid(0.0, 0.0, 1))
    truth = random_targets(rng, 3, grid, snr_db=(0.0, 0.0), on_grid=True)
    X = ds.simulate(ula, sampling, truth, noise_power=0.0, seed=0)
    est = ds.Estimator(ula, sampling, grid, refine=False, decimation=decimation, refine_step_tol=1e-10)
    got = sorted(est.estimate(X, 3).targets, key=lambda t: t.v_r)
    want = sorted(truth, key=lambda t: t.v_r)
    for g, w in zip(got, want):
        assert g.v_r == w.v_r  # exact grid point
        assert g.theta0_deg == pytest.approx(w.theta0_deg, abs=1e-9)
    # with refinement + backfitting the exact parameters and amplitudes come back (noise-free; RELAX cycles
    # converge linearly, so the neighbours' cross-talk needs more than the default single cycle to vanish)
    ref = sorted(ds.Estimator(ula, sampling, grid, decimation=decimation, backfit_cycles=12, refine_step_tol=1e-10)
                 .estimate(X, 3).targets, key=lambda t: t.v_r)
    for g, w in zip(ref, want):
        assert g.theta0_deg == pytest.approx(w.theta0_deg, abs=1e-6)
        assert g.v_r == pytest.approx(w.v_r, abs=1e-4)
        np.testing.assert_allclose(g.amplitude, w.amplitude, rtol=1e-5)


@pytest.mark.parametrize("seed", range(3))
def test_off_grid_noise_free_refinement(seed):
    rng = np.random.default_rng(100 + seed)
    ula, sampling = small_setup(M=12, K=4000, fs=4e6)
    grid = small_grid()
    truth = random_targets(rng, 2, grid, snr_db=(0.0, 3.0))
    X = ds.simulate(ula, sampling, truth, noise_power=0.0, seed=0)
    got = sorted(ds.Estimator(ula, sampling, grid, backfit_cycles=4, refine_step_tol=1e-10).estimate(X, 2).targets,
                 key=lambda t: t.v_r)
    for g, w in zip(got, sorted(truth, key=lambda t: t.v_r)):
        # theta0 and v_r are well determined even with omega_e and a_r free: 1e-3 deg, 0.05 m/s
        assert g.theta0_deg == pytest.approx(w.theta0_deg, abs=1e-3)
        assert g.v_r == pytest.approx(w.v_r, abs=0.05)


@pytest.mark.parametrize("seed", range(3))
def test_residual_energy_never_increases(seed):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    X = ds.simulate(ula, sampling, random_targets(rng, 3, grid), noise_power=1.0, seed=seed)
    # the SIC pass alone (no backfitting, no joint refinement: the 3 noise "targets" may form a cluster)
    r = ds.Estimator(ula, sampling, grid, backfit_cycles=0, joint_refine="off").estimate(X, 6)
    e = [r.input_energy] + [t.residual_energy for t in r.targets]
    assert all(b <= a * (1 + 1e-12) for a, b in zip(e, e[1:]))
    # each cancellation removes exactly the matched-filter peak (Eq. 30/31, working units / D)
    np.testing.assert_allclose(np.diff(e), [-t.peak / r.decimation for t in r.targets], rtol=1e-9)
    rb = ds.Estimator(ula, sampling, grid, backfit_cycles=2, joint_refine="off").estimate(X, 6)
    assert rb.residual_energy <= r.residual_energy * (1 + 1e-12)
    # the joint refinement (after the same backfitting) can only lower it further
    for policy in ("auto", "on"):
        rj = ds.Estimator(ula, sampling, grid, backfit_cycles=2, joint_refine=policy).estimate(X, 6)
        assert rj.residual_energy <= rb.residual_energy * (1 + 1e-12)
    assert ds.Estimator(ula, sampling, grid, backfit_cycles=2, joint_refine="on").estimate(X, 6).joint_targets == 6


def test_multibeam_finds_far_off_broadside_target():
    """Paper Exp. 7: a -30 dB target at 60 deg is lost by the broadside sum (coherent-gain collapse) and found
    with 10-deg multi-beam pre-screening."""
    ula, sampling = scenarios.reference_array()
    broadside = ds.Estimator(ula, sampling)
    multibeam = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
    ok = {"broadside": 0, "multibeam": 0}
    for seed in range(8):
        X = ds.simulate(ula, sampling, [ds.Target(60.0, 0.0, 3000.0, 0.0, 10 ** (-30 / 20))], seed=seed)
        for name, est in (("broadside", broadside), ("multibeam", multibeam)):
            t = est.estimate(X, 1).targets[0]
            ok[name] += abs(t.theta0_deg - 60.0) <= 1.0 and abs(t.v_r - 3000.0) <= 100.0
    assert ok["multibeam"] == 8
    assert ok["broadside"] <= 2


@pytest.mark.parametrize("seed", range(3))
def test_direct4d_and_decomposed_agree_on_small_grids(seed):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup(M=8, K=1000, fs=1e6)
    grid = ds.SearchGrid(ds.Grid(-30, 30, 13), ds.Grid(-0.5, 0.5, 3), ds.Grid(-3000, 3000, 13),
                         ds.Grid(-100, 100, 3))
    truth = random_targets(rng, 1, grid, snr_db=(0.0, 0.0))
    X = ds.simulate(ula, sampling, truth, noise_power=0.1, seed=seed)
    # tight stopping rule: the two refinements start from different points (grid vs parabolic peak)
    a = ds.Estimator(ula, sampling, grid, search="direct4d", refine_step_tol=1e-8).estimate(X, 1).targets[0]
    b = ds.Estimator(ula, sampling, grid, search="decomposed", refine_step_tol=1e-8).estimate(X, 1).targets[0]
    # coarse theta and v_r cells agree; after refinement both converge to the same maximum
    assert a.grid_index[0] == b.grid_index[0] and a.grid_index[2] == b.grid_index[2]
    assert a.theta0_deg == pytest.approx(b.theta0_deg, abs=1e-4)
    assert a.v_r == pytest.approx(b.v_r, abs=1e-2)


@pytest.mark.slow
def test_table1_scenario_finds_all_four_targets():
    """Table 1 (SPEC section 3), K = 25000, multi-beam 10 deg: every target within 0.2 deg and 10 m/s."""
    ula, sampling = scenarios.reference_array()
    est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
    for seed in range(5):
        truth = scenarios.table1(rng=np.random.default_rng(seed))
        X = ds.simulate(ula, sampling, truth, seed=seed)
        got = est.estimate(X, 4).targets
        for t in truth:
            best = min(got, key=lambda e: abs(e.theta0_deg - t.theta0_deg) + abs(e.v_r - t.v_r) / 100)
            assert abs(best.theta0_deg - t.theta0_deg) <= 0.2
            assert abs(best.v_r - t.v_r) <= 10.0


@pytest.mark.parametrize("seed", range(3))
def test_joint_refinement_never_increases_residual_and_recovers_close_pair(seed):
    """Closely spaced pair (about 0.3 array cells and 1 Doppler cell apart), noise-free and noisy: the joint
    refinement ("on") reaches the joint optimum, with a residual never above SIC + RELAX alone ("off"); on
    noise-free data the parameters come back to ~1e-6 while SIC + one RELAX cycle stay biased."""
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid(n_v=81)
    dth, dv = rng.uniform(1.5, 4.0), rng.uniform(180.0, 260.0)
    truth = [ds.Target(5.0, 0.1, 1000.0, 20.0, 1.0),
             ds.Target(5.0 + dth, -0.2, 1000.0 + dv, -30.0, 0.9 * np.exp(2j * np.pi * rng.uniform()))]
    for noise in (0.0, 1.0):
        X = ds.simulate(ula, sampling, truth, noise_power=noise, seed=seed)
        kw = dict(refine_step_tol=1e-9, joint_step_tol=1e-9)
        off = ds.Estimator(ula, sampling, grid, joint_refine="off", **kw).estimate(X, 2)
        on = ds.Estimator(ula, sampling, grid, joint_refine="on", **kw).estimate(X, 2)
        assert on.residual_energy <= off.residual_energy
        assert on.joint_status == "converged"
        if noise == 0.0:
            got = sorted(on.targets, key=lambda t: t.theta0_deg)
            biased = sorted(off.targets, key=lambda t: t.theta0_deg)
            assert max(abs(b.theta0_deg - w.theta0_deg) for b, w in zip(biased, truth)) > 1e-3
            for g, w in zip(got, truth):
                assert g.theta0_deg == pytest.approx(w.theta0_deg, abs=1e-6)
                assert g.v_r == pytest.approx(w.v_r, abs=1e-4)
                np.testing.assert_allclose(g.amplitude, w.amplitude, rtol=1e-6)
