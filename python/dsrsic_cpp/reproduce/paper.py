"""The numbers the paper reports in Section 4, transcribed from its text and tables (Liu et al., Electronics
2026, 15, 1727). Every value carries the sentence or table it comes from, so that ``docs/reproduction.md`` and
each experiment's JSON can put ours beside it. Values read off a figure by the text ("about", "roughly") are
marked ``approx``.
"""

from __future__ import annotations

#: Sec. 4.1 setup shared by every experiment.
SETUP = {
    "fc_hz": 1.5e9, "wavelength_m": 0.2, "n_sensors": 16, "spacing_m": 0.1, "fs_hz": 25e6,
    "t_cpi_s": 1e-3, "n_snapshots": 25000,
    "success_rule": "|dtheta| <= 1 deg and |dv_r| <= 100 m/s",
    "sub_cpi": "K_sub = K / 10 snapshots for MUSIC and CBF in Exps. 2 and 4; full CPI for MUSIC in Exp. 1",
}

PAPER = {
    "exp1": {
        "figure": "Fig. 3",
        "targets": "Table 1",
        "findings": [
            "MUSIC (full-CPI covariance) exhibits peak broadening and subspace leakage",
            "the closely spaced pair (Targets 2 and 3, dtheta = 2 deg) is poorly separated by MUSIC",
            "D-SR-SIC resolves the 2-deg pair and reveals the -15 dB target after SIC",
        ],
        "beam_spacing_deg": 10.0,
    },
    "exp2": {
        "figure": "Figs. 4-6",
        "trials_per_snr": 100,
        "snr_db": [-20.0, 0.0],
        "theta0_rmse_deg_at_m20db": {"value": 0.11, "approx": True,
                                     "text": "at SNR = -20 dB, the proposed method achieves a DOA RMSE of "
                                             "about 0.11 deg across the two targets"},
        "music_over_dsrsic_at_m20db": {"value": 62.0, "approx": True, "text": "about 62x lower than MUSIC"},
        "theta0_rmse_deg_bound_all_snr": {"value": 0.13,
                                          "text": "the RMSE of each target remains below 0.13 deg"},
        "v_r_rmse_ms_bound": {"value": 5.0, "snr_min_db": -12.0,
                              "text": "sub-5 m/s RMSE in this regime (SNR >= -12 dB)"},
        "music_floor": {"text": "MUSIC exhibits a noticeable low-SNR error floor (several degrees)"},
    },
    "exp3": {
        "figure": "Fig. 7",
        "snr_db": 15.0,
        "trials_per_cpi": 200,
        "t_cpi_s": [1e-4, 5e-3],
        "jerk_m_s3": 8000.0,
        "theta0_rmse_deg_at_0p1ms": {"value": 0.15, "approx": True,
                                     "text": "the RMSE drops from about 0.15 deg at T_CPI = 0.1 ms"},
        "theta0_rmse_deg_at_0p5ms": {"value": 0.07, "approx": True, "text": "to around 0.07 deg near 0.5 ms"},
        "findings": ["beyond ~0.5 ms the unmodelled curvature dominates: RMSE increases and the gap to the "
                     "matched-model CRB widens (nonmonotonic curve)"],
        "mismatch_metric": "eps_max(T) = (2 pi / lambda) |j_r| T^3 / 6 (Eq. 10); T_max = (3 lambda eps_tol / "
                           "(pi |j_r|))^(1/3) (Eq. 11), eps_tol not given numerically",
    },
    "exp4": {
        "figure": "Fig. 8a/b",
        "snr_db": 10.0,
        "trials_per_setting": 100,
        "rayleigh_deg": 6.4,
        "resolution_rule": "both DOA errors below min(1 deg, dtheta / 2)",
        "cbf": {"text": "CBF remains near 0 % up to about 6 deg and requires dtheta ~ 8 deg to reach 100 %",
                "zero_until_deg": 6.0, "full_from_deg": 8.0},
        "music": {"text": "MUSIC improves once dtheta exceeds roughly 3 deg and reaches 100 % at dtheta ~ 4 deg",
                  "rises_from_deg": 3.0, "full_from_deg": 4.0},
        "dsrsic": {"text": "D-SR-SIC achieves 100 % resolution down to dtheta = 0.5 deg", "full_from_deg": 0.5},
        "fig8b": {"dtheta_deg": 3.0, "full_from_dv_ms": 100.0, "approx": True,
                  "text": "transitions sharply to 100 % once dv_r reaches about 100 m/s"},
    },
    "exp5": {
        "figure": "Fig. 9",
        "slopes": {"direct4d": 4.0, "decomposed": 2.0},
        "at_ng10_s": {"direct4d": 45.0, "decomposed": 0.35, "approx": True,
                      "text": "At N_g = 10, the direct 4-D search takes about 45 s, D-SR-SIC about 0.35 s"},
        "ng_max": {"direct4d": 12, "decomposed": 200},
    },
    "exp6": {
        "figure": "Fig. 10",
        "snr_db": [5.0, 15.0],
        "coarse_grid": {"dtheta_deg": 2.0, "dv_r_ms": 400.0},
        "dsrsic_theta0_rmse_deg": {"at_5db": 0.15, "at_15db": 0.06, "approx": True},
        "dsrsic_v_r_rmse_ms": {"at_5db": 5.0, "at_15db": 1.5, "approx": True},
        "joint_omp": {"text": "nearly flat RMSE curves versus SNR in both DOA and v_r (off-grid error floor)"},
        "joint_spice": {"text": "DOA errors on the order of 10 deg and v_r errors on the order of 10^3 m/s"},
        "gap_stress": {
            "snr_db": 10.0,
            "gap_db": [20.0, 30.0, 40.0],
            "weak_theta0_rmse_deg": [0.15, 7.07, 11.29],
            "weak_v_r_rmse_ms": [4.2, 899.0, 1514.0],
            "weak_success_pct": [100.0, 68.0, 2.0],
        },
    },
    "table2": {
        "table": "Table 2",
        "runtime_s": {"dsrsic": 0.0065, "joint_omp": 0.0006, "joint_spice": 32.0224},
        "speedup_vs_joint_spice": {"dsrsic": 4.92e3, "joint_omp": 5.33e4, "joint_spice": 1.0},
    },
    "exp7": {
        "table": "Table 3",
        "snr_db": -30.0,
        "theta0_range_deg": [-60.0, 60.0],
        "v_r_ms": 3000.0,
        # (mean %, worst %, coverage %) for v_r success and DOA success
        "broadside": {"v_r": (9.3, 2.5, 0.0), "doa": (9.9, 1.5, 0.0)},
        "beams_20deg": {"v_r": (55.0, 7.0, 50.0), "doa": (46.6, 5.5, 50.0), "n_beams": 7,
                        "worst_gain": 0.10},
        "beams_10deg": {"v_r": (82.4, 24.5, 83.3), "doa": (69.0, 19.0, 75.0), "n_beams": 13,
                        "worst_gain": 0.38},
        "runtime_ms": {"broadside": 0.261, "beams_20deg": 0.452, "beams_10deg": 0.450},
    },
}
PAPER["table3"] = PAPER["exp7"]
