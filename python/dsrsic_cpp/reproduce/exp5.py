"""Experiment 5 (paper Fig. 9): run time versus the per-dimension grid size N_g, direct 4-D search against
the decomposed D-SR-SIC search.

One Table-1 target 1 (25 deg, 0.2 1/s, 4500 m/s, 85 m/s^2, -5 dB) per CPI, random phase, ``refine=False``, one
thread, the reference array with the default automatic decimation. The same N_g on all four grids: theta0
Grid(-60, 60, N), omega_e Grid(-0.5, 0.5, N), v_r Grid(-8000, 8000, N), a_r Grid(-100, 100, N). Series:
``direct4d`` (the exhaustive search, O(M K' N^4)), ``literal`` (Steps 1-2 on every grid point: no thinning, no
search stream: O(N_b K' N_v N_a + M K' N_theta N_omega), the paper's N^2) and ``decomposed`` (default options:
the unresolvable a_r / omega_e dimensions thinned to one point, so the searches are linear in N). Each trial
times one call on a fresh CPI (the first call of each point in a worker is an untimed warm-up); the run times
are medians over the trials, the slopes least-squares fits of log time on log N_g over the points where the
leading term dominates. ``benchmarks/bench_fig9.py`` times the same series round robin for a quieter figure.
"""

from __future__ import annotations

import numpy as np

from .. import Grid, SearchGrid, Target, scenarios, simulate
from .common import figure_axes, method, save, timed_estimate
from .engine import Experiment, register, sim_seed

SERIES = {"direct4d": {"search": "direct4d"},
          "literal": {"max_thinning_loss_db": 0.0, "search_decimation": 1},
          "decomposed": {}}
N_4D = (4, 5, 6, 8, 10, 12)
N_DEC = (10, 12, 15, 20, 30, 50, 75, 100, 150, 200)
#: Least-squares slope fits over N_g >= these (where the N^4 / N^2 terms dominate the fixed per-call cost).
FIT_MIN = {"direct4d": 6, "literal": 75, "decomposed": 75}


def grid(n: int) -> SearchGrid:
    """The Fig. 9 grid: N_g points on every axis."""
    return SearchGrid(Grid(-60.0, 60.0, n), Grid(-0.5, 0.5, n), Grid(-8000.0, 8000.0, n), Grid(-100.0, 100.0, n))


def slope(ns, ts, n_min: int) -> tuple[float, list[int]]:
    """Least-squares log-log slope of ``ts`` over ``ns`` restricted to ``ns >= n_min``."""
    sel = [(n, t) for n, t in zip(ns, ts) if n >= n_min and t and t > 0]
    if len(sel) < 2:
        return float("nan"), []
    k, _ = np.polyfit(np.log([n for n, _ in sel]), np.log([t for _, t in sel]), 1)
    return float(k), [n for n, _ in sel]


class Exp5(Experiment):
    name = "exp5"
    index = 5
    title = "Exp. 5 (Fig. 9): run time vs grid size N_g"
    trials = 7
    quick_trials = 2

    def __init__(self):
        self.chunk = 1000  # all trials of a point in one task: one warm-up per point

    def points(self, quick):
        n4, nd = ((4, 6), (10, 20)) if quick else (N_4D, N_DEC)
        return ([{"series": "direct4d", "n_g": n} for n in n4]
                + [{"series": s, "n_g": n} for s in ("literal", "decomposed") for n in nd])

    def trial(self, point, rng, index):
        ula, sampling = scenarios.reference_array()
        th, w, v, a, snr = scenarios.TABLE1[0]
        m = method("dsrsic", ula, sampling, grid(point["n_g"]), refine=False, n_threads=1, **SERIES[point["series"]])
        truth = [Target(th, w, v, a, scenarios.amplitude_for_snr(snr, 1.0, float(rng.uniform(0, 2 * np.pi))))]
        X = simulate(ula, sampling, truth, noise_power=1.0, seed=sim_seed(rng))
        key = ("warm", point["series"], point["n_g"])
        if key not in _WARM:
            m.estimate(X, n_targets=1)
            _WARM.add(key)
        _, dt = timed_estimate(m, X, 1)
        return {"time_estimate": dt}

    def summarize(self, point, records):
        return {"n_calls": len(records)}

    def _medians(self, payload):
        med = {}
        for t in payload["timing"]:
            med.setdefault(t["point"]["series"], {})[t["point"]["n_g"]] = t["times"]["estimate"]["median_s"]
        return med

    def checks(self, payload):
        med = self._medians(payload)
        out = []
        for s, paper in (("direct4d", 4.0), ("literal", 2.0)):
            if s in med:
                ns = sorted(med[s])
                k, used = slope(ns, [med[s][n] for n in ns], FIT_MIN[s])
                out.append({"name": f"{s} log-log slope (N_g = {used})", "ok": None if not used else
                            bool(abs(k - paper) <= 0.3 if s == "direct4d" else k <= paper + 0.3),
                            "ours": k, "paper": paper, "timing": True})
        if 10 in med.get("direct4d", {}) and 10 in med.get("literal", {}):
            out.append({"name": "direct 4-D / decomposed (literal) time at N_g = 10", "ok": None,
                        "ours": med["direct4d"][10] / med["literal"][10], "paper": 45.0 / 0.35, "timing": True})
        return out

    def figure(self, payload, path):
        med = self._medians(payload)
        fig, axes = figure_axes(1, width=5.5, height=4.2)
        ax = axes[0]
        for s, mk in (("direct4d", "o"), ("literal", "s"), ("decomposed", "^")):
            if s in med:
                ns = np.array(sorted(med[s]))
                ax.loglog(ns, [med[s][n] for n in ns], mk + "-", label=s)
        for s, p in (("direct4d", 4), ("literal", 2)):
            if s in med:
                n0 = max(med[s])
                ns = np.array([min(med[s]), n0], dtype=float)
                ax.loglog(ns, med[s][n0] * (ns / n0) ** p, "k:", lw=0.8)
        ax.plot([10, 10], [45.0, 0.35], "r*", ms=11, label="paper at N_g = 10 (45 s, 0.35 s)")
        ax.set_xlabel("grid points per dimension N_g")
        ax.set_ylabel("median run time per CPI [s] (1 thread)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, title="dotted: slopes 4 and 2", title_fontsize=7)
        save(fig, path, self.title)


_WARM: set = set()

register(Exp5())
