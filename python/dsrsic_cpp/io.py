"""Multichannel recordings on disk: :class:`Recording`, :func:`read`, :func:`write_npz`, :func:`write_sigmf`.

A recording is the waveform-compensated baseband of an M-element ULA (SPEC section 1, paper Eq. 14), sampled
at ``fs`` [Hz]: ``n_snapshots`` time samples of ``n_sensors`` channels, plus the array spacing ``d`` [m] and
the carrier wavelength ``lambda`` [m] that the estimator needs. Formats (docs/recordings.md):

* ``.npy``: one complex array of shape (M, K) (sensors x snapshots, SPEC layout); memory-mapped. ``fs``,
  ``spacing`` and ``wavelength`` are not stored and must be passed to :func:`read`.
* ``.npz``: keys ``X`` (complex, (M, K)), ``fs``, ``spacing``, ``wavelength`` (scalars); loaded into memory.
* SigMF (``.sigmf-meta`` + ``.sigmf-data``, or a ``.sigmf`` archive) read through the ``sigmf`` package:
  ``core:num_channels`` = M channels interleaved per time sample (file shape (K, M)), ``core:datatype`` one of
  ``cf32_le``, ``cf64_le``, ``ci16_le``, ``ci8`` (integers converted to complex64 with their values as they
  are, never rescaled), ``core:sample_rate`` -> ``fs``, ``core:frequency`` of the first capture ->
  ``wavelength = c / f`` (or the ``dsrsic:wavelength`` global field when present), ``dsrsic:spacing`` -> the
  element spacing. The data are memory-mapped.

Keyword arguments of :func:`read` override the metadata; a value found nowhere is a ``ValueError`` naming it.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core

__all__ = ["Recording", "read", "write_npz", "write_sigmf", "SigMFWriter", "SPEED_OF_LIGHT", "SIGMF_DATATYPES"]

#: Speed of light [m/s] used for ``wavelength = c / core:frequency``.
SPEED_OF_LIGHT = 299_792_458.0

#: SigMF datatypes :func:`read` and :func:`write_sigmf` accept -> (numpy component dtype, complex float?).
SIGMF_DATATYPES = {
    "cf32_le": np.dtype("<c8"),
    "cf64_le": np.dtype("<c16"),
    "ci16_le": np.dtype("<i2"),
    "ci8": np.dtype("i1"),
}

_SIGMF_EXTS = (".sigmf-meta", ".sigmf-data", ".sigmf")


class _Source:
    """Where the samples live: a file region (read with ``pread``, bounded memory) or an in-memory array.

    ``layout`` is ``"time"`` (file shape (K, M_all), SigMF / Fortran-order .npy) or ``"channel"`` ((M_all, K),
    C-order .npy / .npz). ``unit`` is the on-disk dtype of one value: a complex dtype, or an integer dtype
    whose I and Q follow each other (SigMF ``ci16_le`` / ``ci8``).
    """

    def __init__(self, *, path=None, offset=0, array=None, unit, layout, n_channels, n_snapshots):
        self.path, self.offset, self.array = path, int(offset), array
        self.unit, self.layout = np.dtype(unit), layout
        self.n_channels, self.n_snapshots = int(n_channels), int(n_snapshots)
        self.is_int = self.unit.kind == "i"
        self.sample_bytes = self.unit.itemsize * (2 if self.is_int else 1)

    @property
    def out_dtype(self) -> np.dtype:
        """complex128 for complex128 files, complex64 otherwise (ci16/ci8 values fit exactly)."""
        return np.dtype(np.complex128) if self.unit == np.dtype("<c16") else np.dtype(np.complex64)

    def memmap(self) -> np.ndarray:
        """The raw data in file layout (memory map where the source is a file; made once, on first use)."""
        if self.array is not None:
            return self.array
        if getattr(self, "_map", None) is not None:
            return self._map
        shape = ((self.n_snapshots, self.n_channels) if self.layout == "time"
                 else (self.n_channels, self.n_snapshots))
        if self.is_int:
            shape = (*shape, 2)
        if self.n_snapshots == 0:
            return np.zeros(shape, self.unit)
        self._map = np.memmap(self.path, dtype=self.unit, mode="r", offset=self.offset, shape=shape)
        return self._map

    def _convert(self, raw: np.ndarray, out: np.ndarray) -> None:
        """raw: (n, M_sel[, 2]) in time layout or (M_sel, n[, 2]) in channel layout -> out (M_sel, n)."""
        if self.layout == "time":
            raw = np.swapaxes(raw, 0, 1)
        if self.is_int:
            out.real = raw[..., 0]
            out.imag = raw[..., 1]
        else:
            out[...] = raw

    def _convert_time(self, raw: np.ndarray, channels: list, out: np.ndarray) -> bool | None:
        """raw: (n, M_all[, 2]) in time layout, all file channels -> out (M_sel, n) of ``channels``. The
        compiled blocked transpose (dsrsic/deinterleave.hpp) where the dtypes match it (out complex64 for
        ci16 / ci8 / cf32, complex128 for cf64), which also tells whether every sample is finite; else NumPy
        (a gather per selected channel), which does not (None)."""
        native = (np.dtype(np.complex128) if self.unit == np.dtype("<c16") else np.dtype(np.complex64))
        if (out.dtype == native and self.unit.isnative and raw.flags.c_contiguous
                and out.flags.c_contiguous and out.flags.writeable):
            return bool(_core.deinterleave(raw, channels, out))
        self._convert(raw[:, channels], out)
        return None

    @property
    def rows_readable(self) -> bool:
        """Whether :meth:`read_rows` applies: complex samples in time layout, native byte order (the
        estimator reads such rows in place as a time-major view)."""
        return self.layout == "time" and not self.is_int and self.unit.isnative

    def read_rows(self, start: int, out: np.ndarray) -> np.ndarray:
        """File rows ``start .. start + n - 1`` (every channel, no conversion) for an (n, n_channels) array
        ``out`` of dtype ``unit`` (C-contiguous, ideally from :func:`_page_aligned_empty`): read into ``out``
        with ``preadv`` for a file and ``out`` returned; for an in-memory source a view of the rows (``out``
        unused). The kernel's copy into a destination 16 bytes past a page boundary, where ``np.empty``
        puts large arrays, measured 1.3-1.8 ms per Table-1 CPI of cf32, page-aligned 0.4-0.6 ms
        (2026-12-22)."""
        n = out.shape[0]
        if self.array is not None:
            return self.array[start:start + n]
        row = self.n_channels * self.sample_bytes
        view = memoryview(out.reshape(-1).view(np.uint8))
        pos, done = self.offset + start * row, 0
        with open(self.path, "rb") as f:
            while done < n * row:
                got = os.preadv(f.fileno(), [view[done:]], pos + done)
                if got <= 0:
                    self._ended_early()
                done += got
        return out

    def _ended_early(self):
        raise ValueError(f"recording: {self.path} ended early (truncated while reading)")

    def _pread(self, fd: int, n_bytes: int, pos: int) -> bytes:
        """Exactly ``n_bytes`` from ``pos``, or the truncated-file ValueError."""
        buf = os.pread(fd, n_bytes, pos)
        if len(buf) != n_bytes:
            self._ended_early()
        return buf

    def read_into(self, start: int, channels, out: np.ndarray) -> bool | None:
        """Fill ``out`` (M_sel, n) with samples ``start .. start + n - 1`` of ``channels``. Returns whether
        every sample is finite where the conversion found out on the way (integer files: True), else None."""
        n = out.shape[1]
        if self.array is not None:
            a = self.array
            if self.layout == "time":
                return self._convert_time(np.ascontiguousarray(a[start:start + n]), channels, out)
            self._convert(a[channels][:, start:start + n], out)
            return True if self.is_int else None
        with open(self.path, "rb") as f:
            fd = f.fileno()
            if self.layout == "time":
                row = self.n_channels * self.sample_bytes
                raw = np.frombuffer(self._pread(fd, n * row, self.offset + start * row), dtype=self.unit)
                raw = raw.reshape((n, self.n_channels, 2) if self.is_int else (n, self.n_channels))
                return self._convert_time(raw, channels, out)
            else:
                for i, c in enumerate(channels):
                    pos = self.offset + (c * self.n_snapshots + start) * self.sample_bytes
                    raw = np.frombuffer(self._pread(fd, n * self.sample_bytes, pos), dtype=self.unit)
                    self._convert(raw.reshape((1, n, 2) if self.is_int else (1, n)), out[i:i + 1])
                return True if self.is_int else None


@dataclass(frozen=True)
class Recording:
    """A multichannel recording opened by :func:`read` (the samples stay on disk where the format allows).

    Attributes
    ----------
    path : str
        The file that was opened.
    format : str
        ``"npy"``, ``"npz"`` or ``"sigmf"``.
    fs : float
        Sampling rate [Hz], > 0.
    spacing : float
        Element spacing d [m], > 0.
    wavelength : float
        Carrier wavelength lambda [m], > 0.
    n_sensors : int
        M, channels used (after ``channels`` selection), >= 1.
    n_snapshots : int
        Total time samples per channel in the file, >= 1.
    datatype : str
        On-disk sample type: a SigMF datatype string (``cf32_le``, ``cf64_le``, ``ci16_le``, ``ci8``) or, for
        NumPy files, ``complex64`` / ``complex128``.
    channels : tuple of int
        File channel index of each sensor, in array order (sensor m = file channel ``channels[m]``).
    metadata : dict
        The format's own metadata (the SigMF ``global`` / ``captures`` / ``annotations``; the extra keys of an
        ``.npz``; empty for ``.npy``).
    """

    path: str
    format: str
    fs: float
    spacing: float
    wavelength: float
    n_sensors: int
    n_snapshots: int
    datatype: str
    channels: tuple
    metadata: dict = field(default_factory=dict)
    _source: _Source = field(default=None, repr=False, compare=False)

    @property
    def duration(self) -> float:
        """Recorded time ``n_snapshots / fs`` [s]."""
        return self.n_snapshots / self.fs

    @property
    def dtype(self) -> np.dtype:
        """dtype of the arrays :meth:`block` returns: complex128 for ``cf64`` / complex128 files, else complex64."""
        return self._source.out_dtype

    @property
    def raw(self) -> np.ndarray:
        """The data in file layout, all file channels, no conversion: a read-only memory map for ``.npy`` and
        SigMF files ((K, M_file) complex for SigMF ``cf*``, (K, M_file, 2) integer I/Q for ``ci*``, (M_file, K)
        for a C-order ``.npy``), the loaded array for ``.npz``."""
        return self._source.memmap()

    @property
    def samples(self) -> np.ndarray:
        """All samples as a (n_sensors, n_snapshots) complex array. For complex files with every channel
        selected this is a view of the memory map (no copy); otherwise it is converted into memory (a long
        recording should be read by :meth:`block` or :func:`dsrsic_cpp.stream.stream`)."""
        src = self._source
        if not src.is_int and self.channels == tuple(range(src.n_channels)):
            raw = src.memmap()
            return raw.T if src.layout == "time" else raw
        return self.block(0, self.n_snapshots)

    def block(self, start: int, stop: int, out: np.ndarray | None = None) -> np.ndarray:
        """Samples ``start <= k < stop`` of every sensor, as a C-contiguous (n_sensors, stop - start) array.

        Reads only that span from disk (bounded memory). ``out``, if given, must be a C-contiguous writeable
        array of shape (n_sensors, stop - start) and dtype complex64 or complex128; it is filled and returned.
        """
        start, stop = _index(start, "start"), _index(stop, "stop")
        if not 0 <= start <= stop <= self.n_snapshots:
            raise ValueError(f"block: expected 0 <= start <= stop <= {self.n_snapshots}, got [{start}, {stop})")
        shape = (self.n_sensors, stop - start)
        if out is None:
            out = np.empty(shape, self.dtype)
        elif (not isinstance(out, np.ndarray) or out.shape != shape or not out.flags.c_contiguous
              or not out.flags.writeable or out.dtype not in (np.complex64, np.complex128)):
            raise ValueError(f"out: expected a writeable C-contiguous complex64/complex128 array of shape {shape}")
        self._source.read_into(start, list(self.channels), out)
        return out

    def _fill_checked(self, start: int, out: np.ndarray) -> bool:
        """Fill ``out`` (n_sensors, n) with the samples from ``start`` (a valid span, as :meth:`block`
        checks) and return whether all are finite: from the conversion when it tells (no second pass),
        else by one ``np.isfinite`` pass (dsrsic_cpp.stream's NaN/Inf check)."""
        finite = self._source.read_into(start, list(self.channels), out)
        return bool(np.isfinite(out).all()) if finite is None else finite


def _page_aligned_empty(shape, dtype) -> np.ndarray:
    """An uninitialised C-contiguous array whose data start on a 4096-byte page boundary."""
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape)) * dtype.itemsize
    raw = np.empty(nbytes + 4096, np.uint8)
    off = (-raw.ctypes.data) % 4096
    return raw[off:off + nbytes].view(dtype).reshape(shape)


def _index(v, name: str) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(v).__name__}")
    return int(v)


def _positive(value, name: str, where: str) -> float:
    """A finite value > 0, or a ValueError naming ``name`` and where it came from."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number > 0 ({where}), got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name}: expected a finite number > 0 ({where}), got {value!r}")
    return v


def _pick(name: str, given, stored, hint: str) -> float:
    if given is not None:
        return _positive(given, name, "argument")
    if stored is None:
        raise ValueError(f"{name}: not in the recording ({hint}); pass {name}=... (dsrsic estimate --{name})")
    return _positive(stored, name, "recording metadata")


def _channels(channels, n_file: int) -> tuple:
    if channels is None:
        return tuple(range(n_file))
    if isinstance(channels, (str, bytes)) or not hasattr(channels, "__iter__"):
        raise TypeError(f"channels: expected a sequence of channel indices, got {type(channels).__name__}")
    out = []
    for c in channels:
        if isinstance(c, (bool, np.bool_)) or not isinstance(c, (int, np.integer)):
            raise TypeError(f"channels: expected integer channel indices, got {c!r}")
        if not 0 <= int(c) < n_file:
            raise ValueError(f"channels: index {int(c)} out of range, the file has {n_file} channel(s)")
        out.append(int(c))
    if not out:
        raise ValueError("channels: expected at least one channel index")
    if len(set(out)) != len(out):
        raise ValueError(f"channels: expected distinct indices, got {out}")
    return tuple(out)


def _complex_dtype(dt: np.dtype, what: str) -> None:
    if dt not in (np.dtype(np.complex64), np.dtype(np.complex128)):
        hint = ("; a real-valued signal yields a mirrored ghost of every target: to use one on purpose, store "
                "it as complex (X.astype(complex))" if dt.kind in "fiub" else "")
        raise ValueError(f"{what}: expected complex64 or complex128 samples, got dtype {dt}{hint}")


def _read_npy(path: Path):
    with open(path, "rb") as f:
        try:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                shape, fortran, dt = np.lib.format.read_array_header_1_0(f)
            else:
                shape, fortran, dt = np.lib.format.read_array_header_2_0(f)
        except ValueError as e:
            raise ValueError(f"recording: {path} is not a valid .npy file ({e})") from None
        offset = f.tell()
    _complex_dtype(np.dtype(dt), f"recording {path}")
    if len(shape) != 2:
        raise ValueError(f"recording: {path}: expected a 2-D array (sensors, snapshots), got shape {shape}")
    M, K = shape
    need = offset + M * K * np.dtype(dt).itemsize
    size = path.stat().st_size
    if size < need:
        raise ValueError(f"recording: {path} is truncated: {size} bytes, the header promises {need}")
    layout = "time" if fortran else "channel"  # Fortran (M, K) is (K, M) row-major on disk
    src = _Source(path=str(path), offset=offset, unit=np.dtype(dt), layout=layout, n_channels=M, n_snapshots=K)
    return src, {}, None, None, None, str(np.dtype(dt).name)


def _read_npz(path: Path):
    with open(path, "rb") as fh:
        try:
            z = np.load(fh, allow_pickle=False)
        except Exception as e:  # zipfile / format errors
            raise ValueError(f"recording: {path} is not a valid .npz file ({e})") from None
        with z:
            if "X" not in z.files:
                raise ValueError(f"recording: {path}: no array 'X' (keys: {', '.join(z.files) or 'none'})")
            try:
                X = z["X"]
                meta = {k: z[k].tolist() for k in z.files if k != "X"}
            except Exception as e:
                raise ValueError(f"recording: {path}: .npz truncated or corrupt ({e})") from None
    _complex_dtype(X.dtype, f"recording {path}: X")
    if X.ndim != 2:
        raise ValueError(f"recording: {path}: X: expected a 2-D array (sensors, snapshots), got shape {X.shape}")
    src = _Source(array=np.ascontiguousarray(X), unit=X.dtype, layout="channel", n_channels=X.shape[0],
                  n_snapshots=X.shape[1])
    return src, meta, meta.get("fs"), meta.get("spacing"), meta.get("wavelength"), str(X.dtype)


def _read_sigmf(path: Path):
    import sigmf
    from sigmf.error import SigMFError

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # sigmf warns about sizes and keys; checked below
            if path.name.lower().endswith(".sigmf-meta"):
                with open(path, "rb") as fh:
                    doc = json.loads(fh.read().decode("utf-8"))
                if not isinstance(doc, dict) or not isinstance(doc.get("global"), dict):
                    raise ValueError("no 'global' object")
                f = sigmf.SigMFFile(metadata=doc)  # metadata only: the data are checked and mapped here
                data_fn = sigmf.sigmffile.get_dataset_filename_from_metadata(str(path), doc)
                if data_fn is not None:
                    f.data_file = Path(data_fn)
            else:
                f = sigmf.fromfile(str(path), skip_checksum=True, autoscale=False)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"recording: {path}: the SigMF metadata is not valid JSON ({e})") from None
    except SigMFError as e:
        raise ValueError(f"recording: {path}: not a readable SigMF recording ({e})") from None
    except Exception as e:  # whatever the sigmf package raises on a malformed file: one clear error
        raise ValueError(f"recording: {path}: not a readable SigMF recording ({type(e).__name__}: {e}; "
                         "truncated file or wrong channel count?)") from None
    if not hasattr(f, "get_global_info"):
        raise ValueError(f"recording: {path}: a SigMF collection, expected one recording")
    meta = {"global": dict(f.get_global_info()), "captures": list(f.get_captures()),
            "annotations": list(f.get_annotations())}
    g = meta["global"]
    datatype = g.get("core:datatype")
    if datatype not in SIGMF_DATATYPES:
        raise ValueError(f"recording: {path}: core:datatype {datatype!r} not supported, expected one of "
                         f"{', '.join(SIGMF_DATATYPES)}")
    unit = SIGMF_DATATYPES[datatype]
    n_ch = g.get("core:num_channels", 1)
    if isinstance(n_ch, bool) or not isinstance(n_ch, int) or n_ch < 1:
        raise ValueError(f"recording: {path}: core:num_channels: expected an integer >= 1, got {n_ch!r}")
    if f.data_file is None and getattr(f, "data_buffer", None) is None:
        raise ValueError(f"recording: {path}: no sample data (missing .sigmf-data file)")
    offset = int(getattr(f, "data_offset", 0) or 0)
    if path.name.lower().endswith(".sigmf-meta") and g.get("core:dataset") and meta["captures"]:
        offset = int(meta["captures"][0].get("core:header_bytes", 0))  # non-conforming dataset header
    if any(c.get("core:header_bytes", 0) for c in meta["captures"][1:]):
        raise ValueError(f"recording: {path}: core:header_bytes in captures after the first is not supported")
    size_bytes = getattr(f, "data_size_bytes", None)
    if size_bytes is None:
        total = f.data_file.stat().st_size if f.data_file is not None else len(f.data_buffer.getbuffer())
        size_bytes = total - offset - int(g.get("core:trailing_bytes", 0))
    row = n_ch * unit.itemsize * (2 if unit.kind == "i" else 1)
    K, rem = divmod(int(size_bytes), row)
    if rem:
        raise ValueError(f"recording: {path}: data size {size_bytes} bytes is not a multiple of "
                         f"core:num_channels x sample size = {n_ch} x {row // n_ch} bytes (truncated file or "
                         "wrong channel count)")
    if K == 0:
        raise ValueError(f"recording: {path}: the data file holds no samples")
    if f.data_file is not None:
        src = _Source(path=str(f.data_file), offset=offset, unit=unit, layout="time", n_channels=n_ch,
                      n_snapshots=K)
    else:  # compressed archive: the sigmf package holds the data in memory
        buf = np.frombuffer(f.data_buffer.getbuffer(), dtype=unit, offset=offset,
                            count=K * n_ch * (2 if unit.kind == "i" else 1))
        buf = buf.reshape((K, n_ch, 2) if unit.kind == "i" else (K, n_ch))
        src = _Source(array=buf, unit=unit, layout="time", n_channels=n_ch, n_snapshots=K)
    wavelength = g.get("dsrsic:wavelength")
    if wavelength is None and meta["captures"] and meta["captures"][0].get("core:frequency") is not None:
        freq = meta["captures"][0]["core:frequency"]
        wavelength = SPEED_OF_LIGHT / _positive(freq, "core:frequency", "first SigMF capture")
    return src, meta, g.get("core:sample_rate"), g.get("dsrsic:spacing"), wavelength, datatype


def read(path, *, fs=None, spacing=None, wavelength=None, channels=None) -> Recording:
    """Open a recording (``.npy``, ``.npz``, ``.sigmf-meta`` / ``.sigmf-data`` / ``.sigmf``).

    Parameters
    ----------
    path : str or os.PathLike
        The file; the format follows from the extension.
    fs : float, optional
        Sampling rate [Hz], > 0; overrides ``core:sample_rate`` / the ``.npz`` key ``fs``.
    spacing : float, optional
        Element spacing d [m], > 0; overrides ``dsrsic:spacing`` / the ``.npz`` key ``spacing``.
    wavelength : float, optional
        Carrier wavelength [m], > 0; overrides ``dsrsic:wavelength`` / ``c / core:frequency`` / the ``.npz`` key.
    channels : sequence of int, optional
        File channels that form the array, in sensor order (default: all, in file order).

    Returns
    -------
    Recording

    Raises
    ------
    FileNotFoundError
        The file (or the SigMF data file) does not exist.
    ValueError
        Unknown extension, truncated or corrupt file, unsupported dtype/datatype, or ``fs`` / ``spacing`` /
        ``wavelength`` neither stored nor given (the message names it); fewer than 2 sensors.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a str or path, got {type(path).__name__}")
    p = Path(path)
    name = p.name.lower()
    if name.endswith(_SIGMF_EXTS):
        fmt = "sigmf"
        meta_p = p.with_name(p.name[: -len(".sigmf-data")] + ".sigmf-meta") if name.endswith(".sigmf-data") else p
        if not meta_p.is_file():
            raise FileNotFoundError(f"recording: no such file: {meta_p}")
        if name.endswith(".sigmf-meta"):
            data_p = p.with_name(p.name[: -len(".sigmf-meta")] + ".sigmf-data")
            try:
                has_dataset = "core:dataset" in json.loads(p.read_text()).get("global", {})
            except (ValueError, AttributeError):
                has_dataset = False  # reported by _read_sigmf
            if not data_p.is_file() and not has_dataset:
                raise FileNotFoundError(f"recording: no such file: {data_p} (the data of {p.name})")
        src, meta, fs0, d0, lam0, datatype = _read_sigmf(meta_p)
        hints = ("SigMF core:sample_rate missing", "SigMF global field dsrsic:spacing missing",
                 "no dsrsic:wavelength and no core:frequency in the first capture")
    elif name.endswith((".npy", ".npz")):
        if not p.is_file():
            raise FileNotFoundError(f"recording: no such file: {p}")
        fmt = name[-3:]
        src, meta, fs0, d0, lam0, datatype = _read_npy(p) if fmt == "npy" else _read_npz(p)
        hints = tuple(f"the .npz has no key '{k}'" if fmt == "npz" else "a .npy file stores samples only"
                      for k in ("fs", "spacing", "wavelength"))
    else:
        raise ValueError(f"recording: {p}: unknown format, expected .npy, .npz, .sigmf-meta, .sigmf-data or "
                         ".sigmf")
    chans = _channels(channels, src.n_channels)
    if src.n_snapshots < 1:
        raise ValueError(f"recording: {p}: holds no samples")
    fs = _pick("fs", fs, fs0, hints[0])
    spacing = _pick("spacing", spacing, d0, hints[1])
    wavelength = _pick("wavelength", wavelength, lam0, hints[2])
    return Recording(path=str(p), format=fmt, fs=fs, spacing=spacing, wavelength=wavelength,
                     n_sensors=len(chans), n_snapshots=src.n_snapshots, datatype=datatype, channels=chans,
                     metadata=meta, _source=src)


def _check_write(X, fs, spacing, wavelength) -> np.ndarray:
    if not isinstance(X, np.ndarray):
        X = np.asarray(X)
    if X.ndim != 2 or X.shape[0] < 1 or X.shape[1] < 1:
        raise ValueError(f"X: expected a non-empty 2-D array (sensors, snapshots), got shape {X.shape}")
    if not np.issubdtype(X.dtype, np.number) or np.issubdtype(X.dtype, np.bool_):
        raise TypeError(f"X: expected numeric samples, got dtype {X.dtype}")
    if not np.all(np.isfinite(X)):
        raise ValueError("X: contains NaN or Inf")
    _positive(fs, "fs", "argument")
    _positive(spacing, "spacing", "argument")
    _positive(wavelength, "wavelength", "argument")
    return X


def write_npz(path, X, fs, spacing, wavelength, *, extra=None) -> None:
    """Write ``X`` (M, K) and its metadata to an uncompressed ``.npz`` that :func:`read` round-trips exactly.

    Parameters
    ----------
    path : str or os.PathLike
        Output file, must end in ``.npz``.
    X : array_like, shape (M, K)
        Samples, sensors x snapshots; complex64/complex128 are stored as they are, other numeric types as
        complex128.
    fs, spacing, wavelength : float
        Sampling rate [Hz], element spacing [m], carrier wavelength [m]; each finite and > 0.
    extra : dict, optional
        More scalar entries (e.g. ``{"cpi_snapshots": 25000}``), returned in ``Recording.metadata``.
    """
    if not str(path).lower().endswith(".npz"):
        raise ValueError(f"path: expected a file name ending in .npz, got {str(path)!r}")
    X = _check_write(X, fs, spacing, wavelength)
    if X.dtype not in (np.complex64, np.complex128):
        X = X.astype(np.complex128)
    extra = dict(extra or {})
    bad = [k for k in extra if k in ("X", "fs", "spacing", "wavelength") or not isinstance(k, str)]
    if bad:
        raise ValueError(f"extra: keys {bad} are reserved or not strings")
    np.savez(path, X=X, fs=np.float64(fs), spacing=np.float64(spacing), wavelength=np.float64(wavelength),
             **{k: np.asarray(v) for k, v in extra.items()})


def _integer_samples(X: np.ndarray, unit: np.dtype, datatype: str) -> np.ndarray:
    """I/Q as integers of ``unit``; refuses non-integer values and values that do not fit (no clipping)."""
    iq = np.stack([X.real, X.imag], axis=-1).astype(np.float64) if np.iscomplexobj(X) else \
        np.stack([X, np.zeros_like(X)], axis=-1).astype(np.float64)
    if not np.array_equal(iq, np.round(iq)):
        raise ValueError(f"X: datatype {datatype} stores integers, X has non-integer values (scale and round "
                         "them first)")
    info = np.iinfo(unit)
    lo, hi = float(iq.min()), float(iq.max())
    if lo < info.min or hi > info.max:
        raise ValueError(f"X: values [{lo:g}, {hi:g}] do not fit datatype {datatype} "
                         f"([{info.min}, {info.max}]); no silent clipping")
    return iq.astype(unit)


class SigMFWriter:
    """Incremental SigMF writer for recordings larger than memory (what :func:`write_sigmf` uses).

    >>> with SigMFWriter("rec.sigmf-meta", 16, 25e6, 0.1, 0.2) as w:   # doctest: +SKIP
    ...     for X in blocks:          # each (16, n) array
    ...         w.write(X)

    Parameters are those of :func:`write_sigmf`, with ``n_sensors`` (M >= 1) instead of ``X``, and ``extra``:
    more global fields, names ``dsrsic:...`` (e.g. ``{"dsrsic:cpi_snapshots": 25000}``). The metadata
    (and, for a ``.sigmf`` path, the archive) are written by :meth:`close`; the data file grows with each
    :meth:`write`. An exception inside the ``with`` block removes the partial files.
    """

    def __init__(self, path, n_sensors, fs, spacing, wavelength, frequency=None, datatype="cf32_le", *,
                 description=None, extra=None):
        p = Path(path)
        low = p.name.lower()
        if not low.endswith((".sigmf-meta", ".sigmf")):
            raise ValueError(f"path: expected a file name ending in .sigmf-meta or .sigmf, got {str(path)!r}")
        if datatype not in SIGMF_DATATYPES:
            raise ValueError(f"datatype: expected one of {', '.join(SIGMF_DATATYPES)}, got {datatype!r}")
        self.n_sensors = _index(n_sensors, "n_sensors")
        if self.n_sensors < 1:
            raise ValueError(f"n_sensors: expected an integer >= 1, got {self.n_sensors}")
        self.fs = _positive(fs, "fs", "argument")
        self.spacing = _positive(spacing, "spacing", "argument")
        self.wavelength = _positive(wavelength, "wavelength", "argument")
        if frequency is None:
            frequency = SPEED_OF_LIGHT / self.wavelength
        else:
            frequency = _positive(frequency, "frequency", "argument")
            if abs(SPEED_OF_LIGHT / frequency - self.wavelength) > 1e-9 * self.wavelength:
                raise ValueError(f"frequency: {frequency:g} Hz gives wavelength {SPEED_OF_LIGHT / frequency:.9g}"
                                 f" m, but wavelength = {self.wavelength:.9g} m")
        self.frequency, self.datatype, self.description = frequency, datatype, description
        self.extra = dict(extra or {})
        for k in self.extra:
            if not isinstance(k, str) or not k.startswith("dsrsic:"):
                raise ValueError(f"extra: expected global field names 'dsrsic:...', got {k!r}")
        self.unit = SIGMF_DATATYPES[datatype]
        self.path = p
        self.archive = low.endswith(".sigmf")
        base = p.with_name(p.name[: -len(".sigmf")] if self.archive else p.name[: -len(".sigmf-meta")])
        self.meta_path = base.with_name(base.name + ".sigmf-meta")
        # an archive is assembled from a hidden temporary data file (never a NAME.sigmf-data of the user's)
        self.data_path = (base.with_name(f".{base.name}.{os.getpid()}.partial.sigmf-data") if self.archive
                          else base.with_name(base.name + ".sigmf-data"))
        self.n_snapshots = 0
        self._f = open(self.data_path, "wb")

    def write(self, X) -> None:
        """Append ``X`` of shape (n_sensors, n) (sensors x snapshots) to the data file."""
        X = _check_write(X, self.fs, self.spacing, self.wavelength)
        if X.shape[0] != self.n_sensors:
            raise ValueError(f"X: expected {self.n_sensors} rows (sensors), got shape {X.shape}")
        if self.unit.kind == "i":
            data = np.ascontiguousarray(np.swapaxes(_integer_samples(X, self.unit, self.datatype), 0, 1))
        else:
            data = np.empty((X.shape[1], X.shape[0]), self.unit)
            data[...] = X.T  # one pass: cast and interleave
        data.tofile(self._f)  # (n, M[, 2]): the channels of each sample follow each other
        self.n_snapshots += X.shape[1]

    def close(self) -> str:
        """Write the metadata (validated by the sigmf package); returns the metadata / archive path."""
        import sigmf

        if self._f.closed:
            return str(self.path)
        self._f.close()
        g = {
            "core:datatype": self.datatype,
            "core:sample_rate": self.fs,
            "core:num_channels": self.n_sensors,
            "core:version": sigmf.__specification__,
            "core:recorder": "dsrsic_cpp.io",
            "core:extensions": [{"name": "dsrsic", "version": "1.0.0", "optional": True}],
            "dsrsic:spacing": self.spacing,
            "dsrsic:wavelength": self.wavelength,
        }
        g.update(self.extra)
        if self.description is not None:
            g["core:description"] = str(self.description)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            meta = sigmf.SigMFFile(data_file=str(self.data_path), global_info=g, skip_checksum=self.archive)
            meta.add_capture(0, metadata={"core:frequency": float(self.frequency)})
            meta.validate()
            if self.archive:
                meta.tofile(str(self.path), overwrite=True)
                self.data_path.unlink()
            else:
                meta.tofile(str(self.meta_path), overwrite=True)
        return str(self.path)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self._f.close()
            self.data_path.unlink(missing_ok=True)
        return False


def write_sigmf(path, X, fs, spacing, wavelength, frequency=None, datatype="cf32_le", *,
                description=None) -> str:
    """Write ``X`` (M, K) as a SigMF recording (M interleaved channels) that :func:`read` round-trips.

    The metadata pass the ``sigmf`` package's validator: ``core:datatype``, ``core:sample_rate``,
    ``core:num_channels = M``, one capture at sample 0 with ``core:frequency``, ``core:sha512`` of the data,
    and the extension fields ``dsrsic:spacing`` and ``dsrsic:wavelength`` (declared in ``core:extensions``;
    ``dsrsic:wavelength`` makes the wavelength round-trip bit-exactly).

    Parameters
    ----------
    path : str or os.PathLike
        ``NAME.sigmf-meta`` (writes ``NAME.sigmf-meta`` + ``NAME.sigmf-data``) or ``NAME.sigmf`` (archive).
    X : array_like, shape (M, K)
        Samples, sensors x snapshots, finite.
    fs : float
        Sampling rate [Hz], > 0.
    spacing, wavelength : float
        Element spacing and carrier wavelength [m], > 0.
    frequency : float, optional
        Carrier frequency [Hz] written to ``core:frequency``; default ``c / wavelength``. If given it must agree
        with ``wavelength`` to 1e-9 relative.
    datatype : {"cf32_le", "cf64_le", "ci16_le", "ci8"}
        Sample type on disk. ``cf32_le`` rounds to complex64; the integer types store the values of ``X`` as
        they are and refuse non-integer values or values outside the type's range (no silent clipping).
    description : str, optional
        ``core:description``.

    Returns
    -------
    str
        The path written (metadata file or archive).
    """
    X = _check_write(X, fs, spacing, wavelength)
    with SigMFWriter(path, X.shape[0], fs, spacing, wavelength, frequency, datatype,
                     description=description) as w:
        w.write(X)
    return str(w.path)
