"""Stream a long recording of Table-1 CPIs from disk: CPIs/s, real-time factor, peak RSS, 1 and 2 threads.

The recording holds ``--n-cpis`` (default 1000) Table-1 CPIs (M = 16, K = 25000, fs = 25 MHz, T = 1 ms each:
the recorded duration is n_cpis x T; fresh noise and amplitude phases per CPI) and is written, one format at
a time, into a temporary directory under ``--dir`` (default ``build/`` of this repository, i.e. on /work; the
free space is checked first and the script refuses when short). Formats (``--formats``, default
``npy64 npy128``):

* ``npy64`` / ``npy128``: one raw ``.npy`` array of shape (n_cpis, M, K), complex64 (3.2 GB for 1000 CPIs)
  or complex128 (6.4 GB). Read by memory map: each ``estimate_batch`` call gets a window of ``--batch`` CPIs
  mapped with ``numpy.memmap`` (C-contiguous, so the compiled estimator reads the mapped pages directly,
  without a copy); the window is unmapped after its batch, so the resident mapped pages, and with them the
  peak RSS, are bounded by the batch. (Mapping each window with ``MAP_POPULATE`` instead was tried on
  2026-12-22: the read-only pass took 0.13 s instead of 0.08 s for 1000 complex64 CPIs and the peak RSS
  rose by ~30 MB, so the page faults on first touch stay.)
* ``sigmf16`` / ``sigmf32``: a SigMF recording (``ci16_le`` scaled by ``--scale`` and rounded, 1.6 MB per
  CPI; or ``cf32_le``, 3.2 MB per CPI) streamed through ``dsrsic_cpp.stream``: ``cf32_le`` rows are read
  with one ``preadv`` per batch into a reused page-aligned buffer and the estimator reads them in place
  (time-major), ``ci16_le``
  samples are converted to the (M, K) complex64 layout (``dsrsic::deinterleave``). ``--compare-conversion``
  adds, for ``sigmf32``, runs that force the conversion path (what ``stream`` did for ``cf32_le`` before
  2026-12-22), so both are measured in the same rounds.

Each configuration runs in a fresh child process (so ``ru_maxrss`` is that run's peak): a read-only pass
(the same reads, no estimation: the I/O floor; for npy a touch of every page), then the default estimator
with multi-beam 10 deg and ``n_targets=4`` at each of ``--threads`` (default 1 2), built and warmed up on
one simulated CPI before the timed loop. The timed loop reads and estimates; the estimates are checked
against the truth (and digested) after it, so that ~50 us of Python per CPI is not counted as streaming
time (it was until 2026-12-22). Every configuration runs ``--rounds`` times (default 3), the
configurations interleaved round by round, so that a slow spell of the shared host lands on all of them
alike; the table reports the median wall time (and its rates) and the range of the real-time factor over
the rounds, every run is kept in the JSON (``runs``). The file is deleted after
its format. The page cache is not dropped (no root): right after writing, the file is usually cached, so the
numbers are those of a warm cache unless the recording exceeds the free memory.

Printed and written to ``results/bench_stream.json``: per format and configuration the wall time, CPIs/s,
real-time factor (recorded duration / wall time), peak RSS, the ratio to the read-only pass, and the
fraction of CPIs in which all four targets are found within 0.2 deg and 10 m/s. Acceptance: peak RSS below
``--max-rss-mb`` (default 500 MB) while streaming; every thread count and round gives identical estimates
(compared by a digest of every estimate); every CPI streamed, with all four targets found. The real-time factors are printed (INFO lines against
the issue's goals 1.0 at 1 thread and 1.8 at 2 threads), not asserted.

The machine is shared (2 logical cores, other engineers' jobs): read the load average printed with the
results before the 2-thread numbers.

    .venv/bin/python benchmarks/bench_stream.py [--n-cpis 1000 --batch 8 --rounds 3 --formats npy64 npy128 --dir /work/tmp]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "experiments"))

import _common as C  # noqa: E402

import dsrsic_cpp as ds  # noqa: E402
from dsrsic_cpp import io, scenarios, stream  # noqa: E402

#: format -> (bytes per complex sample on disk, description)
FORMATS = {
    "npy64": (8, ".npy complex64, memory-mapped windows"),
    "npy128": (16, ".npy complex128, memory-mapped windows"),
    "sigmf16": (4, "SigMF ci16_le via dsrsic_cpp.stream"),
    "sigmf32": (8, "SigMF cf32_le via dsrsic_cpp.stream"),
}
SAMPLES_PER_CPI = 16 * 25000


def _cpis(n_cpis: int, seed: int):
    """The recording's CPIs, one (M, K) complex128 array at a time (same sequence for every format)."""
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(seed)
    for _ in range(n_cpis):
        yield ds.simulate(ula, sampling, scenarios.table1(rng=rng), noise_power=1.0, seed=C.new_seed(rng))


def _write(tmp: Path, fmt: str, n_cpis: int, scale: float, seed: int) -> tuple[Path, float]:
    ula, sampling = scenarios.reference_array()
    t0 = time.perf_counter()
    if fmt.startswith("npy"):
        # header, then one CPI at a time by plain writes: writing through a memory map would make this
        # process's resident set (and, inherited across fork, the children's ru_maxrss) the file size
        path = tmp / "long.npy"
        dtype = np.dtype(np.complex64 if fmt == "npy64" else np.complex128)
        with open(path, "wb") as f:
            np.lib.format.write_array_header_2_0(f, {"descr": np.lib.format.dtype_to_descr(dtype),
                                                     "fortran_order": False,
                                                     "shape": (n_cpis, ula.n_sensors, sampling.n_snapshots)})
            for X in _cpis(n_cpis, seed):
                f.write(np.ascontiguousarray(X, dtype=dtype).tobytes())
        return path, time.perf_counter() - t0
    path = tmp / "long.sigmf-meta"
    datatype = "ci16_le" if fmt == "sigmf16" else "cf32_le"
    with io.SigMFWriter(path, ula.n_sensors, sampling.fs, ula.spacing, ula.wavelength, datatype=datatype,
                        description=f"bench_stream: {n_cpis} Table-1 CPIs, seed {seed}",
                        extra={"dsrsic:cpi_snapshots": sampling.n_snapshots}) as w:
        for X in _cpis(n_cpis, seed):
            w.write(np.round(X * scale) if datatype == "ci16_le" else X)
    return path, time.perf_counter() - t0


def _npy_batches(path: str, batch: int):
    """(first CPI index, mapped window of <= batch CPIs) over a (n_cpis, M, K) .npy file; each window is
    unmapped when the next one is made."""
    with open(path, "rb") as f:
        version = np.lib.format.read_magic(f)
        shape, fortran, dtype = (np.lib.format.read_array_header_1_0(f) if version == (1, 0)
                                 else np.lib.format.read_array_header_2_0(f))
        offset = f.tell()
    assert not fortran and len(shape) == 3
    n, M, K = shape
    cpi_bytes = M * K * np.dtype(dtype).itemsize
    for b0 in range(0, n, batch):
        nb = min(batch, n - b0)
        window = np.memmap(path, dtype=dtype, mode="r", offset=offset + b0 * cpi_bytes, shape=(nb, M, K))
        yield b0, window
        del window


_MODE_NAMES = {"estimate": "estimate", "estimate-convert": "convert+estimate", "estimate-serial": "no prefetch"}


def _summarise(rows: list[dict]) -> list[dict]:
    """One row per (format, mode, threads): the median wall time over the rounds and its rates, the range
    of the real-time factor, the largest peak RSS, the fewest CPIs with all targets found."""
    out = []
    keys = list(dict.fromkeys((r["format"], r["mode"], r["threads"]) for r in rows))
    for fmt, mode, threads in keys:
        runs = [r for r in rows if (r["format"], r["mode"], r["threads"]) == (fmt, mode, threads)]
        walls = sorted(r["wall_s"] for r in runs)
        med = float(np.median(walls))
        n = runs[0]["n_cpis"]
        rt = [r["realtime_factor"] for r in runs]
        out.append({"format": fmt, "mode": mode, "threads": threads, "rounds": len(runs), "n_cpis": n,
                    "wall_s": med, "cpis_per_s": n / med,
                    "realtime_factor": float(np.median(rt)), "realtime_min": min(rt), "realtime_max": max(rt),
                    "peak_rss_mb": max(r["peak_rss_mb"] for r in runs),
                    "cores": float(np.median([r["cpu_s"] / r["wall_s"] for r in runs])),
                    "found_all": min(r["found_all"] for r in runs), "digest": runs[0]["digest"]})
    return out


def _child(path: str, threads: int, batch: int, mode: str) -> None:
    """One configuration in this (fresh) process; prints a JSON line."""
    ula, sampling = scenarios.reference_array()
    K = sampling.n_snapshots
    truth = scenarios.table1()
    npy = path.endswith(".npy")
    rec = None if npy else io.read(path)
    est = None
    if mode != "read":  # built and warmed up (one CPI not from the file) outside the timed loop
        est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=threads)
        est.estimate_batch(ds.simulate(ula, sampling, truth, noise_power=1.0, seed=1)[None], n_targets=4)
    t0 = time.perf_counter()
    ru0 = resource.getrusage(resource.RUSAGE_SELF)
    n = ok = 0
    digest = hashlib.sha256()

    results = []  # checked against the truth after the timed loop (~50 us of Python per CPI)

    def record(r):
        nonlocal n
        n += 1
        results.append(r)

    if mode == "estimate-convert":  # the conversion path for every recording (bench comparison only)
        stream._rows_in_place = lambda *a, **k: None
    if mode == "read":
        if npy:
            page = 4096
            for _, w in _npy_batches(path, batch):  # touch one byte per page of every CPI (the floor)
                flat = w.reshape(-1).view(np.uint8)
                int(flat[::page].sum())
                n += w.shape[0]
        elif stream._rows_in_place(rec, K, K, batch) is not None:  # the reads of stream's in-place path
            n_all = rec.n_snapshots // K
            rows = io._page_aligned_empty((batch * K, rec._source.n_channels), rec._source.unit)
            for b0 in range(0, n_all, batch):
                nb = min(batch, n_all - b0)
                rec._source.read_rows(b0 * K, rows[:nb * K])
                n += nb
        else:
            buf = np.empty((ula.n_sensors, K), rec.dtype)
            for s in stream.cpi_starts(rec.n_snapshots, K, K):
                rec.block(s, s + K, out=buf)
                n += 1
    else:
        if npy:
            for _, w in _npy_batches(path, batch):
                for r in est.estimate_batch(w, n_targets=4):
                    record(r)
        else:
            for _, r in stream.stream(rec, est, n_targets=4, batch=batch, prefetch=mode != "estimate-serial"):
                record(r)
    wall = time.perf_counter() - t0
    ru1 = resource.getrusage(resource.RUSAGE_SELF)
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)  # every thread of this process
    for r in results:
        idx = C.match(truth, r.targets)
        ok += all(j is not None and abs(r.targets[j].theta0_deg - t.theta0_deg) <= 0.2
                  and abs(r.targets[j].v_r - t.v_r) <= 10.0 for t, j in zip(truth, idx))
        digest.update(np.array([[e.theta0_deg, e.omega_e, e.v_r, e.a_r] for e in r.targets]).tobytes())
    print(json.dumps({"mode": mode, "threads": threads, "n_cpis": n, "wall_s": wall, "found_all": ok,
                      "digest": digest.hexdigest() if mode != "read" else None,
                      "cpu_s": cpu, "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n-cpis", type=int, default=1000, help="CPIs in the recording (default 1000)")
    p.add_argument("--formats", nargs="+", default=["npy64", "npy128"], choices=list(FORMATS),
                   help="recording formats, one after the other (default npy64 npy128)")
    p.add_argument("--batch", type=int, default=8, help="CPIs per estimate_batch call (default 8)")
    p.add_argument("--rounds", type=int, default=3,
                   help="runs of every configuration, interleaved round by round (default 3); medians reported")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts (default 1 2)")
    p.add_argument("--scale", type=float, default=100.0, help="ci16 scale of the unit-noise data (default 100)")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--dir", default=str(HERE.parent / "build"), help="where the temporary recording goes")
    p.add_argument("--max-rss-mb", type=float, default=500.0, help="acceptance: peak RSS while streaming")
    p.add_argument("--compare-conversion", action="store_true",
                   help="sigmf32: also run the conversion path (deinterleave) instead of the in-place read")
    p.add_argument("--compare-prefetch", action="store_true",
                   help="sigmf formats: also stream with prefetch=False (read, then estimate, on one thread)")
    p.add_argument("--out", default=str(HERE / "results" / "bench_stream.json"))
    p.add_argument("--child", nargs=4, metavar=("PATH", "THREADS", "BATCH", "MODE"), help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        _child(args.child[0], int(args.child[1]), int(args.child[2]), args.child[3])
        return 0
    if args.n_cpis < 1 or args.batch < 1 or args.rounds < 1:
        p.error("--n-cpis, --batch and --rounds must be >= 1")

    env = C.environment("1 and 2", n_cpis=args.n_cpis, batch=args.batch, formats=args.formats)
    C.print_environment(env)
    ula, sampling = scenarios.reference_array()
    duration = args.n_cpis * sampling.n_snapshots / sampling.fs  # recorded time: n_cpis x T
    base = Path(args.dir)
    base.mkdir(parents=True, exist_ok=True)
    rows, sizes, writes = [], {}, {}
    for fmt in args.formats:
        need = args.n_cpis * SAMPLES_PER_CPI * FORMATS[fmt][0]
        free = shutil.disk_usage(base).free
        if need > 0.8 * free:
            print(f"refusing: the {fmt} recording needs {need / 1e9:.2f} GB, {free / 1e9:.2f} GB free in {base}"
                  " (keep 20% spare); pass --n-cpis or --dir")
            return 2
        tmp = Path(tempfile.mkdtemp(prefix="bench_stream_", dir=base))
        try:
            path, writes[fmt] = _write(tmp, fmt, args.n_cpis, args.scale, args.seed)
            sizes[fmt] = sum(f.stat().st_size for f in tmp.iterdir())
            print(f"recording {fmt:<8}: {FORMATS[fmt][1]}, {sizes[fmt] / 1e9:.2f} GB, {args.n_cpis} CPIs ="
                  f" {duration:.3f} s recorded, written in {writes[fmt]:.1f} s")
            # the configurations interleaved round by round, so that a slow spell of the shared host
            # lands on every configuration alike
            for rnd in range(args.rounds):
                configs = [("read", 1)] + [("estimate", t) for t in args.threads]
                if args.compare_conversion and fmt == "sigmf32":
                    configs += [("estimate-convert", t) for t in args.threads]
                if args.compare_prefetch and fmt.startswith("sigmf"):
                    configs += [("estimate-serial", t) for t in args.threads]
                for mode, threads in configs:
                    out = subprocess.run([sys.executable, __file__, "--child", str(path), str(threads),
                                          str(args.batch), mode], capture_output=True, text=True, check=True)
                    r = json.loads(out.stdout.strip().splitlines()[-1])
                    r["format"] = fmt
                    r["round"] = rnd
                    r["cpis_per_s"] = r["n_cpis"] / r["wall_s"]
                    r["realtime_factor"] = duration * r["n_cpis"] / (args.n_cpis * r["wall_s"])
                    rows.append(r)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    summary = _summarise(rows)
    print(f"\n{args.rounds} round(s) per configuration: medians, and the range of the real-time factor")
    print(f"{'format':<8} {'configuration':<24} {'wall s':>8} {'CPIs/s':>8} {'x real time':>11} {'range':>11} "
          f"{'/ read-only':>11} {'peak RSS MB':>11} {'cores':>6} {'all 4 found':>11}")
    for r in summary:
        floor = next(x["wall_s"] for x in summary if x["format"] == r["format"] and x["mode"] == "read")
        name = ("read only" if r["mode"] == "read" else
                f"{_MODE_NAMES[r['mode']]}, {r['threads']} thr")
        found = "-" if r["mode"] == "read" else f"{r['found_all']}/{r['n_cpis']}"
        spread = f"{r['realtime_min']:.2f}-{r['realtime_max']:.2f}"
        print(f"{r['format']:<8} {name:<24} {r['wall_s']:8.2f} {r['cpis_per_s']:8.1f} {r['realtime_factor']:11.2f} "
              f"{spread:>11} {r['wall_s'] / floor:11.2f} {r['peak_rss_mb']:11.1f} {r['cores']:6.2f} {found:>11}")
    print(f"load average after: {C._loadavg()}")
    est_rows = [r for r in rows if r["mode"].startswith("estimate")]
    checks = C.Checks()
    for r in (x for x in summary if x["mode"].startswith("estimate")):
        checks.add(f"{r['format']} {r['mode']}: peak RSS {r['threads']} thread(s) < {args.max_rss_mb:g} MB (largest of {r['rounds']})",
                   r["peak_rss_mb"] < args.max_rss_mb,
                   f"{r['peak_rss_mb']:.1f} MB for a {sizes[r['format']] / 1e9:.2f} GB recording")
    checks.add("every CPI streamed", all(r["n_cpis"] == args.n_cpis for r in rows))
    checks.add("every CPI found all 4 targets", all(r["found_all"] == r["n_cpis"] for r in est_rows),
               ", ".join(f"{r['format']} {r['threads']} thread(s) round {r['round']}: {r['found_all']}"
                         for r in est_rows if r["found_all"] != r["n_cpis"]))
    for fmt in args.formats:
        digests = {r["digest"] for r in est_rows if r["format"] == fmt}
        if len(args.threads) > 1 or args.rounds > 1:
            checks.add(f"{fmt}: identical estimates for every thread count and round", len(digests) == 1)
    for r in summary:
        goal = {1: 1.0, 2: 1.8}.get(r["threads"]) if r["mode"] == "estimate" else None
        if goal is not None:
            print(f"INFO: {r['format']} {r['threads']} thread(s): {r['realtime_factor']:.2f} x real time (median of"
                  f" {args.rounds}; range {r['realtime_min']:.2f}-{r['realtime_max']:.2f}; issue goal >= {goal:g}):"
                  f" {'met' if r['realtime_factor'] >= goal else 'not met'}")
    C.write_json(Path(args.out), {"name": "bench_stream", "args": {k: v for k, v in vars(args).items()
                                                                  if k != "child"},
                                  "environment": env, "recorded_s": duration, "recording_bytes": sizes,
                                  "write_s": writes, "results": summary, "runs": rows,
                                  "checks": checks.items})
    return checks.report()


if __name__ == "__main__":
    sys.exit(main())
