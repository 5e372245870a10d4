"""Pieces the experiment modules share: cached methods, the reference array, timed estimation, figures."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from .engine import cached
from .metrics import matched_errors, rmse, success

#: Parameters whose errors the accuracy experiments record.
ERR_PARAMS = ("theta0_deg", "omega_e", "v_r")


def grid_key(grid) -> tuple | None:
    if grid is None:
        return None
    return tuple((g.lo, g.hi, g.n) for g in (grid.theta0_deg, grid.omega_e, grid.v_r, grid.a_r))


def method(name: str, ula, sampling, grid=None, **options):
    """``dsrsic_cpp.methods.create(name, ula, sampling, grid, **options)``, built once per worker process."""
    from .. import methods

    key = (name, ula.n_sensors, ula.spacing, ula.wavelength, sampling.fs, sampling.n_snapshots, grid_key(grid),
           tuple(sorted(options.items())))
    return cached(key, lambda: methods.create(name, ula, sampling, grid, **options))


def timed_estimate(m, X, n_targets: int):
    t0 = time.perf_counter()
    r = m.estimate(X, n_targets=n_targets)
    return r, time.perf_counter() - t0


def errors_record(truth, targets, params=ERR_PARAMS) -> dict:
    """``{param: [error of true target i]}`` under the minimum-cost matching, NaN if not estimated."""
    errs = matched_errors(truth, targets)
    return {p: [e[p] for e in errs] for p in params} | {"success": [bool(success(e)) for e in errs]}


def error_stats(records: list[dict], key: str, n_targets: int, params=ERR_PARAMS) -> dict:
    """RMSE per parameter and target, and the success rate per target (paper rule), of ``records[.][key]``."""
    out = {}
    for p in params:
        arr = np.array([r[key][p] for r in records], dtype=float).reshape(len(records), n_targets)
        out[f"rmse_{p}"] = [rmse(arr[:, i]) for i in range(n_targets)]
    succ = np.array([r[key]["success"] for r in records], dtype=bool).reshape(len(records), n_targets)
    out["success"] = [float(np.mean(succ[:, i])) for i in range(n_targets)]
    return out


def figure_axes(n: int, width: float = 4.2, height: float = 3.4):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, n, figsize=(width * n, height), squeeze=False)
    return fig, axes[0]


def label(ax, xlabel: str, ylabel: str, title: str | None = None, *, ylim=None, legend: int | None = 7) -> None:
    """Axis labels, title (9 pt), light grid, optional y-limits and a legend of ``legend`` pt."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.grid(True, which="both", alpha=0.3)
    if legend:
        ax.legend(fontsize=legend)


def save(fig, path: Path, title: str) -> None:
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)


def finite(x) -> np.ndarray:
    """A float array with JSON nulls (None) as NaN."""
    return np.array([math.nan if v is None else v for v in x], dtype=float)
