"""Experiment 2 (paper Figs. 4-6): RMSE of theta0, omega_e and v_r versus SNR for two closely spaced dynamic
targets, D-SR-SIC against MUSIC on a K/10 sub-CPI, with the CRB.

Targets (SPEC ``exp2``): 10 and 8 deg, omega_0 = 0.1 and 0.15 rad/s (omega_e = omega_0 cos theta0), v_r = 1500
and 4500 m/s, a_r = 0, both at the swept per-sensor SNR, moved off-grid in every trial (theta0 +- 0.25 deg,
v_r +- 25 m/s, random phases). D-SR-SIC: the default estimator with the broadside sum (the paper does not use
beams in Exp. 2), n_targets = 2. MUSIC: sample covariance of the first K/10 snapshots, 2 peaks. CRB: exact FIM
of the nominal targets, all four parameters unknown and with omega_e, a_r known.
"""

from __future__ import annotations

import numpy as np

from .. import crb, scenarios, simulate
from .common import ERR_PARAMS, error_stats, errors_record, figure_axes, finite, method, save, timed_estimate
from .engine import Experiment, register, sim_seed

METHODS = {"dsrsic": ("dsrsic", {}), "music_sub": ("music", {"sub_cpi": 10})}


class Exp2(Experiment):
    name = "exp2"
    index = 2
    title = "Exp. 2 (Figs. 4-6): RMSE vs SNR, two close dynamic targets"
    trials = 100
    quick_trials = 4

    def points(self, quick):
        snrs = [-20.0, -10.0, 0.0] if quick else [float(s) for s in range(-20, 1, 2)]
        return [{"snr_db": s} for s in snrs]

    def trial(self, point, rng, index):
        ula, sampling = scenarios.reference_array()
        truth = scenarios.exp2(point["snr_db"], rng=rng, offgrid=True)
        X = simulate(ula, sampling, truth, noise_power=1.0, seed=sim_seed(rng))
        rec = {}
        for key, (name, opts) in METHODS.items():
            r, dt = timed_estimate(method(name, ula, sampling, None, **opts), X, 2)
            rec[key] = errors_record(truth, r.targets)
            rec["time_" + key] = dt
        return rec

    def summarize(self, point, records):
        ula, sampling = scenarios.reference_array()
        stats = {key: error_stats(records, key, 2) for key in METHODS}
        nominal = scenarios.exp2(point["snr_db"])
        for label, known in (("crb", ()), ("crb_known_omega_a", ("omega_e", "a_r"))):
            b = crb(ula, sampling, nominal, noise_power=1.0, known=known)
            stats[label] = {f"std_{p}": [float(getattr(bi, p)) for bi in b] for p in ERR_PARAMS}
        return stats

    def checks(self, payload):
        pts = {p["point"]["snr_db"]: p["stats"] for p in payload["points"]}
        paper = payload["paper"]
        out = []
        if -20.0 in pts:
            ours = float(np.mean(pts[-20.0]["dsrsic"]["rmse_theta0_deg"]))
            ref = paper["theta0_rmse_deg_at_m20db"]["value"]
            out.append({"name": "theta0 RMSE at -20 dB (mean of the two targets) <= the paper's 0.11 deg",
                        "ok": bool(ours <= ref), "ours": ours, "paper": ref})
            music = float(np.nanmean(pts[-20.0]["music_sub"]["rmse_theta0_deg"]))
            out.append({"name": "MUSIC (K/10 sub-CPI) / D-SR-SIC theta0 RMSE at -20 dB", "ok": None,
                        "ours": music / ours if ours > 0 else None, "paper": paper["music_over_dsrsic_at_m20db"]["value"]})
        worst = max(max(s["dsrsic"]["rmse_theta0_deg"]) for s in pts.values())
        bound = paper["theta0_rmse_deg_bound_all_snr"]["value"]
        out.append({"name": "every target's theta0 RMSE below 0.13 deg at every SNR", "ok": bool(worst < bound),
                    "ours": worst, "paper": bound})
        hi = [s["dsrsic"]["rmse_v_r"] for snr, s in pts.items() if snr >= paper["v_r_rmse_ms_bound"]["snr_min_db"]]
        if hi:
            w = max(max(v) for v in hi)
            out.append({"name": "v_r RMSE below 5 m/s for SNR >= -12 dB", "ok": bool(w < 5.0), "ours": w,
                        "paper": 5.0})
        return out

    def figure(self, payload, path):
        snr = np.array([p["point"]["snr_db"] for p in payload["points"]])
        fig, axes = figure_axes(3)
        units = {"theta0_deg": "deg", "omega_e": "1/s", "v_r": "m/s"}
        labels = {"theta0_deg": "DOA theta0 (Fig. 4)", "omega_e": "drift omega_e (Fig. 5)", "v_r": "v_r (Fig. 6)"}
        for ax, p in zip(axes, ERR_PARAMS):
            for i, (mk, tgt) in enumerate((("o", "target 1 (10 deg)"), ("s", "target 2 (8 deg)"))):
                y = finite([pt["stats"]["dsrsic"][f"rmse_{p}"][i] for pt in payload["points"]])
                ax.semilogy(snr, y, mk + "-", label=f"D-SR-SIC {tgt}")
                if p == "theta0_deg":
                    m = finite([pt["stats"]["music_sub"][f"rmse_{p}"][i] for pt in payload["points"]])
                    ax.semilogy(snr, m, mk + ":", color="gray", label=f"MUSIC K/10 {tgt}")
            # the two targets' bounds agree within a few % (same SNR, 2 deg apart): target 1's is drawn
            c = finite([pt["stats"]["crb"][f"std_{p}"][0] for pt in payload["points"]])
            ax.semilogy(snr, c, "k--", label="CRB, all 4 parameters unknown")
            if p != "omega_e":
                c = finite([pt["stats"]["crb_known_omega_a"][f"std_{p}"][0] for pt in payload["points"]])
                ax.semilogy(snr, c, "k:", label="CRB, omega_e and a_r known")
            if p == "theta0_deg":
                ax.plot([-20.0], [payload["paper"]["theta0_rmse_deg_at_m20db"]["value"]], "r*", ms=12,
                        label="paper: 0.11 deg at -20 dB")
            if p == "v_r":
                ax.axhline(5.0, color="r", lw=0.8, ls="-.", label="paper: < 5 m/s (SNR >= -12 dB)")
            ax.set_xlabel("per-sensor SNR [dB]")
            ax.set_ylabel(f"RMSE [{units[p]}]")
            ax.set_title(labels[p], fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=6)
        save(fig, path, f"{self.title} ({payload['settings']['trials']} trials/point)")


register(Exp2())
