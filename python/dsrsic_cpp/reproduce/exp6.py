"""Experiment 6 (paper Fig. 10, Table 2): off-grid robustness under a strong near-far condition, D-SR-SIC
against Joint-OMP and Joint-SPICE on the coarse joint grid; the 20/30/40 dB power-gap stress; run times.

Targets (SPEC ``exp6``): a strong on-grid interferer (10 deg, 0, 3000 m/s, 0) at the swept SNR and a weak
off-grid target (5.7 deg, 0, 1750 m/s, 0) ``gap`` dB below it (20 dB in Fig. 10), random phases. Coarse joint
grid of Sec. 4: theta0 every 2 deg over [-90, 90] (91 points), v_r every 400 m/s over [-7000, 9000] (41 points:
3000 on the grid, 1750 half-way between 1400 and 1800 + 150 m/s), omega_e = a_r = 0. Every method gets that
grid: Joint-OMP and Joint-SPICE as their dictionary on the uniformly decimated snapshots (the paper's
runtime measure; ``DECIMATION``), D-SR-SIC as its coarse search grid followed by its refinement and LS-SIC.
Reported: the weak target's theta0 and v_r RMSE (Fig. 10 plots the off-grid target) and success rate, and
the strong target's for information. Joint-SPICE (2 s per CPI on an idle core here, 30-200 s under load, 32 s
in the paper) runs on the first ``SPICE_TRIALS`` trials of each point only; its statistics say over how many
(``n_trials``).
"""

from __future__ import annotations

import numpy as np

from .. import Grid, SearchGrid, scenarios, simulate
from .common import error_stats, errors_record, figure_axes, finite, label, method, save, timed_estimate
from .engine import Experiment, register, sim_seed

#: Uniform decimation of the snapshots for the joint baselines (paper: "to keep runtime manageable while
#: preserving T_CPI"): K' = 25000 / 125 = 200 at fs' = 200 kHz, above the 80 kHz Doppler band of the grid.
DECIMATION = 125
#: Joint-SPICE costs 2 s per CPI on an idle core here (30-200 s under load; paper: 32 s): it runs on the first
#: SPICE_TRIALS trials of a point.
SPICE_TRIALS = 20
#: --quick (a smoke test of the pipeline): Joint-SPICE stopped after 3 iterations.
QUICK_SPICE = {"spice_max_iterations": 3}
METHODS = {"dsrsic": ("dsrsic", {}), "joint_omp": ("joint_omp", {"decimation": DECIMATION}),
           "joint_spice": ("joint_spice", {"decimation": DECIMATION})}
PARAMS = ("theta0_deg", "v_r")


def coarse_grid() -> SearchGrid:
    return SearchGrid(Grid(-90.0, 90.0, 91), Grid(0.0, 0.0, 1), Grid(-7000.0, 9000.0, 41), Grid(0.0, 0.0, 1))


class Exp6(Experiment):
    name = "exp6"
    index = 6
    title = "Exp. 6 (Fig. 10): off-grid near-far, D-SR-SIC vs Joint-OMP vs Joint-SPICE"
    trials = 100
    quick_trials = 2
    chunk = 5
    methods = METHODS
    spice_trials = SPICE_TRIALS

    def points(self, quick):
        snrs = (5.0, 15.0) if quick else (5.0, 7.5, 10.0, 12.5, 15.0)
        gaps = (30.0,) if quick else (30.0, 40.0)
        pts = ([{"sweep": "snr", "snr_db": s, "gap_db": 20.0} for s in snrs]
               + [{"sweep": "gap", "snr_db": 10.0, "gap_db": g} for g in gaps])
        return [p | QUICK_SPICE for p in pts] if quick else pts

    def trial(self, point, rng, index):
        ula, sampling = scenarios.reference_array()
        truth = scenarios.exp6(point["gap_db"], strong_snr_db=point["snr_db"], rng=rng)
        X = simulate(ula, sampling, truth, noise_power=1.0, seed=sim_seed(rng))
        rec = {}
        for key, (name, opts) in self.methods.items():
            if key == "joint_spice" and index >= self.spice_trials:
                continue
            if key == "joint_spice" and "spice_max_iterations" in point:
                opts = opts | {"max_iterations": point["spice_max_iterations"]}
            r, dt = timed_estimate(method(name, ula, sampling, coarse_grid(), **opts), X, 2)
            rec[key] = errors_record(truth, r.targets, PARAMS)
            rec["time_" + key] = dt
        return rec

    def summarize(self, point, records):
        return {key: error_stats([r for r in records if key in r], key, 2, PARAMS) | {
            "n_trials": sum(key in r for r in records)} for key in self.methods}

    def checks(self, payload):
        snr = {p["point"]["snr_db"]: p["stats"] for p in payload["points"] if p["point"]["sweep"] == "snr"}
        out = []
        if len(snr) >= 2:
            lo, hi = min(snr), max(snr)
            d_lo, d_hi = snr[lo]["dsrsic"]["rmse_theta0_deg"][1], snr[hi]["dsrsic"]["rmse_theta0_deg"][1]
            out.append({"name": "D-SR-SIC weak-target DOA RMSE decreases with SNR", "ok": bool(d_hi < d_lo),
                        "ours": [d_lo, d_hi], "paper": [0.15, 0.06]})
            o_lo, o_hi = snr[lo]["joint_omp"]["rmse_theta0_deg"][1], snr[hi]["joint_omp"]["rmse_theta0_deg"][1]
            out.append({"name": "Joint-OMP weak-target DOA RMSE has a flat floor (changes < 30 % over the sweep)",
                        "ok": bool(np.isfinite(o_lo) and abs(o_hi - o_lo) <= 0.3 * max(o_lo, 1e-9)),
                        "ours": [o_lo, o_hi], "paper": "flat"})
            out.append({"name": "D-SR-SIC below Joint-OMP at the highest SNR", "ok": bool(d_hi < o_hi),
                        "ours": [d_hi, o_hi], "paper": None})
        gap = {p["point"]["gap_db"]: p["stats"] for p in payload["points"] if p["point"]["sweep"] == "gap"}
        g = payload["paper"]["gap_stress"]
        for gd, s in sorted(gap.items()):
            if gd in g["gap_db"]:
                i = g["gap_db"].index(gd)
                out.append({"name": f"weak-target success at a {gd:g} dB gap (paper {g['weak_success_pct'][i]:g} %)",
                            "ok": None, "ours": 100 * s["dsrsic"]["success"][1], "paper": g["weak_success_pct"][i]})
        return out

    def figure(self, payload, path):
        fig, axes = figure_axes(3)
        pts = [p for p in payload["points"] if p["point"]["sweep"] == "snr"]
        x = np.array([p["point"]["snr_db"] for p in pts])
        labels = {"dsrsic": "D-SR-SIC", "joint_omp": "Joint-OMP", "joint_spice": "Joint-SPICE"}
        for ax, prm, unit, paper_key, name in ((axes[0], "theta0_deg", "deg", "dsrsic_theta0_rmse_deg", "(a) DOA"),
                                               (axes[1], "v_r", "m/s", "dsrsic_v_r_rmse_ms", "(b) v_r")):
            for key in self.methods:
                ax.semilogy(x, finite([p["stats"][key][f"rmse_{prm}"][1] for p in pts]), "o-", ms=4,
                            label=labels[key])
            pv = payload["paper"][paper_key]
            ax.plot([5.0, 15.0], [pv["at_5db"], pv["at_15db"]], "C0*", ms=11, label="paper: D-SR-SIC")
            label(ax, "SNR of the strong target [dB] (weak target 20 dB below)", f"weak-target RMSE [{unit}]",
                  f"{name} RMSE of the off-grid weak target")
        gpts = [p for p in payload["points"] if p["point"]["sweep"] == "gap"]
        gx = [20.0] + [p["point"]["gap_db"] for p in gpts]
        at10 = [p for p in pts if p["point"]["snr_db"] == 10.0]
        ys = ([100 * at10[0]["stats"]["dsrsic"]["success"][1]] if at10 else [np.nan]) + \
             [100 * p["stats"]["dsrsic"]["success"][1] for p in gpts]
        axes[2].plot(gx, ys, "o-", label="D-SR-SIC (ours)")
        g = payload["paper"]["gap_stress"]
        axes[2].plot(g["gap_db"], g["weak_success_pct"], "k*--", ms=10, label="paper")
        label(axes[2], "strong-to-weak power gap [dB] (strong at 10 dB)", "weak-target success [%]",
              "SIC error propagation: gap stress", ylim=(-3, 103))
        save(fig, path, f"{self.title} ({payload['settings']['trials']} trials/point)")


register(Exp6())


class Table2(Exp6):
    """Table 2: average run time per CPI of each method in the Exp. 6 scenario (strong target at 10 dB)."""

    name = "table2"
    index = 9
    order = 6.5
    #: Run times on one thread each (the paper does not say how many its MATLAB code used).
    methods = {key: (name, opts | {"n_threads": 1}) for key, (name, opts) in METHODS.items()}
    title = "Table 2: average runtime in the off-grid scenario"
    trials = 3
    quick_trials = 1
    spice_trials = 3

    def points(self, quick):
        p = {"sweep": "snr", "snr_db": 10.0, "gap_db": 20.0}
        return [p | QUICK_SPICE] if quick else [p]

    def checks(self, payload):
        t = payload["timing"][0]["times"]
        if "joint_spice" not in t:
            return []
        ratio = t["joint_spice"]["mean_s"] / t["dsrsic"]["mean_s"]
        return [{"name": "Joint-SPICE / D-SR-SIC mean time >= 1000", "ok": bool(ratio >= 1000), "ours": ratio,
                 "paper": payload["paper"]["speedup_vs_joint_spice"]["dsrsic"], "timing": True}]

    def figure(self, payload, path):
        fig, axes = figure_axes(1, width=5.5)
        ax = axes[0]
        t = payload["timing"][0]["times"]
        keys = [k for k in self.methods if k in t]
        ours = [t[k]["mean_s"] for k in keys]
        paper = [payload["paper"]["runtime_s"][k] for k in keys]
        xs = np.arange(len(keys))
        ax.bar(xs - 0.2, ours, 0.4, label="ours (this machine, 1 thread)")
        ax.bar(xs + 0.2, paper, 0.4, label="paper (MATLAB)")
        ax.set_yscale("log")
        ax.set_xticks(xs, [{"dsrsic": "D-SR-SIC", "joint_omp": "Joint-OMP", "joint_spice": "Joint-SPICE"}[k]
                           for k in keys])
        ax.set_ylabel("mean runtime per CPI [s]")
        ax.grid(True, axis="y", which="both", alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, path, self.title)


register(Table2())
