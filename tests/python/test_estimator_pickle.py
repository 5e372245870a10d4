"""Estimator and Result pickle (what Dask / multiprocessing workers receive), and estimate(diagnostics=True)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import dsrsic_cpp as ds
from conftest import small_grid, small_setup


@pytest.mark.parametrize("kwargs", [{}, {"beam_spacing_deg": 10.0, "refine": False}, {"profile": "paper"},
                                    {"beam_spacing_deg": "auto", "reference_epoch": "centre", "n_threads": 1}])
def test_estimator_round_trips_through_pickle(kwargs):
    ula, sampling = small_setup()
    grid = small_grid()
    est = ds.Estimator(ula, sampling, grid, **kwargs)
    back = pickle.loads(pickle.dumps(est))
    assert type(back) is ds.Estimator
    np.testing.assert_array_equal(back.beam_angles_deg, est.beam_angles_deg)
    assert (back.decimation, back.search_decimation, back.profile) == (est.decimation, est.search_decimation,
                                                                        est.profile)
    assert (back.ula.n_sensors, back.sampling.n_snapshots, back.grid.v_r.n) == (8, 2000, grid.v_r.n)
    X = ds.simulate(ula, sampling, [ds.Target(12.0, 0.1, 1500.0, 0.0, 2.0)], noise_power=1.0, seed=4)
    a, b = est.estimate(X, n_targets=1), back.estimate(X, n_targets=1)
    assert a == b  # bit-identical results from the rebuilt plan
    r = pickle.loads(pickle.dumps(a))
    assert r == a and r.targets[0].theta0_deg == a.targets[0].theta0_deg
    assert "Estimator(" in repr(est) and "profile=" in repr(est)


def test_diagnostics_are_attached_on_request_only():
    ula, sampling = small_setup()
    est = ds.Estimator(ula, sampling, small_grid(), beam_spacing_deg=20.0)
    # v_r on the grid: small_grid() steps v_r by 400 m/s, twice the Doppler cell lambda / T of this 1 ms CPI
    X = ds.simulate(ula, sampling, [ds.Target(-20.0, 0.0, 2800.0, 0.0, 3.0)], noise_power=1.0, seed=9)
    plain = est.estimate(X, n_targets=1)
    assert plain.diagnostics is None
    res = est.estimate(X, n_targets=1, diagnostics=True)
    assert res == plain  # the same estimates (diagnostics do not take part in ==)
    d = res.diagnostics
    assert d.radial_map.shape == (len(est.beam_angles_deg), small_grid().a_r.n, small_grid().v_r.n)
    assert d.spatial_spectra.shape == (1, small_grid().theta0_deg.n)
    assert abs(d.theta_deg[np.argmax(d.spatial_spectra[0])] - (-20.0)) <= small_grid().theta0_deg.step
    with pytest.raises(TypeError, match="diagnostics"):
        est.estimate(X, n_targets=1, diagnostics="yes")
