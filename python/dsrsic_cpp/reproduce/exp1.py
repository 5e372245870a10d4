"""Experiment 1 (paper Fig. 3): spatial spectrum under high dynamics, Table-1 targets.

MUSIC on the full-CPI sample covariance (the stationarity violation of Sec. 2.3) against D-SR-SIC (default
estimator, 10-deg beams as in the paper) and, beyond the paper, ESPRIT on the full CPI. Per trial: the four
Table-1 targets with random phases, n_targets = 4 for every method; errors per target under the
minimum-cost matching; "pair resolved" when targets 2 and 3 (-10 and -12 deg) are both within 1 deg.
The figure shows one CPI (trial 0 of the run's seed): (a) the MUSIC pseudo-spectrum, (b) the D-SR-SIC
compensated spatial spectra of the residual before each extraction (Eqs. 27, 29), true DOAs marked.
"""

from __future__ import annotations

import numpy as np

from .. import scenarios, simulate
from .common import figure_axes, method, save, timed_estimate
from .engine import Experiment, register, sim_seed, trial_rng
from .metrics import matched_errors, rmse

METHODS = {"dsrsic": ("dsrsic", {"beam_spacing_deg": 10.0}), "music_full": ("music", {"sub_cpi": 1}),
           "esprit_full": ("esprit", {"sub_cpi": 1})}


def cpi(rng):
    ula, sampling = scenarios.reference_array()
    truth = scenarios.table1(rng=rng)
    return ula, sampling, truth, simulate(ula, sampling, truth, noise_power=1.0, seed=sim_seed(rng))


class Exp1(Experiment):
    name = "exp1"
    index = 1
    title = "Exp. 1 (Fig. 3): spectra under high dynamics, Table-1 targets"
    trials = 100
    quick_trials = 2

    def points(self, quick):
        return [{"scenario": "table1"}]

    def trial(self, point, rng, index):
        ula, sampling, truth, X = cpi(rng)
        rec = {}
        for key, (name, opts) in METHODS.items():
            r, dt = timed_estimate(method(name, ula, sampling, None, **opts), X, 4)
            errs = matched_errors(truth, r.targets)
            dth = [abs(e["theta0_deg"]) for e in errs]
            rec[key] = {"dtheta": dth, "pair_resolved": bool(np.all(np.isfinite(dth[1:3]))
                                                             and max(dth[1:3]) <= 1.0)}
            rec["time_" + key] = dt
        return rec

    def summarize(self, point, records):
        out = {}
        for key in METHODS:
            d = np.array([r[key]["dtheta"] for r in records], dtype=float)
            out[key] = {"rmse_theta0_deg": [rmse(d[:, i]) for i in range(4)],
                        "pair_resolved": float(np.mean([r[key]["pair_resolved"] for r in records])),
                        "all_within_1deg": float(np.mean(np.all(d <= 1.0, axis=1)))}
        return out

    def checks(self, payload):
        s = payload["points"][0]["stats"]
        return [
            {"name": "D-SR-SIC resolves the 2-deg pair (targets 2, 3 within 1 deg)",
             "ok": bool(s["dsrsic"]["pair_resolved"] >= 0.95), "ours": s["dsrsic"]["pair_resolved"], "paper": 1.0},
            {"name": "D-SR-SIC finds the -15 dB target at 50 deg within 1 deg (all four within 1 deg)",
             "ok": bool(s["dsrsic"]["all_within_1deg"] >= 0.95), "ours": s["dsrsic"]["all_within_1deg"],
             "paper": 1.0},
            {"name": "full-CPI MUSIC separates the pair less often than D-SR-SIC",
             "ok": bool(s["music_full"]["pair_resolved"] < s["dsrsic"]["pair_resolved"]),
             "ours": [s["music_full"]["pair_resolved"], s["dsrsic"]["pair_resolved"]], "paper": "poorly separated"},
        ]

    def figure(self, payload, path):
        from .. import Estimator
        from ..diagnostics import diagnose

        ula, sampling, truth, X = cpi(trial_rng(payload["settings"]["seed"], self.index, 0, 0))
        fig, axes = figure_axes(2, width=5.0)
        sp = method("music", ula, sampling, None, sub_cpi=1).spectrum(X, n_targets=4)
        theta, spec = sp.theta_deg, np.asarray(sp.values, dtype=float)
        axes[0].plot(theta, 10 * np.log10(spec / spec.max()), lw=1)
        axes[0].set_title("(a) MUSIC, full-CPI covariance", fontsize=9)
        est = Estimator(ula, sampling, beam_spacing_deg=10.0)
        res = est.estimate(X, n_targets=4)
        diag = diagnose(est, X, res)
        for p, s in enumerate(np.asarray(diag.spatial_spectra, dtype=float)):
            axes[1].plot(diag.theta_deg, 10 * np.log10(s / s.max()), lw=1, label=f"before extraction {p + 1}")
        axes[1].set_title("(b) D-SR-SIC compensated spectra (Eqs. 27, 29)", fontsize=9)
        for ax in axes:
            for t in truth:
                ax.axvline(t.theta0_deg, color="r", ls=":", lw=0.8)
            ax.set_xlabel("theta [deg] (dotted: true DOAs)")
            ax.set_ylabel("normalised spectrum [dB]")
            ax.set_ylim(-40, 1)
            ax.grid(alpha=0.3)
        axes[1].legend(fontsize=7)
        save(fig, path, self.title)


register(Exp1())
