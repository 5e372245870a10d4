"""The simulator's third-order range term (``Target(j_r=...)``, Exp. 3): compiled and NumPy simulators
against the closed form, validation and pickling."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import dsrsic_cpp as ds
from conftest import small_setup


def closed_form(ula, sampling, tg):
    m = np.arange(ula.n_sensors)[:, None]
    t = np.arange(sampling.n_snapshots)[None, :] / sampling.fs
    k0 = 2 * np.pi / ula.wavelength
    return tg.amplitude * np.exp(-1j * k0 * (m * ula.spacing * (np.sin(np.radians(tg.theta0_deg)) + tg.omega_e * t)
                                             + tg.v_r * t + 0.5 * tg.a_r * t**2 + tg.j_r * t**3 / 6))


@pytest.mark.parametrize("j_r", [8000.0, -3.0e6, 2.5e7])
def test_jerk_term_matches_the_closed_form(j_r):
    ula, sampling = small_setup(M=5, K=3001, fs=1e6)
    tg = ds.Target(12.0, 0.1, 1500.0, -20.0, 0.8 - 0.3j, j_r=j_r)
    want = closed_form(ula, sampling, tg)
    X = ds.simulate(ula, sampling, [tg], noise_power=0.0, seed=1)
    # phases reach ~1e5 rad here: the closed form itself rounds to ~1e-11 rad
    np.testing.assert_allclose(X, want, rtol=0, atol=5e-10)
    np.testing.assert_allclose(ds.reference.simulate(ula, sampling, [tg], noise_power=0.0), want, rtol=0,
                               atol=5e-10)
    # the jerk is a pure common phase: the ratio to the jerk-free target is exp(-j k0 j_r t^3 / 6)
    base = ds.simulate(ula, sampling, [ds.Target(12.0, 0.1, 1500.0, -20.0, 0.8 - 0.3j)], noise_power=0.0)
    t = np.arange(3001) / 1e6
    np.testing.assert_allclose(X / base, np.broadcast_to(np.exp(-2j * np.pi / 0.2 * j_r * t**3 / 6), X.shape),
                               rtol=0, atol=5e-10)


def test_zero_jerk_is_the_second_order_model_exactly():
    ula, sampling = small_setup(M=3, K=500, fs=1e6)
    a = ds.simulate(ula, sampling, [ds.Target(5.0, 0.2, 300.0, 10.0, 1j, j_r=0.0)], noise_power=0.0)
    b = ds.simulate(ula, sampling, [ds.Target(5.0, 0.2, 300.0, 10.0, 1j)], noise_power=0.0)
    np.testing.assert_array_equal(a, b)


def test_jerk_is_validated_kept_and_pickled():
    with pytest.raises(ValueError, match=r"j_r: expected a finite value"):
        ds.Target(0.0, j_r=float("nan"))
    with pytest.raises(TypeError, match="j_r"):
        ds.Target(0.0, j_r="fast")
    assert ds.Target(0.0, 0.0, 0.0, 0.0, 1.0, 5.0).j_r == 5.0  # sixth positional argument
    tg = ds.Target(1.0, 0.0, 2.0, 3.0, 1.0, j_r=8000.0)
    assert tg.j_r == 8000.0 and "j_r=8000" in repr(tg)
    back = pickle.loads(pickle.dumps(tg))
    assert (back.theta0_deg, back.v_r, back.j_r) == (1.0, 2.0, 8000.0)
    assert "j_r" not in repr(ds.Target(1.0))
