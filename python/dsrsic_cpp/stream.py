"""Per-CPI estimates over a recording longer than memory: :func:`stream`.

The recording is cut into CPIs of the estimator's ``K = sampling.n_snapshots`` samples, CPI ``i`` starting at
sample ``i * hop`` (``t_start = i * hop / fs`` [s] from the start of the file); CPIs that would run past the end
are dropped. ``batch`` CPIs at a time are read from disk and passed to ``Estimator.estimate_batch`` (OpenMP
over CPIs, GIL released), so the memory in use is one batch (two with ``prefetch``) plus the estimator's
working set, whatever the length of the file. Back-to-back CPIs (``hop = K``) of complex samples stored time-major (SigMF ``cf32`` /
``cf64``, Fortran-order ``.npy``) whose selected channels are consecutive are read as file rows, one ``preadv``
per batch into a reused page-aligned buffer, and the estimator reads them in place (no layout conversion);
other recordings are converted into a reused (batch, M, K) buffer. With ``prefetch`` (default) the next
batch is read on a background thread while the current one is estimated (two buffers). Each CPI is checked
for NaN/Inf before it is estimated. Every estimate is exactly what
``estimator.estimate(recording.block(s, s + K), n_targets)`` gives.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from ._errors import NonFiniteInputError
from .io import Recording, _page_aligned_empty

__all__ = ["stream", "cpi_starts", "estimator_geometry", "check_compatible", "check_buffer", "MAX_BUFFER_BYTES"]

#: Largest read buffer (batch x M x K samples) :func:`stream` allocates [bytes]; beyond it the batch (or the
#: CPI) is too large for a bounded-memory stream and :func:`check_buffer` refuses it.
MAX_BUFFER_BYTES = 1 << 30


def estimator_geometry(estimator):
    """``(ula, sampling)`` of an estimator (its ``ula`` and ``sampling`` properties)."""
    if hasattr(estimator, "ula") and hasattr(estimator, "sampling"):
        return estimator.ula, estimator.sampling
    raise TypeError(f"estimator: expected a dsrsic_cpp.Estimator, got {type(estimator).__name__}")


def _int(v, name: str, lo: int) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(v).__name__}")
    if int(v) < lo:
        raise ValueError(f"{name}: expected an integer >= {lo}, got {int(v)}")
    return int(v)


def cpi_starts(n_snapshots: int, cpi: int, hop: int) -> range:
    """Start samples of the CPIs: ``0, hop, 2 hop, ...`` while a whole CPI of ``cpi`` samples fits."""
    n_snapshots, cpi, hop = _int(n_snapshots, "n_snapshots", 0), _int(cpi, "cpi", 1), _int(hop, "hop", 1)
    return range(0, n_snapshots - cpi + 1, hop)


def check_compatible(recording: Recording, ula, sampling, rtol: float = 1e-9) -> None:
    """Raise ValueError unless the recording matches the estimator's array and sampling rate, and holds a CPI."""
    if recording.n_sensors != ula.n_sensors:
        raise ValueError(f"recording: {recording.n_sensors} channel(s), the estimator's array has "
                         f"{ula.n_sensors} sensors (wrong channel count)")
    for name, a, b in (("fs", recording.fs, sampling.fs), ("spacing", recording.spacing, ula.spacing),
                       ("wavelength", recording.wavelength, ula.wavelength)):
        if abs(a - b) > rtol * abs(b):
            raise ValueError(f"recording: {name} = {a:.12g}, the estimator was built for {b:.12g}")
    if recording.n_snapshots < sampling.n_snapshots:
        raise ValueError(f"recording: {recording.n_snapshots} samples per channel, shorter than one CPI of "
                         f"{sampling.n_snapshots} (truncated file or too long a CPI)")


def check_buffer(batch: int, n_sensors: int, n_snapshots: int, itemsize: int) -> None:
    """Raise ValueError if a (batch, n_sensors, n_snapshots) buffer would exceed :data:`MAX_BUFFER_BYTES`."""
    need = batch * n_sensors * n_snapshots * itemsize
    if need > MAX_BUFFER_BYTES:
        raise ValueError(f"batch: {batch} CPI(s) of {n_sensors} x {n_snapshots} samples need a "
                         f"{need / 2**30:.2f} GiB buffer (limit {MAX_BUFFER_BYTES / 2**30:.0f} GiB); use a smaller "
                         "batch or CPI")


def stream(recording, estimator, n_targets=None, hop=None, batch=8, *, first=0, count=None,
           progress=False, prefetch=True) -> Iterator[tuple[float, object]]:
    """Yield ``(t_start, Result)`` for each CPI of ``recording``, in time order.

    Parameters
    ----------
    recording : Recording
        From :func:`dsrsic_cpp.io.read`; must match the estimator's array (``n_sensors``, ``spacing``,
        ``wavelength``) and ``fs`` (relative 1e-9).
    estimator : Estimator
        Built for CPIs of ``K = sampling.n_snapshots`` samples (the CPI length).
    n_targets : int or None
        Targets per CPI (>= 0), or ``None`` for the estimator's automatic count.
    hop : int or None
        Samples between CPI starts, >= 1 (default K: back-to-back CPIs; < K overlaps them).
    batch : int
        CPIs read and estimated per ``estimate_batch`` call, >= 1. Memory grows linearly with it
        (``batch * M * K`` complex samples, at most :data:`MAX_BUFFER_BYTES`), throughput saturates around
        2 x the thread count.
    first : int
        Index of the first CPI to yield, >= 0 (CPI ``i`` starts at sample ``i * hop``).
    count : int or None
        Number of CPIs to yield from ``first`` (default: all that remain); parallel runners give each task a
        contiguous ``(first, count)`` chunk.
    progress : bool
        Show a tqdm progress bar (on stderr) counting CPIs.
    prefetch : bool
        Read (and, where needed, convert) the next batch on a background thread while the current one is
        estimated: two buffers instead of one (only when both fit in :data:`MAX_BUFFER_BYTES`), and the read
        (~0.4 ms per Table-1 CPI of cf32 from the page cache) runs beside the estimator, on another core
        where there is one. ``False``: read, then estimate, on the calling thread. Same results either way.

    Yields
    ------
    (float, Result)
        ``t_start = start / fs`` [s] of the CPI in the recording, and its estimate (parameters at the
        estimator's reference epoch/element, relative to the CPI start).

    Raises
    ------
    TypeError, ValueError
        Bad arguments, a recording that does not match the estimator or is shorter than one CPI, or a CPI
        holding NaN/Inf (the message gives its index and start time).
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording: expected a dsrsic_cpp.io.Recording, got {type(recording).__name__}")
    ula, sampling = estimator_geometry(estimator)
    K = sampling.n_snapshots
    hop = K if hop is None else _int(hop, "hop", 1)
    batch = _int(batch, "batch", 1)
    first = _int(first, "first", 0)
    if n_targets is not None:
        n_targets = _int(n_targets, "n_targets", 0)
    check_compatible(recording, ula, sampling)
    starts = cpi_starts(recording.n_snapshots, K, hop)
    stop = len(starts) if count is None else first + _int(count, "count", 0)
    if stop > len(starts) or first > len(starts):
        raise ValueError(f"count: CPIs [{first}, {stop}) requested, the recording holds {len(starts)}")
    check_buffer(min(batch, max(stop - first, 1)), recording.n_sensors, K, recording.dtype.itemsize)
    if not isinstance(prefetch, (bool, np.bool_)):
        raise TypeError(f"prefetch: expected a bool, got {type(prefetch).__name__}")
    return _generate(recording, estimator, n_targets, starts, first, stop, batch, K, progress, bool(prefetch))


def _rows_in_place(recording, hop: int, K: int, n_buf: int = 1) -> int | None:
    """The first selected channel ``c0`` when :func:`stream` reads ``recording`` in place: complex samples in
    time layout (SigMF ``cf32``/``cf64``, Fortran-order ``.npy``), selected channels a run ``c0 .. c0 + M - 1``
    and back-to-back CPIs (``hop == K``), so that the file rows of a batch are one time-major
    (M, batch K) view for the estimator; and ``n_buf`` CPIs of file rows (all channels) within
    :data:`MAX_BUFFER_BYTES`. None otherwise (the conversion path)."""
    src, ch = recording._source, recording.channels
    if hop != K or not src.rows_readable or ch != tuple(range(ch[0], ch[0] + len(ch))):
        return None
    if n_buf * K * src.n_channels * src.unit.itemsize > MAX_BUFFER_BYTES:
        return None
    return ch[0]


def _bad_cpi(i: int, starts: range, fs: float, overflow: bool = False) -> ValueError:
    """The error for the recording's CPI i: NaN/Inf samples, or (overflow) finite values too large to sum."""
    what = "has values whose block sums overflow (too large)" if overflow else "contains NaN or Inf samples"
    return ValueError(f"recording: CPI {i} (t = {starts[i] / fs:.9g} s) {what}")


def _generate(recording, estimator, n_targets, starts, first, stop, batch, K, progress, prefetch):
    n_buf, M = min(batch, max(stop - first, 1)), recording.n_sensors
    c0 = _rows_in_place(recording, starts.step, K, n_buf)
    src = recording._source
    if c0 is None:  # converted into (batch, M, K)
        shape, dtype = (n_buf, M, K), recording.dtype
    else:  # file rows of a batch, read into a page-aligned buffer
        shape, dtype = (n_buf * K, src.n_channels), src.unit
    two = prefetch and 2 * int(np.prod(shape)) * dtype.itemsize <= MAX_BUFFER_BYTES
    bufs = [(np.empty if c0 is None else _page_aligned_empty)(shape, dtype) for _ in range(2 if two else 1)]

    def fill(buf, idx):
        """The estimator's input for CPIs idx, read into buf (NaN/Inf of converted samples checked here)."""
        if c0 is not None:  # used as stored; the estimator checks NaN/Inf as it reads them
            rows = src.read_rows(starts[idx[0]], buf[:len(idx) * K])
            return rows.reshape(len(idx), K, -1)[:, :, c0:c0 + M].transpose(0, 2, 1)
        for j, i in enumerate(idx):
            # integer samples are finite by construction; the compiled conversion of float SigMF samples
            # checks them on the way; the other paths scan the block once
            if not recording._fill_checked(starts[i], buf[j]):
                raise _bad_cpi(i, starts, recording.fs)
        return buf[:len(idx)]

    def estimate(x, idx):
        try:
            return estimator.estimate_batch(x, n_targets)
        except NonFiniteInputError as e:  # e.cpi: the CPI's index in this batch
            raise _bad_cpi(idx[e.cpi], starts, recording.fs, overflow=e.sensor is None) from None

    batches = [range(b0, min(b0 + batch, stop)) for b0 in range(first, stop, batch)]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=stop - first, unit="CPI", desc="dsrsic", leave=False)
    pool = None
    try:
        if two and len(batches) > 1:
            from concurrent.futures import ThreadPoolExecutor

            pool = ThreadPoolExecutor(1, thread_name_prefix="dsrsic-stream-read")
            pending = pool.submit(fill, bufs[0], batches[0]) if batches else None
        for n, idx in enumerate(batches):
            if pool is None:
                x = fill(bufs[0], idx)
            else:
                # batch n was read into bufs[n % 2]; batch n + 1 goes into the other buffer meanwhile
                x = pending.result()
                pending = pool.submit(fill, bufs[(n + 1) % 2], batches[n + 1]) if n + 1 < len(batches) else None
            results = estimate(x, idx)
            del x
            for i, r in zip(idx, results):
                yield starts[i] / recording.fs, r
            if bar is not None:
                bar.update(len(idx))
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)  # a read in flight ends before its buffer goes
        if bar is not None:
            bar.close()
