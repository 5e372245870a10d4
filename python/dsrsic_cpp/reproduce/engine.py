"""The experiment engine: an experiment is a scenario generator, a set of methods, metrics and the paper's
values; the engine runs its trials (in-process or on Dask), summarises them and writes ``<name>.json`` and
``<name>.png``.

Seeding. Trial ``i`` of point ``p`` of experiment ``e`` draws everything (amplitude phases, off-grid offsets,
the simulator's noise seed) from ``np.random.default_rng(np.random.SeedSequence([seed, e, p, i]))``, so a
result never depends on the number of workers, the chunking or the order in which trials finish.

Determinism. ``payload["points"]`` (the statistics) is a deterministic function of (experiment, trials,
seed, quick); measured run times go to ``payload["timing"]`` and the run itself (workers, wall time) to
``payload["run"]``, the only parts that differ between two runs.
"""

from __future__ import annotations

import json
import math
import platform
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import parallel
from .paper import PAPER

#: Registered experiments by name (filled by the experiment modules through :func:`register`).
EXPERIMENTS: dict[str, Experiment] = {}


class Experiment:
    """Base class of one experiment of the paper's Section 4.

    Subclasses set the class attributes and implement :meth:`points`, :meth:`trial`, :meth:`summarize`,
    :meth:`checks` and :meth:`figure`. ``trial`` must be a pure function of ``(point, rng, index)`` apart
    from run times, which it returns under keys starting with ``"time_"`` (seconds); ``index`` only selects
    the trials on which an expensive method runs (e.g. Joint-SPICE on the first few trials of a point).
    """

    #: CLI name, e.g. "exp2".
    name: str = ""
    #: The integer ``e`` of the seed sequence (unique per experiment).
    index: int = 0
    #: Place in :func:`names` (the paper's order: a table right after its experiment); None: ``index``.
    order: float | None = None
    #: One line for the CLI and the figure.
    title: str = ""
    #: Trials per point of a full run (the paper's count or more) and of ``--quick``.
    trials: int = 100
    quick_trials: int = 3
    #: Trials per task: contiguous chunks of trials of one point go to one worker.
    chunk: int = 10

    def points(self, quick: bool) -> list[dict]:
        raise NotImplementedError

    def trial(self, point: dict, rng: np.random.Generator, index: int) -> dict:
        """The record of trial ``index`` of ``point``; everything random comes from ``rng``."""
        raise NotImplementedError

    def summarize(self, point: dict, records: list[dict]) -> dict:
        raise NotImplementedError

    def aggregate(self, payload: dict) -> dict:
        """Statistics over points (e.g. a table over the swept angles), stored as ``payload["summary"]``."""
        return {}

    def checks(self, payload: dict) -> list[dict]:
        """The paper's findings, each ``{"name", "ok", "ours", "paper"}`` (``ok`` None: information only;
        ``"timing": True`` for a check on measured run times, which may differ between runs)."""
        return []

    def figure(self, payload: dict, path: Path) -> None:
        raise NotImplementedError


def register(exp: Experiment) -> Experiment:
    if exp.name in EXPERIMENTS:
        raise ValueError(f"experiment {exp.name!r} registered twice")
    if any(e.index == exp.index for e in EXPERIMENTS.values()):
        raise ValueError(f"experiment index {exp.index} of {exp.name!r} is already used")
    EXPERIMENTS[exp.name] = exp
    return exp


def trial_rng(seed: int, experiment: int, point: int, trial: int) -> np.random.Generator:
    """The generator of trial ``trial`` of point ``point`` of experiment ``experiment``."""
    return np.random.default_rng(np.random.SeedSequence([seed, experiment, point, trial]))


def sim_seed(rng: np.random.Generator) -> int:
    """A simulator seed drawn from the trial's generator."""
    return int(rng.integers(0, 2**63 - 1))


# --- per-worker cache: methods and estimators are built once per process and reused -----------------------
_CACHE: dict[Any, Any] = {}


def cached(key, factory):
    """``factory()`` once per process for a hashable ``key`` (Estimator plans, method objects)."""
    try:
        return _CACHE[key]
    except KeyError:
        _CACHE[key] = obj = factory()
        return obj


@dataclass(frozen=True)
class Task:
    """Trials ``start .. stop-1`` of point ``point`` of experiment ``name``."""

    name: str
    point: int
    start: int
    stop: int
    seed: int
    quick: bool


def run_task(task: Task) -> list[dict]:
    """Runs one task (in a worker or in-process): the records of its trials, in trial order."""
    from . import experiments  # noqa: F401  (registers every experiment in a fresh worker)

    exp = EXPERIMENTS[task.name]
    point = exp.points(task.quick)[task.point]
    return [exp.trial(point, trial_rng(task.seed, exp.index, task.point, i), i) for i in range(task.start, task.stop)]


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        f = float(o)
        return f if math.isfinite(f) else None  # JSON has no NaN/Inf: null (documented in docs/reproduction.md)
    if isinstance(o, np.ndarray):
        return _jsonable(o.tolist())
    if isinstance(o, (np.bool_,)):
        return bool(o)
    return o


def _split(records: list[dict]) -> tuple[list[dict], dict]:
    """Separates the deterministic part of the records from their ``time_*`` entries (median per key)."""
    clean, times = [], {}
    for r in records:
        clean.append({k: v for k, v in r.items() if not k.startswith("time_")})
        for k, v in r.items():
            if k.startswith("time_"):
                times.setdefault(k[5:], []).append(float(v))
    return clean, {k: {"median_s": float(np.median(v)), "mean_s": float(np.mean(v)), "n": len(v)}
                   for k, v in times.items()}


def versions() -> dict:
    import dsrsic_cpp

    out = {"dsrsic": dsrsic_cpp.__version__, "numpy": np.__version__, "python": platform.python_version()}
    try:
        import scipy

        out["scipy"] = scipy.__version__
    except ImportError:  # pragma: no cover
        pass
    return out


def run(name: str, *, trials: int | None = None, seed: int = 2026, out: Path | str | None = None,
        jobs: int | None = None, scheduler: str | None = None, quick: bool = False, progress: bool = False,
        figure: bool = True) -> dict:
    """Runs experiment ``name`` and returns its payload; writes ``out/<name>.json`` and ``.png`` if ``out``.

    Parameters
    ----------
    name : str
        One of :func:`names`.
    trials : int, optional
        Trials per point (default: the experiment's full count, or its quick count with ``quick``), >= 1.
    seed : int
        Root of every trial's seed sequence, >= 0.
    out : path, optional
        Output directory (created).
    jobs, scheduler :
        ``jobs=N`` starts a Dask ``LocalCluster`` with N single-threaded worker processes; ``scheduler`` is
        the address of an existing Dask scheduler; neither: in-process (see :mod:`dsrsic_cpp.parallel`).
    quick : bool
        Fewer points and trials (a smoke test of the whole pipeline).
    progress : bool
        A tqdm progress bar over tasks (chunks of ``Experiment.chunk`` trials).
    figure : bool
        Draw the PNG (needs matplotlib) when ``out`` is given.
    """
    from . import experiments  # noqa: F401

    if name not in EXPERIMENTS:
        raise ValueError(f"experiment: expected one of {names()}, got {name!r}")
    exp = EXPERIMENTS[name]
    n = exp.quick_trials if (trials is None and quick) else (exp.trials if trials is None else trials)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"trials: expected an integer >= 1, got {trials!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected an integer >= 0, got {seed!r}")
    if out is not None and Path(out).exists() and not Path(out).is_dir():
        raise ValueError(f"out: {out} exists and is not a directory")
    points = exp.points(quick)
    tasks = [Task(name, p, s, min(s + exp.chunk, n), int(seed), bool(quick))
             for p in range(len(points)) for s in range(0, n, exp.chunk)]
    t0 = time.perf_counter()
    chunks = parallel.map_chunks(run_task, tasks, jobs=jobs, scheduler=scheduler, progress=progress)
    wall = time.perf_counter() - t0
    per_point: list[list[dict]] = [[] for _ in points]
    for task, recs in zip(tasks, chunks):
        per_point[task.point].extend(recs)
    results, timing = [], []
    for point, recs in zip(points, per_point):
        clean, times = _split(recs)
        results.append({"point": point, "stats": exp.summarize(point, clean)})
        if times:
            timing.append({"point": point, "times": times})
    payload = {
        "name": name,
        "title": exp.title,
        "settings": {"trials": int(n), "seed": int(seed), "quick": bool(quick), "n_points": len(points)},
        "points": results,
        "timing": timing,
        "paper": PAPER.get(name, {}),
        "versions": versions(),
        "run": {"jobs": jobs, "scheduler": scheduler, "wall_s": wall, "machine": platform.machine(),
                "processor": platform.processor()},
    }
    payload["summary"] = _jsonable(exp.aggregate(payload))
    payload["checks"] = exp.checks(payload)
    payload = _jsonable(payload)
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / f"{name}.json").write_text(json.dumps(payload, indent=1) + "\n")
        if figure:
            exp.figure(payload, out / f"{name}.png")
    return payload


def replot(name: str, directory: Path | str) -> Path:
    """Redraws ``directory/<name>.png`` from ``directory/<name>.json`` (no trials are run)."""
    from . import experiments  # noqa: F401

    directory = Path(directory)
    payload = json.loads((directory / f"{name}.json").read_text())
    EXPERIMENTS[name].figure(payload, directory / f"{name}.png")
    return directory / f"{name}.png"


def deterministic_part(payload: dict) -> dict:
    """The part of a payload that must not depend on workers, chunking or timing."""
    out = {k: v for k, v in payload.items() if k not in ("timing", "run", "checks")}
    out["checks"] = [c for c in payload.get("checks", []) if not c.get("timing")]
    return out


def names() -> list[str]:
    """The experiments in the paper's order (each table right after the experiment it belongs to)."""
    from . import experiments  # noqa: F401

    return sorted(EXPERIMENTS, key=lambda n: EXPERIMENTS[n].index if EXPERIMENTS[n].order is None
                  else EXPERIMENTS[n].order)
