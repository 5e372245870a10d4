"""Experiment 4 (paper Fig. 8): conditional super-resolution — resolution probability versus DOA separation
(a) and versus v_r separation at dtheta = 3 deg (b).

Two equal-power targets at 10 dB per sensor, theta0 = 10 -+ dtheta/2 deg, v_r = 2500 -+ dv_r/2 m/s,
omega_e = a_r = 0, random phases, the pair centre moved off-grid in every trial (U(+-0.25) deg, U(+-25) m/s;
the separations stay exact). (a) dtheta in 0.5 ... 10 deg at dv_r = 1000 m/s (radial-motion diversity well
above the Doppler cell lambda / T = 200 m/s); (b) dtheta = 3 deg, dv_r in 0 ... 400 m/s. Methods: D-SR-SIC
(default estimator, 10-deg beams as in Exp. 1, n_targets = 2), CBF and MUSIC on the first K/10 snapshots
(the paper's fairness setting), and D-SR-SIC as the paper wrote it (``profile="paper"``: no backfitting, no
joint refinement — the SIC of Algorithm 1 with its optional local refinement). A trial resolves the pair when both matched DOA errors are below
min(1 deg, dtheta / 2) (the paper's rule).
"""

from __future__ import annotations

import numpy as np

from .. import Target, scenarios, simulate
from .common import figure_axes, finite, method, save, timed_estimate
from .engine import Experiment, register, sim_seed
from .metrics import matched_errors

METHODS = {"dsrsic": ("dsrsic", {"beam_spacing_deg": 10.0}),
           "dsrsic_paper": ("dsrsic", {"beam_spacing_deg": 10.0, "profile": "paper"}),
           "cbf_sub": ("cbf", {"sub_cpi": 10}), "music_sub": ("music", {"sub_cpi": 10})}
DTHETA_A = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0)
DV_A = 1000.0
DV_B = (0.0, 25.0, 50.0, 100.0, 150.0, 200.0, 400.0)
SNR_DB = 10.0


def pair(dtheta: float, dv: float, rng: np.random.Generator) -> list[Target]:
    c_th = 10.0 + float(rng.uniform(-0.25, 0.25))
    c_v = 2500.0 + float(rng.uniform(-25.0, 25.0))
    return [Target(c_th - s * dtheta / 2, 0.0, c_v - s * dv / 2, 0.0,
                   scenarios.amplitude_for_snr(SNR_DB, 1.0, float(rng.uniform(0, 2 * np.pi))))
            for s in (1.0, -1.0)]


class Exp4(Experiment):
    name = "exp4"
    index = 4
    title = "Exp. 4 (Fig. 8): resolution probability vs separation"
    trials = 100
    quick_trials = 3

    def points(self, quick):
        a = (0.5, 3.0, 8.0) if quick else DTHETA_A
        b = (0.0, 100.0) if quick else DV_B
        return ([{"sweep": "a", "dtheta_deg": d, "dv_r": DV_A} for d in a]
                + [{"sweep": "b", "dtheta_deg": 3.0, "dv_r": v} for v in b])

    def trial(self, point, rng, index):
        ula, sampling = scenarios.reference_array()
        truth = pair(point["dtheta_deg"], point["dv_r"], rng)
        X = simulate(ula, sampling, truth, noise_power=1.0, seed=sim_seed(rng))
        tol = min(1.0, point["dtheta_deg"] / 2)
        rec = {}
        for key, (name, opts) in METHODS.items():
            r, dt = timed_estimate(method(name, ula, sampling, None, **opts), X, 2)
            errs = matched_errors(truth, r.targets)
            dth = [abs(e["theta0_deg"]) for e in errs]
            rec[key] = {"resolved": bool(all(np.isfinite(dth)) and max(dth) < tol), "dtheta_err": dth}
            rec["time_" + key] = dt
        return rec

    def summarize(self, point, records):
        return {key: {"p_resolved": float(np.mean([r[key]["resolved"] for r in records]))} for key in METHODS}

    def checks(self, payload):
        a = {p["point"]["dtheta_deg"]: p["stats"] for p in payload["points"] if p["point"]["sweep"] == "a"}
        out = []
        below6 = [s["cbf_sub"]["p_resolved"] for d, s in a.items() if d < 6.0]
        if below6:
            out.append({"name": "CBF (K/10) ~0 % below 6 deg", "ok": bool(max(below6) <= 0.1),
                        "ours": max(below6), "paper": 0.0})
        if 0.5 in a:
            full = min(s["dsrsic"]["p_resolved"] for s in a.values())
            out.append({"name": "D-SR-SIC 100 % from 0.5 deg", "ok": bool(full >= 1.0), "ours": full, "paper": 1.0})
        at4 = [s["music_sub"]["p_resolved"] for d, s in a.items() if d >= 4.0]
        if at4:
            out.append({"name": "MUSIC (K/10) 100 % by ~4 deg", "ok": bool(min(at4) >= 0.95), "ours": min(at4),
                        "paper": 1.0})
        b = {p["point"]["dv_r"]: p["stats"] for p in payload["points"] if p["point"]["sweep"] == "b"}
        if 0.0 in b:
            out.append({"name": "Fig. 8b: resolution at dv_r = 0 (the paper's D-SR-SIC collapses there)", "ok": None,
                        "ours": {k: b[0.0][k]["p_resolved"] for k in b[0.0]}, "paper": "collapse"})
        for key in ("dsrsic", "dsrsic_paper"):
            hi = [s[key]["p_resolved"] for v, s in b.items() if v >= 100.0]
            if hi:
                out.append({"name": f"Fig. 8b: {key} 100 % once dv_r >= ~100 m/s (dtheta = 3 deg)",
                            "ok": bool(min(hi) >= 0.95), "ours": min(hi), "paper": 1.0})
        return out

    def figure(self, payload, path):
        fig, axes = figure_axes(2)
        labels = {"dsrsic": "D-SR-SIC (default, 10-deg beams)", "dsrsic_paper": "D-SR-SIC, profile='paper'",
                  "cbf_sub": "CBF, K/10 sub-CPI", "music_sub": "MUSIC, K/10 sub-CPI"}
        for ax, sweep, xkey, xlabel in ((axes[0], "a", "dtheta_deg", "DOA separation dtheta [deg]"),
                                        (axes[1], "b", "dv_r", "v_r separation dv_r [m/s] (dtheta = 3 deg)")):
            pts = [p for p in payload["points"] if p["point"]["sweep"] == sweep]
            x = np.array([p["point"][xkey] for p in pts])
            for key in METHODS:
                ax.plot(x, 100 * finite([p["stats"][key]["p_resolved"] for p in pts]), "o-", ms=4, label=labels[key])
            ax.set_xlabel(xlabel)
            ax.set_ylabel("resolution probability [%]")
            ax.set_ylim(-3, 103)
            ax.grid(alpha=0.3)
        paper = payload["paper"]
        axes[0].axvline(paper["rayleigh_deg"], color="k", ls=":", lw=1, label="Rayleigh proxy 6.4 deg")
        axes[0].plot([paper["cbf"]["zero_until_deg"], paper["cbf"]["full_from_deg"]], [0, 100], "C2*", ms=10,
                     label="paper: CBF 0 % to 6 deg, 100 % at 8 deg")
        axes[0].plot([paper["music"]["rises_from_deg"], paper["music"]["full_from_deg"]], [0, 100], "C3*", ms=10,
                     label="paper: MUSIC rises at 3, 100 % at 4 deg")
        axes[0].plot([paper["dsrsic"]["full_from_deg"]], [100], "C0*", ms=10, label="paper: D-SR-SIC 100 % from 0.5")
        axes[0].set_title(f"(a) dv_r = {DV_A:g} m/s, {SNR_DB:g} dB", fontsize=9)
        axes[1].plot([paper["fig8b"]["full_from_dv_ms"]], [100], "C0*", ms=10, label="paper: 100 % from ~100 m/s")
        axes[1].set_title(f"(b) dtheta = 3 deg, {SNR_DB:g} dB", fontsize=9)
        for ax in axes:
            ax.legend(fontsize=6)
        save(fig, path, f"{self.title} ({payload['settings']['trials']} trials/point)")


register(Exp4())
