"""Hardened inputs (issue 12, second half): work limits, decimation floor, scale, real data, batch errors.

Each case must give a result or a ValueError / TypeError / MemoryError whose message names the argument and
the limit, in under a second, with the process still usable afterwards.
"""

from __future__ import annotations

import pickle
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from numpy.testing import assert_allclose

import dsrsic_cpp as ds

ULA, SMP = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000)  # the reference scenario (K' = 1000)
TARGETS = [ds.Target(10.0, 0.1, 1500.0, 20.0, 1.0 + 0.5j), ds.Target(-25.0, -0.2, -3000.0, -40.0, 0.7)]


@pytest.fixture(scope="module")
def data():
    return ds.simulate(ULA, SMP, TARGETS, noise_power=1.0, seed=12)


@pytest.fixture(scope="module")
def est():
    return ds.Estimator(ULA, SMP, beam_spacing_deg=10.0)


def _fast(call, exc, match):
    t0 = time.perf_counter()
    with pytest.raises(exc, match=match):
        call()
    assert time.perf_counter() - t0 < 1.0


# --- absurd work sizes, refused up front with the estimated cost -------------------------------------------

@pytest.mark.parametrize("n", [10**4, 5334, 2**31 - 1])
def test_unidentifiable_target_count_refused(est, data, n):
    # 6 real unknowns per target > 2 M K' = 32000 real data from n = 5334 on
    _fast(lambda: est.estimate(data, n_targets=n), ValueError,
          r"n_targets: expected an integer in \[0, 5333\].*6 real unknowns")
    assert len(est.estimate(data, n_targets=2).targets) == 2  # the process and the object live on


def test_identifiable_count_accepted():
    e = ds.Estimator(ds.ULA(2, 0.1, 0.2), ds.Sampling(1e4, 12), decimation=1, refine=False)  # M K' / 3 = 8
    x = ds.simulate(e.ula, e.sampling, [ds.Target(0.0)], noise_power=1.0, seed=1)
    assert len(e.estimate(x, n_targets=8).targets) == 8
    with pytest.raises(ValueError, match=r"\[0, 8\]"):
        e.estimate(x, n_targets=9)


@pytest.mark.parametrize("options, n", [
    ({"backfit_cycles": 10**6}, 2),
    ({"backfit_cycles": 10**6}, None),
    ({"max_refine_iterations": 10**7}, 3),
    ({"joint_refine": "on", "max_joint_iterations": 10**5}, 100),
    ({"max_targets": 10**5, "backfit_cycles": 100}, None),
], ids=["backfit", "backfit-auto", "lm-iterations", "joint", "max-targets"])
def test_absurd_work_refused_with_cost(data, options, n):
    e = ds.Estimator(ULA, SMP, beam_spacing_deg=10.0, **options)
    _fast(lambda: e.estimate(data, n_targets=n), ValueError,
          r"estimated cost of this call, [\d.e+]+ complex multiply-adds \(about [\d.e+]+ s on one core.*exceeds "
          r"the limit 2e\+12")
    _fast(lambda: e.estimate_batch(data[None], n_targets=n), ValueError, r"^the estimated cost")


def test_huge_direct4d_grid_refused_at_construction():
    g = ds.SearchGrid(ds.Grid(-90, 90, 10**4), ds.Grid(-0.5, 0.5, 100), ds.Grid(-8000, 8000, 10**4),
                      ds.Grid(-100, 100, 100))
    assert g.size == 10**12
    _fast(lambda: ds.Estimator(ULA, SMP, g, search="direct4d"), ValueError,
          r"grid: the direct 4-D search of one target evaluates 1e\+12 grid points .* search=\"decomposed\"")


def test_sensible_work_accepted(data):
    # the reference direct 4-D search (1.7e6 points x 16000) and 300 targets' worth of a budget are fine
    ds.Estimator(ULA, SMP, search="direct4d")
    e = ds.Estimator(ULA, SMP, backfit_cycles=1000)
    assert len(e.estimate(data, n_targets=2).targets) == 2


@pytest.mark.parametrize("pfa", [5e-324, 1e-300])
def test_tiny_false_alarm_gives_a_finite_threshold(data, pfa):
    """log(N_cells / false_alarm) overflowed to inf for a subnormal false_alarm: silently no detection."""
    r = ds.Estimator(ULA, SMP, beam_spacing_deg=10.0, false_alarm=pfa).estimate(data)
    usual = ds.Estimator(ULA, SMP, beam_spacing_deg=10.0, false_alarm=1e-2).estimate(data)
    assert np.isfinite(r.threshold)
    assert_allclose(r.threshold, usual.threshold + np.log(1e-2) - np.log(pfa), rtol=1e-12)
    assert len(r.targets) >= 1  # the 0 dB targets of 16000 working samples are far above it


# --- batch errors name the argument (and the CPI) ------------------------------------------------------------

def test_batch_blames_n_targets_not_x0(est, data):
    with pytest.raises(ValueError, match=r"^n_targets: expected an integer in \[0, 5333\]") as info:
        est.estimate_batch(np.stack([data, data]), n_targets=10**4)
    assert "X[0]" not in str(info.value)


def test_batch_names_the_bad_cpi(est, data):
    xb = np.stack([data, data, data])
    xb[2, 3, 7] = np.nan
    with pytest.raises(ValueError, match=r"^X\[2\]: X: contains NaN or Inf at \(3, 7\)"):
        est.estimate_batch(xb, n_targets=1)


@pytest.mark.parametrize("dtype", [np.complex128, np.complex64])
@pytest.mark.parametrize("layout", ["C", "time-major"])
def test_nan_error_carries_the_cpi_and_the_sample(est, data, dtype, layout):
    xb = np.stack([data, data, data]).astype(dtype)
    xb[2, 3, 7] = np.inf
    xb[2, 5, 1] = np.nan  # later in sensor order: (3, 7) is the first one
    if layout == "time-major":  # consecutive CPIs of a (samples, sensors) recording, read in place
        xb = np.ascontiguousarray(xb.transpose(0, 2, 1)).transpose(0, 2, 1)
    with pytest.raises(ds.NonFiniteInputError, match=r"^X\[2\]: X: contains NaN or Inf at \(3, 7\)") as info:
        est.estimate_batch(xb, n_targets=1)
    assert isinstance(info.value, ValueError)
    assert (info.value.cpi, info.value.sensor, info.value.sample) == (2, 3, 7)
    with pytest.raises(ds.NonFiniteInputError, match=r"^X: contains NaN or Inf at \(3, 7\)") as info:
        est.estimate(xb[2], n_targets=1)
    assert (info.value.cpi, info.value.sensor, info.value.sample) == (None, 3, 7)


def test_nan_error_survives_pickling(est, data):
    """A Dask worker's error reaches the client with its attributes."""
    x = data.copy()
    x[1, 2] = np.nan
    with pytest.raises(ds.NonFiniteInputError) as info:
        est.estimate_batch(x[None], n_targets=1)
    back = pickle.loads(pickle.dumps(info.value))
    assert type(back) is ds.NonFiniteInputError and str(back) == str(info.value)
    assert (back.cpi, back.sensor, back.sample) == (0, 1, 2)


def test_overflow_error_has_no_sample(est, data):
    xb = np.stack([data, data * 1e307])
    with pytest.raises(ds.NonFiniteInputError, match=r"^X\[1\]: X: contains NaN or Inf \(block sums overflow") as info:
        est.estimate_batch(xb, n_targets=1)
    assert (info.value.cpi, info.value.sensor, info.value.sample) == (1, None, None)


def test_other_batch_errors_are_plain_value_errors(est, data):
    with pytest.raises(ValueError, match=r"^X\[0\]: X: the energy of the data") as info:
        est.estimate_batch(np.stack([data * 1e300, data]), n_targets=1)
    assert not isinstance(info.value, ds.NonFiniteInputError)


# --- decimation floor ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("D", [25000, 12500, 6250 * 2])
def test_decimation_leaving_too_few_samples_refused(D):
    _fast(lambda: ds.Estimator(ULA, SMP, decimation=D), ValueError,
          rf"decimation: {D} leaves K / D = {25000 // D} working sample\(s\).*at least 4")


def test_decimation_at_the_floor_accepted():
    assert ds.Estimator(ULA, SMP, decimation=6250).decimation == 6250  # K' = 4
    assert ds.Estimator(ULA, ds.Sampling(1e3, 2), decimation=1).decimation == 1  # full rate: the data as given


# --- huge and tiny finite inputs ---------------------------------------------------------------------------------

def _params(r):
    return np.array([[t.theta0_deg, t.omega_e, t.v_r, t.a_r] for t in r.targets])


@pytest.mark.parametrize("e", [500, 200, -500, -1000])
def test_power_of_two_scale_is_exact(est, data, e):
    ref = est.estimate(data, n_targets=2)
    res = est.estimate(data * 2.0**e, n_targets=2)
    assert np.array_equal(_params(res), _params(ref))
    assert [t.amplitude for t in res.targets] == [t.amplitude * 2.0**e for t in ref.targets]
    assert res.residual_energy == np.ldexp(ref.residual_energy, 2 * e)  # 0 where 4^e underflows


def test_subnormal_input(est, data):
    """2^-1040 leaves 34 significant bits of every sample: the estimates agree to about that precision."""
    ref = est.estimate(data, n_targets=2)
    res = est.estimate(data * 2.0**-1040, n_targets=2)
    assert_allclose(_params(res), _params(ref), rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("scale", [1e150, 1e-300, 3.7e-200, 1e100])
def test_huge_and_tiny_inputs_give_the_same_estimates(est, data, scale):
    ref = est.estimate(data, n_targets=2)
    res = est.estimate(data * scale, n_targets=2)
    assert len(res.targets) == 2
    assert_allclose(_params(res), _params(ref), rtol=1e-9, atol=1e-9)  # rounding of the scaled input only
    assert_allclose([t.amplitude for t in res.targets], [t.amplitude * scale for t in ref.targets], rtol=1e-9)
    assert_allclose(res.input_energy, ref.input_energy * scale**2, rtol=1e-9)  # 0 when it underflows
    assert [t.crb.theta0_deg for t in res.targets] == pytest.approx([t.crb.theta0_deg for t in ref.targets],
                                                                    rel=1e-9)


@pytest.mark.parametrize("scale, match", [
    (1e300, r"X: the energy of the data, about 2\^[\d.]+, overflows double precision"),
    (1e307, r"X: contains NaN or Inf \(block sums overflow"),
])
def test_overflowing_inputs_refused(est, data, scale, match):
    _fast(lambda: est.estimate(data * scale, n_targets=1), ValueError, match)


@pytest.mark.parametrize("t_ref", [1e308, -1e7, 1e6 * (1 + 1e-15)])
def test_huge_reference_epoch_refused(t_ref):
    with pytest.raises(ValueError, match=r"reference_epoch: expected a time \[s\] in \[-1e\+06, 1e\+06\]"):
        ds.Estimator(ULA, SMP, reference_epoch=t_ref)
    with pytest.raises(ValueError, match=r"reference_epoch: expected a time \[s\] in \[-1e\+06, 1e\+06\]"):
        ds.crb(ULA, SMP, TARGETS[:1], reference_epoch=t_ref)
    assert ds.Estimator(ULA, SMP, reference_epoch=1e6).options.reference_epoch == 1e6


# --- real-valued and integer X refused -------------------------------------------------------------------------

REAL_DTYPES = [np.float64, np.float32, np.int16, np.int64, np.uint8, np.bool_]


@pytest.mark.parametrize("dtype", REAL_DTYPES, ids=lambda d: np.dtype(d).name)
def test_real_x_refused(est, data, dtype):
    x = data.real.astype(dtype)
    msg = rf"X: expected a complex array \(complex128 or complex64\), got dtype {np.dtype(dtype).name}.*X\.astype"
    with pytest.raises(TypeError, match=msg):
        est.estimate(x, n_targets=1)
    with pytest.raises(TypeError, match=msg):
        est.estimate_batch(x[None], n_targets=1)
    with pytest.raises(TypeError, match=msg):
        ds.methods.create("music", ULA, SMP).estimate(x, n_targets=1)
    with pytest.raises(TypeError, match=r"X: expected a complex array .* got dtype (float64|int64|bool)"):
        est.estimate(x.tolist(), n_targets=1)  # a nested list of reals likewise


@pytest.mark.parametrize("name", ["real.npy", "real.npz"])
def test_real_recording_refused_by_the_cli(tmp_path, name):
    path = tmp_path / name
    if name.endswith(".npy"):
        np.save(path, np.ones((4, 1000)))
        argv = ["estimate", str(path), "--fs", "1e6", "--spacing", "0.1", "--wavelength", "0.2"]
    else:
        np.savez(path, X=np.ones((4, 1000)), fs=1e6, spacing=0.1, wavelength=0.2)
        argv = ["estimate", str(path)]
    proc = subprocess.run([sys.executable, "-m", "dsrsic_cpp.cli", *argv], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode != 0
    assert "expected complex64 or complex128 samples, got dtype float64" in proc.stderr
    assert "X.astype(complex)" in proc.stderr


def test_real_x_on_purpose(est, data):
    r = est.estimate(data.real.astype(complex), n_targets=2)
    # the mirrored ghost that refusing real data protects against: the pair (theta, v_r), (-theta, -v_r)
    assert_allclose(r.targets[0].theta0_deg, -r.targets[1].theta0_deg, atol=0.1)
    assert_allclose(r.targets[0].v_r, -r.targets[1].v_r, atol=1.0)


# --- the bad_alloc translator and objects without a C++ value --------------------------------------------------

def test_bad_alloc_becomes_a_readable_memory_error():
    child = textwrap.dedent("""
        import resource, sys
        import dsrsic_cpp as ds
        ula, smp = ds.ULA(16, 0.1, 0.2), ds.Sampling(1e6, 4_000_000)  # a 1 GiB result
        with open("/proc/self/statm") as f:
            vm = int(f.read().split()[0]) * resource.getpagesize()
        resource.setrlimit(resource.RLIMIT_AS, (vm + 256 * 2**20, resource.RLIM_INFINITY))
        try:
            ds.simulate(ula, smp, [ds.Target(0.0)], noise_power=0.0, seed=1, n_threads=1)
        except MemoryError as e:
            print("MemoryError:", e)
            x = ds.simulate(ula, ds.Sampling(1e6, 1000), [ds.Target(0.0)], seed=1, n_threads=1)
            sys.exit(0 if x.shape == (16, 1000) else 4)
        sys.exit(3)
    """)
    proc = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-2000:]
    assert "MemoryError: dsrsic: a C++ allocation failed (std::bad_alloc): the inputs need more memory" in proc.stdout


BOUND_CLASSES = [getattr(ds._core, n) for n in dir(ds._core) if isinstance(getattr(ds._core, n), type)
                 and getattr(ds._core, n).__module__.startswith("dsrsic_cpp")]


@pytest.mark.parametrize("cls", BOUND_CLASSES, ids=lambda c: c.__name__)
def test_base_new_refused(cls):
    """``pybind11_object.__new__(cls)`` bypasses the guard of ``cls.__new__`` (test_hardening.py): it made
    an object without a C++ value whose methods read unconstructed memory (``Grid.points()`` allocated
    from a garbage count until the OOM killer ended the process). The base's ``__new__`` refuses it."""
    base = cls.__mro__[1]
    assert base.__name__ == "pybind11_object"
    with pytest.raises(TypeError, match=rf"{cls.__name__}\.__new__: refused \(through the pybind11 base type\)"):
        base.__new__(cls)


def test_base_new_still_serves_other_classes():
    """The forwarder refuses only this module's classes and hands every other class to pybind11's own
    ``__new__``: for a plain Python subclass of the base, pybind11's own error (no registered C++ type)."""
    base = ds.ULA.__mro__[1]

    class Other(base):
        pass

    with pytest.raises(RuntimeError, match="no pybind11-registered base types"):
        base.__new__(Other)


INT_OPTIONS = [k for k, v in ds._validate.OPTION_DEFAULTS.items() if type(v) is int]


def test_integer_options_listed():
    assert {"backfit_cycles", "decimation", "refine_compression", "max_targets", "n_threads"} <= set(INT_OPTIONS)


@pytest.mark.parametrize("name", INT_OPTIONS)
def test_integer_option_beyond_cpp_int_names_the_option(name):
    # C++ ints: 2^31 and above are refused by name (not pybind11's generic "incompatible function arguments")
    with pytest.raises(ValueError, match=rf"^{name}: expected an integer in \[\d, 2147483647\], got 2147483648"):
        ds.Estimator(ULA, SMP, **{name: 2**31})
