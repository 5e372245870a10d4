"""The paper-literal oracle ``dsrsic_cpp.reference.literal`` (Eqs. 20-31, Algorithm 1 with fixed P).

It must recover planted noise-free on-grid targets exactly, lay out its beams by Eq. 20 and by the fixed
Eqs. 21-22 rule, find the same grid peaks as the compiled estimator at its exact (paper) settings on noisy
CPIs, agree with the compiled refinement within 0.05 CRB, and refuse bad options and inputs by name.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import random_targets, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp.reference import literal


def paper_kwargs() -> dict:
    """The compiled estimator's paper profile (Algorithm 1 as written), refinement off."""
    return dict(profile="paper", refine=False)


def dirichlet(M: int, d: float, lam: float, theta_a_deg, theta_b_deg) -> np.ndarray:
    """|a(theta_a)^H a(theta_b)| / M by the closed form |sin(M x/2) / (M sin(x/2))|, x = k0 d (sin a - sin b)."""
    x = 2 * np.pi / lam * d * (np.sin(np.radians(theta_a_deg)) - np.sin(np.radians(theta_b_deg)))
    with np.errstate(invalid="ignore", divide="ignore"):
        g = np.abs(np.sin(M * x / 2) / (M * np.sin(x / 2)))
    return np.where(np.abs(np.sin(x / 2)) < 1e-12, 1.0, g)


# --- planted targets -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("n_targets", [1, 2, 3])
def test_planted_noise_free_on_grid_targets_are_recovered_exactly(seed, n_targets):
    rng = np.random.default_rng(seed)
    # a 0.1 s CPI resolves all four grids (a 1 ms one cannot tell the omega_e and a_r points apart)
    ula, sampling = small_setup(M=8, K=4000, fs=4e4)
    grid = ds.SearchGrid(ds.Grid(-60.0, 60.0, 61), ds.Grid(-0.5, 0.5, 3), ds.Grid(-2000.0, 2000.0, 41),
                         ds.Grid(-100.0, 100.0, 3))
    truth = random_targets(rng, n_targets, grid, on_grid=True)
    X = ds.simulate(ula, sampling, truth, noise_power=0.0)
    res = literal.Estimator(ula, sampling, grid, beam_spacing_deg=10.0, refine=False).estimate(X, n_targets)
    axes = [np.asarray(g.points()) for g in (grid.theta0_deg, grid.omega_e, grid.v_r, grid.a_r)]
    got = sorted((t.grid_index for t in res.targets), key=lambda i: i[2])
    want = sorted((tuple(int(np.argmin(np.abs(ax - getattr(t, p)))) for ax, p in
                         zip(axes, ("theta0_deg", "omega_e", "v_r", "a_r"))) for t in truth), key=lambda i: i[2])
    assert got == want
    for t in res.targets:  # the reported parameters are the grid points of the indices
        np.testing.assert_array_equal([t.theta0_deg, t.omega_e, t.v_r, t.a_r],
                                      [ax[i] for ax, i in zip(axes, t.grid_index)])
    if n_targets == 1:  # one atom: Eq. 30 gives its amplitude and Eq. 31 leaves nothing
        np.testing.assert_allclose(res.targets[0].amplitude, truth[0].amplitude, rtol=1e-10)
        assert res.residual_energy <= 1e-20 * res.input_energy


@pytest.mark.parametrize("seed", [3, 4])
def test_refinement_of_a_noise_free_off_grid_target_reaches_the_truth(seed):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = random_targets(rng, 1, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=0.0)
    res = literal.Estimator(ula, sampling, grid, beam_spacing_deg=10.0).estimate(X, 1)
    t, tr = res.targets[0], truth[0]
    assert t.refine_status == "converged" and res.status == "converged"
    # noise-free: the maximum of the single-target cost is the truth (tolerances ~1e-4 curvature widths)
    np.testing.assert_allclose(t.theta0_deg, tr.theta0_deg, rtol=0, atol=1e-4)
    np.testing.assert_allclose(t.v_r, tr.v_r, rtol=0, atol=1e-2)
    np.testing.assert_allclose(t.amplitude, tr.amplitude, rtol=1e-3)


# --- beams (Eqs. 20-22) --------------------------------------------------------------------------------------


@pytest.mark.parametrize("lo, hi, spacing", [(-60.0, 60.0, 10.0), (-60.0, 60.0, 7.0), (-90.0, 90.0, 10.0),
                                             (5.0, 12.0, 3.0), (-20.0, 20.0, 100.0), (30.0, 30.0, 5.0)])
def test_beams_of_eq20(lo, hi, spacing):
    ula, sampling = small_setup()
    n_th = 1 if lo == hi else 13
    grid = ds.SearchGrid(ds.Grid(lo, hi, n_th), ds.Grid(0.0, 0.0, 1), ds.Grid(-1000.0, 1000.0, 11),
                         ds.Grid(0.0, 0.0, 1))
    est = literal.Estimator(ula, sampling, grid, beam_spacing_deg=spacing)
    if lo == hi:
        want = [lo]
    else:
        n_b = math.ceil((hi - lo) / spacing) + 1
        want = [lo + b * (hi - lo) / (n_b - 1) for b in range(n_b)]
    np.testing.assert_allclose(est.beam_angles_deg, want, rtol=0, atol=1e-12)
    assert literal.Estimator(ula, sampling, grid).beam_angles_deg is None  # Eq. 23, the broadside sum
    if lo == hi:  # a point FOV: one beam there for "auto" too
        np.testing.assert_array_equal(literal.Estimator(ula, sampling, grid, beam_spacing_deg="auto"
                                                        ).beam_angles_deg, [lo])


@pytest.mark.parametrize("M, gain, lo, hi", [(4, 0.5, -60.0, 60.0), (8, 0.3, -60.0, 60.0), (8, 0.7, 0.0, 20.0),
                                             (16, 0.5, -90.0, 90.0), (16, 0.7, -60.0, 60.0),
                                             (16, 0.9, -10.0, 30.0), (1, 0.9, -60.0, 60.0)])
def test_auto_beams_are_the_fewest_meeting_the_gain(M, gain, lo, hi):
    ula, sampling = ds.ULA(M, 0.1, 0.2), ds.Sampling(2e6, 200)
    grid = ds.SearchGrid(ds.Grid(lo, hi, 5), ds.Grid(0.0, 0.0, 1), ds.Grid(-1000.0, 1000.0, 11),
                         ds.Grid(0.0, 0.0, 1))
    beams = literal.Estimator(ula, sampling, grid, beam_spacing_deg="auto", min_beam_gain=gain).beam_angles_deg
    n_b = beams.size
    assert n_b >= 2
    np.testing.assert_allclose(beams, lo + np.arange(n_b) * (hi - lo) / (n_b - 1), rtol=0, atol=1e-12)
    F = lo + (hi - lo) * np.arange(math.ceil((hi - lo) / 0.01) + 1) / math.ceil((hi - lo) / 0.01)

    def worst(n):  # eta_min by the closed-form array factor, independently of the module
        b = lo + np.arange(n) * (hi - lo) / (n - 1)
        return float(np.min(np.max(dirichlet(M, 0.1, 0.2, b[:, None], F[None, :]), axis=0)))

    assert worst(n_b) >= gain
    if n_b > 2:
        assert worst(n_b - 1) < gain  # minimal: one beam fewer misses the requirement somewhere in F
    np.testing.assert_allclose(literal.eta_min(M, 0.1, 0.2, beams, lo, hi), worst(n_b), rtol=1e-9)


# --- against the compiled estimator --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [10, 11])
@pytest.mark.parametrize("n_targets", [1, 2, 3])
@pytest.mark.parametrize("beam_spacing_deg", [None, 15.0])
def test_grid_peaks_equal_the_compiled_paper_path(seed, n_targets, beam_spacing_deg):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = random_targets(rng, n_targets, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
    got = literal.Estimator(ula, sampling, grid, beam_spacing_deg=beam_spacing_deg, refine=False
                            ).estimate(X, n_targets)
    want = ds.Estimator(ula, sampling, grid, beam_spacing_deg=beam_spacing_deg, **paper_kwargs()
                        ).estimate(X, n_targets)
    assert [t.grid_index for t in got.targets] == [t.grid_index for t in want.targets]
    assert [t.beam_theta_deg for t in got.targets] == pytest.approx([t.beam_theta_deg for t in want.targets],
                                                                    abs=1e-12)
    for g, w in zip(got.targets, want.targets):  # same atoms: same LS amplitudes and residuals (rounding)
        np.testing.assert_allclose(g.amplitude, w.amplitude, rtol=1e-9)
        np.testing.assert_allclose([g.peak, g.residual_energy], [w.peak, w.residual_energy], rtol=1e-9)
    np.testing.assert_allclose(got.residual_energy, want.residual_energy, rtol=1e-9)


@pytest.mark.parametrize("seed", [20, 21])
@pytest.mark.parametrize("n_targets", [1, 2, 3])
def test_refined_estimates_agree_with_the_compiled_exact_path_within_5_percent_of_the_crb(seed, n_targets):
    rng = np.random.default_rng(seed)
    ula, sampling = small_setup()
    # v_r step 100 m/s, half the Doppler cell lambda/T (small_grid's 400 m/s can leave the coarse peak a
    # whole cell off, where a local search from the grid point and one from the interpolated point differ)
    grid = small_grid(n_v=161)
    truth = random_targets(rng, n_targets, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=seed)
    got = literal.Estimator(ula, sampling, grid, beam_spacing_deg=15.0).estimate(X, n_targets)
    want = ds.Estimator(ula, sampling, grid, beam_spacing_deg=15.0, **(paper_kwargs() | {"refine": True})
                        ).estimate(X, n_targets)
    assert [t.grid_index for t in got.targets] == [t.grid_index for t in want.targets]
    at = [ds.Target(w.theta0_deg, w.omega_e, w.v_r, w.a_r, w.amplitude) for w in want.targets]
    bound = ds.crb(ula, sampling, at, noise_power=1.0)  # all four unknown, at the compiled estimates
    for g, w, b in zip(got.targets, want.targets, bound):
        assert abs(g.theta0_deg - w.theta0_deg) <= 0.05 * b.theta0_deg
        assert abs(g.v_r - w.v_r) <= 0.05 * b.v_r
        assert g.refine_status == "converged"


# --- result fields and refusals ------------------------------------------------------------------------------


def test_fields_the_oracle_does_not_compute_are_nan():
    ula, sampling = small_setup(M=4, K=400)
    grid = small_grid(n_theta=13, n_v=11)
    X = ds.simulate(ula, sampling, [ds.Target(10.0, 0.0, 800.0, 0.0, 3.0)], noise_power=1.0, seed=1)
    res = literal.Estimator(ula, sampling, grid, refine=False).estimate(X, 1)
    t = res.targets[0]
    assert (res.decimation, res.automatic_count, res.status, t.refine_status) == (1, False, "not_refined",
                                                                                  "not_refined")
    for x in (t.detection_statistic, t.crb.theta0_deg, t.crb.omega_e, t.crb.v_r, t.crb.a_r, res.noise_power,
              res.threshold):
        assert math.isnan(x)
    assert t.beam_theta_deg == 0.0
    np.testing.assert_allclose(res.input_energy, np.vdot(X, X).real, rtol=1e-12)
    assert literal.Estimator(ula, sampling, grid).estimate(X, 0).targets == []


def test_the_oracle_imports_nothing_of_the_engineered_path():
    tree = ast.parse(Path(literal.__file__).read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            names.add(node.module or "")
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    assert not any("engineered" in n or "_core" in n or "_reference_frame" in n for n in names), names


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"decimation": 1}, TypeError, "the literal oracle has no option 'decimation'"),
    ({"backfit_cycles": 0}, TypeError, "no option 'backfit_cycles'"),
    ({"beam_spacing_deg": -1.0}, ValueError, "beam_spacing_deg"),
    ({"beam_spacing_deg": float("nan")}, ValueError, "beam_spacing_deg"),
    ({"beam_spacing_deg": "wide"}, ValueError, "beam_spacing_deg"),
    ({"beam_spacing_deg": True}, TypeError, "beam_spacing_deg"),
    ({"min_beam_gain": 0.0}, ValueError, "min_beam_gain"),
    ({"min_beam_gain": 1.0}, ValueError, "min_beam_gain"),
    ({"min_beam_gain": "high"}, TypeError, "min_beam_gain"),
    ({"refine": "yes"}, TypeError, "refine"),
    ({"grid": {"v_r": 1}}, TypeError, "grid"),
])
def test_bad_options_are_refused_by_name(kwargs, exc, match):
    ula, sampling = small_setup(M=4, K=400)
    kwargs = {"grid": small_grid(n_theta=13, n_v=11)} | kwargs
    grid = kwargs.pop("grid")
    with pytest.raises(exc, match=match):
        literal.Estimator(ula, sampling, grid, **kwargs)


def test_bad_geometry_is_refused_by_name():
    _, sampling = small_setup(M=4, K=400)
    with pytest.raises(TypeError, match="ula"):
        literal.Estimator(object(), sampling, small_grid())
    with pytest.raises(TypeError, match="sampling"):
        literal.Estimator(ds.ULA(4, 0.1, 0.2), None, small_grid())


@pytest.mark.parametrize("X, n_targets, exc, match", [
    ("shape", 1, ValueError, r"X: expected shape \(4, 400\)"),
    ("transposed", 1, ValueError, r"X: expected shape \(4, 400\)"),
    ("object", 1, TypeError, "X: expected a numeric"),
    ("nan", 1, ValueError, "NaN or Inf"),
    ("ok", None, ValueError, "n_targets: the literal oracle runs the fixed-P loop"),
    ("ok", -1, ValueError, "n_targets"),
    ("ok", 1.5, TypeError, "n_targets"),
    ("ok", 4 * 400 + 1, ValueError, "n_targets"),
])
def test_bad_inputs_are_refused_by_name(X, n_targets, exc, match):
    ula, sampling = small_setup(M=4, K=400)
    data = {"shape": np.zeros((4, 399), complex), "transposed": np.zeros((400, 4), complex),
            "object": np.full((4, 400), None, dtype=object), "ok": np.zeros((4, 400), complex),
            "nan": np.full((4, 400), np.nan, dtype=complex)}[X]
    est = literal.Estimator(ula, sampling, small_grid(n_theta=13, n_v=11), refine=False)
    with pytest.raises(exc, match=match):
        est.estimate(data, n_targets)
