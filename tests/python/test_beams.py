"""Automatic beam spacing (paper Eqs. 21-22): eta_min against a direct evaluation, minimality of the chosen
N_b, the NumPy mirror, the paper's numbers, the estimator's report, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import reference
from dsrsic_cpp.reference import engineered

REF_ULA = ds.ULA(16, 0.1, 0.2)


def direct_eta(ula, lo, hi, beams):
    """min over the 0.01-deg grid of max_b |w_b^H a(theta)|, w_b = a(theta_b)/M, written out."""
    n = math.ceil((hi - lo) / 0.01) + 1 if hi > lo else 1
    theta = np.linspace(lo, hi, n)
    m = np.arange(ula.n_sensors)[:, None]
    k0d = 2 * np.pi / ula.wavelength * ula.spacing
    a = np.exp(-1j * k0d * m * np.sin(np.radians(theta))[None, :])  # (M, F)
    gains = [np.abs(np.conj(np.exp(-1j * k0d * m[:, 0] * np.sin(np.radians(b))) / ula.n_sensors) @ a)
             for b in beams]
    return float(np.max(gains, axis=0).min())


@pytest.mark.parametrize("ula", [REF_ULA, ds.ULA(5, 0.14, 0.2), ds.ULA(8, 0.08, 0.2)], ids=["ref", "grating", "small"])
@pytest.mark.parametrize("beams", [[0.0], [-60.0, -30.0, 0.0, 30.0, 60.0], [-45.0, 12.5, 70.0]])
def test_worst_beam_gain_matches_direct_evaluation(ula, beams):
    theta = ds.Grid(-60.0, 60.0, 5)
    want = direct_eta(ula, -60.0, 60.0, beams)
    np.testing.assert_allclose(ds.worst_beam_gain(ula, beams, theta), want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(engineered.worst_beam_gain(ula, -60.0, 60.0, beams), want, rtol=0, atol=1e-12)


def test_paper_values_and_broadside_nulls():
    fov = ds.Grid(-60.0, 60.0, 241)
    e10 = ds.Estimator(REF_ULA, ds.Sampling(25e6, 25000), ds.SearchGrid(fov, ds.Grid(-0.5, 0.5, 5),
                       ds.Grid(-8000.0, 8000.0, 321), ds.Grid(-100.0, 100.0, 3)), beam_spacing_deg=10.0)
    assert len(e10.beam_angles_deg) == 13
    np.testing.assert_allclose(e10.beam_gain, 0.377, atol=0.005)  # paper: ~0.38
    np.testing.assert_allclose(ds.worst_beam_gain(REF_ULA, np.linspace(-60, 60, 7), fov), 0.094, atol=0.01)
    # broadside sum: nulls at sin(theta) = q lambda / (M d) = q / 8 -> 7.18, 14.48, 22.02, 30 deg
    nulls = np.degrees(np.arcsin(np.arange(1, 5) / 8.0))
    np.testing.assert_allclose(nulls, [7.18, 14.48, 22.02, 30.0], atol=0.01)
    for q in nulls:
        assert ds.worst_beam_gain(REF_ULA, [0.0], ds.Grid(q, q, 1)) < 1e-12
    assert ds.worst_beam_gain(REF_ULA, [0.0], fov) < 1e-3


@pytest.mark.parametrize(("lo", "hi"), [(-60.0, 60.0), (-90.0, 90.0), (-10.0, 35.0)])
@pytest.mark.parametrize("eta0", [0.2, 0.377, 0.5, 0.7])
def test_auto_is_the_fewest_beams_reaching_the_gain(lo, hi, eta0):
    theta = ds.Grid(lo, hi, 3)
    beams, gain = ds.auto_beams(REF_ULA, theta, eta0)
    nb = beams.size
    assert gain >= eta0
    np.testing.assert_allclose(beams, np.linspace(lo, hi, nb), rtol=0, atol=1e-12)
    np.testing.assert_allclose(gain, ds.worst_beam_gain(REF_ULA, beams, theta), rtol=0, atol=0)
    for k in range(2, nb):  # every smaller set falls short (eta_min is not monotone in N_b)
        assert ds.worst_beam_gain(REF_ULA, np.linspace(lo, hi, k), theta) < eta0, k


@pytest.mark.parametrize(("lo", "hi", "eta0"), [(-60.0, 60.0, 0.5), (-90.0, 90.0, 0.5), (-30.0, 30.0, 0.7),
                                                (-60.0, 60.0, 0.377)])
def test_numpy_mirror_agrees(lo, hi, eta0):
    b_cpp, g_cpp = ds.auto_beams(REF_ULA, ds.Grid(lo, hi, 3), eta0)
    b_ref, g_ref = engineered.auto_beams(REF_ULA, lo, hi, eta0)
    np.testing.assert_allclose(b_ref, b_cpp, rtol=0, atol=1e-12)
    np.testing.assert_allclose(g_ref, g_cpp, rtol=0, atol=1e-12)
    np.testing.assert_allclose(g_cpp, direct_eta(REF_ULA, lo, hi, b_cpp), rtol=0, atol=1e-12)


def test_estimators_report_the_automatic_beams():
    ula, sampling = small_setup()
    grid = ds.SearchGrid(ds.Grid(-50.0, 40.0, 91), ds.Grid(-0.5, 0.5, 3), ds.Grid(-8000.0, 8000.0, 41),
                         ds.Grid(-100.0, 100.0, 3))
    for eta0 in (0.4, 0.8):
        est = ds.Estimator(ula, sampling, grid, beam_spacing_deg="auto", min_beam_gain=eta0)
        ref = reference.Estimator(ula, sampling, grid, beam_spacing_deg="auto", min_beam_gain=eta0)
        beams, gain = ds.auto_beams(ula, grid, eta0)
        np.testing.assert_array_equal(est.beam_angles_deg, beams)
        assert est.beam_gain == gain >= eta0
        np.testing.assert_allclose(ref.beam_angles_deg, beams, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ref.beam_gain, gain, rtol=0, atol=1e-12)
    # a spacing or the broadside sum also report their gain
    e = ds.Estimator(ula, sampling, grid, beam_spacing_deg=10.0)
    np.testing.assert_allclose(e.beam_gain, direct_eta(ula, -50.0, 40.0, e.beam_angles_deg), rtol=0, atol=1e-12)


def test_single_point_theta_range_gives_one_beam():
    theta = ds.Grid(12.0, 12.0, 1)
    beams, gain = ds.auto_beams(REF_ULA, theta, 0.9)
    assert beams.tolist() == [12.0] and gain == 1.0
    assert engineered.auto_beams(REF_ULA, 12.0, 12.0, 0.9)[0].tolist() == [12.0]


@pytest.mark.parametrize(("value", "exc"), [(0.0, ValueError), (1.0, ValueError), (-0.2, ValueError),
                                            (float("nan"), ValueError), ("0.5", TypeError), (True, TypeError)])
def test_bad_min_beam_gain_refused(value, exc):
    with pytest.raises(exc, match="min_beam_gain"):
        ds.auto_beams(REF_ULA, None, value)


def test_unreachable_gain_refused_with_the_numbers():
    # compiled only: the NumPy mirror takes ~20 s to try all 4096 candidate sets
    with pytest.raises(ValueError, match=r"min_beam_gain: no set of at most 4096 beams .*\[-90, 90\].* 0\.999999999"):
        ds.Estimator(REF_ULA, ds.Sampling(25e6, 25000), beam_spacing_deg="auto", min_beam_gain=1 - 1e-9)


@pytest.mark.parametrize(("beams", "exc"), [([], ValueError), ([float("nan")], ValueError), ([95.0], ValueError),
                                            (["a"], TypeError), ([[0.0, 1.0]], ValueError)])
def test_worst_beam_gain_refuses_bad_beams(beams, exc):
    with pytest.raises(exc, match="beams_deg"):
        ds.worst_beam_gain(REF_ULA, beams)


def test_worst_beam_gain_refuses_bad_theta():
    with pytest.raises(TypeError, match="theta"):
        ds.worst_beam_gain(REF_ULA, [0.0], (-60.0, 60.0))
