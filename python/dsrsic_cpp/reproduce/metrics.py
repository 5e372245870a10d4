"""Matching of estimates to true targets and the statistics the experiments report.

The pairing of estimates with true targets is a minimum-cost assignment with the cost
``|theta_j - theta_i| [deg] + |v_j - v_i| / V_SCALE`` (1 deg of DOA weighs as much as ``V_SCALE`` = 100 m/s),
so that a swap of two close targets is never counted as two large errors. Methods that do not estimate v_r
(MUSIC, CBF, ESPRIT: ``v_r`` is NaN) are matched on theta alone.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

#: Matching cost |dtheta| [deg] + |dv_r| / V_SCALE [m/s].
V_SCALE = 100.0
#: The four parameters of a target, in the order of the estimates.
PARAMS = ("theta0_deg", "omega_e", "v_r", "a_r")


def _pair_cost(t, e, v_scale: float) -> float:
    c = abs(e.theta0_deg - t.theta0_deg)
    dv = e.v_r - t.v_r
    return c + (abs(dv) / v_scale if math.isfinite(dv) else 0.0)


def match(truth, estimates, v_scale: float = V_SCALE) -> list[int | None]:
    """Per true target, the index of its estimate under the minimum-cost assignment (``None`` if unmatched).

    Exhaustive over permutations for up to 7 targets, ``scipy.optimize.linear_sum_assignment`` beyond.
    """
    n_t, n_e = len(truth), len(estimates)
    if n_t == 0:
        return []
    if n_e == 0:
        return [None] * n_t
    cost = np.array([[_pair_cost(t, e, v_scale) for e in estimates] for t in truth])
    cost[~np.isfinite(cost)] = 1e300  # a NaN estimate (method found fewer peaks) is matched last
    if min(n_t, n_e) > 7:
        from scipy.optimize import linear_sum_assignment

        out: list[int | None] = [None] * n_t
        for r, c in zip(*linear_sum_assignment(cost)):
            out[int(r)] = int(c)
        return out
    best, best_cost = None, math.inf
    if n_t <= n_e:
        for perm in itertools.permutations(range(n_e), n_t):
            c = sum(cost[i, j] for i, j in enumerate(perm))
            if c < best_cost:
                best, best_cost = list(perm), c
        return best
    for perm in itertools.permutations(range(n_t), n_e):
        c = sum(cost[i, j] for j, i in enumerate(perm))
        if c < best_cost:
            best, best_cost = perm, c
    out = [None] * n_t
    for j, i in enumerate(best):
        out[i] = j
    return out


def matched_errors(truth, estimates) -> list[dict]:
    """Per true target: the errors (estimate - truth) of the four parameters, NaN when unmatched or when the
    method does not estimate the parameter, and ``"index"``, the matched estimate (``None`` if unmatched)."""
    out = []
    for t, j in zip(truth, match(truth, estimates)):
        if j is None:
            out.append({p: math.nan for p in PARAMS} | {"index": None})
        else:
            e = estimates[j]
            out.append({p: float(getattr(e, p) - getattr(t, p)) for p in PARAMS} | {"index": j})
    return out


def success(err: dict, theta_tol: float = 1.0, v_tol: float = 100.0) -> bool:
    """The paper's success rule |dtheta| <= 1 deg and |dv_r| <= 100 m/s (v_r ignored if not estimated)."""
    dth, dv = err["theta0_deg"], err["v_r"]
    if not math.isfinite(dth) or abs(dth) > theta_tol:
        return False
    return math.isnan(dv) or abs(dv) <= v_tol


def rmse(x) -> float:
    """Root mean square over all trials (no outlier removal); NaN if a trial has no estimate or if the
    method does not estimate the parameter."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x**2))) if x.size else math.nan
