"""The reproduction engine (``dsrsic_cpp.reproduce``): seeding, determinism across runners (in-process and a
real Dask LocalCluster), every experiment end to end on a tiny run (JSON + PNG), the metrics and the
closed forms of Exp. 3."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import dsrsic_cpp as ds
from dsrsic_cpp import reproduce
from dsrsic_cpp.reproduce import engine, exp3, metrics

ALL = ["exp1", "exp2", "exp3", "exp4", "exp5", "exp6", "table2", "exp7", "table3"]


def test_names_are_the_cli_choices():
    assert reproduce.names() == ALL
    assert len({e.index for e in reproduce.EXPERIMENTS.values()}) == len(ALL)


def test_trial_rng_depends_on_every_coordinate_only():
    a = reproduce.trial_rng(1, 2, 3, 4).standard_normal(4)
    np.testing.assert_array_equal(a, reproduce.trial_rng(1, 2, 3, 4).standard_normal(4))
    for other in ((2, 2, 3, 4), (1, 3, 3, 4), (1, 2, 4, 4), (1, 2, 3, 5)):
        assert not np.allclose(a, reproduce.trial_rng(*other).standard_normal(4))


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="experiment: expected one of"):
        reproduce.run("exp8")
    with pytest.raises(ValueError, match="trials: expected an integer >= 1"):
        reproduce.run("exp2", trials=0)
    with pytest.raises(ValueError, match="seed: expected an integer >= 0"):
        reproduce.run("exp2", trials=1, seed=-1)
    with pytest.raises(ValueError, match="jobs"):
        reproduce.run("exp2", trials=1, quick=True, jobs=0)


def test_out_must_be_a_directory(tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    with pytest.raises(ValueError, match="out: .* exists and is not a directory"):
        reproduce.run("exp2", trials=1, quick=True, out=f)


@pytest.mark.parametrize("name", ALL)
def test_every_experiment_writes_json_and_png(name, tmp_path):
    payload = reproduce.run(name, trials=1, quick=True, out=tmp_path, seed=5)
    data = json.loads((tmp_path / f"{name}.json").read_text())
    assert data == payload
    for key in ("settings", "points", "timing", "paper", "versions", "checks", "summary", "run"):
        assert key in data, key
    assert data["settings"] == {"trials": 1, "seed": 5, "quick": True, "n_points": len(data["points"])}
    assert data["paper"] == json.loads(json.dumps(reproduce.PAPER[name]))
    for c in data["checks"]:
        assert set(c) >= {"name", "ok", "ours", "paper"}
    png = (tmp_path / f"{name}.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_result_does_not_depend_on_chunking(monkeypatch):
    a = reproduce.run("exp2", trials=3, quick=True, seed=11)
    monkeypatch.setattr(reproduce.EXPERIMENTS["exp2"], "chunk", 1)
    b = reproduce.run("exp2", trials=3, quick=True, seed=11)
    assert reproduce.deterministic_part(a) == reproduce.deterministic_part(b)
    c = reproduce.run("exp2", trials=3, quick=True, seed=12)
    assert reproduce.deterministic_part(a) != reproduce.deterministic_part(c)


def test_local_clusters_of_1_and_2_workers_give_the_in_process_result():
    pytest.importorskip("distributed")
    serial = reproduce.run("exp4", trials=2, quick=True, seed=3)
    for jobs in (1, 2):
        dask = reproduce.run("exp4", trials=2, quick=True, seed=3, jobs=jobs)
        assert dask["run"]["jobs"] == jobs
        assert reproduce.deterministic_part(dask) == reproduce.deterministic_part(serial)


def test_match_pairs_close_targets_and_ignores_missing_v_r():
    truth = [ds.Target(-10.0, 0, 2000.0), ds.Target(-12.0, 0, 2500.0)]
    est = [ds.Target(-11.9, 0, 2490.0), ds.Target(-10.2, 0, 2010.0)]
    assert metrics.match(truth, est) == [1, 0]
    e = metrics.matched_errors(truth, est)
    assert e[0]["theta0_deg"] == pytest.approx(-0.2) and e[1]["v_r"] == pytest.approx(-10.0)
    spectral = [type("E", (), {"theta0_deg": th, "v_r": math.nan, "omega_e": math.nan, "a_r": math.nan})()
                for th in (-12.1, -9.5)]
    assert metrics.match(truth, spectral) == [1, 0]
    assert metrics.match(truth, []) == [None, None]
    assert metrics.success({"theta0_deg": 0.5, "v_r": math.nan})
    assert not metrics.success({"theta0_deg": 0.5, "v_r": 150.0})
    assert not metrics.success({"theta0_deg": math.nan, "v_r": 0.0})


def test_exp3_mismatch_metrics_match_their_closed_forms():
    T, j, lam = 5e-3, 8000.0, 0.2
    assert exp3.eps_max(j, T, lam) == pytest.approx(2 * math.pi / lam * j * T**3 / 6, rel=1e-15)
    # Eq. 11 inverted: eps_max(T_ONSET) at the onset jerk equals the tolerance
    assert exp3.eps_max(exp3.onset_jerk(lam), exp3.T_ONSET, lam) == pytest.approx(exp3.EPS_TOL, rel=1e-12)
    # least squares leaves the Legendre P3 part of t^3 on [0, T]: max |t^3 - fit| = T^3 / 20 (the minimax
    # fit would leave T^3 / 32): the second-order model absorbs 95 % of Eq. 10's worst case
    r = exp3.unabsorbed_phase(j, T, 25e6, lam)
    assert r == pytest.approx(2 * math.pi / lam * j / 6 * T**3 / 20, rel=1e-3)
    # the linear coefficient of that fit is the v_r the estimator reports: -j_r T^2 / 10
    t = np.linspace(0.0, T, 20001)
    c2, c1, _ = np.polyfit(t / T, j * t**3 / 6, 2)
    assert exp3.v_r_bias(j, T) == pytest.approx(c1 / T, rel=1e-4)  # 20001 samples vs the continuous fit


def test_jsonable_turns_non_finite_into_null():
    assert engine._jsonable({"a": [np.nan, np.float64(1.5), np.int64(2), np.bool_(True)], "b": math.inf}) == \
        {"a": [None, 1.5, 2, True], "b": None}
