"""dsrsic_cpp.io: read / write_npz / write_sigmf round trips, SigMF written by the sigmf package itself,
integer datatypes without rescaling, memory maps, and one clear error per bad file or argument."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_array_equal

sigmf = pytest.importorskip("sigmf")

from dsrsic_cpp import io  # noqa: E402

FS, D, LAM = 2e6, 0.1, 0.2


def _data(rng, M=4, K=300, dtype=np.complex128, scale=1.0):
    X = (rng.standard_normal((M, K)) + 1j * rng.standard_normal((M, K))) * scale
    return X.astype(dtype)


def _ints(rng, M, K, lo, hi):
    return (rng.integers(lo, hi + 1, (M, K)) + 1j * rng.integers(lo, hi + 1, (M, K))).astype(np.complex128)


@pytest.mark.parametrize("dtype", [np.complex64, np.complex128])
def test_npz_round_trip_exact(tmp_path, rng, dtype):
    X = _data(rng, 3, 257, dtype)
    p = tmp_path / "r.npz"
    io.write_npz(p, X, FS, D, LAM, extra={"cpi_snapshots": 128})
    rec = io.read(p)
    assert (rec.format, rec.fs, rec.spacing, rec.wavelength) == ("npz", FS, D, LAM)
    assert (rec.n_sensors, rec.n_snapshots, rec.dtype) == (3, 257, np.dtype(dtype))
    assert rec.metadata["cpi_snapshots"] == 128
    assert_array_equal(rec.samples, X)
    assert_array_equal(rec.block(10, 30), X[:, 10:30])


@pytest.mark.parametrize(("datatype", "dtype"), [("cf32_le", np.complex64), ("cf64_le", np.complex128)])
@pytest.mark.parametrize("archive", [False, True])
def test_sigmf_float_round_trip_exact(tmp_path, rng, datatype, dtype, archive):
    X = _data(rng, 5, 311, dtype)
    p = tmp_path / ("r.sigmf" if archive else "r.sigmf-meta")
    io.write_sigmf(p, X, FS, D, LAM, datatype=datatype)
    rec = io.read(p)
    assert (rec.format, rec.datatype, rec.fs, rec.spacing, rec.wavelength) == ("sigmf", datatype, FS, D, LAM)
    assert (rec.n_sensors, rec.n_snapshots) == (5, 311)
    assert_array_equal(rec.samples, X)
    assert_array_equal(rec.block(7, 100), X[:, 7:100])
    g = rec.metadata["global"]
    assert g["core:num_channels"] == 5 and g["core:sample_rate"] == FS
    assert rec.metadata["captures"][0]["core:frequency"] == pytest.approx(io.SPEED_OF_LIGHT / LAM, rel=1e-15)


@pytest.mark.parametrize(("datatype", "lo", "hi"), [("ci16_le", -32768, 32767), ("ci8", -128, 127)])
def test_sigmf_integer_values_kept_as_they_are(tmp_path, rng, datatype, lo, hi):
    X = _ints(rng, 4, 200, lo, hi)
    X[0, 0] = complex(lo, hi)  # the extremes fit and survive
    p = tmp_path / "r.sigmf-meta"
    io.write_sigmf(p, X, FS, D, LAM, datatype=datatype)
    rec = io.read(p)
    assert rec.dtype == np.complex64 and rec.datatype == datatype
    assert_array_equal(rec.samples, X.astype(np.complex64))  # integers, not rescaled to [-1, 1)
    raw = rec.raw
    assert raw.shape == (200, 4, 2) and raw.dtype.kind == "i"
    assert_array_equal(raw[:, :, 0].T, X.real)


@pytest.mark.parametrize(("datatype", "value", "match"), [
    ("ci16_le", 32768.0, "do not fit"), ("ci16_le", -32769.0, "do not fit"), ("ci8", 128.0, "do not fit"),
    ("ci8", 1.5, "non-integer"), ("ci16_le", 0.25j, "non-integer")])
def test_write_sigmf_integer_refuses_clipping_and_fractions(tmp_path, rng, datatype, value, match):
    X = _ints(rng, 2, 10, -3, 3)
    X[1, 4] = value
    p = tmp_path / "r.sigmf-meta"
    with pytest.raises(ValueError, match=match):
        io.write_sigmf(p, X, FS, D, LAM, datatype=datatype)
    assert not (tmp_path / "r.sigmf-data").exists() and not p.exists()  # no partial recording left


def test_sigmf_passes_the_sigmf_validator_and_checksum(tmp_path, rng):
    X = _data(rng, 3, 100)
    p = tmp_path / "r.sigmf-meta"
    io.write_sigmf(p, X, FS, D, LAM)
    f = sigmf.fromfile(str(p))  # checks core:sha512 against the data
    f.validate()  # JSON schema of the specification
    assert f.num_channels == 3
    assert_array_equal(f.read_samples().T, X.astype(np.complex64))


def test_sigmf_written_by_the_sigmf_package_itself(tmp_path, rng):
    """A recording made with sigmf's own API (not ours): ci16_le, 6 interleaved channels, no dsrsic:wavelength
    (wavelength from core:frequency), spacing passed as an argument, then from a custom global field."""
    M, K, f0 = 6, 240, 1.2e9
    X = _ints(rng, M, K, -2000, 2000)
    iq = np.stack([X.real, X.imag], axis=-1).astype("<i2")  # (M, K, 2)
    data = tmp_path / "ext.sigmf-data"
    np.ascontiguousarray(iq.transpose(1, 0, 2)).tofile(data)  # (K, M, 2): channels per sample
    meta = sigmf.SigMFFile(data_file=str(data), global_info={
        "core:datatype": "ci16_le", "core:sample_rate": 2.4e6, "core:num_channels": M,
        "core:version": sigmf.__specification__})
    meta.add_capture(0, metadata={"core:frequency": f0})
    meta.tofile(str(tmp_path / "ext.sigmf-meta"))
    rec = io.read(tmp_path / "ext.sigmf-meta", spacing=0.05)
    assert (rec.n_sensors, rec.n_snapshots, rec.fs) == (M, K, 2.4e6)
    np.testing.assert_allclose(rec.wavelength, io.SPEED_OF_LIGHT / f0, rtol=1e-15)
    assert_array_equal(rec.samples, X.astype(np.complex64))
    with pytest.raises(ValueError, match=r"spacing: not in the recording.*dsrsic:spacing"):
        io.read(tmp_path / "ext.sigmf-meta")
    # reading the .sigmf-data path finds the metadata beside it
    assert io.read(data, spacing=0.05).n_snapshots == K


def test_keyword_arguments_override_metadata(tmp_path, rng):
    p = tmp_path / "r.sigmf-meta"
    io.write_sigmf(p, _data(rng, 2, 50), FS, D, LAM)
    rec = io.read(p, fs=1e6, spacing=0.07, wavelength=0.3)
    assert (rec.fs, rec.spacing, rec.wavelength) == (1e6, 0.07, 0.3)


def test_npy_is_memory_mapped_and_needs_metadata(tmp_path, rng):
    X = _data(rng, 4, 128, np.complex64)
    p = tmp_path / "x.npy"
    np.save(p, X)
    rec = io.read(p, fs=FS, spacing=D, wavelength=LAM)
    assert isinstance(rec.raw, np.memmap)
    assert_array_equal(rec.samples, X)
    assert_array_equal(rec.block(3, 9), X[:, 3:9])
    for missing in ("fs", "spacing", "wavelength"):
        kw = {"fs": FS, "spacing": D, "wavelength": LAM}
        del kw[missing]
        with pytest.raises(ValueError, match=f"{missing}: not in the recording"):
            io.read(p, **kw)


def test_npy_fortran_order(tmp_path, rng):
    X = np.asfortranarray(_data(rng, 3, 64))
    p = tmp_path / "f.npy"
    np.save(p, X)
    rec = io.read(p, fs=FS, spacing=D, wavelength=LAM)
    assert_array_equal(rec.block(0, 64), X)
    assert_array_equal(rec.block(5, 17), X[:, 5:17])


def test_sigmf_data_is_memory_mapped(tmp_path, rng):
    p = tmp_path / "r.sigmf-meta"
    X = _data(rng, 3, 80, np.complex64)
    io.write_sigmf(p, X, FS, D, LAM)
    rec = io.read(p)
    assert isinstance(rec.raw, np.memmap) and rec.raw.shape == (80, 3)
    assert isinstance(rec.samples, np.memmap) and not rec.samples.flags.owndata  # a view of the map
    assert np.shares_memory(rec.samples, rec.raw)


def test_channel_selection(tmp_path, rng):
    X = _data(rng, 6, 90)
    p = tmp_path / "r.npz"
    io.write_npz(p, X, FS, D, LAM)
    rec = io.read(p, channels=[4, 0, 2])
    assert rec.n_sensors == 3 and rec.channels == (4, 0, 2)
    assert_array_equal(rec.samples, X[[4, 0, 2]])
    for bad, err, match in (([6], ValueError, "out of range"), ([1, 1], ValueError, "distinct"),
                            ([], ValueError, "at least one"), ("0,1", TypeError, "sequence"),
                            ([0.5], TypeError, "integer")):
        with pytest.raises(err, match=match):
            io.read(p, channels=bad)


def _truncate(path, n_bytes):
    b = path.read_bytes()
    path.write_bytes(b[: len(b) - n_bytes])


def test_read_errors(tmp_path, rng):
    X = _data(rng, 4, 100)
    meta = tmp_path / "r.sigmf-meta"
    io.write_sigmf(meta, X, FS, D, LAM)
    data = tmp_path / "r.sigmf-data"

    with pytest.raises(FileNotFoundError, match="no such file"):
        io.read(tmp_path / "nothere.sigmf-meta")
    with pytest.raises(FileNotFoundError, match="no such file"):
        io.read(tmp_path / "nothere.npz")
    with pytest.raises(ValueError, match="unknown format"):
        io.read(tmp_path / "r.wav")
    with pytest.raises(TypeError, match="path"):
        io.read(3)
    for kw, match in (({"fs": -1.0}, "fs: expected a finite number > 0"), ({"spacing": 0}, "spacing"),
                      ({"wavelength": float("nan")}, "wavelength"), ({"fs": "x"}, "fs")):
        with pytest.raises(ValueError, match=match):
            io.read(meta, **kw)

    _truncate(data, 3)  # not a whole number of (channel x sample) rows
    with pytest.raises(ValueError, match="not a multiple of core:num_channels"):
        io.read(meta)
    data.unlink()
    with pytest.raises(FileNotFoundError, match="r.sigmf-data"):
        io.read(meta)


@pytest.mark.parametrize(("edit", "match"), [
    (lambda g: g.pop("core:sample_rate"), "fs: not in the recording.*core:sample_rate"),
    (lambda g: g.update({"core:datatype": "ri16_le"}), "core:datatype 'ri16_le' not supported"),
    (lambda g: g.update({"core:datatype": "cu8"}), "not supported"),
    (lambda g: g.update({"core:num_channels": 3}), "not a multiple"),  # 4 channels written
    (lambda g: g.pop("dsrsic:wavelength"), None),  # falls back to core:frequency: fine
])
def test_sigmf_metadata_errors(tmp_path, rng, edit, match):
    meta = tmp_path / "r.sigmf-meta"
    io.write_sigmf(meta, _data(rng, 4, 100), FS, D, LAM)
    doc = json.loads(meta.read_text())
    edit(doc["global"])
    doc["global"].pop("core:sha512")
    meta.write_text(json.dumps(doc))
    if match is None:
        np.testing.assert_allclose(io.read(meta).wavelength, LAM, rtol=1e-15)
    else:
        with pytest.raises(ValueError, match=match):
            io.read(meta)


def test_sigmf_no_wavelength_anywhere(tmp_path, rng):
    meta = tmp_path / "r.sigmf-meta"
    io.write_sigmf(meta, _data(rng, 2, 20), FS, D, LAM)
    doc = json.loads(meta.read_text())
    doc["global"].pop("dsrsic:wavelength")
    doc["captures"][0].pop("core:frequency")
    meta.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="wavelength: not in the recording.*core:frequency"):
        io.read(meta)
    assert io.read(meta, wavelength=0.5).wavelength == 0.5


def test_sigmf_bad_json(tmp_path):
    (tmp_path / "b.sigmf-data").write_bytes(b"\0" * 64)
    (tmp_path / "b.sigmf-meta").write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON|not a readable SigMF"):
        io.read(tmp_path / "b.sigmf-meta")


def test_npy_and_npz_errors(tmp_path, rng):
    real = tmp_path / "real.npy"
    np.save(real, rng.standard_normal((4, 10)))
    with pytest.raises(ValueError, match="expected complex64 or complex128 samples, got dtype float64"):
        io.read(real, fs=FS, spacing=D, wavelength=LAM)
    one_d = tmp_path / "v.npy"
    np.save(one_d, _data(rng, 1, 10)[0])
    with pytest.raises(ValueError, match="2-D"):
        io.read(one_d, fs=FS, spacing=D, wavelength=LAM)
    trunc = tmp_path / "t.npy"
    np.save(trunc, _data(rng, 4, 10))
    _truncate(trunc, 16)
    with pytest.raises(ValueError, match="truncated"):
        io.read(trunc, fs=FS, spacing=D, wavelength=LAM)
    (tmp_path / "junk.npy").write_bytes(b"not numpy")
    with pytest.raises(ValueError, match="not a valid .npy"):
        io.read(tmp_path / "junk.npy", fs=FS, spacing=D, wavelength=LAM)

    nox = tmp_path / "nox.npz"
    np.savez(nox, Y=np.zeros((2, 2), complex))
    with pytest.raises(ValueError, match="no array 'X'"):
        io.read(nox)
    z = tmp_path / "z.npz"
    io.write_npz(z, _data(rng, 2, 1000), FS, D, LAM)
    _truncate(z, 500)
    with pytest.raises(ValueError, match="npz"):
        io.read(z)
    partial = tmp_path / "p.npz"
    np.savez(partial, X=_data(rng, 2, 10), fs=FS)
    with pytest.raises(ValueError, match="spacing: not in the recording"):
        io.read(partial)


def test_block_arguments(tmp_path, rng):
    p = tmp_path / "r.npz"
    io.write_npz(p, _data(rng, 2, 50), FS, D, LAM)
    rec = io.read(p)
    with pytest.raises(ValueError, match="0 <= start <= stop"):
        rec.block(10, 51)
    with pytest.raises(TypeError, match="start"):
        rec.block(1.0, 5)
    with pytest.raises(ValueError, match="out"):
        rec.block(0, 5, out=np.empty((2, 4), np.complex128))
    out = np.empty((2, 5), np.complex64)
    assert rec.block(0, 5, out=out) is out


@pytest.mark.parametrize(("kw", "err", "match"), [
    ({"X": np.zeros((0, 4), complex)}, ValueError, "non-empty 2-D"),
    ({"X": np.zeros(4, complex)}, ValueError, "2-D"),
    ({"X": np.full((2, 2), np.nan, complex)}, ValueError, "NaN"),
    ({"X": np.array([["a", "b"]])}, TypeError, "numeric"),
    ({"fs": 0.0}, ValueError, "fs"),
    ({"spacing": -1.0}, ValueError, "spacing"),
    ({"datatype": "cf16"}, ValueError, "datatype"),
    ({"frequency": 1e9}, ValueError, "frequency"),  # disagrees with wavelength 0.2 m
])
def test_write_sigmf_errors(tmp_path, kw, err, match):
    args = {"X": np.ones((2, 4), complex), "fs": FS, "spacing": D, "wavelength": LAM}
    args.update(kw)
    with pytest.raises(err, match=match):
        io.write_sigmf(tmp_path / "w.sigmf-meta", **args)
    with pytest.raises(ValueError, match="path"):
        io.write_sigmf(tmp_path / "w.dat", np.ones((2, 4)), FS, D, LAM)
    with pytest.raises(ValueError, match="path"):
        io.write_npz(tmp_path / "w.npy", np.ones((2, 4)), FS, D, LAM)


def test_sigmf_writer_streams_blocks(tmp_path, rng):
    X = _data(rng, 3, 400, np.complex64)
    with io.SigMFWriter(tmp_path / "s.sigmf-meta", 3, FS, D, LAM, extra={"dsrsic:cpi_snapshots": 100}) as w:
        for k in range(0, 400, 100):
            w.write(X[:, k:k + 100])
        with pytest.raises(ValueError, match="3 rows"):
            w.write(X[:2])
    rec = io.read(tmp_path / "s.sigmf-meta")
    assert rec.metadata["global"]["dsrsic:cpi_snapshots"] == 100
    assert_array_equal(rec.samples, X)
    with pytest.raises(ValueError, match="dsrsic:"):
        io.SigMFWriter(tmp_path / "t.sigmf-meta", 3, FS, D, LAM, extra={"core:foo": 1})
