"""The default grid follows the array and the CPI (issue 12; docs/algorithm.md section 3).

``default_grid(ula, sampling)`` (``Estimator(grid=None)``) derives its steps from the array cell and the CPI
over the box of ``SearchGrid()``, reproduces ``SearchGrid()`` exactly for the reference scenario, refuses a
CPI whose grid would be huge, and a user grid coarser than its resolution cell gets a CoarseGridWarning.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

import dsrsic_cpp as ds

AXES = ("theta0_deg", "omega_e", "v_r", "a_r")


def _axes(g):
    return [(getattr(g, a).lo, getattr(g, a).hi, getattr(g, a).n) for a in AXES]


def test_reference_scenario_is_searchgrid():
    g = ds.default_grid(ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000))
    assert _axes(g) == _axes(ds.SearchGrid())


@pytest.mark.parametrize("fs, K", [(25e6, 25000), (1e6, 1000), (5e6, 5000)])
def test_reference_cpi_at_other_rates(fs, K):
    """Only T = K / fs matters: every 1 ms CPI gets SearchGrid()."""
    assert _axes(ds.default_grid(ds.ULA(16, 0.1, 0.2), ds.Sampling(fs, K))) == _axes(ds.SearchGrid())


@pytest.mark.parametrize("T", [1e-4, 1e-3, 4e-3, 1e-2, 4e-2, 1e-1])
@pytest.mark.parametrize("M", [4, 16, 64])
def test_steps_follow_the_cells(T, M):
    lam, d, fs = 0.2, 0.1, 1e6
    ula, smp = ds.ULA(M, d, lam), ds.Sampling(fs, int(round(T * fs)))
    g = ds.default_grid(ula, smp)
    box = ds.SearchGrid()
    for a in AXES:  # same box, odd counts (the centre is a grid point)
        assert (getattr(g, a).lo, getattr(g, a).hi) == (getattr(box, a).lo, getattr(box, a).hi)
        assert getattr(g, a).n % 2 == 1
    cell_v = lam / T
    assert cell_v / 10 <= g.v_r.step <= cell_v / 4 * (1 + 1e-9) or g.v_r.n == 3
    cell_theta = np.degrees(lam / (M * d))
    assert cell_theta / 20 <= g.theta0_deg.step <= cell_theta / 8 * (1 + 1e-9)
    # omega_e and a_r: within the 0.25 dB budget, never fewer points than SearchGrid()
    assert g.omega_e.n >= 5 and g.a_r.n >= 3
    for axis, step, loss, cell in ds._core.grid_resolution(ula, smp, g):
        assert loss <= 0.25 + 1e-9, (axis, step, loss)


def test_resolution_of_the_reference_grid():
    """The worst off-grid losses of docs/algorithm.md section 3 (table of the default grid)."""
    res = {a: (s, loss, c) for a, s, loss, c in
           ds._core.grid_resolution(ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000), ds.SearchGrid())}
    assert_allclose(res["v_r"][0], 50.0, rtol=1e-12)
    # v_r: sinc loss of a quarter-cell offset (25 m/s of a 200 m/s cell)
    x = 25.0 / 200.0
    assert_allclose(res["v_r"][1], -20 * np.log10(np.sinc(x)), atol=0.01)
    # theta at broadside: |sum_m exp(i pi m sin(0.25 deg))| / 16
    s = np.sin(np.radians(0.25))
    af = abs(np.exp(1j * 2 * np.pi / 0.2 * 0.1 * np.arange(16) * s).mean())
    assert_allclose(res["theta0_deg"][1], -20 * np.log10(af), rtol=1e-9)
    assert res["omega_e"][1] < 0.001 and res["a_r"][1] < 0.001
    assert_allclose(res["v_r"][2], 0.886 * 200.0, rtol=0.01)  # 3 dB width of the sinc


@pytest.mark.parametrize("T", [1e-3, 1e-2])
def test_decimation_unchanged_by_the_default_grid(T):
    """D depends on the box only, which the default grid keeps."""
    ula, smp = ds.ULA(16, 0.1, 0.2), ds.Sampling(1e6, int(round(T * 1e6)))
    assert ds.Estimator(ula, smp).decimation == ds.decimation_factor(ula, smp)
    assert ds.decimation_factor(ula, smp) == ds.decimation_factor(ula, smp, ds.default_grid(ula, smp))


@pytest.mark.parametrize("fs, K", [(1e5, 10**6), (25e6, 2**31 - 1)])
def test_huge_default_grid_refused(fs, K):
    with pytest.raises(ValueError, match=r"default_grid: .* pass an explicit grid"):
        ds.default_grid(ds.ULA(16, 0.1, 0.2), ds.Sampling(fs, K))
    with pytest.raises(ValueError, match=r"default_grid"):
        ds.Estimator(ds.ULA(16, 0.1, 0.2), ds.Sampling(fs, K))


def test_coarse_user_grid_warns():
    ula, smp = ds.ULA(16, 0.1, 0.2), ds.Sampling(1e6, 10000)  # T = 10 ms: Doppler cell 20 m/s
    with pytest.warns(ds.CoarseGridWarning, match=r"grid\.v_r: the step 50 m/s is coarser than the resolution "
                                                   r"cell 17\.\d+ m/s"):
        ds.Estimator(ula, smp, ds.SearchGrid())
    with warnings.catch_warnings():
        warnings.simplefilter("error", ds.CoarseGridWarning)
        ds.Estimator(ula, smp)  # the default grid of this CPI
        ds.Estimator(ula, smp, ds.default_grid(ula, smp))
        ds.Estimator(ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000), ds.SearchGrid())  # reference: fine


def test_coarse_theta_warns_and_fixed_axes_do_not():
    ula, smp = ds.ULA(16, 0.1, 0.2), ds.Sampling(1e6, 1000)
    g = ds.SearchGrid(ds.Grid(-90, 90, 19), ds.Grid(0.0, 0.0, 1), ds.Grid(-8000, 8000, 321), ds.Grid(0.0, 0.0, 1))
    with pytest.warns(ds.CoarseGridWarning, match=r"grid\.theta0_deg: the step 10 deg") as rec:
        ds.Estimator(ula, smp, g)
    assert len(rec) == 1  # one-point axes fix their parameter: no warning


def _trial(ula, smp, rng):
    target = ds.Target(rng.uniform(-60, 60), rng.uniform(-0.4, 0.4), rng.uniform(-7000, 7000),
                       rng.uniform(-80, 80), np.exp(2j * np.pi * rng.uniform()))
    X = ds.simulate(ula, smp, [target], noise_power=1.0, seed=int(rng.integers(2**63)))
    return target, X


@pytest.mark.parametrize("T, fs", [(10e-3, 1e6), (40e-3, 1.25e6)], ids=["10ms", "40ms"])
def test_default_grid_long_cpi_single_target(T, fs):
    """One target at 0 dB per sample in a 10 ms and a 40 ms CPI, default grid, automatic count: exactly
    one target in each of 20 seeded trials; no gross error (every error within 5 CRB standard deviations)
    and the RMS error over the trials within 2 CRB."""
    ula, smp = ds.ULA(16, 0.1, 0.2), ds.Sampling(fs, int(round(T * fs)))
    est = ds.Estimator(ula, smp, beam_spacing_deg=10.0)
    rng = np.random.default_rng(20261216)
    z = []
    for _ in range(20):
        target, X = _trial(ula, smp, rng)
        res = est.estimate(X)
        assert res.automatic_count and len(res.targets) == 1, [(t.theta0_deg, t.v_r) for t in res.targets]
        b = ds.crb(ula, smp, [target], noise_power=1.0)[0]
        t = res.targets[0]
        z.append(((t.theta0_deg - target.theta0_deg) / b.theta0_deg, (t.v_r - target.v_r) / b.v_r))
    z = np.asarray(z)
    assert np.all(np.abs(z) < 5.0), z
    assert np.all(np.sqrt(np.mean(z**2, axis=0)) < 2.0), z
