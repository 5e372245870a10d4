"""The compiled layout conversion of time-major interleaved recordings (``_core.deinterleave``,
dsrsic/deinterleave.hpp) against the textbook NumPy gather ``out[m, k] = raw[k, channels[m]]``, exactly (a
copy, and integers convert to float exactly), over every datatype, channel selections and sizes around the
transpose's block of 256 samples; its argument errors; and the SigMF reads that use it (``Recording.block``
with a channel selection, and the NumPy fallback for an output dtype it does not produce)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from dsrsic_cpp import _core, io

FS, D, LAM = 2e6, 0.1, 0.2


def _raw(rng, n, C, dtype):
    """(n, C) complex or (n, C, 2) integer I/Q samples, time-major."""
    if np.dtype(dtype).kind == "i":
        info = np.iinfo(dtype)
        return rng.integers(info.min, info.max + 1, (n, C, 2)).astype(dtype)
    return (rng.standard_normal((n, C)) + 1j * rng.standard_normal((n, C))).astype(dtype)


def _textbook(raw, channels):
    """out[m, k] = raw[k, channels[m]] (complex64 for integer and complex64 input, complex128 otherwise)."""
    sel = raw[:, channels]
    if raw.dtype.kind == "i":
        return (sel[..., 0].astype(np.float32) + 1j * sel[..., 1].astype(np.float32)).T.astype(np.complex64)
    return sel.T.copy()


@pytest.mark.parametrize("dtype", [np.int16, np.int8, np.complex64, np.complex128])
@pytest.mark.parametrize(("n", "C", "channels"), [
    (0, 3, [0, 1, 2]), (1, 1, [0]), (255, 3, [2, 0]), (256, 16, list(range(16))),
    (257, 5, [4, 4, 1]), (1000, 16, [15, 3, 0, 7]), (25000, 16, list(range(16)))])
def test_matches_the_textbook_gather_exactly(rng, dtype, n, C, channels):
    raw = _raw(rng, n, C, dtype)
    out = np.full((len(channels), n), np.nan, np.complex128 if dtype == np.complex128 else np.complex64)
    _core.deinterleave(raw, channels, out)
    assert_array_equal(out, _textbook(raw, channels))


def test_integer_extremes_convert_exactly():
    raw = np.array([[[-32768, 32767]], [[0, -1]]], np.int16)
    out = np.empty((1, 2), np.complex64)
    _core.deinterleave(raw, [0], out)
    assert_array_equal(out, [[-32768 + 32767j, -1j]])


@pytest.mark.parametrize(("raw", "channels", "out", "err", "match"), [
    (np.zeros((4, 2), np.float32), [0], np.empty((1, 4), np.complex64), TypeError, "raw: expected int16"),
    (np.zeros((4, 2, 3), np.int16), [0], np.empty((1, 4), np.complex64), ValueError, r"raw: expected shape \(samples, channels, 2\)"),
    (np.zeros((4, 2), np.int16), [0], np.empty((1, 4), np.complex64), ValueError, "raw: expected shape"),
    (np.zeros((4, 2, 2), np.complex64), [0], np.empty((1, 4), np.complex64), ValueError, r"raw: expected shape \(samples, channels\)"),
    (np.zeros((2, 8), np.complex64).T, [0], np.empty((1, 8), np.complex64), ValueError, "raw: expected a C-contiguous"),
    (np.zeros((4, 0), np.complex64), [0], np.empty((1, 4), np.complex64), ValueError, "at least one channel"),
    (np.zeros((4, 2), np.complex64), [2], np.empty((1, 4), np.complex64), ValueError, "channels: index 2 out of range"),
    (np.zeros((4, 2), np.complex64), [-1], np.empty((1, 4), np.complex64), ValueError, "channels: index -1"),
    (np.zeros((4, 2), np.complex64), [], np.empty((0, 4), np.complex64), ValueError, "channels: expected at least"),
    (np.zeros((4, 2), np.complex64), [0], np.empty((1, 4), np.complex128), TypeError, "out: expected dtype complex64"),
    (np.zeros((4, 2), np.complex128), [0], np.empty((1, 4), np.complex64), TypeError, "out: expected dtype complex128"),
    (np.zeros((4, 2, 2), np.int8), [0, 1], np.empty((1, 4), np.complex64), ValueError, r"out: expected shape \(2, 4\)"),
    (np.zeros((4, 2), np.complex64), [0], np.empty((1, 8), np.complex64)[:, ::2], ValueError, "out: expected a writeable C-contiguous"),
])
def test_argument_errors_name_the_argument(raw, channels, out, err, match):
    with pytest.raises(err, match=match):
        _core.deinterleave(raw, channels, out)


def test_read_only_output_refused():
    out = np.empty((1, 4), np.complex64)
    out.flags.writeable = False
    with pytest.raises(ValueError, match="out: expected a writeable"):
        _core.deinterleave(np.zeros((4, 2), np.complex64), [0], out)


@pytest.mark.parametrize(("datatype", "dtype", "scale"), [
    ("ci16_le", np.complex64, 1000.0), ("ci8", np.complex64, 50.0), ("cf32_le", np.complex64, 1.0),
    ("cf64_le", np.complex128, 1.0)])
def test_sigmf_block_with_a_channel_selection(tmp_path, rng, datatype, dtype, scale):
    X = (rng.standard_normal((6, 700)) + 1j * rng.standard_normal((6, 700))) * scale
    if datatype.startswith("ci"):
        X = np.clip(np.round(X.real), -127, 127) + 1j * np.clip(np.round(X.imag), -127, 127)
    p = tmp_path / "r.sigmf-meta"
    io.write_sigmf(p, X, FS, D, LAM, datatype=datatype)
    rec = io.read(p, channels=[5, 0, 3])
    want = X[[5, 0, 3]].astype(dtype)
    assert rec.dtype == dtype
    assert_array_equal(rec.block(0, 700), want)
    assert_array_equal(rec.block(123, 600), want[:, 123:600])
    # an output dtype the compiled conversion does not produce goes through NumPy, with the same values
    other = np.empty((3, 300), np.complex128 if dtype == np.complex64 else np.complex64)
    assert rec.block(7, 307, out=other) is other
    assert_array_equal(other, want[:, 7:307].astype(other.dtype))


@pytest.mark.parametrize("dtype", [np.complex64, np.complex128])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, complex(0.0, np.nan), complex(1.0, -np.inf)])
def test_reports_non_finite_samples_of_the_selected_channels(rng, dtype, bad):
    raw = _raw(rng, 300, 4, dtype)
    out = np.empty((2, 300), dtype)
    assert _core.deinterleave(raw, [3, 1], out) is True
    raw[257, 2] = bad  # an unselected channel: not looked at
    assert _core.deinterleave(raw, [3, 1], out) is True
    raw[299, 1] = bad  # the last sample of a selected one
    assert _core.deinterleave(raw, [3, 1], out) is False
    assert_array_equal(out, _textbook(raw, [3, 1]))  # converted all the same


def test_integer_samples_are_always_finite(rng):
    out = np.empty((3, 50), np.complex64)
    assert _core.deinterleave(_raw(rng, 50, 3, np.int16), [0, 1, 2], out) is True
