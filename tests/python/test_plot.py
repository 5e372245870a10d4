"""dsrsic_cpp.diagnostics + dsrsic_cpp.plot: the maps are right (peaks where the targets are) and every
figure renders to a non-empty PNG with the Agg backend."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import diagnostics

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from dsrsic_cpp import plot  # noqa: E402

# v_r on the 400 m/s grid of small_grid (coarser than the 200 m/s Doppler cell of a 1 ms CPI)
TARGETS = [ds.Target(20.0, 0.1, 2000.0, 30.0, 3.0), ds.Target(-25.0, -0.2, -2800.0, -50.0, 2.0j)]


@pytest.fixture(scope="module", params=["start", "centre"])
def case(request):
    ula, sampling = small_setup(M=8, K=2000)
    grid = small_grid()
    ref = {} if request.param == "start" else {"reference_epoch": "centre", "reference_element": "centre"}
    est = ds.Estimator(ula, sampling, grid, beam_spacing_deg=10.0, **ref)
    X = ds.simulate(ula, sampling, TARGETS, noise_power=1.0, seed=4)
    res = est.estimate(X, n_targets=2)
    return est, X, res, diagnostics.diagnose(est, X, res)


def test_diagnose_shapes_and_peaks(case):
    est, X, res, dg = case
    g = est.grid
    assert dg.radial_map.shape == (len(est.beam_angles_deg), g.a_r.n, g.v_r.n)
    assert dg.spatial_spectra.shape == (2, g.theta0_deg.n)
    assert dg.decimation == est.decimation and dg.noise_level > 0
    # the targets come back in the paper convention whatever the estimator's reference
    for t, truth in zip(sorted(dg.targets, key=lambda t: t.v_r), sorted(TARGETS, key=lambda t: t.v_r)):
        assert abs(t.theta0_deg - truth.theta0_deg) < 0.5 and abs(t.v_r - truth.v_r) < 20
    # Step-1 map: its maximum is at the first extracted target's v_r cell (grid step 400 m/s)
    _, _, iv = np.unravel_index(np.argmax(dg.radial_map), dg.radial_map.shape)
    assert abs(dg.v_r[iv] - dg.targets[0].v_r) <= g.v_r.step / 2 + 1e-9
    # each compensated spatial spectrum peaks at its target's theta0 (grid step 2 deg)
    for P2, t in zip(dg.spatial_spectra, dg.targets):
        assert abs(dg.theta_deg[np.argmax(P2)] - t.theta0_deg) <= g.theta0_deg.step / 2 + 1e-9
    # the second spectrum is computed after the first target was cancelled: its peak is far above the
    # residual of target 1 at target 1's angle
    i1 = np.argmin(np.abs(dg.theta_deg - dg.targets[0].theta0_deg))
    assert dg.spatial_spectra[1].max() > 10 * dg.spatial_spectra[1][i1]


def test_diagnose_errors(case):
    est, X, res, _ = case
    with pytest.raises(ValueError, match=r"X: expected shape \(8, 2000\)"):
        diagnostics.diagnose(est, X[:, :100], res)
    bad = X.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        diagnostics.diagnose(est, bad, res)
    with pytest.raises(TypeError, match="result"):
        diagnostics.diagnose(est, X, [1, 2])
    with pytest.raises(TypeError, match="estimator"):
        diagnostics.diagnose(object(), X, res)


def _check_png(path):
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(str(path))
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    assert float(img[..., :3].std()) > 0.01  # not a blank canvas


def test_every_plot_renders(case, tmp_path):
    est, X, res, dg = case
    figs = {
        "radial": plot.radial_map(dg, path=tmp_path / "radial.png"),
        "spectra": plot.spatial_spectra(dg, truth=TARGETS, path=tmp_path / "spectra.png"),
        "truth": plot.estimates_vs_truth(res, TARGETS,
                                         path=tmp_path / "truth.png"),
        "tracks": plot.stream_tracks([(0.0, res), (1e-3, res)], truth=[(0.0, TARGETS), (1e-3, TARGETS)],
                                     path=tmp_path / "tracks.png"),
    }
    for name, fig in figs.items():
        _check_png(tmp_path / f"{name}.png")
        assert fig.axes  # the Figure is returned
    rows = [{"t_start_s": 0.0, "theta0_deg": 1.0, "v_r": 5.0}, {"t_start_s": 1e-3, "theta0_deg": 2.0, "v_r": 6.0}]
    plot.stream_tracks(rows, path=tmp_path / "rows.png")
    _check_png(tmp_path / "rows.png")
