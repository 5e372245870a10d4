"""Front end and Step 1 on the Table-1 CPI (M = 16, K = 25000 -> K' = 1000, 10-deg beams: a 19 x 321 map).

* complex64 input (read as float, block sums accumulated in double, docs/algorithm.md section 2) gives the
  complex128 working data and first Step-1 map of the same CPI to float rounding of the input, the same
  grid cells and estimates far within their CRB, for 1 and 2 threads, and the two thread counts are
  bit-identical;
* the first target's detection statistic, ``max P1 / (median(P1) / ln 2)``, whose median the compiled map
  selects exactly (``detail::kth_smallest``, section 4 "Peak and median of the map"), equals the NumPy
  reference's ``np.partition`` median to rounding of the map values;
* the Step-1 FFT (``detail::FftPlan``) leaves the estimates equal to the reference's (numpy.fft) within
  the cross-validation tolerances (grid indices identical).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import TOL

import dsrsic_cpp as ds
from dsrsic_cpp import reference, scenarios


def table1_cpi(seed: int):
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(seed)
    X = ds.simulate(ula, sampling, scenarios.table1(rng=rng), noise_power=1.0, seed=int(rng.integers(1 << 31)))
    return ula, sampling, X


@pytest.mark.parametrize("seed", [1, 2])
def test_complex64_matches_complex128_and_threads_agree(seed):
    ula, sampling, X = table1_cpi(seed)
    X64 = X.astype(np.complex64)
    res = {}
    for n_threads in (1, 2):
        est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=n_threads)
        assert est.decimation == 25
        res[n_threads, "c128"] = est.estimate(X, n_targets=4)
        res[n_threads, "c64"] = est.estimate(X64, n_targets=4)
    assert res[1, "c64"] == res[2, "c64"]  # bit-identical for any thread count
    assert res[1, "c128"] == res[2, "c128"]
    got, want = res[1, "c64"], res[1, "c128"]
    # what is a continuous function of the input agrees to float rounding of the input (6e-8 relative per
    # sample, summed in double): the working-data energy and the first Step-1 map (its peak and median)
    np.testing.assert_allclose(got.input_energy, want.input_energy, rtol=1e-7)
    # ... and the complex64 block sums are accumulated in double: the energy of the block sums of the
    # complex64 values, formed in double by NumPy, agrees to double rounding (float accumulation: ~1e-9)
    Y = X64.astype(np.complex128).reshape(X.shape[0], -1, 25).sum(axis=2)
    np.testing.assert_allclose(got.input_energy, np.sum(np.abs(Y) ** 2) / 25, rtol=1e-12)
    np.testing.assert_allclose(got.targets[0].detection_statistic, want.targets[0].detection_statistic, rtol=1e-6)
    assert [t.grid_index for t in got.targets] == [t.grid_index for t in want.targets]
    # the estimates pass through the refinement's stopping decisions (an iteration more or less moves an
    # estimate along the weakly observable theta0 / omega_e valley), so they are compared on the scale of
    # their own CRB: far below one standard deviation
    for g, w in zip(got.targets, want.targets):
        assert abs(g.theta0_deg - w.theta0_deg) <= 0.25 * w.crb.theta0_deg
        assert abs(g.v_r - w.v_r) <= 0.25 * w.crb.v_r
        np.testing.assert_allclose(g.amplitude, w.amplitude, rtol=1e-3)


@pytest.mark.parametrize("seed", [3, 4])
def test_detection_statistic_and_estimates_match_reference(seed):
    ula, sampling, X = table1_cpi(seed)
    est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
    ref = reference.Estimator(ula, sampling, beam_spacing_deg=10.0)
    got, want = est.estimate(X, n_targets=4), ref.estimate(X, n_targets=4)
    assert est.search_decimation == ref.search_decimation
    assert [t.grid_index for t in got.targets] == [t.grid_index for t in want.targets]
    # first target: both maps come from the data itself (later ones: the compiled map is series-updated,
    # 1e-4 truncation), so the statistic agrees to the rounding of the map cells
    np.testing.assert_allclose(got.targets[0].detection_statistic, want.targets[0].detection_statistic,
                               rtol=1e-9)
    for g, w in zip(got.targets, want.targets):
        np.testing.assert_allclose(g.theta0_deg, w.theta0_deg, rtol=0, atol=TOL["theta0_deg"])
        np.testing.assert_allclose(g.v_r, w.v_r, rtol=0, atol=TOL["v_r"])
        assert g.beam_theta_deg == pytest.approx(w.beam_theta_deg, abs=1e-12)
