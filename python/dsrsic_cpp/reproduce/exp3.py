"""Experiment 3 (paper Fig. 7): DOA RMSE versus CPI length under a jerk mismatch.

One target (10 deg, omega_e = 0.1 cos 10 deg, v_r = 1500 m/s, a_r = 0) at 15 dB per sensor, random phase,
whose simulated common phase carries a third-order term j_r t^3 / 6 (``Target(j_r=...)``) that the
second-order estimator does not model. T_CPI from 0.1 to 5 ms at fs = 25 MHz (K = T fs). Two sweeps:

* ``paper``: j_r = 8000 m/s^3, the paper's value;
* ``onset``: the jerk at which the paper's mismatch metric (Eq. 10), eps_max(T) = (2 pi / lambda) |j_r| T^3 / 6,
  reaches ``EPS_TOL`` = pi / 4 rad at T = 2 ms, inside the swept range, so that the figure shows where the
  onset really is; its a_r search box is widened to hold the equivalent acceleration j_r T.

Each point also records eps_max(T) and the phase the second-order model cannot absorb: the largest residual
of the least-squares fit of k0 j_r t^3 / 6 by a quadratic in t over the CPI (the fitted v_r, a_r take up the
rest). The estimator: the default estimator on a grid whose v_r step is at most half the Doppler cell
lambda / T of each CPI; the matched CRB: the exact FIM of the jerk-free target at each T.
"""

from __future__ import annotations

import math

import numpy as np

from .. import Grid, Sampling, SearchGrid, Target, crb, scenarios, simulate
from .common import figure_axes, finite, method, save, timed_estimate
from .engine import Experiment, register, sim_seed
from .metrics import matched_errors, rmse

T_MS = (0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0)
SNR_DB = 15.0
JERK_PAPER = 8000.0
EPS_TOL = math.pi / 4
T_ONSET = 2e-3
TARGET = (10.0, 0.1 * math.cos(math.radians(10.0)), 1500.0, 0.0)


def eps_max(jerk: float, T: float, wavelength: float = 0.2) -> float:
    """Eq. 10: worst-case phase mismatch (2 pi / lambda) |j_r| T^3 / 6 [rad]."""
    return 2 * math.pi / wavelength * abs(jerk) * T**3 / 6


def onset_jerk(wavelength: float = 0.2) -> float:
    """The jerk with eps_max(T_ONSET) = EPS_TOL (Eq. 11 solved for j_r)."""
    return 6 * wavelength * EPS_TOL / (2 * math.pi * T_ONSET**3)


def unabsorbed_phase(jerk: float, T: float, fs: float, wavelength: float = 0.2) -> float:
    """Largest residual [rad] of the LS fit of k0 j_r t^3 / 6 by c0 + c1 t + c2 t^2 over the CPI's samples."""
    n = min(int(round(T * fs)), 20001)
    t = np.linspace(0.0, T, n)
    phase = 2 * math.pi / wavelength * jerk * t**3 / 6
    A = np.vander(t / T, 3)
    coef, *_ = np.linalg.lstsq(A, phase, rcond=None)
    return float(np.max(np.abs(phase - A @ coef)))


def v_r_bias(jerk: float, T: float) -> float:
    """The v_r the second-order fit reports for a jerk: the least-squares quadratic of j_r t^3 / 6 over
    [0, T] is j_r (T t^2 / 4 - T^2 t / 10 + T^3 / 120), so v_r(0) moves by -j_r T^2 / 10 [m/s]."""
    return -jerk * T * T / 10.0


def grid_for(T: float, jerk: float) -> SearchGrid:
    g = SearchGrid()
    dv = min(50.0, 0.2 / T / 2)
    n_v = int(math.ceil(16000.0 / dv)) + 1
    a_half = max(100.0, 1.5 * abs(jerk) * T)  # the fitted a_r takes up ~ j_r T / 2 of the jerk
    # a_r step at most lambda / (2 T^2): a quarter-cycle of k0 a t^2 / 2 over the CPI between grid points
    n_a = max(3, 2 * int(math.ceil(a_half / (0.2 / (2 * T * T)))) + 1)
    return SearchGrid(g.theta0_deg, g.omega_e, Grid(-8000.0, 8000.0, n_v), Grid(-a_half, a_half, n_a))


class Exp3(Experiment):
    name = "exp3"
    index = 3
    title = "Exp. 3 (Fig. 7): DOA RMSE vs CPI length under a jerk mismatch"
    trials = 200
    quick_trials = 3
    chunk = 20

    def points(self, quick):
        ts = (0.1, 1.0, 5.0) if quick else T_MS
        return [{"sweep": s, "t_cpi_ms": t, "jerk": j} for s, j in (("paper", JERK_PAPER), ("onset", onset_jerk()))
                for t in ts]

    def trial(self, point, rng, index):
        ula, _ = scenarios.reference_array()
        T = point["t_cpi_ms"] * 1e-3
        sampling = Sampling(25e6, int(round(T * 25e6)))
        amp = scenarios.amplitude_for_snr(SNR_DB, 1.0, float(rng.uniform(0, 2 * np.pi)))
        truth = [Target(*TARGET, amplitude=amp, j_r=point["jerk"])]
        X = simulate(ula, sampling, truth, noise_power=1.0, seed=sim_seed(rng))
        r, dt = timed_estimate(method("dsrsic", ula, sampling, grid_for(T, point["jerk"])), X, 1)
        e = matched_errors(truth, r.targets)[0]
        return {"theta0_deg": e["theta0_deg"], "v_r": e["v_r"], "time_dsrsic": dt}

    def summarize(self, point, records):
        ula, _ = scenarios.reference_array()
        T = point["t_cpi_ms"] * 1e-3
        sampling = Sampling(25e6, int(round(T * 25e6)))
        b = crb(ula, sampling, [Target(*TARGET, amplitude=scenarios.amplitude_for_snr(SNR_DB))], noise_power=1.0)[0]
        return {"rmse_theta0_deg": rmse([r["theta0_deg"] for r in records]),
                "rmse_v_r": rmse([r["v_r"] for r in records]),
                "crb_theta0_deg": float(b.theta0_deg), "crb_v_r": float(b.v_r),
                "eps_max_rad": eps_max(point["jerk"], T),
                "unabsorbed_rad": unabsorbed_phase(point["jerk"], T, 25e6)}

    def checks(self, payload):
        out = []
        for sweep in ("paper", "onset"):
            pts = [p for p in payload["points"] if p["point"]["sweep"] == sweep]
            if len(pts) < 2:
                continue
            ratio = [p["stats"]["rmse_theta0_deg"] / p["stats"]["crb_theta0_deg"] for p in pts]
            out.append({"name": f"{sweep} sweep: RMSE / matched CRB over T = {pts[0]['point']['t_cpi_ms']:g}"
                                f" .. {pts[-1]['point']['t_cpi_ms']:g} ms", "ok": None, "ours": ratio,
                        "paper": "nonmonotonic: minimum near 0.5 ms, growing gap beyond"})
            if sweep == "paper":
                out.append({"name": "Eq. 10 mismatch of j_r = 8000 m/s^3 at the longest CPI [rad]", "ok": None,
                            "ours": pts[-1]["stats"]["eps_max_rad"], "paper": None})
        return out

    def figure(self, payload, path):
        fig, axes = figure_axes(3, height=4.4)
        for ax, sweep in zip(axes[:2], ("paper", "onset")):
            pts = [p for p in payload["points"] if p["point"]["sweep"] == sweep]
            if not pts:
                continue
            t = np.array([p["point"]["t_cpi_ms"] for p in pts])
            ax.loglog(t, finite([p["stats"]["rmse_theta0_deg"] for p in pts]), "o-", label="D-SR-SIC RMSE")
            ax.loglog(t, finite([p["stats"]["crb_theta0_deg"] for p in pts]), "k--", label="matched CRB")
            if sweep == "paper":
                ax.plot([0.1, 0.5], [0.15, 0.07], "r*", ms=11, label="paper: 0.15 at 0.1 ms, 0.07 at 0.5 ms")
            ax.set_xlabel("T_CPI [ms]")
            ax.set_ylabel("theta0 RMSE [deg]")
            ax.grid(True, which="both", alpha=0.3)
            ax2 = ax.twinx()
            ax2.semilogy(t, finite([p["stats"]["eps_max_rad"] for p in pts]), "g:", label="Eq. 10 eps_max [rad]")
            ax2.semilogy(t, finite([p["stats"]["unabsorbed_rad"] for p in pts]), "m:",
                         label="unabsorbed phase [rad]")
            ax2.axhline(EPS_TOL, color="g", lw=0.6)
            ax2.set_ylabel("phase mismatch [rad]")
            h1, l1 = ax.get_legend_handles_labels()
            h2, l2 = ax2.get_legend_handles_labels()
            ax.legend(h1 + h2, l1 + l2, fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
            ax.set_title(f"j_r = {pts[0]['point']['jerk']:.3g} m/s^3 ({sweep})", fontsize=9)
        ax = axes[2]
        for sweep, mk in (("paper", "o"), ("onset", "s")):
            pts = [p for p in payload["points"] if p["point"]["sweep"] == sweep]
            t = np.array([p["point"]["t_cpi_ms"] for p in pts])
            ax.loglog(t, finite([p["stats"]["rmse_v_r"] for p in pts]), mk + "-",
                      label=f"v_r RMSE, j_r = {pts[0]['point']['jerk']:.3g}")
            ax.loglog(t, [abs(v_r_bias(p["point"]["jerk"], p["point"]["t_cpi_ms"] * 1e-3)) for p in pts], "--",
                      color=ax.lines[-1].get_color(), label="|j_r| T^2 / 10 (fit bias)")
        ax.loglog(t, finite([p["stats"]["crb_v_r"] for p in pts]), "k:", label="matched CRB")
        ax.set_xlabel("T_CPI [ms]")
        ax.set_ylabel("v_r RMSE [m/s]")
        ax.set_title("the jerk goes into v_r: bias -j_r T^2 / 10", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
        save(fig, path, f"{self.title}, {SNR_DB:g} dB ({payload['settings']['trials']} trials/point)")


register(Exp3())
