"""Figures (matplotlib, the ``[plot]`` extra, imported inside each function; safe with the Agg backend).

* :func:`radial_map` -- the Step-1 radial map of a CPI (beam x v_r, maximum over a_r) from :func:`diagnose`;
* :func:`spatial_spectra` -- the compensated spatial spectrum of each extracted target (paper Fig. 3b style);
* :func:`estimates_vs_truth` -- estimated vs true (theta0, v_r) of one CPI, with CRB error bars;
* :func:`stream_tracks` -- theta0 and v_r against time over a stream of CPIs (optionally with the truth).

Each returns the matplotlib ``Figure``; with ``path`` it is also saved (PNG at ``dpi``) and closed.
"""

from __future__ import annotations

import numpy as np

__all__ = ["radial_map", "spatial_spectra", "estimates_vs_truth", "stream_tracks"]


def _pyplot():
    """pyplot with whatever backend is selected (matplotlib falls back to Agg without a display)."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError(f"plots need matplotlib: pip install 'dsrsic[plot]' ({e})") from None
    return plt


def _finish(fig, path, dpi):
    if path is not None:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
        import matplotlib.pyplot as plt

        plt.close(fig)
    return fig


def _db(x, ref):
    return 10.0 * np.log10(np.maximum(x, 1e-300) / ref)


def radial_map(diag, *, path=None, dpi=110, title=None):
    """Step-1 map P1 (Eq. 26) of ``diag`` (:class:`Diagnostics`): beam angle [deg] vs v_r [m/s], maximum over
    a_r, in dB above the map's noise level; the extracted targets' v_r are marked."""
    plt = _pyplot()
    P = diag.radial_map.max(axis=1)  # (N_b, N_v)
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    v, b = diag.v_r, diag.beam_angles_deg
    dv = (v[1] - v[0]) / 2 if v.size > 1 else 1.0
    db = (b[1] - b[0]) / 2 if b.size > 1 else 1.0
    im = ax.imshow(_db(P, diag.noise_level), origin="lower", aspect="auto", cmap="viridis",
                   extent=(v[0] - dv, v[-1] + dv, b[0] - db, b[-1] + db), vmin=0.0)
    fig.colorbar(im, ax=ax, label="P1 / noise level [dB]")
    for i, t in enumerate(diag.targets):
        ax.axvline(t.v_r, color="w", lw=0.6, ls=":")
        ax.annotate(f"#{i + 1}", (t.v_r, b[-1] + db), color="w", fontsize=8, ha="center", va="top")
    ax.set_xlabel("v_r [m/s]")
    ax.set_ylabel("beam angle [deg]")
    ax.set_title(title or f"Step-1 radial map (max over a_r, D = {diag.decimation})")
    return _finish(fig, path, dpi)


def spatial_spectra(diag, *, truth=None, path=None, dpi=110, title=None):
    """Compensated spatial spectra P2_p(theta) (Eqs. 27, 29) of the extracted targets, each in dB relative to
    its own peak, with the estimated theta0 (dashed) and, if given, the true theta0 (``truth``: Targets)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for p, (P2, t) in enumerate(zip(diag.spatial_spectra, diag.targets)):
        c = colors[p % len(colors)]
        ax.plot(diag.theta_deg, _db(P2, P2.max()), color=c, lw=1.0,
                label=f"#{p + 1}: theta0 = {t.theta0_deg:.2f} deg, v_r = {t.v_r:.0f} m/s")
        ax.axvline(t.theta0_deg, color=c, lw=0.8, ls="--")
    for t in truth or []:
        ax.axvline(t.theta0_deg, color="k", lw=0.6, ls=":")
    if truth:
        ax.plot([], [], color="k", lw=0.6, ls=":", label="true theta0")
    ax.set_ylim(-40, 2)
    ax.set_xlabel("theta [deg]")
    ax.set_ylabel("P2 / peak [dB]")
    ax.set_title(title or "Compensated spatial spectrum per extracted target")
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(alpha=0.3)
    return _finish(fig, path, dpi)


def estimates_vs_truth(result, truth, *, path=None, dpi=110, title=None):
    """Estimated (circles, 2-sigma CRB bars) and true (crosses) targets of one CPI in the (v_r, theta0) plane.

    ``result``: a Result (or a list of TargetEstimate); ``truth``: a list of Target (same convention)."""
    plt = _pyplot()
    targets = getattr(result, "targets", result)
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    ax.scatter([t.v_r for t in truth], [t.theta0_deg for t in truth], marker="x", s=60, color="k",
               label="truth", zorder=3)
    ax.errorbar([e.v_r for e in targets], [e.theta0_deg for e in targets],
                xerr=[2 * e.crb.v_r for e in targets], yerr=[2 * e.crb.theta0_deg for e in targets],
                fmt="o", mfc="none", color="C3", label="estimate (2 sigma CRB)", zorder=2)
    ax.set_xlabel("v_r [m/s]")
    ax.set_ylabel("theta0 [deg]")
    ax.set_title(title or "Estimates vs truth")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _finish(fig, path, dpi)


def _column(rows, key):
    return np.array([r[key] for r in rows], dtype=np.float64)


def stream_tracks(rows, *, truth=None, path=None, dpi=110, title=None):
    """theta0 [deg] and v_r [m/s] of every (CPI, target) against the CPI start time [s].

    ``rows``: dicts with ``t_start_s``, ``theta0_deg``, ``v_r`` (the rows of ``dsrsic estimate``), or
    ``(t_start, Result)`` pairs from :func:`dsrsic_cpp.stream.stream`. ``truth``: optional list of
    ``(t_start, [Target, ...])`` drawn as black plus signs (estimates: red circles)."""
    plt = _pyplot()
    rows = list(rows)
    if rows and isinstance(rows[0], tuple):
        rows = [{"t_start_s": t, "theta0_deg": e.theta0_deg, "v_r": e.v_r} for t, r in rows for e in r.targets]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.0, 4.8), sharex=True)
    if rows:
        t = _column(rows, "t_start_s") * 1e3
        a1.plot(t, _column(rows, "theta0_deg"), "o", ms=6, mfc="none", color="C3", label="estimate")
        a2.plot(t, _column(rows, "v_r"), "o", ms=6, mfc="none", color="C3", label="estimate")
    if truth:
        tt = np.array([ts for ts, tg in truth for _ in tg]) * 1e3
        a1.plot(tt, [x.theta0_deg for _, tg in truth for x in tg], "+", ms=5, color="k", label="truth")
        a2.plot(tt, [x.v_r for _, tg in truth for x in tg], "+", ms=5, color="k", label="truth")
    a1.set_ylabel("theta0 [deg]")
    a2.set_ylabel("v_r [m/s]")
    a2.set_xlabel("CPI start [ms]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.legend(fontsize=8, loc="best")
    a1.set_title(title or "Stream: estimates per CPI")
    return _finish(fig, path, dpi)
