"""The ``dsrsic`` command line: ``demo``, ``simulate``, ``estimate``, ``bench``, ``reproduce``.

A front end only: parse and check every flag, call the library (:mod:`dsrsic_cpp.io`, :mod:`.stream`,
:mod:`.parallel`, :mod:`.plot`), print. Any error -- a bad flag, a missing, truncated or malformed file, a
recording that does not fit the estimator, NaN/Inf in a CPI -- prints one line ``dsrsic: error: <message>``
on stderr and exits with status 2; ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import csv
import io as _stdio
import json
import math
import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np

EXIT_USAGE = 2


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own usage errors -> one line
        raise CliError(message)


_FORMATTER = argparse.RawDescriptionHelpFormatter


# --------------------------------------------------------------------------------------------------------
# Flag parsers (each raises argparse.ArgumentTypeError with the message argparse reports)
# --------------------------------------------------------------------------------------------------------

def _int_ge(lo):
    def parse(s):
        try:
            v = int(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer >= {lo}, got {s!r}") from None
        if v < lo:
            raise argparse.ArgumentTypeError(f"expected an integer >= {lo}, got {s!r}")
        return v
    return parse


def _positive_float(s):
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {s!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {s!r}")
    return v


def _finite_float(s):
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {s!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {s!r}")
    return v


def _n_targets(s):
    if s == "auto":
        return None
    return _int_ge(0)(s)


def _beam_spacing(s):
    if s in ("auto", "none"):
        return s
    return _positive_float(s)


def _channels(s):
    try:
        out = [int(c) for c in s.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated channel indices such as 0,1,2,3, got {s!r}")\
            from None
    return out


#: Flag limits that keep a mistyped value from allocating the machine away (docs/recordings.md).
MAX_GRID_POINTS = 100_001  # per axis
MAX_MAP_CELLS = 50_000_000  # Step-1 map beams x N_a x N_v and Step-2 map N_theta x N_omega (8 bytes a cell)


def _max_threads() -> int:
    return 4 * (os.cpu_count() or 1)


_GRID_KEYS = {"theta": "theta0_deg", "theta0": "theta0_deg", "theta0_deg": "theta0_deg",
              "omega": "omega_e", "omega_e": "omega_e", "v": "v_r", "v_r": "v_r", "a": "a_r", "a_r": "a_r"}


def _grid(s):
    """``theta=lo:hi:n,omega=lo:hi:n,v=lo:hi:n,a=lo:hi:n`` (any subset; the others keep their default)."""
    out = {}
    for item in s.split(","):
        key, sep, rng = item.partition("=")
        key = key.strip()
        if not sep or key not in _GRID_KEYS:
            raise argparse.ArgumentTypeError(f"expected KEY=lo:hi:n with KEY in theta, omega, v, a, got {item!r}")
        parts = rng.split(":")
        try:
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
            if len(parts) != 3:
                raise ValueError
        except (ValueError, IndexError):
            raise argparse.ArgumentTypeError(f"{key}: expected lo:hi:n (numbers, integer n), got {rng!r}") from None
        if n > MAX_GRID_POINTS:
            raise argparse.ArgumentTypeError(f"{key}: n = {n} points, at most {MAX_GRID_POINTS}")
        if not (math.isfinite(lo) and math.isfinite(hi)) or n < 1 or hi < lo or (n == 1 and lo != hi):
            raise argparse.ArgumentTypeError(f"{key}: expected finite lo <= hi and n >= 1 (n = 1 needs lo == hi), "
                                             f"got {rng!r}")
        name = _GRID_KEYS[key]
        if name in out:
            raise argparse.ArgumentTypeError(f"{key}: given twice")
        out[name] = (lo, hi, n)
    return out


# --------------------------------------------------------------------------------------------------------
# demo
# --------------------------------------------------------------------------------------------------------

def _demo(args) -> int:
    import dsrsic_cpp as ds
    from dsrsic_cpp import scenarios

    ula, sampling = scenarios.reference_array()
    est = ds.Estimator(ula, sampling, beam_spacing_deg=args.beam_spacing)
    print("dsrsic demo: paper Table 1 (M = 16, lambda = 0.2 m, fs = 25 MHz, K = 25000, T = 1 ms)")
    print(f"  estimator: default grid, multi-beam {args.beam_spacing:g} deg "
          f"({len(est.beam_angles_deg)} beams), refinement on, decimation D = {est.decimation}")
    worst_th = worst_v = 0.0
    for trial in range(args.trials):
        rng = np.random.default_rng(args.seed + trial)
        truth = scenarios.table1(rng=rng)
        X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=args.seed + trial)
        t0 = time.perf_counter()
        res = est.estimate(X, n_targets=len(truth))
        dt = time.perf_counter() - t0
        print(f"\ntrial {trial} (seed {args.seed + trial}): estimate() took {dt * 1e3:.1f} ms")
        print(f"  {'':>6} {'theta0 deg':>22} {'omega_e 1/s':>16} {'v_r m/s':>22} {'a_r m/s^2':>16}"
              f" {'SNR dB':>14}")
        used = set()
        for i, t in enumerate(truth):
            # match each true target to the nearest unused estimate in (theta, v_r)
            cand = [(abs(e.theta0_deg - t.theta0_deg) + abs(e.v_r - t.v_r) / 100.0, j)
                    for j, e in enumerate(res.targets) if j not in used]
            _, j = min(cand)
            used.add(j)
            e = res.targets[j]
            snr_t = 20 * np.log10(abs(t.amplitude))
            snr_e = 20 * np.log10(max(abs(e.amplitude), 1e-300))
            worst_th = max(worst_th, abs(e.theta0_deg - t.theta0_deg))
            worst_v = max(worst_v, abs(e.v_r - t.v_r))
            print(f"  T{i + 1} true {t.theta0_deg:10.3f} {t.omega_e:16.3f} {t.v_r:22.2f} {t.a_r:16.1f}"
                  f" {snr_t:14.2f}")
            print(f"     est  {e.theta0_deg:10.3f} {e.omega_e:16.3f} {e.v_r:22.2f} {e.a_r:16.1f}"
                  f" {snr_e:14.2f}   (extracted #{j + 1})")
            b, flag = e.crb, e.unobservable
            cells = [f"{'n/o' if f else '+-'} {v:.3g}" for v, f in
                     zip((b.theta0_deg, b.omega_e, b.v_r, b.a_r), flag)]
            print(f"     CRB  {cells[0]:>10} {cells[1]:>16} {cells[2]:>22} {cells[3]:>16}")
    print(f"\nworst |theta0 error| = {worst_th:.3f} deg, worst |v_r error| = {worst_v:.2f} m/s "
          f"over {args.trials} trial(s)")
    print("CRB: standard deviation of each estimate (Cramer-Rao bound at the joint final estimates, estimated"
          " noise power); n/o: the bound exceeds the search range, not observable in this CPI.")
    print("note: omega_e and a_r are barely observable in a 1 ms CPI; their estimates stay inside the "
          "search box.")
    return 0


# --------------------------------------------------------------------------------------------------------
# simulate
# --------------------------------------------------------------------------------------------------------

_SIM_DEFAULT_SNR = {"exp2": -10.0, "exp6": 10.0, "exp7": -30.0}
_SIM_MAX_NPZ_BYTES = 2 * 2**30  # an .npz is assembled in memory


def _scenario_targets(scenario, snr, gap, rng):
    from dsrsic_cpp import scenarios

    if scenario == "table1":
        return scenarios.table1(rng=rng)
    if scenario == "exp2":
        return scenarios.exp2(snr, rng=rng)
    if scenario == "exp6":
        return scenarios.exp6(gap, snr, rng=rng)
    theta = float(rng.uniform(-60.0, 60.0))
    return scenarios.exp7(theta, snr, rng=rng)


def _target_dict(t):
    return {"theta0_deg": t.theta0_deg, "omega_e": t.omega_e, "v_r": t.v_r, "a_r": t.a_r,
            "amplitude": [t.amplitude.real, t.amplitude.imag],
            "snr_db": 20 * math.log10(abs(t.amplitude)) if t.amplitude != 0 else -math.inf}


def _simulate(args) -> int:
    import dsrsic_cpp as ds
    from dsrsic_cpp import io, scenarios

    out = Path(args.out)
    low = out.name.lower()
    if not low.endswith((".npz", ".sigmf-meta", ".sigmf")):
        raise CliError(f"--out: expected a file name ending in .npz, .sigmf-meta or .sigmf, got {args.out!r}")
    if not out.parent.is_dir():
        raise CliError(f"--out: directory {str(out.parent)!r} does not exist")
    if args.scenario == "table1" and args.snr is not None:
        raise CliError("--snr: the table1 scenario has fixed per-target SNRs (paper Table 1)")
    if args.gap is not None and args.scenario != "exp6":
        raise CliError("--gap: only for --scenario exp6")
    snr = _SIM_DEFAULT_SNR.get(args.scenario, 0.0) if args.snr is None else args.snr
    gap = 30.0 if args.gap is None else args.gap
    ula, sampling = scenarios.reference_array()
    M, K = ula.n_sensors, sampling.n_snapshots
    itemsize = 8 if args.datatype in ("cf32_le",) else {"cf64_le": 16, "ci16_le": 4, "ci8": 2}[args.datatype]
    n_bytes = args.n_cpis * M * K * itemsize
    if low.endswith(".npz"):
        n_bytes = args.n_cpis * M * K * 16
        if n_bytes > _SIM_MAX_NPZ_BYTES:
            raise CliError(f"--n-cpis: {args.n_cpis} CPIs make a {n_bytes / 2**30:.1f} GiB .npz, assembled in "
                           "memory (limit 2 GiB); write .sigmf-meta instead, which streams to disk")
    free = shutil.disk_usage(out.parent).free
    if n_bytes > 0.9 * free:
        raise CliError(f"--out: {n_bytes / 2**30:.2f} GiB needed, {free / 2**30:.2f} GiB free on "
                       f"{str(out.parent)!r}")
    if args.datatype != "cf32_le" and low.endswith(".npz"):
        raise CliError("--datatype: only for SigMF output (.npz stores complex128)")
    scale = 1.0 if args.scale is None else args.scale
    if args.datatype in ("ci16_le", "ci8") and args.scale is None:
        raise CliError(f"--scale: needed with --datatype {args.datatype} (samples are multiplied by it and "
                       "rounded; e.g. 100 for ci16)")
    rng = np.random.default_rng(args.seed)
    truth_cpis = []
    blocks = []
    writer = None
    if not low.endswith(".npz"):
        writer = io.SigMFWriter(out, M, sampling.fs, ula.spacing, ula.wavelength, datatype=args.datatype,
                                description=f"dsrsic simulate --scenario {args.scenario} --seed {args.seed}",
                                extra={"dsrsic:cpi_snapshots": K})
    try:
        for i in range(args.n_cpis):
            targets = _scenario_targets(args.scenario, snr, gap, rng)
            seed = int(rng.integers(0, 2**63))
            X = ds.simulate(ula, sampling, targets, noise_power=1.0, seed=seed)
            if args.datatype in ("ci16_le", "ci8"):
                X = np.round(X * scale)
            truth_cpis.append({"cpi": i, "t_start": i * K / sampling.fs, "seed": seed,
                               "targets": [_target_dict(t) for t in targets]})
            if writer is not None:
                writer.write(X)
            else:
                blocks.append(X)
        if writer is not None:
            writer.close()
        else:
            io.write_npz(out, np.concatenate(blocks, axis=1), sampling.fs, ula.spacing, ula.wavelength,
                         extra={"cpi_snapshots": K})
    except BaseException:
        if writer is not None:
            writer.__exit__(RuntimeError, None, None)
        raise
    truth = {"scenario": args.scenario, "seed": args.seed, "snr_db": None if args.scenario == "table1" else snr,
             "gap_db": gap if args.scenario == "exp6" else None, "noise_power": 1.0, "scale": scale,
             "n_sensors": M, "spacing": ula.spacing, "wavelength": ula.wavelength, "fs": sampling.fs,
             "cpi_snapshots": K, "convention": "paper (t = 0 at each CPI start, sensor 0)", "cpis": truth_cpis}
    truth_path = Path(str(out) + ".truth.json")
    truth_path.write_text(json.dumps(truth, indent=1) + "\n")
    print(f"wrote {out} ({args.n_cpis} CPI(s) of {M} x {K}, {args.scenario}) and {truth_path}")
    return 0


# --------------------------------------------------------------------------------------------------------
# estimate
# --------------------------------------------------------------------------------------------------------

COLUMNS = ("cpi", "t_start_s", "target", "theta0_deg", "omega_e", "v_r", "a_r", "power_db", "crb_theta0_deg",
           "crb_v_r", "not_observable", "detection_statistic")
_PARAMS = ("theta0_deg", "omega_e", "v_r", "a_r")


def _rows(cpi_index, t_start, result):
    rows = []
    for p, t in enumerate(result.targets):
        amp = abs(t.amplitude)
        rows.append({
            "cpi": cpi_index, "t_start_s": t_start, "target": p, "theta0_deg": t.theta0_deg,
            "omega_e": t.omega_e, "v_r": t.v_r, "a_r": t.a_r,
            "power_db": 20 * math.log10(amp) if amp > 0 else -math.inf,
            "crb_theta0_deg": t.crb.theta0_deg, "crb_v_r": t.crb.v_r,
            "not_observable": "+".join(n for n, f in zip(_PARAMS, t.unobservable) if f) or "-",
            "detection_statistic": t.detection_statistic,
        })
    return rows


def _estimate_task(task) -> list[dict]:
    """One contiguous chunk of CPIs (module level: picklable for the Dask workers)."""
    import dsrsic_cpp as ds
    from dsrsic_cpp import io, stream

    rec = io.read(task["path"], **task["read"])
    recipe = task["recipe"]
    est = ds.Estimator(recipe["ula"], recipe["sampling"], recipe["grid"], **recipe["options"])
    rows = []
    first = task["first"]
    for i, (t, r) in enumerate(stream.stream(rec, est, task["n_targets"], task["hop"], task["batch"],
                                             first=first, count=task["count"], progress=task["progress"])):
        rows.extend(_rows(first + i, t, r))
    return rows


def _beam_spacing_deg(value):
    """--beam-spacing -> the Estimator's beam_spacing_deg: None (broadside sum), "auto" (Eqs. 21-22) or DEG."""
    return None if value == "none" else value


def _build_recipe(args, rec):
    import dsrsic_cpp as ds

    ula = ds.ULA(rec.n_sensors, rec.spacing, rec.wavelength)
    cpi = args.cpi
    if cpi is None:
        stored = rec.metadata.get("global", {}).get("dsrsic:cpi_snapshots") or rec.metadata.get("cpi_snapshots")
        cpi = int(stored) if stored else max(1, int(round(1e-3 * rec.fs)))
    if cpi > rec.n_snapshots:
        raise CliError(f"--cpi: a CPI of {cpi} samples is longer than the recording ({rec.n_snapshots} samples "
                       f"per channel; truncated file?); pass a shorter --cpi")
    from dsrsic_cpp import stream

    n_cpis = len(stream.cpi_starts(rec.n_snapshots, cpi, args.hop or cpi))
    stream.check_buffer(max(1, min(args.batch, n_cpis)), rec.n_sensors, cpi, rec.dtype.itemsize)
    sampling = ds.Sampling(rec.fs, cpi)
    base = ds.default_grid(ula, sampling)
    g = {name: getattr(base, name) for name in _PARAMS}
    for name, (lo, hi, n) in (args.grid or {}).items():
        g[name] = ds.Grid(lo, hi, n)
    grid = ds.SearchGrid(g["theta0_deg"], g["omega_e"], g["v_r"], g["a_r"])
    spacing = _beam_spacing_deg(args.beam_spacing)
    th = grid.theta0_deg
    if spacing == "auto":
        n_beams = len(ds.auto_beams(ula, th)[0])
    else:
        n_beams = 1 if spacing is None or th.hi == th.lo else math.ceil((th.hi - th.lo) / spacing) + 1
    for what, cells in ((f"{n_beams} beam(s) x a_r x v_r", n_beams * grid.a_r.n * grid.v_r.n),
                        ("theta x omega_e", grid.theta0_deg.n * grid.omega_e.n)):
        if cells > MAX_MAP_CELLS:
            raise CliError(f"--grid/--beam-spacing: the {what} map has {cells:.3g} cells, at most "
                           f"{MAX_MAP_CELLS:.3g}; use fewer grid points or wider beams")
    options = {"beam_spacing_deg": spacing,
               "n_threads": 1 if (args.jobs or args.scheduler) else args.threads}
    if args.reference == "centre":
        options.update(reference_epoch="centre", reference_element="centre")
    est = ds.Estimator(ula, sampling, grid, **options)  # validates everything once, here
    return {"ula": ula, "sampling": sampling, "grid": grid, "options": options}, est


def _format_rows(rows, fmt) -> str:
    if fmt == "json":
        return json.dumps(rows, indent=1) + "\n"
    if fmt == "csv":
        buf = _stdio.StringIO()
        w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
        return buf.getvalue()
    head = (f"{'cpi':>5} {'t_start s':>11} {'#':>2} {'theta0 deg':>11} {'omega_e 1/s':>11} {'v_r m/s':>10} "
            f"{'a_r m/s^2':>10} {'|a|^2 dB':>9} {'crb th deg':>10} {'crb v m/s':>10} {'detect':>9}  not obs.")
    lines = [head]
    for r in rows:
        lines.append(f"{r['cpi']:>5} {r['t_start_s']:>11.6f} {r['target']:>2} {r['theta0_deg']:>11.4f} "
                     f"{r['omega_e']:>11.4f} {r['v_r']:>10.2f} {r['a_r']:>10.2f} {r['power_db']:>9.2f} "
                     f"{r['crb_theta0_deg']:>10.3g} {r['crb_v_r']:>10.3g} {r['detection_statistic']:>9.1f}  "
                     f"{r['not_observable']}")
    return "\n".join(lines) + "\n"


def _estimate(args) -> int:
    from dsrsic_cpp import io, parallel, stream

    if args.jobs is not None and args.scheduler is not None:
        raise CliError("--jobs and --scheduler: give one of them, not both")
    for flag, v in (("--threads", args.threads), ("--jobs", args.jobs)):
        if v is not None and v > _max_threads():
            raise CliError(f"{flag}: {v} is more than 4 x the {os.cpu_count()} CPU(s) of this machine")
    if args.out is not None and not Path(args.out).resolve().parent.is_dir():
        raise CliError(f"--out: directory {str(Path(args.out).parent)!r} does not exist")
    if args.plot is not None and not args.plot.lower().endswith(".png"):
        raise CliError(f"--plot: expected a file name ending in .png, got {args.plot!r}")
    read_kw = {"fs": args.fs, "spacing": args.spacing, "wavelength": args.wavelength, "channels": args.channels}
    rec = io.read(args.file, **read_kw)
    if rec.n_sensors < 2:
        raise CliError(f"{args.file}: {rec.n_sensors} channel: DOA estimation needs an array of >= 2 channels "
                       "(check core:num_channels / --channels)")
    if args.n_sensors is not None and rec.n_sensors != args.n_sensors:
        raise CliError(f"{args.file}: {rec.n_sensors} channel(s), --n-sensors {args.n_sensors} expected "
                       "(wrong channel count; check core:num_channels / --channels)")
    recipe, est = _build_recipe(args, rec)
    stream.check_compatible(rec, recipe["ula"], recipe["sampling"])
    hop = recipe["sampling"].n_snapshots if args.hop is None else args.hop
    n_cpis = len(stream.cpi_starts(rec.n_snapshots, recipe["sampling"].n_snapshots, hop))
    show = args.progress == "on" or (args.progress == "auto" and sys.stderr.isatty())
    task = {"path": args.file, "read": read_kw, "recipe": recipe, "n_targets": args.n_targets, "hop": hop,
            "batch": args.batch}
    if args.jobs is None and args.scheduler is None:
        rows = _estimate_task({**task, "first": 0, "count": n_cpis, "progress": show})
    else:
        n_chunks = (args.jobs or 1) * 4
        tasks = [{**task, "first": f, "count": c, "progress": False} for f, c in parallel.chunks(n_cpis, n_chunks)]
        parts = parallel.map_chunks(_estimate_task, tasks, jobs=args.jobs, scheduler=args.scheduler,
                                    progress=show)
        rows = [r for part in parts for r in part]
    text = _format_rows(rows, args.format)
    if args.out is None:
        sys.stdout.write(text)
    else:
        Path(args.out).write_text(text)
    if args.plot is not None:
        from dsrsic_cpp import plot

        plot.stream_tracks(rows, path=args.plot, title=f"{Path(args.file).name}: {n_cpis} CPI(s)")
    return 0


# --------------------------------------------------------------------------------------------------------
# bench
# --------------------------------------------------------------------------------------------------------

def _bench(args) -> int:
    import dsrsic_cpp as ds
    from dsrsic_cpp import scenarios

    ula, sampling = scenarios.reference_array()
    n_cpu = os.cpu_count() or 1
    threads = sorted({1, min(2, n_cpu)})
    print(f"dsrsic bench: one Table-1 CPI (M = 16, K = 25000, 4 targets, multi-beam 10 deg), "
          f"{args.repeats} repeats, median; machine: {n_cpu} logical CPU(s)")
    rng = np.random.default_rng(args.seed)
    cpis = []
    for r in range(args.repeats):
        cpis.append(ds.simulate(ula, sampling, scenarios.table1(rng=rng), noise_power=1.0,
                                seed=int(rng.integers(0, 2**63))))
    floor = []
    for X in cpis:
        t0 = time.perf_counter()
        X.sum()
        floor.append(time.perf_counter() - t0)
    base = float(np.median(floor))
    print(f"  {'X.sum() (memory floor)':<34} {base * 1e3:8.3f} ms")
    for n in threads:
        est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=n)
        est.estimate(cpis[0], n_targets=4)  # warm-up
        times = []
        for X in cpis:
            t0 = time.perf_counter()
            est.estimate(X, n_targets=4)
            times.append(time.perf_counter() - t0)
        med = float(np.median(times))
        print(f"  {f'estimate(), {n} thread(s)':<34} {med * 1e3:8.3f} ms   {med / base:6.1f} x X.sum(), "
              f"real-time factor {sampling.duration / med:5.2f}")
    n = threads[-1]
    est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=n)
    batch = np.stack(cpis).astype(np.complex64)
    est.estimate_batch(batch[:1], 4)
    t0 = time.perf_counter()
    est.estimate_batch(batch, 4)
    dt = (time.perf_counter() - t0) / len(cpis)
    print(f"  {f'estimate_batch() c64, {n} thread(s)':<34} {dt * 1e3:8.3f} ms/CPI  {1 / dt:6.1f} CPIs/s, "
          f"real-time factor {sampling.duration / dt:5.2f}")
    print("timings on a shared machine vary; benchmarks/bench_table1.py is the full comparison")
    return 0


def _reproduce(args) -> int:
    from . import reproduce

    names = reproduce.names() if args.experiment == "all" else [args.experiment]
    print(f"dsrsic reproduce: {', '.join(names)} -> {args.out}/ (seed {args.seed}"
          f"{', quick' if args.quick else ''}{f', {args.jobs} Dask workers' if args.jobs else ''}"
          f"{f', scheduler {args.scheduler}' if args.scheduler else ''})")
    for name in names:
        payload = reproduce.run(name, trials=args.trials, seed=args.seed, out=args.out, jobs=args.jobs,
                                scheduler=args.scheduler, quick=args.quick, progress=sys.stderr.isatty())
        s = payload["settings"]
        print(f"\n{payload['title']}: {s['n_points']} points x {s['trials']} trials in"
              f" {payload['run']['wall_s']:.1f} s -> {args.out / (name + '.json')}, {name}.png")
        for c in payload["checks"]:
            verdict = {True: "PASS", False: "FAIL", None: "info"}[c["ok"]]
            print(f"  {verdict:4}  {c['name']}: ours {_fmt_value(c['ours'])}, paper {_fmt_value(c['paper'])}")
    return 0


def _fmt_value(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt_value(x) for x in v) + "]"
    return "-" if v is None else str(v)


# --------------------------------------------------------------------------------------------------------
# parser
# --------------------------------------------------------------------------------------------------------

_SIM_EPILOG = """examples:
  dsrsic simulate --scenario table1 --n-cpis 3 --out rec.sigmf-meta
  dsrsic simulate --scenario exp2 --snr -15 --n-cpis 10 --seed 7 --out exp2.npz
  dsrsic simulate --scenario table1 --n-cpis 100 --datatype ci16_le --scale 100 --out long.sigmf-meta

Each CPI is the paper's reference array (M = 16, d = 0.1 m, lambda = 0.2 m, fs = 25 MHz, K = 25000) with
fresh noise (power 1) and amplitude phases; exp7 draws theta0 uniformly in [-60, 60] deg per CPI.
The truth (paper convention: t = 0 at each CPI start, sensor 0) goes to FILE.truth.json."""

_EST_EPILOG = """examples:
  dsrsic estimate rec.sigmf-meta --n-targets 4 --beam-spacing 10 --format csv
  dsrsic estimate rec.npz --grid theta=-60:60:121,v=-5000:5000:201 --plot tracks.png
  dsrsic estimate capture.sigmf-meta --spacing 0.05 --cpi 20000 --hop 10000 --format json --out est.json
  dsrsic estimate x.npy --fs 2e6 --spacing 0.1 --wavelength 0.2 --channels 0,1,2,3,4,5,6,7
  dsrsic estimate long.sigmf-meta --jobs 2            # contiguous chunks of CPIs on a local Dask cluster

One row per (CPI, target): CPI start [s], theta0 [deg], omega_e [1/s], v_r [m/s], a_r [m/s^2],
|alpha|^2 [dB re one sample], CRB std of theta0 and v_r, not-observable parameters, detection statistic."""


_EXPERIMENTS = ("exp1", "exp2", "exp3", "exp4", "exp5", "exp6", "table2", "exp7", "table3")

_REP_EPILOG = """examples:
  dsrsic reproduce exp2 --trials 100 --out results/      # Figs. 4-6: results/exp2.json and exp2.png
  dsrsic reproduce all --quick --jobs 2 --out /tmp/rq     # every experiment, a few trials, 2 Dask workers
  dsrsic reproduce exp7 --scheduler tcp://10.0.0.5:8786  # on a running Dask cluster

Each experiment writes DIR/NAME.json (settings, per-point statistics, the paper's values, checks, versions)
and DIR/NAME.png. Trial i of point p is seeded by SeedSequence([seed, experiment, p, i]): the statistics do
not depend on --jobs or the scheduler. docs/reproduction.md has the full runs beside the paper."""


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="dsrsic", description="Dynamic DOA estimation on a moving ULA by D-SR-SIC.")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    demo = sub.add_parser("demo", help="run the paper's Table-1 scenario and print truth vs estimate")
    demo.add_argument("--debug", action="store_true", help="show the traceback of an error")
    demo.add_argument("--trials", type=_int_ge(1), default=3, help="number of seeded CPIs (default 3)")
    demo.add_argument("--seed", type=_int_ge(0), default=1, help="first seed (default 1)")
    demo.add_argument("--beam-spacing", type=_positive_float, default=10.0, help="multi-beam spacing [deg]")

    sim = sub.add_parser("simulate", help="write a simulated recording (.npz or SigMF) and its truth",
                         epilog=_SIM_EPILOG, formatter_class=_FORMATTER)
    sim.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sim.add_argument("--scenario", required=True, choices=("table1", "exp2", "exp6", "exp7"),
                     help="paper scenario (SPEC section 3)")
    sim.add_argument("--snr", type=_finite_float, default=None,
                     help="per-sensor SNR [dB]: exp2 both targets (default -10), exp6 the strong target "
                          "(default 10), exp7 the target (default -30); not for table1")
    sim.add_argument("--gap", type=_finite_float, default=None, help="exp6: strong - weak SNR [dB] (default 30)")
    sim.add_argument("--n-cpis", type=_int_ge(1), default=1, help="CPIs (1 ms each) to write (default 1)")
    sim.add_argument("--seed", type=_int_ge(0), default=0, help="seed of the whole recording (default 0)")
    sim.add_argument("--datatype", choices=("cf32_le", "cf64_le", "ci16_le", "ci8"), default="cf32_le",
                     help="SigMF sample type (default cf32_le)")
    sim.add_argument("--scale", type=_positive_float, default=None,
                     help="ci16_le / ci8: multiply the samples by this and round (required for them)")
    sim.add_argument("--out", required=True, help="FILE.npz, FILE.sigmf-meta or FILE.sigmf")

    est = sub.add_parser("estimate", help="per-CPI estimates of a recording as a table",
                         epilog=_EST_EPILOG, formatter_class=_FORMATTER)
    est.add_argument("--debug", action="store_true", help="show the traceback of an error")
    est.add_argument("file", help="recording: .npy, .npz, .sigmf-meta, .sigmf-data or .sigmf")
    est.add_argument("--n-targets", type=_n_targets, default=None, metavar="N|auto",
                     help="targets per CPI, or auto (stopping rule; default)")
    est.add_argument("--beam-spacing", type=_beam_spacing, default="auto", metavar="DEG|auto|none",
                     help="multi-beam spacing [deg]; auto: the fewest equally spaced beams whose worst-case "
                          "gain over the theta range is >= 0.5 (Eqs. 21-22, default); none: broadside sum (Eq. 23)")
    est.add_argument("--grid", type=_grid, default=None, metavar="theta=lo:hi:n,...",
                     help="search grid per axis: theta [deg], omega [1/s], v [m/s], a [m/s^2]; others default")
    est.add_argument("--fs", type=_positive_float, default=None, help="sampling rate [Hz] (overrides the file)")
    est.add_argument("--spacing", type=_positive_float, default=None, help="element spacing [m]")
    est.add_argument("--wavelength", type=_positive_float, default=None, help="carrier wavelength [m]")
    est.add_argument("--n-sensors", type=_int_ge(2), default=None, metavar="M",
                     help="expected array size: an error unless the recording (after --channels) has M channels")
    est.add_argument("--channels", type=_channels, default=None, metavar="LIST",
                     help="file channels forming the array, in sensor order (default all)")
    est.add_argument("--cpi", type=_int_ge(1), default=None, metavar="K",
                     help="snapshots per CPI (default: the file's dsrsic:cpi_snapshots, else 1 ms of samples)")
    est.add_argument("--hop", type=_int_ge(1), default=None, metavar="H", help="samples between CPIs (default K)")
    est.add_argument("--reference", choices=("start", "centre"), default="start",
                     help="report at the CPI start and sensor 0 (paper) or at the CPI and array centre")
    est.add_argument("--format", choices=("table", "json", "csv"), default="table", help="output format")
    est.add_argument("--out", default=None, help="write the table to this file instead of stdout")
    est.add_argument("--plot", default=None, metavar="PNG", help="also plot theta0 and v_r vs time to PNG")
    est.add_argument("--threads", type=_int_ge(0), default=0, help="OpenMP threads (0: default)")
    est.add_argument("--batch", type=_int_ge(1), default=8, help="CPIs per estimate_batch call (default 8)")
    est.add_argument("--jobs", type=_int_ge(1), default=None, help="Dask LocalCluster with N worker processes")
    est.add_argument("--scheduler", default=None, metavar="ADDRESS", help="running Dask scheduler address")
    est.add_argument("--progress", choices=("auto", "on", "off"), default="auto",
                     help="tqdm progress bar on stderr (auto: when stderr is a terminal)")

    rep = sub.add_parser("reproduce", help="re-run the paper's Section 4 (experiments, figures, tables)",
                         epilog=_REP_EPILOG, formatter_class=_FORMATTER)
    rep.add_argument("--debug", action="store_true", help="show the traceback of an error")
    rep.add_argument("experiment", choices=_EXPERIMENTS + ("all",), help="which experiment (all: every one)")
    rep.add_argument("--trials", type=_int_ge(1), default=None,
                     help="trials per point (default: the paper's count; with --quick a few)")
    rep.add_argument("--seed", type=_int_ge(0), default=2026, help="root seed (default 2026)")
    rep.add_argument("--out", type=Path, default=Path("reproduction"), help="output directory (default ./reproduction)")
    rep.add_argument("--jobs", type=_int_ge(1), default=None, help="Dask LocalCluster with N worker processes")
    rep.add_argument("--scheduler", default=None, metavar="ADDRESS", help="running Dask scheduler address")
    rep.add_argument("--quick", action="store_true", help="few points and trials: a smoke test of the pipeline")

    bench = sub.add_parser("bench", help="time one Table-1 CPI (short version of benchmarks/bench_table1.py)")
    bench.add_argument("--debug", action="store_true", help="show the traceback of an error")
    bench.add_argument("--repeats", type=_int_ge(1), default=5, help="timed CPIs (default 5)")
    bench.add_argument("--seed", type=_int_ge(0), default=0, help="seed (default 0)")
    return parser


_COMMANDS = {"demo": _demo, "simulate": _simulate, "estimate": _estimate, "bench": _bench,
             "reproduce": _reproduce}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv
    try:
        args = _parser().parse_args(argv)
        return _COMMANDS[args.command](args)
    except SystemExit:  # --help
        raise
    except KeyboardInterrupt:
        if debug:
            raise
        print("dsrsic: error: interrupted", file=sys.stderr)
        return EXIT_USAGE
    except Exception as e:  # one line, no traceback (CliError, ValueError, OSError, ...)
        if debug:
            raise
        if isinstance(e, (CliError, ValueError, TypeError)):
            msg = str(e)
        elif isinstance(e, OSError):  # ours carry the message; the system's have strerror + filename
            msg = str(e) if e.filename is None else f"{e.strerror}: {e.filename}"
        else:
            msg = f"{type(e).__name__}: {e}"
        msg = " ".join(msg.split())  # one line
        print(f"dsrsic: error: {msg}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
