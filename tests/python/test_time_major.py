"""Time-major input (the sensors of a sample adjacent, as SigMF and SDR buffers store them) is read in place
by Estimator.estimate / estimate_batch and gives exactly the estimates of the same values in C order."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_targets, small_grid, small_setup

import dsrsic_cpp as ds


def _fields(r):
    return [(t.theta0_deg, t.omega_e, t.v_r, t.a_r, t.amplitude, t.residual_energy, t.grid_index)
            for t in r.targets] + [(r.residual_energy, r.noise_power, r.status)]


def _cpis(seed, n, M=8, K=2000, dtype=np.complex128):
    ula, sampling = small_setup(M=M, K=K)
    rng = np.random.default_rng(seed)
    grid = small_grid(n_v=121)
    X = [ds.simulate(ula, sampling, random_targets(rng, 2, grid), seed=seed + b) for b in range(n)]
    return ula, sampling, grid, np.stack(X).astype(dtype)


def _layouts(X, extra):
    """(K, C) sample-major buffer holding the M channels of X at channel offset 0, C = M + extra."""
    M, K = X.shape
    buf = np.zeros((K, M + extra), X.dtype)
    buf[:, :M] = X.T
    return buf


@pytest.mark.parametrize("dtype", [np.complex128, np.complex64])
@pytest.mark.parametrize("extra", [0, 3])
@pytest.mark.parametrize("n_threads", [1, 2])
def test_time_major_cpi_identical_to_c_order(dtype, extra, n_threads):
    ula, sampling, grid, X = _cpis(11, 1, dtype=dtype)
    est = ds.Estimator(ula, sampling, grid, n_threads=n_threads)
    view = _layouts(X[0], extra).T[: X.shape[1]]  # (M, K) view, element stride M + extra between samples
    assert not view.flags.c_contiguous and view.strides == (X.itemsize, (X.shape[1] + extra) * X.itemsize)
    want = est.estimate(np.ascontiguousarray(X[0]), 2)
    assert _fields(est.estimate(view, 2)) == _fields(want)
    assert _fields(est.estimate(np.asfortranarray(X[0]), 2)) == _fields(want)


@pytest.mark.parametrize("dtype", [np.complex128, np.complex64])
@pytest.mark.parametrize("extra", [0, 2])
@pytest.mark.parametrize("n_threads", [1, 2])
def test_time_major_batch_identical_to_one_by_one(dtype, extra, n_threads):
    B = 3
    ula, sampling, grid, X = _cpis(5, B, dtype=dtype)
    M, K = X.shape[1:]
    raw = np.zeros((B * K, M + extra), dtype)  # a recording's rows: CPI b = samples [b K, (b + 1) K)
    for b in range(B):
        raw[b * K:(b + 1) * K, :M] = X[b].T
    view = raw.reshape(B, K, M + extra)[:, :, :M].transpose(0, 2, 1)
    assert view.shape == (B, M, K) and not view.flags.c_contiguous
    est = ds.Estimator(ula, sampling, grid, n_threads=n_threads)
    got = est.estimate_batch(view, 2)
    assert [_fields(r) for r in got] == [_fields(est.estimate(np.ascontiguousarray(X[b]), 2)) for b in range(B)]


def test_other_strided_layouts_still_work():
    """Layouts that are neither C order nor time-major (every other sample, reversed sensors, a
    non-native byte order) are copied, with the same results."""
    ula, sampling, grid, X = _cpis(3, 1, K=4000)
    est = ds.Estimator(ula, ds.Sampling(sampling.fs / 2, 2000), small_grid(n_v=241))  # T = 2 ms
    want = _fields(est.estimate(np.ascontiguousarray(X[0][:, ::2]), 2))
    assert _fields(est.estimate(X[0][:, ::2], 2)) == want
    assert _fields(est.estimate(np.asfortranarray(X[0])[:, ::2], 2)) == want
    assert _fields(est.estimate(X[0][:, ::2].astype(">c16"), 2)) == want
    rev = np.ascontiguousarray(X[0][::-1, ::2])
    assert _fields(est.estimate(rev[::-1], 2)) == want


def test_time_major_errors_name_the_argument_and_position():
    ula, sampling, grid, X = _cpis(2, 2)
    M, K = X.shape[1:]
    est = ds.Estimator(ula, sampling, grid)
    bad = np.asfortranarray(X[0])
    bad[5, 1234] = np.nan
    with pytest.raises(ValueError, match=r"X: contains NaN or Inf at \(5, 1234\)"):
        est.estimate(bad, 2)
    raw = np.ascontiguousarray(np.concatenate([X[0].T, X[1].T]))  # (2K, M)
    raw[K + 17, 3] = np.inf
    with pytest.raises(ValueError, match=r"^X\[1\]: X: contains NaN or Inf at \(3, 17\)"):
        est.estimate_batch(raw.reshape(2, K, M).transpose(0, 2, 1), 2)
    with pytest.raises(ValueError, match=r"X: expected shape \(8, 2000\)"):
        est.estimate(np.asfortranarray(X[0][:, :1999]), 2)
    with pytest.raises(ValueError, match=r"X: expected shape \(B, 8, 2000\)"):
        est.estimate_batch(raw.reshape(2, K, M).transpose(0, 2, 1)[:, :7], 2)


def _numpy_peak(f):
    """Peak of the Python/NumPy allocations (tracemalloc traces NumPy's data buffers) during f()."""
    import tracemalloc

    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        f()
        return tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("dtype", [np.complex128, np.complex64])
def test_time_major_input_is_not_copied(dtype):
    """A time-major CPI or batch costs no copy of the samples; a layout the estimator cannot read in
    place (every other sensor) costs one, which the same probe sees."""
    B = 2
    ula, sampling, grid, X = _cpis(8, B, dtype=dtype)
    M, K = X.shape[1:]
    est = ds.Estimator(ula, sampling, grid)
    raw = np.zeros((B * K, 2 * M), dtype)
    for b in range(B):
        raw[b * K:(b + 1) * K, :M] = X[b].T
    cpi = raw[:K].T[:M]
    batch = raw.reshape(B, K, 2 * M)[:, :, :M].transpose(0, 2, 1)
    est.estimate(cpi, 2), est.estimate_batch(batch, 2)  # warm-up (lazy imports, caches)
    assert _numpy_peak(lambda: est.estimate(cpi, 2)) < cpi.nbytes / 4
    assert _numpy_peak(lambda: est.estimate_batch(batch, 2)) < cpi.nbytes / 4
    assert _numpy_peak(lambda: est.estimate(raw[:K].T[::2], 2)) >= cpi.nbytes
