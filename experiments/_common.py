"""Helpers shared by the scripts in ``experiments/`` and ``benchmarks/`` (not part of the package).

Environment record, target matching, error statistics, JSON output and PASS/FAIL reporting. The benchmark
scripts import this module by putting ``experiments/`` on ``sys.path``.
"""

from __future__ import annotations

import datetime
import hashlib
import importlib.util
import json
import math
import os
import platform
import shlex
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


#: The CRB variants the accuracy experiments report, and the parameters they report it for.
KNOWN = {"all unknown": (), "omega_e, a_r known": ("omega_e", "a_r")}
REPORTED = ("theta0_deg", "v_r")


# ----------------------------------------------------------------------------------------------------------
# Command line, estimator, CRB shared by the experiment scripts
# ----------------------------------------------------------------------------------------------------------


def add_common_args(p, name: str, *, trials: int, trials_help: str, beam_spacing: float | None = None,
                    beam_help: str | None = None) -> None:
    """--trials, --seed, --snapshots, --beam-spacing, --threads and --out (results/<name>.json)."""
    p.add_argument("--trials", type=int, default=trials, help=f"{trials_help} (default {trials})")
    p.add_argument("--seed", type=int, default=2026, help="seed of np.random.default_rng (default 2026)")
    p.add_argument("--snapshots", type=int, default=25000, help="K (default 25000)")
    default_help = ("multi-beam spacing [deg] (default: None, broadside sensor sum)" if beam_spacing is None
                    else f"multi-beam spacing [deg] (default {beam_spacing:g}; 0 = broadside sensor sum)")
    p.add_argument("--beam-spacing", type=float, default=beam_spacing, help=beam_help or default_help)
    p.add_argument("--threads", type=int, default=1,
                   help="estimator n_threads (default 1; results are identical for any value, 0 = OpenMP"
                        " default, which is slow on a loaded shared machine)")
    p.add_argument("--joint-refine", choices=("auto", "off", "on"), default="auto",
                   help="estimator joint_refine policy (default auto, the estimator default)")
    p.add_argument("--out", type=Path, default=REPO / "experiments" / "results" / f"{name}.json",
                   help="JSON output")


def reference_estimator(args, **options):
    """(ula, sampling, Estimator) on the reference array with --snapshots, --beam-spacing (None or 0: the
    broadside sum), --threads and --joint-refine; ``options`` go to the Estimator."""
    import dsrsic_cpp as ds
    from dsrsic_cpp import scenarios

    ula, sampling = scenarios.reference_array(args.snapshots)
    options.setdefault("joint_refine", getattr(args, "joint_refine", "auto"))
    est = ds.Estimator(ula, sampling, beam_spacing_deg=args.beam_spacing or None, n_threads=args.threads,
                       **options)
    return ula, sampling, est


def step1_text(est) -> str:
    """How Step 1 combines the sensors, for the headers."""
    spacing = est.options.beam_spacing_deg
    if spacing is None:
        return "broadside sensor sum"
    return f"multi-beam {spacing:g} deg ({len(est.beam_angles_deg)} beams)"


def estimate_trial(est, X, truth, n_targets, err: dict, trial: int, times: list | None = None):
    """``est.estimate(X, n_targets)``, timed into ``times`` if given; the matched errors (``matched_errors``)
    are stored into ``err[param][trial, target]``. Returns (result, errors)."""
    import time

    t0 = time.perf_counter()
    res = est.estimate(X, n_targets=n_targets)
    if times is not None:
        times.append(time.perf_counter() - t0)
    e = matched_errors(truth, res.targets)
    for i, ei in enumerate(e):
        for p_ in PARAMS:
            err[p_][trial, i] = ei[p_]
    return res, e


def params_record(targets) -> list[dict]:
    """The four parameters of each target (or estimate), for the JSON records."""
    return [{p_: getattr(t, p_) for p_ in PARAMS} for t in targets]


def record_crb(bound: dict, trial: int, ula, sampling, truth, **reference) -> dict:
    """CRB standard deviations of ``truth`` (paper convention) for every set in KNOWN: stored into
    ``bound[known][param][trial, target]`` and returned as ``{known: [{param: std} per target]}``.
    ``reference`` (``reference_epoch``, ``reference_element``) goes to ``dsrsic_cpp.crb``."""
    import dsrsic_cpp as ds

    out = {}
    for kn, known in KNOWN.items():
        b = ds.crb(ula, sampling, truth, noise_power=1.0, known=known, **reference)
        for i, bi in enumerate(b):
            for p_ in REPORTED:
                bound[kn][p_][trial, i] = getattr(bi, p_)
        out[kn] = [{p_: float(getattr(bi, p_)) for p_ in REPORTED} for bi in b]
    return out


# ----------------------------------------------------------------------------------------------------------
# Environment
# ----------------------------------------------------------------------------------------------------------


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def command_line() -> str:
    return shlex.join([sys.executable, *sys.argv])


def environment(n_threads: int, **extra) -> dict:
    """What was run, where: command line, CPU, thread count, library versions."""
    import dsrsic_cpp

    env = {
        "command": command_line(),
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "n_threads": n_threads,
        "numpy": np.__version__,
        "dsrsic_cpp": getattr(dsrsic_cpp, "__version__", "unknown"),
        "dsrsic_cpp_file": dsrsic_cpp.__file__,
        "python": platform.python_version(),
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "loadavg": _loadavg(),
        "env": {k: os.environ[k] for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
                if k in os.environ},
    }
    env.update(extra)
    return env


def _loadavg() -> str | None:
    try:
        with open("/proc/loadavg", encoding="utf-8") as f:
            return f.read().strip()
    except OSError:
        return None


def pin_malloc(mmap_threshold: int = 32 << 20, trim_threshold: int = 128 << 20) -> str:
    """Pin glibc's mmap and trim thresholds (``mallopt``) for timing; returns what was done.

    glibc serves a block of several MB (one CPI is 6.4 MB) by a fresh ``mmap`` or from the heap depending on
    a threshold that moves with the blocks the process freed before, so the same call costs more or less
    page faults depending on history (MUSIC on one CPI: 4.0 vs 2.9 ms). Pinned, every block below 32 MiB
    comes from the heap and freed memory is kept: the steady state of a long-running process.
    """
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        m_trim_threshold, m_mmap_threshold = -1, -3  # <malloc.h>
        ok = (libc.mallopt(m_mmap_threshold, mmap_threshold) == 1
              and libc.mallopt(m_trim_threshold, trim_threshold) == 1)
    except (OSError, AttributeError) as e:
        return f"not pinned ({e})"
    return (f"glibc mmap threshold {mmap_threshold >> 20} MiB, trim threshold {trim_threshold >> 20} MiB"
            f" (mallopt){'' if ok else ' FAILED'}")


def last_level_cache_bytes(default: int = 32 << 20) -> int:
    """Size [bytes] of the largest CPU cache Linux reports (``/sys/devices/system/cpu/cpu0/cache``), else
    ``default`` (32 MiB)."""
    best = 0
    base = Path("/sys/devices/system/cpu/cpu0/cache")
    for index in base.glob("index*"):
        try:
            text = (index / "size").read_text(encoding="utf-8").strip().upper()
        except OSError:
            continue
        scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}.get(text[-1:], 1)
        digits = text[:-1] if text[-1:] in "KMG" else text
        if digits.isdigit():
            best = max(best, int(digits) * scale)
    return best or default


def lagged(items, make, ahead_bytes: int):
    """Yields ``(item, make(item))`` for every item, each value made well before it is yielded: a queue of
    values made ahead holds at least ``ahead_bytes`` (of ``.nbytes``) beyond the one yielded, so that, with
    ``ahead_bytes`` = twice the last-level cache, a freshly written array (a simulated CPI) has left every
    cache when it is timed and the timed call reads it from memory. The real-time issue's rule: "fresh CPIs
    that every method reads from memory, not from cache". A CPI simulated just before its call is still in
    the 32 MiB last-level cache here (``X.sum()`` 0.24 ms against ~0.45 ms from memory), while the
    estimator's own tables stay as warm as in a long-running process. The last items, after which fewer
    bytes are made, are preceded by a write of an ``ahead_bytes`` buffer instead."""
    from collections import deque

    items = list(items)
    queue: deque = deque()
    held = 0
    nxt = 0
    filler = None  # the last items have fewer made after them: a buffer written instead
    for _ in items:
        while nxt < len(items) and (not queue or held < ahead_bytes + queue[0][1].nbytes):
            v = make(items[nxt])
            queue.append((items[nxt], v))
            held += v.nbytes
            nxt += 1
        it, v = queue.popleft()
        held -= v.nbytes
        if held < ahead_bytes:
            if filler is None:
                filler = np.empty(ahead_bytes // 8 + 1, dtype=np.float64)
            filler.fill(float(held))  # writes every line of the buffer: evicts the item as its successors would
        yield it, v


class CpuMeter:
    """CPU time of this process and of the whole machine over timed sections (Linux ``/proc/stat``).

    ``with meter.section(name): ...`` accumulates, per name, the wall time, this process's CPU time (all
    threads) and the machine's busy time; ``summary()`` gives per name ``own_cores`` (CPU / wall: how many
    cores this process kept busy) and ``other_cores`` (busy time of everything else / wall: the load other
    processes put on the machine while the section ran; jiffy resolution, 10 ms). NaN without /proc/stat.
    """

    def __init__(self) -> None:
        self.acc: dict[str, list[float]] = {}
        self._hz = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100

    def _busy(self) -> float:
        try:
            with open("/proc/stat", encoding="utf-8") as f:
                # user nice system idle iowait irq softirq steal
                v = [int(x) for x in f.readline().split()[1:9]]
        except (OSError, ValueError):
            return math.nan
        return (sum(v) - v[3] - v[4]) / self._hz

    def section(self, name: str):
        import contextlib
        import time

        @contextlib.contextmanager
        def cm():
            t, b = os.times(), self._busy()
            w = time.perf_counter()
            try:
                yield
            finally:
                w1, b1, t1 = time.perf_counter(), self._busy(), os.times()
                a = self.acc.setdefault(name, [0.0, 0.0, 0.0])
                a[0] += w1 - w
                a[1] += (t1.user + t1.system) - (t.user + t.system)
                a[2] += b1 - b

        return cm()

    def summary(self) -> dict:
        out = {}
        for k, (wall, own, busy) in self.acc.items():
            out[k] = {"wall_s": wall, "own_cores": own / wall if wall > 0 else math.nan,
                      "other_cores": max(busy - own, 0.0) / wall if wall > 0 else math.nan}
        return out


def print_environment(env: dict) -> None:
    print(f"command     : {env['command']}")
    print(f"cpu         : {env['cpu_model']} ({env['cpu_count']} logical cores, load {env['loadavg']})")
    threads = env["n_threads"]
    shown = str(threads) if threads else f"0 (OpenMP default, {env['cpu_count']} cores)"
    print(f"threads     : {shown}")
    print(f"numpy       : {env['numpy']}    dsrsic_cpp {env['dsrsic_cpp']} ({env['dsrsic_cpp_file']})")
    for k, v in env.items():
        if k not in ("command", "cpu_model", "cpu_count", "n_threads", "numpy", "dsrsic_cpp",
                     "dsrsic_cpp_file", "python", "date_utc", "loadavg", "env"):
            print(f"{k:<12}: {v}")
    if env["env"]:
        print("environment : " + " ".join(f"{k}={v}" for k, v in env["env"].items()))
    print()


# ----------------------------------------------------------------------------------------------------------
# Matching and statistics
# ----------------------------------------------------------------------------------------------------------


# One implementation of the matching, the errors and the RMSE, shared with the reproduction engine.
from dsrsic_cpp.reproduce.metrics import PARAMS, match, matched_errors, rmse  # noqa: E402, F401


def max_abs(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.max(np.abs(x))) if x.size else math.nan


def new_seed(rng: np.random.Generator) -> int:
    """An integer simulator seed drawn from the scenario generator."""
    return int(rng.integers(0, 2**63 - 1))


# ----------------------------------------------------------------------------------------------------------
# Output
# ----------------------------------------------------------------------------------------------------------


def write_json(path: Path, payload: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)

    def default(o):
        if isinstance(o, (np.integer,)):
            return int(o)
        if isinstance(o, (np.floating,)):
            return float(o)
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, complex):
            return [o.real, o.imag]
        raise TypeError(f"not JSON serialisable: {type(o)}")

    with open(path, "w", encoding="utf-8") as f:
        json.dump(payload, f, indent=1, default=default, allow_nan=True)
        f.write("\n")
    print(f"results written to {path}")


class Checks:
    """Collects acceptance checks, prints ``PASS``/``FAIL`` lines, gives the exit code."""

    def __init__(self) -> None:
        self.items: list[dict] = []

    def add(self, name: str, ok: bool, detail: str = "") -> bool:
        self.items.append({"name": name, "passed": bool(ok), "detail": detail})
        return bool(ok)

    def report(self) -> int:
        for c in self.items:
            print(f"{'PASS' if c['passed'] else 'FAIL'}: {c['name']}" + (f" ({c['detail']})" if c["detail"]
                                                                           else ""))
        ok = all(c["passed"] for c in self.items)
        print("OVERALL: " + ("PASS" if ok else "FAIL"))
        return 0 if ok else 1

    @property
    def passed(self) -> bool:
        return all(c["passed"] for c in self.items)


def fmt(x: float, spec: str = ".4f") -> str:
    return "nan" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


# ----------------------------------------------------------------------------------------------------------
# NumPy reference
# ----------------------------------------------------------------------------------------------------------


def _sha(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def load_reference(path: str | None = None):
    """``dsrsic_cpp.reference.engineered``: the installed module, or the file ``path`` loaded in its place.

    Returns ``(module, info)``; ``info`` says which file was used and whether it matches the source tree's
    ``python/dsrsic_cpp/reference/engineered.py`` (the installed copy goes stale until the package is
    reinstalled).
    """
    import dsrsic_cpp

    if path is None:
        import dsrsic_cpp.reference.engineered as ref
    else:
        name = "dsrsic_cpp.reference.engineered"
        spec = importlib.util.spec_from_file_location(name, path)
        ref = importlib.util.module_from_spec(spec)
        sys.modules[name] = ref
        spec.loader.exec_module(ref)
        dsrsic_cpp.reference.engineered = ref
    used = Path(ref.__file__).resolve()
    source = REPO / "python" / "dsrsic_cpp" / "reference" / "engineered.py"
    info = {"file": str(used), "sha256": _sha(used), "source_tree_file": str(source),
            "matches_source_tree": _sha(used) == _sha(source),
            "matches_git_head": _sha_head("python/dsrsic_cpp/reference/engineered.py") == _sha(used)}
    return ref, info


def _sha_head(relpath: str) -> str | None:
    """sha256 of ``relpath`` as committed at ``HEAD`` (None without git): tells an installed copy that
    matches the last commit from one that is merely stale while the working tree is being edited."""
    import subprocess

    try:
        blob = subprocess.run(["git", "-C", str(REPO), "show", f"HEAD:{relpath}"], capture_output=True,
                              check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return hashlib.sha256(blob).hexdigest()
