"""The fast path (decimation, thinning, FFT Step 1, incremental Step-1 map) against the exact path, and the
batch API against one-by-one calls."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_targets, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import scenarios

EXACT = dict(decimation=1, max_thinning_loss_db=0.0, use_fft=False, search_decimation=1)


def _match(got, truth):
    """Estimates reordered to the true targets (nearest in theta + v_r/100)."""
    out = []
    for t in truth:
        out.append(min(got, key=lambda e: abs(e.theta0_deg - t.theta0_deg) + abs(e.v_r - t.v_r) / 100))
    return out


@pytest.mark.slow
def test_fast_path_within_a_fifth_of_the_crb_of_the_exact_path():
    """Issue 3, acceptance 3: one seeded Table-1 CPI, fast (default) vs exact path (full rate, full grids,
    direct correlation): every target's theta0 and v_r within 0.2 of its CRB standard deviation."""
    ula, sampling = scenarios.reference_array()
    truth = scenarios.table1(rng=np.random.default_rng(7))
    X = ds.simulate(ula, sampling, truth, seed=7)
    fast = ds.Estimator(ula, sampling, beam_spacing_deg=10.0).estimate(X, 4)
    exact = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, **EXACT).estimate(X, 4)
    bounds = ds.crb(ula, sampling, truth, noise_power=1.0)
    assert fast.decimation == 25 and exact.decimation == 1
    for f, e, b in zip(_match(fast.targets, truth), _match(exact.targets, truth), bounds):
        assert abs(f.theta0_deg - e.theta0_deg) <= 0.2 * b.theta0_deg
        assert abs(f.v_r - e.v_r) <= 0.2 * b.v_r


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("beam_spacing_deg", [None, 20.0])
def test_fft_step1_equals_direct_correlation(seed, beam_spacing_deg):
    """The FFT evaluation of Step 1 and the incremental map update are exact up to rounding (and the
    1e-6 series truncation): same grid indices, same estimates."""
    ula, sampling = scenarios.reference_array(n_snapshots=5000)
    grid = ds.SearchGrid(v_r=ds.Grid(-8000.0, 8000.0, 321))
    rng = np.random.default_rng(seed)
    truth = random_targets(rng, 4, grid, snr_db=(-12.0, -2.0))
    X = ds.simulate(ula, sampling, truth, seed=seed)
    a = ds.Estimator(ula, sampling, grid, beam_spacing_deg=beam_spacing_deg)
    # same search stream for both (the automatic choice weighs FFT and direct costs differently)
    b = ds.Estimator(ula, sampling, grid, beam_spacing_deg=beam_spacing_deg, use_fft=False,
                     search_decimation=a.search_decimation)
    assert a.decimation == b.decimation == 25  # K = 5000: K' = 200
    ra, rb = a.estimate(X, 4), b.estimate(X, 4)
    for ta, tb in zip(ra.targets, rb.targets):
        assert ta.grid_index == tb.grid_index
        assert ta.beam_theta_deg == tb.beam_theta_deg
        np.testing.assert_allclose(ta.theta0_deg, tb.theta0_deg, atol=1e-8)
        np.testing.assert_allclose(ta.v_r, tb.v_r, atol=1e-6)


def test_thinning_keeps_the_centre_of_unresolvable_dimensions():
    # The thinned subsets depend on the working time axis (decimation) only, not on the Step-1 search
    # stream, so the stream is switched off (search_decimation=1): its automatic choice builds dense
    # (K'' x K') filter matrices in the NumPy reference, 7.5 GB for the long CPI below.
    ula, sampling = scenarios.reference_array()
    ref = ds.reference.Estimator(ula, sampling, search_decimation=1)
    assert list(ref.a_search) == [1] and list(ref.w_search) == [2]
    assert ref.decimation == ds.Estimator(ula, sampling).decimation  # the default working axis
    # a long CPI resolves a_r: with K = 25000 at fs = 250 kHz (T = 0.1 s) every a_r point is kept
    # (on the 1 ms grid SearchGrid(): the default grid of this CPI has more a_r points, all kept as well)
    long_sampling = ds.Sampling(2.5e5, 25000)
    long = ds.reference.Estimator(ula, long_sampling, ds.SearchGrid(), search_decimation=1)
    assert list(long.a_search) == [0, 1, 2]
    assert long.decimation == ds.Estimator(ula, long_sampling, ds.SearchGrid()).decimation


@pytest.mark.parametrize("dtype", [np.complex128, np.complex64])
@pytest.mark.parametrize("n_threads", [1, 2])
def test_batch_equals_one_by_one(dtype, n_threads):
    ula, sampling = small_setup()
    grid = small_grid()
    rng = np.random.default_rng(3)
    Xb = np.stack([ds.simulate(ula, sampling, random_targets(rng, 2, grid), seed=s) for s in range(5)])
    Xb = Xb.astype(dtype)
    est = ds.Estimator(ula, sampling, grid, beam_spacing_deg=20.0, n_threads=n_threads)
    batch = est.estimate_batch(Xb, 2)
    single = ds.Estimator(ula, sampling, grid, beam_spacing_deg=20.0, n_threads=1)
    assert len(batch) == 5
    for b, x in zip(batch, Xb):
        assert b == single.estimate(x, 2)  # bit-identical


def test_batch_rejects_bad_input():
    ula, sampling = small_setup()
    est = ds.Estimator(ula, sampling, small_grid())
    X = ds.simulate(ula, sampling, [ds.Target(0.0, 0.0, 500.0)], seed=1)
    with pytest.raises(ValueError, match=r"X: expected a 3-D array"):
        est.estimate_batch(X, 1)
    with pytest.raises(ValueError, match=r"X: expected shape \(B, 8, 2000\)"):
        est.estimate_batch(np.stack([X, X])[:, :4], 1)
    bad = np.stack([X, X, X])
    bad[2, 1, 7] = np.nan
    with pytest.raises(ValueError, match=r"X\[2\]: X: contains NaN or Inf at \(1, 7\)"):
        est.estimate_batch(bad, 1)
    with pytest.raises(ValueError, match="n_targets"):
        est.estimate_batch(np.stack([X]), -1)
    assert est.estimate_batch(np.stack([X]), None)[0].automatic_count
    assert est.estimate_batch(np.zeros((0, 8, 2000), complex), 1) == []
