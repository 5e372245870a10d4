"""dsrsic_cpp.stream: per-CPI results identical to estimate() on each CPI, CPI timing and hops, chunks
(first/count), bad recordings and arguments, and peak RSS independent of the recording's length."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import small_grid, small_setup
from numpy.testing import assert_array_equal

import dsrsic_cpp as ds
from dsrsic_cpp import io, stream

pytest.importorskip("sigmf")


def _recording(tmp_path, rng, n_cpis, ula, sampling, fmt="npz", extra=0, dtype=np.complex128):
    """n_cpis CPIs of one moving target plus noise, back to back, + ``extra`` trailing samples."""
    M, K = ula.n_sensors, sampling.n_snapshots
    blocks = []
    for _ in range(n_cpis):
        tg = ds.Target(float(rng.uniform(-40, 40)), 0.0, float(rng.uniform(-4000, 4000)), 0.0,
                       complex(3.0 * np.exp(2j * np.pi * rng.uniform())))
        blocks.append(ds.simulate(ula, sampling, [tg], noise_power=1.0, seed=int(rng.integers(2**32))))
    blocks.append(rng.standard_normal((M, extra)) + 0j)
    X = np.concatenate(blocks, axis=1).astype(dtype)
    if fmt == "npz":
        p = tmp_path / "s.npz"
        io.write_npz(p, X, sampling.fs, ula.spacing, ula.wavelength)
    else:
        p = tmp_path / "s.sigmf-meta"
        io.write_sigmf(p, X, sampling.fs, ula.spacing, ula.wavelength,
                       datatype="cf64_le" if dtype == np.complex128 else "cf32_le")
    return io.read(p), X


def _same(a, b):
    assert len(a.targets) == len(b.targets)
    for x, y in zip(a.targets, b.targets):
        assert (x.theta0_deg, x.omega_e, x.v_r, x.a_r, x.amplitude) == (y.theta0_deg, y.omega_e, y.v_r, y.a_r,
                                                                         y.amplitude)
        assert x.grid_index == y.grid_index


@pytest.mark.parametrize("prefetch", [True, False])
@pytest.mark.parametrize("fmt", ["npz", "sigmf"])
@pytest.mark.parametrize(("hop_frac", "batch"), [(None, 1), (None, 3), (0.5, 4), (1.5, 8)])
def test_stream_equals_estimate_per_cpi(tmp_path, rng, fmt, hop_frac, batch, prefetch):
    ula, sampling = small_setup(K=1000)
    K = sampling.n_snapshots
    rec, X = _recording(tmp_path, rng, 5, ula, sampling, fmt, extra=K // 3)
    est = ds.Estimator(ula, sampling, small_grid(), beam_spacing_deg=10.0)
    hop = None if hop_frac is None else int(hop_frac * K)
    out = list(stream.stream(rec, est, n_targets=1, hop=hop, batch=batch, prefetch=prefetch))
    h = K if hop is None else hop
    starts = list(range(0, X.shape[1] - K + 1, h))
    assert len(out) == len(starts)  # the trailing partial CPI is dropped
    for (t, r), s in zip(out, starts):
        assert t == s / sampling.fs
        _same(r, est.estimate(X[:, s:s + K], n_targets=1))


def test_stream_chunks_concatenate_to_the_whole(tmp_path, rng):
    ula, sampling = small_setup(K=800)
    rec, _ = _recording(tmp_path, rng, 7, ula, sampling)
    est = ds.Estimator(ula, sampling, small_grid(), beam_spacing_deg=10.0)
    whole = list(stream.stream(rec, est, None, batch=2))
    parts = list(stream.stream(rec, est, None, batch=3, first=0, count=3))
    parts += list(stream.stream(rec, est, None, batch=3, first=3, count=4))
    assert [t for t, _ in whole] == [t for t, _ in parts]
    for (_, a), (_, b) in zip(whole, parts):
        _same(a, b)
    assert list(stream.stream(rec, est, 1, first=7, count=0)) == []


def test_stream_complex64_recording_uses_complex64(tmp_path, rng):
    ula, sampling = small_setup(K=600)
    rec, X = _recording(tmp_path, rng, 2, ula, sampling, "sigmf", dtype=np.complex64)
    assert rec.dtype == np.complex64
    est = ds.Estimator(ula, sampling, small_grid(), beam_spacing_deg=10.0)
    (t0, r0), (t1, r1) = stream.stream(rec, est, 1)
    _same(r1, est.estimate(X[:, 600:1200], 1))


@pytest.mark.parametrize("fmt", ["npz", "cf32_le", "cf64_le"])
def test_stream_rejects_nan_cpi_with_its_index(tmp_path, rng, fmt):
    # npz: NumPy's check of the block; SigMF float files: the compiled conversion's check on the way
    ula, sampling = small_setup(K=500)
    _, X = _recording(tmp_path, rng, 4, ula, sampling)
    X[3, 2 * 500 + 17] = np.nan
    if fmt == "npz":
        p = tmp_path / "nan.npz"
        np.savez(p, X=X, fs=sampling.fs, spacing=ula.spacing, wavelength=ula.wavelength)
    else:  # the writer refuses NaN: the sample is planted in the data file afterwards
        p = tmp_path / "nan.sigmf-meta"
        io.write_sigmf(p, np.where(np.isfinite(X), X, 0.0), sampling.fs, ula.spacing, ula.wavelength, datatype=fmt)
        data = np.memmap(p.with_suffix(".sigmf-data"), dtype=io.SIGMF_DATATYPES[fmt], mode="r+",
                         shape=(X.shape[1], X.shape[0]))
        data[2 * 500 + 17, 3] = np.nan
        data.flush()
        del data
    rec = io.read(p)
    est = ds.Estimator(ula, sampling, small_grid())
    it = stream.stream(rec, est, 1, batch=1)
    next(it), next(it)  # CPIs 0 and 1 are fine
    with pytest.raises(ValueError, match=r"CPI 2 \(t = 0.0005 s\) contains NaN or Inf"):
        next(it)
    with pytest.raises(ValueError, match=r"^recording: CPI 2 \(t = 0.0005 s\) contains NaN or Inf"):
        next(stream.stream(rec, est, 1, batch=4))  # the third CPI of a batch: named by its own index


@pytest.mark.parametrize("fmt", ["npz", "cf64_le"])
def test_stream_names_a_cpi_whose_block_sums_overflow(tmp_path, rng, fmt):
    # finite samples near the double range: the estimator's NonFiniteInputError (no sample position) is
    # reported as the recording's CPI, through the conversion path (npz) and the in-place path (cf64)
    ula, sampling = small_setup(K=500)
    _, X = _recording(tmp_path, rng, 4, ula, sampling)
    X[:, 2 * 500:3 * 500] = 1.5e308  # finite; the sum of two (D = 2) is not
    p = tmp_path / ("big.npz" if fmt == "npz" else "big.sigmf-meta")
    if fmt == "npz":
        np.savez(p, X=X, fs=sampling.fs, spacing=ula.spacing, wavelength=ula.wavelength)
    else:
        io.write_sigmf(p, X, sampling.fs, ula.spacing, ula.wavelength, datatype=fmt)
    est = ds.Estimator(ula, sampling, small_grid())
    with pytest.raises(ValueError, match=r"^recording: CPI 2 \(t = 0.0005 s\) has values whose block sums overflow"):
        list(stream.stream(io.read(p), est, 1, batch=4))


@pytest.mark.parametrize(("change", "match"), [
    ({"M": 6}, "6 channel.*8 sensors.*wrong channel count"),
    ({"fs": 1e6}, "fs = 1000000, the estimator was built for 2000000"),
    ({"spacing": 0.05}, "spacing"),
    ({"K": 100}, "shorter than one CPI"),
])
def test_stream_rejects_a_recording_that_does_not_fit(tmp_path, rng, change, match):
    ula, sampling = small_setup(K=400)
    M, fs, K = change.get("M", 8), change.get("fs", sampling.fs), change.get("K", 1200)
    p = tmp_path / "r.npz"
    io.write_npz(p, rng.standard_normal((M, K)) + 0j, fs, change.get("spacing", ula.spacing), ula.wavelength)
    est = ds.Estimator(ula, sampling, small_grid())
    with pytest.raises(ValueError, match=match):
        stream.stream(io.read(p), est)


@pytest.mark.parametrize(("kw", "err", "match"), [
    ({"hop": 0}, ValueError, "hop"), ({"hop": 1.5}, TypeError, "hop"), ({"batch": 0}, ValueError, "batch"),
    ({"n_targets": -1}, ValueError, "n_targets"), ({"first": -1}, ValueError, "first"),
    ({"count": 99}, ValueError, "count"), ({"batch": True}, TypeError, "batch")])
def test_stream_argument_errors(tmp_path, rng, kw, err, match):
    ula, sampling = small_setup(K=400)
    rec, _ = _recording(tmp_path, rng, 2, ula, sampling)
    est = ds.Estimator(ula, sampling, small_grid())
    with pytest.raises(err, match=match):
        stream.stream(rec, est, **kw)
    with pytest.raises(TypeError, match="recording"):
        stream.stream(np.zeros((8, 400)), est)
    with pytest.raises(TypeError, match="estimator"):
        stream.stream(rec, object())


def test_stream_refuses_an_oversized_buffer(tmp_path, rng, monkeypatch):
    ula, sampling = small_setup(K=400)
    rec, _ = _recording(tmp_path, rng, 4, ula, sampling)
    est = ds.Estimator(ula, sampling, small_grid())
    monkeypatch.setattr(stream, "MAX_BUFFER_BYTES", 3 * 8 * 400 * 16)  # 3 CPIs of complex128
    assert len(list(stream.stream(rec, est, 1, batch=3))) == 4
    with pytest.raises(ValueError, match="batch: 4 CPI.*GiB buffer"):
        stream.stream(rec, est, 1, batch=4)


def test_cpi_starts():
    assert list(stream.cpi_starts(10, 4, 3)) == [0, 3, 6]
    assert list(stream.cpi_starts(3, 4, 1)) == []
    with pytest.raises(ValueError, match="hop"):
        stream.cpi_starts(10, 4, 0)


_RSS_SCRIPT = textwrap.dedent("""
    import resource, sys
    import dsrsic_cpp as ds
    from dsrsic_cpp import io, stream
    rec = io.read(sys.argv[1])
    ula, sampling = ds.ULA(4, 0.1, 0.2), ds.Sampling(20e6, 20000)
    grid = ds.SearchGrid(ds.Grid(-60, 60, 61), ds.Grid(-0.5, 0.5, 3), ds.Grid(-8000, 8000, 41),
                         ds.Grid(-100, 100, 3))
    est = ds.Estimator(ula, sampling, grid, beam_spacing_deg=10.0, n_threads=1)
    n = sum(1 for _ in stream.stream(rec, est, n_targets=1, batch=4))
    print(n, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
""")


def test_stream_peak_rss_does_not_grow_with_the_file(tmp_path, rng):
    """A 200-CPI recording (128 MB of cf32 data) streams within 50 MB of the peak RSS of a 20-CPI one; reading
    the whole file (or touching all of a memory map) would add ~115 MB."""
    M, K = 4, 20000
    peaks = {}
    noise = (rng.standard_normal((M, 20 * K), np.float32)
             + 1j * rng.standard_normal((M, 20 * K), np.float32)).astype(np.complex64)
    for n_cpis in (20, 200):
        p = tmp_path / f"r{n_cpis}.sigmf-meta"
        with io.SigMFWriter(p, M, 20e6, 0.1, 0.2) as w:
            for i in range(n_cpis // 20):
                w.write(noise * np.float32(1 + i))  # 20 CPIs of noise per block
        out = subprocess.run([sys.executable, "-c", _RSS_SCRIPT, str(p)], capture_output=True, text=True,
                             check=True, timeout=300)
        n, kib = (int(v) for v in out.stdout.split())
        assert n == n_cpis
        peaks[n_cpis] = kib / 1024.0
        assert_array_equal(io.read(p).n_snapshots, n_cpis * K)
    assert peaks[200] - peaks[20] < 50.0, peaks


@pytest.mark.parametrize(("fmt", "channels", "in_place"), [
    ("cf32_le", range(8), True), ("cf64_le", range(2, 10), True), ("cf32_le", range(3, 11), True),
    ("cf64_le", [0, 2, 1, 3, 4, 5, 6, 7], False), ("ci16_le", range(1, 9), False), ("npy-fortran", range(2, 10), True),
    ("npy", range(2, 10), False), ("cf32_le archive", range(1, 9), True)])
def test_stream_selected_channels_of_a_wider_file(tmp_path, rng, fmt, channels, in_place):
    """File rows are read in place (as a time-major batch) when the selected channels are a run of a
    complex time-major file, converted otherwise; either way every estimate is estimate() on block()."""
    ula, sampling = small_setup(K=500)
    K = sampling.n_snapshots
    _, X = _recording(tmp_path, rng, 4, ula, sampling)
    wide = np.concatenate([X, rng.standard_normal((3, X.shape[1])) + 0j])[[8, 9, 0, 1, 2, 3, 4, 5, 6, 7, 10]]
    if fmt.startswith("npy"):
        p = tmp_path / "w.npy"
        np.save(p, np.asfortranarray(wide) if fmt == "npy-fortran" else wide)
        rec = io.read(p, fs=sampling.fs, spacing=ula.spacing, wavelength=ula.wavelength, channels=list(channels))
    else:
        p = tmp_path / ("w.sigmf" if fmt.endswith("archive") else "w.sigmf-meta")  # archive: held in memory
        io.write_sigmf(p, np.round(wide * 1000) if fmt == "ci16_le" else wide, sampling.fs, ula.spacing,
                       ula.wavelength, datatype=fmt.split()[0])
        rec = io.read(p, channels=list(channels))
    assert (stream._rows_in_place(rec, K, K) is not None) == in_place
    assert stream._rows_in_place(rec, K // 2, K) is None  # overlapping CPIs: the conversion path
    est = ds.Estimator(ula, sampling, small_grid(), beam_spacing_deg=10.0)
    out = list(stream.stream(rec, est, 1, batch=3))
    assert len(out) == 4
    for i, (t, r) in enumerate(out):
        assert t == i * K / sampling.fs
        _same(r, est.estimate(rec.block(i * K, (i + 1) * K), 1))


def test_stream_reports_a_file_truncated_while_streaming(tmp_path, rng):
    ula, sampling = small_setup(K=500)
    rec, _ = _recording(tmp_path, rng, 4, ula, sampling, "sigmf")
    est = ds.Estimator(ula, sampling, small_grid())
    it = stream.stream(rec, est, 1, batch=1)
    next(it)
    data = tmp_path / "s.sigmf-data"
    with open(data, "r+b") as f:  # another process cuts the file to 2.5 CPIs
        f.truncate(int(2.5 * 500) * 8 * 16)
    next(it)
    with pytest.raises(ValueError, match="ended early"):
        next(it)


def test_page_aligned_buffer():
    for shape, dtype in (((3, 5), np.complex64), ((1000, 16), np.complex128), ((1, 1), np.complex64)):
        a = io._page_aligned_empty(shape, dtype)
        assert a.shape == shape and a.dtype == dtype and a.flags.c_contiguous and a.flags.writeable
        assert a.ctypes.data % 4096 == 0


@pytest.mark.parametrize("fmt", ["npz", "sigmf"])
def test_stream_prefetch_errors_in_order_and_early_close(tmp_path, rng, fmt):
    """With the next batch read on a background thread, a bad CPI still raises after every earlier
    batch was yielded (the read of batch 2 fails while batch 1 is estimated), and closing the generator
    early ends the reader thread."""
    import threading

    ula, sampling = small_setup(K=500)
    _, X = _recording(tmp_path, rng, 6, ula, sampling)
    X[2, 4 * 500 + 9] = np.inf  # CPI 4: the first CPI of batch 2 (batch=2)
    if fmt == "npz":
        p = tmp_path / "inf.npz"
        np.savez(p, X=X, fs=sampling.fs, spacing=ula.spacing, wavelength=ula.wavelength)
    else:
        p = tmp_path / "inf.sigmf-meta"
        io.write_sigmf(p, np.where(np.isfinite(X), X, 0.0), sampling.fs, ula.spacing, ula.wavelength,
                       datatype="cf64_le")
        data = np.memmap(p.with_suffix(".sigmf-data"), dtype="<c16", mode="r+", shape=(X.shape[1], X.shape[0]))
        data[4 * 500 + 9, 2] = np.inf
        data.flush()
        del data
    rec = io.read(p)
    est = ds.Estimator(ula, sampling, small_grid())
    before = threading.active_count()
    got = []
    with pytest.raises(ValueError, match=r"^recording: CPI 4 \(t = 0.001 s\) contains NaN or Inf"):
        for t, _ in stream.stream(rec, est, 1, batch=2):
            got.append(t)
    assert got == [i * 500 / sampling.fs for i in range(4)]
    it = stream.stream(rec, est, 1, batch=1)
    next(it)
    it.close()  # a read of the next batch may be in flight: it finishes, the thread ends
    assert threading.active_count() == before
    with pytest.raises(TypeError, match="prefetch"):
        stream.stream(rec, est, 1, prefetch="yes")
