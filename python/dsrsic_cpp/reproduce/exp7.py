"""Experiment 7 (paper Table 3): wide-FOV robustness of Step 1 — broadside sum vs multi-beam pre-screening.

One target, omega_e = a_r = 0, v_r = 3000 m/s, theta0 swept over {+-10, +-20, ..., +-60} deg (12 angles,
theta0 = 0 excluded; the paper's coverages 83.3 / 75.0 / 50.0 % are multiples of 1/12), per-sensor SNR -30 dB
(and -36, -40 dB beyond the paper), random amplitude phase. The search grid covers the FOV, theta0 in
[-60, 60] deg (0.5-deg step; the beams of Eq. 20 are spread over it), the other axes as the default grid.
Each trial runs the four Step-1 front ends on the same CPI: the broadside sum (Eq. 23), beams every 20 and
10 deg (7 and 13 beams), and ``beam_spacing_deg="auto"`` (Eqs. 21-22). Success: |dv_r| <= 100 m/s ("v_r
success") and |dtheta| <= 1 deg ("DOA success"), as in the paper; coverage = share of the angles with a
success rate >= 50 %.

The paper uniformly decimates the snapshots in Exp. 7 to save time, which costs coherent gain; our
estimator's block-sum front end is lossless (<= 0.05 dB), so our -30 dB point is easier than the paper's.
"""

from __future__ import annotations

import numpy as np

from .. import Grid, SearchGrid, scenarios, simulate
from .common import figure_axes, label, method, save, timed_estimate
from .engine import Experiment, register, sim_seed
from .metrics import matched_errors

CONFIGS = {"broadside": None, "beams_20deg": 20.0, "beams_10deg": 10.0, "auto": "auto"}
ANGLES = [float(a) for a in (-60, -50, -40, -30, -20, -10, 10, 20, 30, 40, 50, 60)]


def fov_grid() -> SearchGrid:
    g = SearchGrid()
    return SearchGrid(Grid(-60.0, 60.0, 241), g.omega_e, g.v_r, g.a_r)


class Exp7(Experiment):
    name = "exp7"
    index = 7
    title = "Exp. 7 (Table 3): wide-FOV success, broadside sum vs multi-beam"
    trials = 200
    quick_trials = 4
    chunk = 25
    snrs = (-30.0, -36.0, -40.0)

    def points(self, quick):
        snrs = self.snrs[:1] if quick else self.snrs
        angles = ANGLES[::3] if quick else ANGLES
        return [{"snr_db": s, "theta0_deg": a} for s in snrs for a in angles]

    def trial(self, point, rng, index):
        ula, sampling = scenarios.reference_array()
        truth = scenarios.exp7(point["theta0_deg"], point["snr_db"], rng=rng)
        X = simulate(ula, sampling, truth, noise_power=1.0, seed=sim_seed(rng))
        rec = {}
        for key, spacing in CONFIGS.items():
            r, dt = timed_estimate(method("dsrsic", ula, sampling, fov_grid(), beam_spacing_deg=spacing), X, 1)
            e = matched_errors(truth, r.targets)[0]
            rec[key] = {"v_ok": bool(abs(e["v_r"]) <= 100.0), "doa_ok": bool(abs(e["theta0_deg"]) <= 1.0)}
            rec["time_" + key] = dt
        return rec

    def summarize(self, point, records):
        return {key: {"v_success": float(np.mean([r[key]["v_ok"] for r in records])),
                      "doa_success": float(np.mean([r[key]["doa_ok"] for r in records])),
                      "both_success": float(np.mean([r[key]["v_ok"] and r[key]["doa_ok"] for r in records]))}
                for key in CONFIGS}

    def aggregate(self, payload):
        from .. import Estimator

        ula, sampling = scenarios.reference_array()
        beams = {}
        for key, spacing in CONFIGS.items():
            est = Estimator(ula, sampling, fov_grid(), beam_spacing_deg=spacing)
            beams[key] = {"n_beams": int(len(est.beam_angles_deg)), "eta_min": float(est.beam_gain),
                          "beam_angles_deg": [float(b) for b in est.beam_angles_deg]}
        table = {}
        for snr in sorted({p["point"]["snr_db"] for p in payload["points"]}, reverse=True):
            rows = [p["stats"] for p in payload["points"] if p["point"]["snr_db"] == snr]
            table[str(snr)] = {
                key: {kind: {"mean_pct": 100 * float(np.mean([r[key][f"{kind}_success"] for r in rows])),
                             "worst_pct": 100 * float(np.min([r[key][f"{kind}_success"] for r in rows])),
                             "coverage_pct": 100 * float(np.mean([r[key][f"{kind}_success"] >= 0.5 for r in rows]))}
                      for kind in ("v", "doa")}
                for key in CONFIGS}
        return {"table": table, "beams": beams}

    def checks(self, payload):
        table, paper = payload["summary"]["table"], payload["paper"]
        out = []
        if "-30.0" in table:
            t = table["-30.0"]
            ours = t["beams_10deg"]["doa"]["mean_pct"]
            out.append({"name": "10-deg beams: mean DOA success at -30 dB >= the paper's 69 %",
                        "ok": bool(ours >= paper["beams_10deg"]["doa"][0]), "ours": ours,
                        "paper": paper["beams_10deg"]["doa"][0]})
            out.append({"name": "multi-beam (10 deg) mean DOA success above the broadside sum's",
                        "ok": bool(ours > t["broadside"]["doa"]["mean_pct"]),
                        "ours": [t["broadside"]["doa"]["mean_pct"], ours],
                        "paper": [paper["broadside"]["doa"][0], paper["beams_10deg"]["doa"][0]]})
            out.append({"name": "auto beams: mean DOA success >= that of 10-deg beams",
                        "ok": bool(t["auto"]["doa"]["mean_pct"] >= ours),
                        "ours": [t["auto"]["doa"]["mean_pct"], ours], "paper": None})
        return out

    def figure(self, payload, path):
        fig, axes = figure_axes(3)
        snr0 = max(p["point"]["snr_db"] for p in payload["points"])
        rows = [p for p in payload["points"] if p["point"]["snr_db"] == snr0]
        ang = np.array([p["point"]["theta0_deg"] for p in rows])
        paper = payload["paper"]
        for ax, kind, title in ((axes[0], "v", "v_r success"), (axes[1], "doa", "DOA success")):
            for key in CONFIGS:
                y = 100 * np.array([p["stats"][key][f"{kind}_success"] for p in rows])
                ax.plot(ang, y, "o-", ms=3, label=key.replace("_", " "))
                if key in paper:
                    ax.axhline(paper[key]["v_r" if kind == "v" else "doa"][0], color=ax.lines[-1].get_color(),
                               ls=":", lw=1)
            label(ax, "theta0 [deg]", f"{title} [%]", f"{title} at {snr0:g} dB (dotted: paper's mean)",
                  ylim=(-3, 103))
        table = payload["summary"]["table"]
        snrs = sorted(float(s) for s in table)
        for key in CONFIGS:
            axes[2].plot(snrs, [table[str(s)][key]["doa"]["mean_pct"] for s in snrs], "o-", label=key)
        for key in ("broadside", "beams_20deg", "beams_10deg"):
            axes[2].plot([-30.0], [paper[key]["doa"][0]], "*", ms=10, color="k")
        label(axes[2], "per-sensor SNR [dB]", "mean DOA success over the 12 angles [%]",
              "mean DOA success vs SNR (stars: paper, -30 dB)")
        save(fig, path, f"{self.title} ({payload['settings']['trials']} trials/angle)")


register(Exp7())


class Table3(Exp7):
    """Table 3 alone: Exp. 7 at the paper's -30 dB."""

    name = "table3"
    index = 8
    order = 7.5
    title = "Table 3: wide-FOV robustness at -30 dB"
    snrs = (-30.0,)


register(Table3())
