"""Stream a long ci16 SigMF recording through ``dsrsic_cpp.stream``: CPIs/s, real-time factor, peak RSS.

Writes a recording of ``--n-cpis`` (default 2000) Table-1 CPIs (M = 16, K = 25000, fs = 25 MHz, 1 ms each;
fresh noise and amplitude phases per CPI), scaled by ``--scale`` (default 100) and rounded to ``ci16_le``
(16 x 25000 x 4 bytes = 1.6 MB per CPI: 3.2 GB for 2000 CPIs) into a temporary directory under ``--dir``
(default ``build/`` of this repository, i.e. on /work; the free space is checked first and the script
refuses when short), then streams it in a fresh child process per configuration (so ``ru_maxrss`` is that
run's peak): ``--batch`` (default 8) CPIs per ``estimate_batch`` call, complex64 path (ci16 is converted to
complex64 per batch), default estimator with multi-beam 10 deg and ``n_targets=4``, at 1 and 2 OpenMP
threads, plus a read-only pass (same reads and conversion, no estimation: the I/O floor). The directory is
deleted afterwards.

Printed and written to ``results/bench_stream.json``: per configuration wall time, CPIs/s, real-time factor
(recorded duration / wall time), peak RSS, the ratio to the read-only pass, and the fraction of CPIs in which
all four targets are found within 0.2 deg and 10 m/s. Acceptance (issue 11): peak RSS < 500 MB while
streaming; 1 and 2 threads give identical estimates (compared by a digest of every estimate).

The machine is shared (2 logical cores, other engineers' jobs): read the load average printed with the
results before the 2-thread numbers.

    .venv/bin/python benchmarks/bench_stream.py [--n-cpis 2000 --batch 8 --dir /work/tmp]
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

BYTES_PER_CPI = 16 * 25000 * 4  # ci16_le: 2 x int16 per complex sample


def _write(path: Path, n_cpis: int, scale: float, seed: int) -> float:
    ula, sampling = scenarios.reference_array()
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    with io.SigMFWriter(path, ula.n_sensors, sampling.fs, ula.spacing, ula.wavelength, datatype="ci16_le",
                        description=f"bench_stream: {n_cpis} Table-1 CPIs x {scale:g}, seed {seed}",
                        extra={"dsrsic:cpi_snapshots": sampling.n_snapshots}) as w:
        for _ in range(n_cpis):
            X = ds.simulate(ula, sampling, scenarios.table1(rng=rng), noise_power=1.0, seed=C.new_seed(rng))
            w.write(np.round(X * scale))
    return time.perf_counter() - t0


def _child(path: str, threads: int, batch: int, mode: str) -> None:
    """One configuration in this (fresh) process; prints a JSON line."""
    ula, sampling = scenarios.reference_array()
    rec = io.read(path)
    K = sampling.n_snapshots
    truth = scenarios.table1()
    t0 = time.perf_counter()
    n = ok = 0
    digest = hashlib.sha256()
    if mode == "read":
        buf = np.empty((ula.n_sensors, K), np.complex64)
        for s in stream.cpi_starts(rec.n_snapshots, K, K):
            rec.block(s, s + K, out=buf)
            n += 1
    else:
        est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=threads)
        for _, r in stream.stream(rec, est, n_targets=4, batch=batch):
            n += 1
            idx = C.match(truth, r.targets)
            ok += all(j is not None and abs(r.targets[j].theta0_deg - t.theta0_deg) <= 0.2
                      and abs(r.targets[j].v_r - t.v_r) <= 10.0 for t, j in zip(truth, idx))
            digest.update(np.array([[e.theta0_deg, e.omega_e, e.v_r, e.a_r] for e in r.targets]).tobytes())
    wall = time.perf_counter() - t0
    print(json.dumps({"mode": mode, "threads": threads, "n_cpis": n, "wall_s": wall, "found_all": ok,
                      "digest": digest.hexdigest() if mode != "read" else None,
                      "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n-cpis", type=int, default=2000, help="CPIs in the recording (default 2000, ~3.2 GB)")
    p.add_argument("--batch", type=int, default=8, help="CPIs per estimate_batch call (default 8)")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts (default 1 2)")
    p.add_argument("--scale", type=float, default=100.0, help="ci16 scale of the unit-noise data (default 100)")
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--dir", default=str(HERE.parent / "build"), help="where the temporary recording goes")
    p.add_argument("--max-rss-mb", type=float, default=500.0, help="acceptance: peak RSS while streaming")
    p.add_argument("--out", default=str(HERE / "results" / "bench_stream.json"))
    p.add_argument("--child", nargs=4, metavar=("PATH", "THREADS", "BATCH", "MODE"), help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        _child(args.child[0], int(args.child[1]), int(args.child[2]), args.child[3])
        return 0

    env = C.environment("1 and 2", n_cpis=args.n_cpis, batch=args.batch)
    C.print_environment(env)
    need = args.n_cpis * BYTES_PER_CPI
    base = Path(args.dir)
    base.mkdir(parents=True, exist_ok=True)
    free = shutil.disk_usage(base).free
    if need > 0.8 * free:
        print(f"refusing: the recording needs {need / 1e9:.2f} GB, {free / 1e9:.2f} GB free in {base} "
              "(keep 20% spare); pass --n-cpis or --dir")
        return 2
    tmp = Path(tempfile.mkdtemp(prefix="bench_stream_", dir=base))
    rows = []
    try:
        path = tmp / "long.sigmf-meta"
        t_write = _write(path, args.n_cpis, args.scale, args.seed)
        size = (tmp / "long.sigmf-data").stat().st_size
        rec = io.read(path)
        print(f"recording   : {path} ({size / 1e9:.2f} GB ci16_le, {rec.n_sensors} channels, "
              f"{rec.duration:.3f} s recorded), written in {t_write:.1f} s")
        configs = [("read", 1)] + [("estimate", t) for t in args.threads]
        for mode, threads in configs:
            out = subprocess.run([sys.executable, __file__, "--child", str(path), str(threads), str(args.batch),
                                  mode], capture_output=True, text=True, check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            r["cpis_per_s"] = r["n_cpis"] / r["wall_s"]
            r["realtime_factor"] = rec.duration * r["n_cpis"] / (args.n_cpis * r["wall_s"])
            rows.append(r)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    floor = rows[0]["wall_s"]
    print(f"\n{'configuration':<26} {'wall s':>8} {'CPIs/s':>8} {'x real time':>11} {'/ read-only':>11} "
          f"{'peak RSS MB':>11} {'all 4 found':>11}")
    for r in rows:
        name = "read + convert only" if r["mode"] == "read" else f"stream, {r['threads']} thread(s)"
        found = "-" if r["mode"] == "read" else f"{r['found_all']}/{r['n_cpis']}"
        print(f"{name:<26} {r['wall_s']:8.2f} {r['cpis_per_s']:8.1f} {r['realtime_factor']:11.2f} "
              f"{r['wall_s'] / floor:11.2f} {r['peak_rss_mb']:11.1f} {found:>11}")
    print(f"load average after: {C._loadavg()}")
    est_rows = [r for r in rows if r["mode"] == "estimate"]
    checks = C.Checks()
    for r in est_rows:
        checks.add(f"peak RSS {r['threads']} thread(s) < {args.max_rss_mb:g} MB", r["peak_rss_mb"] < args.max_rss_mb,
                   f"{r['peak_rss_mb']:.1f} MB for a {size / 1e9:.2f} GB recording")
    checks.add("every CPI streamed", all(r["n_cpis"] == args.n_cpis for r in rows))
    if len(est_rows) > 1:
        checks.add("identical estimates for every thread count", len({r["digest"] for r in est_rows}) == 1)
    C.write_json(Path(args.out), {"name": "bench_stream", "args": {k: v for k, v in vars(args).items()
                                                                  if k != "child"},
                                  "environment": env, "recording_bytes": size, "write_s": t_write,
                                  "results": rows, "checks": checks.items})
    return checks.report()


if __name__ == "__main__":
    sys.exit(main())
