"""The Step-1 search stream (docs/algorithm.md section 3): the compiled and the NumPy reference choose the
same factor and loss, the stream off reproduces Eq. 26 itself, and the detection statistic on the stream
agrees between both implementations."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import reference, scenarios


def _configs():
    ula, smp = scenarios.reference_array()
    ula5, smp5 = scenarios.reference_array(n_snapshots=5000)
    ula_s, smp_s = small_setup()
    return [
        ("table1 beams", ula, smp, None, dict(beam_spacing_deg=10.0)),
        ("table1 broadside", ula, smp, None, {}),
        ("table1 tight budget", ula, smp, None, dict(max_search_loss_db=0.002)),
        ("table1 forced 4", ula, smp, None, dict(search_decimation=4)),
        ("table1 direct", ula, smp, None, dict(use_fft=False)),
        ("K 5000", ula5, smp5, None, dict(beam_spacing_deg=20.0)),
        ("small", ula_s, smp_s, small_grid(), {}),
        ("full rate", ula_s, smp_s, small_grid(), dict(decimation=1)),
    ]


@pytest.mark.parametrize("name, ula, smp, grid, kw", _configs(), ids=[c[0] for c in _configs()])
def test_compiled_and_reference_choose_the_same_stream(name, ula, smp, grid, kw):
    c = ds.Estimator(ula, smp, grid, **kw)
    r = reference.Estimator(ula, smp, grid, **kw)
    assert c.search_decimation == r.search_decimation
    np.testing.assert_allclose(c.search_loss_db, r.search_loss_db, rtol=1e-8, atol=1e-15)
    assert c.search_loss_db <= (kw.get("max_search_loss_db", 0.01) if "search_decimation" not in kw else 3.0)


def test_reference_scenario_uses_d2_8_within_budget():
    ula, smp = scenarios.reference_array()
    est = ds.Estimator(ula, smp, beam_spacing_deg=10.0)
    assert (est.decimation, est.search_decimation) == (25, 8)
    assert 0 < est.search_loss_db <= 0.01
    off = ds.Estimator(ula, smp, beam_spacing_deg=10.0, search_decimation=1)
    assert off.search_decimation == 1 and off.search_loss_db == 0.0


def test_stream_off_is_eq26():
    """search_decimation=1: the reference map is P1 = |sum_j exp(+1j k0 (v t_j + a t_j^2/2)) y_b[j]|^2 / K'."""
    ula, smp = small_setup()
    grid = small_grid()
    est = reference.Estimator(ula, smp, grid, beam_spacing_deg=20.0, search_decimation=1, max_thinning_loss_db=0.0)
    rng = np.random.default_rng(3)
    R = rng.standard_normal((8, 1000)) + 1j * rng.standard_normal((8, 1000))
    t = (np.arange(1000) * 2 + 0.5) / 2e6
    P1 = est._step1_map(R, t)
    k0, m = 2 * np.pi / 0.2, np.arange(8)
    for b, th in enumerate(est.beam_angles_deg):
        yb = np.exp(1j * k0 * m * 0.1 * np.sin(np.radians(th))) @ R / 8
        for ia, a in enumerate(est._a[est.a_search]):
            for iv in (0, 7, 20, 40):
                v = est._v[iv]
                want = abs(np.sum(np.exp(1j * k0 * (v * t + 0.5 * a * t**2)) * yb)) ** 2 / 1000
                np.testing.assert_allclose(P1[b, ia, iv], want, rtol=1e-10)


@pytest.mark.parametrize("seed", [0, 1])
def test_detection_statistic_on_the_stream_matches_reference(seed):
    """Table-1 CPI: same grid indices and detection statistics with D2 = 8 on both sides: relative 1e-9
    for the first target (the same map); the later ones differ by the map update (the compiled map is
    updated by the
    truncated series of docs/algorithm.md section 4, first omitted term <= 1e-4 of each cancelled atom's
    own map; measured up to 1.1e-4 of the statistics cancelled before, with or without the stream, so the
    check allows 3e-4 of them)."""
    ula, smp = scenarios.reference_array()
    truth = scenarios.table1(rng=np.random.default_rng(seed))
    X = ds.simulate(ula, smp, truth, seed=seed)
    c = ds.Estimator(ula, smp, beam_spacing_deg=10.0)
    r = reference.Estimator(ula, smp, beam_spacing_deg=10.0)
    assert c.search_decimation == r.search_decimation == 8
    rc, rr = c.estimate(X, 4), r.estimate(X, 4)
    cancelled = 0.0  # the truncation bound scales with the maps of the atoms cancelled so far
    for p, (a, b) in enumerate(zip(rc.targets, rr.targets)):
        assert a.grid_index == b.grid_index
        tol = 1e-9 * b.detection_statistic if p == 0 else 3e-4 * cancelled
        assert abs(a.detection_statistic - b.detection_statistic) <= tol
        cancelled += b.detection_statistic


def test_stream_and_plain_map_find_the_same_targets():
    """The stream only changes Step 1: on a Table-1 CPI both settings give the same estimates to within a
    small fraction of the CRB (the refinement starts from the same cells and converges to the same optimum)."""
    ula, smp = scenarios.reference_array()
    truth = scenarios.table1(rng=np.random.default_rng(4))
    X = ds.simulate(ula, smp, truth, seed=4)
    a = ds.Estimator(ula, smp, beam_spacing_deg=10.0).estimate(X, 4)
    b = ds.Estimator(ula, smp, beam_spacing_deg=10.0, search_decimation=1).estimate(X, 4)
    bounds = ds.crb(ula, smp, truth)
    assert len(a.targets) == len(b.targets) == 4
    for ta, tb in zip(a.targets, b.targets):
        p = min(range(4), key=lambda i, t=ta: abs(truth[i].theta0_deg - t.theta0_deg) + abs(truth[i].v_r - t.v_r) / 100)
        assert abs(ta.theta0_deg - tb.theta0_deg) <= 0.05 * bounds[p].theta0_deg
        assert abs(ta.v_r - tb.v_r) <= 0.05 * bounds[p].v_r
