"""The Python facade: defaults, types, validation, dtype handling, thread invariance."""

from __future__ import annotations

import inspect
import pickle

import numpy as np
import pytest
from conftest import small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import scenarios
from dsrsic_cpp._validate import OPTION_DEFAULTS


def _cpp_option_fields():
    return [n for n in dir(ds.Options()) if not n.startswith("_") and n != "validate"]


def test_option_table_covers_every_cpp_field_with_its_default():
    """The one option table (_validate.OPTION_DEFAULTS) has one entry per C++ Options field (auto_beam_spacing
    and profile are spelled beam_spacing_deg="auto" and the profile argument), with the C++ default."""
    o = ds.Options()
    fields = set(_cpp_option_fields()) - {"auto_beam_spacing", "profile"}
    assert fields == set(OPTION_DEFAULTS)
    for name, default in OPTION_DEFAULTS.items():
        cpp = getattr(o, name)
        assert (cpp.name if hasattr(cpp, "name") else cpp) == default, name
    assert o.auto_beam_spacing is False and o.profile.name == "engineered"


@pytest.mark.parametrize("cls", [ds.Estimator, ds.reference.Estimator])
def test_estimator_signature_is_profile_plus_options(cls):
    sig = inspect.signature(cls.__init__).parameters
    assert list(sig) == ["self", "ula", "sampling", "grid", "profile", "options"]
    assert sig["profile"].default == "engineered"
    assert sig["profile"].kind is inspect.Parameter.KEYWORD_ONLY
    assert sig["options"].kind is inspect.Parameter.VAR_KEYWORD


def test_facade_passes_every_option_to_cpp(small):
    """Each non-default value reaches the C++ Options (the facade iterates the table)."""
    ula, sampling, grid, _ = small
    changed = {"min_beam_gain": 0.6, "refine": False, "backfit_cycles": 3, "joint_refine": "on",
               "joint_cluster_cells": 1.5, "max_joint_iterations": 7, "joint_step_tol": 2e-3, "decimation": 2,
               "max_decimation_loss_db": 0.1, "max_thinning_loss_db": 0.02, "map_series": False, "use_fft": False,
               "search_decimation": 1, "max_search_loss_db": 0.02, "max_refine_iterations": 9,
               "refine_step_tol": 2e-3, "refine_compression": 20, "search": "direct4d", "false_alarm": 1e-2, "max_targets": 3,
               "n_threads": 1, "reference_epoch": 1e-4, "reference_element": 1.0, "uncertainty": False,
               "beam_spacing_deg": 7.5}
    assert set(changed) == set(OPTION_DEFAULTS)
    o = ds.Estimator(ula, sampling, grid, **changed).options
    for name, value in changed.items():
        got = getattr(o, name)
        assert (got.name if hasattr(got, "name") else got) == value, name
    assert ds.Estimator(ula, sampling, grid, beam_spacing_deg="auto").options.auto_beam_spacing is True


def test_default_search_grid_covers_spec_bounds():
    g = ds.SearchGrid()
    assert (g.theta0_deg.lo, g.theta0_deg.hi) == (-90.0, 90.0)
    assert g.omega_e.lo <= -0.5 and g.omega_e.hi >= 0.5
    assert g.v_r.lo <= -8000 and g.v_r.hi >= 8000
    assert g.a_r.lo <= -100 and g.a_r.hi >= 100
    assert g.theta0_deg.step == pytest.approx(0.5)
    assert g.v_r.step == pytest.approx(50.0)


@pytest.mark.parametrize("obj", [ds.ULA(4, 0.1, 0.2), ds.Sampling(1e6, 100), ds.Grid(-1.0, 1.0, 5),
                                 ds.Target(10.0, 0.1, 100.0, 5.0, 0.5 - 0.25j), ds.SearchGrid()])
def test_value_types_pickle(obj):
    assert repr(pickle.loads(pickle.dumps(obj))) == repr(obj)


def test_grid_points_include_both_ends():
    g = ds.Grid(-3.0, 7.0, 6)
    np.testing.assert_array_equal(g.points(), np.linspace(-3.0, 7.0, 6))
    assert ds.Grid(2.0, 2.0, 1).points() == [2.0]


@pytest.mark.parametrize(("ctor", "match"), [
    (lambda: ds.ULA(0, 0.1, 0.2), "n_sensors"),
    (lambda: ds.ULA(4, -0.1, 0.2), "spacing"),
    (lambda: ds.ULA(4, 0.1, float("nan")), "wavelength"),
    (lambda: ds.Sampling(0.0, 10), "fs"),
    (lambda: ds.Sampling(1e6, 0), "n_snapshots"),
    (lambda: ds.Grid(1.0, -1.0, 3), "inverted"),
    (lambda: ds.Grid(-1.0, 1.0, 0), "Grid.n"),
    (lambda: ds.Grid(-1.0, 1.0, 1), "n = 1 needs lo == hi"),
    (lambda: ds.Grid(1.0, 1.0, 3), "need lo < hi"),
    (lambda: ds.Grid(float("inf"), 1.0, 3), "finite"),
    (lambda: ds.SearchGrid(theta0_deg=ds.Grid(-95.0, 0.0, 5)), "theta0_deg"),
    (lambda: ds.Target(91.0), "theta0_deg"),
    (lambda: ds.Target(0.0, v_r=float("nan")), "v_r"),
])
def test_value_types_reject_bad_input(ctor, match):
    with pytest.raises(ValueError, match=match):
        ctor()


@pytest.fixture(scope="module")
def small():
    ula, sampling = small_setup()
    grid = small_grid()
    X = ds.simulate(ula, sampling, [ds.Target(12.0, 0.1, 1200.0, 20.0, 2.0)], noise_power=1.0, seed=5)
    return ula, sampling, grid, X


@pytest.mark.parametrize(("kwargs", "exc", "match"), [
    ({"beam_spacing_deg": 0.0}, ValueError, "beam_spacing_deg"),
    ({"beam_spacing_deg": float("nan")}, ValueError, "beam_spacing_deg"),
    ({"beam_spacing_deg": "10"}, TypeError, "beam_spacing_deg"),
    ({"beam_spacing_deg": 1e-6}, ValueError, "beam_spacing_deg.*4096"),
    ({"min_beam_gain": 0.0}, ValueError, "min_beam_gain"),
    ({"min_beam_gain": 1.0}, ValueError, "min_beam_gain"),
    ({"min_beam_gain": float("nan")}, ValueError, "min_beam_gain"),
    ({"min_beam_gain": "0.5"}, TypeError, "min_beam_gain"),
    ({"map_series": 0}, TypeError, "map_series"),
    ({"profile": "literal"}, ValueError, "profile"),
    ({"profile": None}, ValueError, "profile"),
    ({"beam_spacng_deg": 10.0}, TypeError, "beam_spacng_deg"),
    ({"refine": 1}, TypeError, "refine"),
    ({"decimation": -1}, ValueError, "decimation"),
    ({"decimation": 3}, ValueError, "divisor"),
    ({"decimation": 2.0}, TypeError, "decimation"),
    ({"max_decimation_loss_db": 0.0}, ValueError, "max_decimation_loss_db"),
    ({"max_refine_iterations": 0}, ValueError, "max_refine_iterations"),
    ({"max_thinning_loss_db": -0.1}, ValueError, "max_thinning_loss_db"),
    ({"max_thinning_loss_db": 4.0}, ValueError, "max_thinning_loss_db"),
    ({"use_fft": "yes"}, TypeError, "use_fft"),
    ({"uncertainty": 1}, TypeError, "uncertainty"),
    ({"search_decimation": float("nan")}, TypeError, "search_decimation"),
    ({"search_decimation": -1}, ValueError, "search_decimation"),
    ({"search_decimation": 7}, ValueError, "search_decimation"),
    ({"search_decimation": 2.0}, TypeError, "search_decimation"),
    ({"max_search_loss_db": 0.0}, ValueError, "max_search_loss_db"),
    ({"max_search_loss_db": 3.5}, ValueError, "max_search_loss_db"),
    ({"refine_step_tol": -1.0}, ValueError, "refine_step_tol"),
    ({"backfit_cycles": -1}, ValueError, "backfit_cycles"),
    ({"joint_refine": "sometimes"}, ValueError, "joint_refine"),
    ({"joint_refine": True}, ValueError, "joint_refine"),
    ({"joint_cluster_cells": 0.0}, ValueError, "joint_cluster_cells"),
    ({"joint_cluster_cells": float("inf")}, ValueError, "joint_cluster_cells"),
    ({"joint_cluster_cells": "2"}, TypeError, "joint_cluster_cells"),
    ({"max_joint_iterations": 0}, ValueError, "max_joint_iterations"),
    ({"max_joint_iterations": 2.5}, TypeError, "max_joint_iterations"),
    ({"joint_step_tol": 0.0}, ValueError, "joint_step_tol"),
    ({"search": "music"}, ValueError, "search"),
    ({"n_threads": -2}, ValueError, "n_threads"),
    ({"false_alarm": 0.0}, ValueError, "false_alarm"),
    ({"false_alarm": 0.9}, ValueError, "false_alarm"),
    ({"max_targets": 0}, ValueError, "max_targets"),
    ({"n_threads": True}, TypeError, "n_threads"),
])
@pytest.mark.parametrize("module", ["cpp", "reference"])
def test_estimator_rejects_bad_options(small, kwargs, exc, match, module):
    ula, sampling, grid, _ = small
    cls = ds.Estimator if module == "cpp" else ds.reference.Estimator
    with pytest.raises(exc, match=match):
        cls(ula, sampling, grid, **kwargs)


@pytest.mark.parametrize("module", ["cpp", "reference"])
def test_estimator_rejects_bad_types(small, module):
    ula, sampling, grid, _ = small
    cls = ds.Estimator if module == "cpp" else ds.reference.Estimator
    with pytest.raises(TypeError, match="ula"):
        cls("ula", sampling, grid)
    with pytest.raises(TypeError, match="grid"):
        cls(ula, sampling, {"theta0_deg": None})


@pytest.mark.parametrize("module", ["cpp", "reference"])
def test_estimate_rejects_bad_data(small, module):
    ula, sampling, grid, X = small
    cls = ds.Estimator if module == "cpp" else ds.reference.Estimator
    est = cls(ula, sampling, grid, refine=False)
    with pytest.raises(ValueError, match=r"X: expected shape \(8, 2000\)"):
        est.estimate(X.T.copy(), 1)
    with pytest.raises(ValueError, match="X"):
        est.estimate(X[None], 1)
    with pytest.raises(ValueError, match="X"):
        est.estimate(X[0], 1)
    with pytest.raises(ValueError, match="X"):
        est.estimate(X[:, :-1], 1)
    bad = X.copy()
    bad[3, 17] = np.nan
    with pytest.raises(ValueError, match="NaN or Inf"):
        est.estimate(bad, 1)
    bad[3, 17] = np.inf
    with pytest.raises(ValueError, match="NaN or Inf"):
        est.estimate(bad, 1)
    with pytest.raises(TypeError, match="X"):
        est.estimate(X.astype(str), 1)
    with pytest.raises(ValueError, match="n_targets"):
        est.estimate(X, -1)
    with pytest.raises(ValueError, match="n_targets"):
        est.estimate(X, 8 * 2000 + 1)
    with pytest.raises(TypeError, match="n_targets"):
        est.estimate(X, 1.5)
    with pytest.raises(TypeError, match="n_targets"):
        est.estimate(X, True)
    # n_targets=None is the automatic count (test_target_count.py)
    assert est.estimate(X, None).automatic_count


def test_simulate_rejects_bad_input():
    ula, sampling = small_setup()
    t = ds.Target(0.0)
    with pytest.raises(TypeError, match="targets"):
        ds.simulate(ula, sampling, t)
    with pytest.raises(TypeError, match=r"targets\[1\]"):
        ds.simulate(ula, sampling, [t, (0.0, 0.0)])
    with pytest.raises(ValueError, match="noise_power"):
        ds.simulate(ula, sampling, [t], noise_power=-1.0)
    with pytest.raises(ValueError, match="seed"):
        ds.simulate(ula, sampling, [t], seed=-3)
    with pytest.raises(TypeError, match="ula"):
        ds.simulate(None, sampling, [t])


def test_simulate_is_seeded_and_thread_invariant():
    ula, sampling = small_setup()
    tg = [ds.Target(5.0, 0.2, 300.0, 10.0, 1.0)]
    a = ds.simulate(ula, sampling, tg, seed=11, n_threads=1)
    b = ds.simulate(ula, sampling, tg, seed=11, n_threads=2)
    c = ds.simulate(ula, sampling, tg, seed=12)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.shape == (8, 2000) and a.dtype == np.complex128 and a.flags.c_contiguous


def test_simulate_matches_the_spec_model():
    ula, sampling = small_setup(M=5, K=333, fs=1e6)
    tg = [ds.Target(-33.0, 0.3, -2500.0, 70.0, 0.7 + 0.2j), ds.Target(48.0, -0.4, 6100.0, -90.0, -1.1j)]
    X = ds.simulate(ula, sampling, tg, noise_power=0.0, seed=0)
    m = np.arange(5)[:, None]
    t = np.arange(333)[None, :] / 1e6
    k0 = 2 * np.pi / 0.2
    want = sum(
        tt.amplitude * np.exp(-1j * k0 * (m * 0.1 * (np.sin(np.radians(tt.theta0_deg)) + tt.omega_e * t)
                                          + tt.v_r * t + 0.5 * tt.a_r * t**2))
        for tt in tg)
    np.testing.assert_allclose(X, want, rtol=0, atol=1e-12)  # phasor recurrence vs direct exp
    np.testing.assert_allclose(ds.full_atom(ula, sampling, -33.0, 0.3, -2500.0, 70.0) * tg[0].amplitude,
                               ds.reference.full_atom(ula, sampling, -33.0, 0.3, -2500.0, 70.0)
                               * tg[0].amplitude, rtol=0, atol=1e-12)


def test_simulate_noise_power():
    ula, sampling = small_setup(M=4, K=100000, fs=1e6)
    X = ds.simulate(ula, sampling, [], noise_power=2.5, seed=3)
    # 4e5 samples: the sample power has relative std 1/sqrt(4e5) = 0.0016; allow 5 sigma
    assert np.mean(np.abs(X) ** 2) == pytest.approx(2.5, rel=0.008)
    assert abs(np.mean(X.real**2) - np.mean(X.imag**2)) < 0.02 * 2.5


@pytest.mark.parametrize("dtype", [np.complex64, np.complex128, np.float64])
def test_dtypes_and_layouts(small, dtype):
    ula, sampling, grid, X = small
    est = ds.Estimator(ula, sampling, grid)
    base = est.estimate(X, 1).targets[0]
    if dtype is np.float64:
        # a real signal holds the target and its mirror image at -v_r: refused unless made complex on
        # purpose (test_hardening_inputs.py)
        with pytest.raises(TypeError, match=r"X: expected a complex array .*X\.astype\(complex\)"):
            est.estimate(X.real.astype(dtype), 1)
        assert np.isfinite(est.estimate(X.real.astype(complex), 1).targets[0].theta0_deg)
        return
    got = est.estimate(X.astype(dtype), 1).targets[0]
    assert got.grid_index == base.grid_index
    np.testing.assert_allclose(got.theta0_deg, base.theta0_deg, atol=1e-4)  # complex64 input rounding
    np.testing.assert_allclose(got.v_r, base.v_r, atol=1e-2)
    # Fortran-ordered and strided inputs are copied and give identical results
    f = est.estimate(np.asfortranarray(X), 1).targets[0]
    assert f == base
    wide = np.zeros((X.shape[0], 2 * X.shape[1]), complex)
    wide[:, ::2] = X
    assert est.estimate(wide[:, ::2], 1).targets[0] == base
    assert est.estimate(X.tolist(), 1).targets[0] == base


def test_thread_count_invariance():
    ula, sampling = scenarios.reference_array()
    X = ds.simulate(ula, sampling, scenarios.table1(rng=np.random.default_rng(4)), seed=4)
    r1 = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=1).estimate(X, 4)
    r2 = ds.Estimator(ula, sampling, beam_spacing_deg=10.0, n_threads=2).estimate(X, 4)
    assert r1 == r2  # dataclass equality: every float bit-identical


def test_zero_targets_and_result_fields(small):
    ula, sampling, grid, X = small
    r = ds.Estimator(ula, sampling, grid).estimate(X, 0)
    assert r.targets == []
    assert r.input_energy == pytest.approx(r.residual_energy)
    assert r.status == "converged"
    r = ds.Estimator(ula, sampling, grid, refine=False).estimate(X, 1)
    assert r.status == "not_refined" and r.targets[0].refine_status == "not_refined"
    assert r.targets[0].refine_iterations == 0


def test_estimator_properties():
    ula, sampling = scenarios.reference_array()
    est = ds.Estimator(ula, sampling, beam_spacing_deg=10.0)
    assert est.decimation == 25 == ds.decimation_factor(ula, sampling)
    np.testing.assert_allclose(est.beam_angles_deg, np.arange(-90.0, 90.1, 10.0))
    assert list(ds.Estimator(ula, sampling).beam_angles_deg) == [0.0]
    # spacing that does not divide the range: beams at most that far apart, ends included
    b = ds.Estimator(ula, sampling, beam_spacing_deg=7.0).beam_angles_deg
    assert b[0] == -90.0 and b[-1] == 90.0 and np.max(np.diff(b)) <= 7.0


def test_atoms_closed_forms():
    ula, sampling = small_setup(M=3, K=77, fs=1e5)
    k0 = 2 * np.pi / 0.2
    t = np.arange(77) / 1e5
    m = np.arange(3)[:, None]
    np.testing.assert_allclose(ds.time_atom(ula, sampling, 900.0, -30.0),
                               np.exp(-1j * k0 * (900.0 * t - 15.0 * t**2)), rtol=0, atol=1e-13)
    sa = ds.steering_atom(ula, sampling, 20.0, 0.4)
    np.testing.assert_allclose(sa, np.exp(-1j * k0 * m * 0.1 * (np.sin(np.radians(20.0)) + 0.4 * t)),
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(ds.full_atom(ula, sampling, 20.0, 0.4, 900.0, -30.0),
                               sa * ds.time_atom(ula, sampling, 900.0, -30.0)[None, :], rtol=0, atol=1e-13)


def test_cli_demo_prints_estimates_and_bounds(capsys):
    """`dsrsic demo` (the README's main job): one seeded Table-1 CPI, every target matched within 0.2 deg /
    10 m/s, and a CRB row per target."""
    from dsrsic_cpp import cli

    assert cli.main(["demo", "--trials", "1", "--seed", "2"]) == 0
    out = capsys.readouterr().out
    assert out.count("     CRB  ") == 4 and "n/o" in out
    worst = out.split("worst |theta0 error| = ")[1]
    th, v = float(worst.split(" deg")[0]), float(worst.split("|v_r error| = ")[1].split(" m/s")[0])
    assert th < 0.2 and v < 10.0


@pytest.mark.parametrize("uncertainty", [True, False])
def test_result_conversion_matches_the_core_attributes_field_by_field(uncertainty):
    """Estimator.estimate builds its dataclasses from one positional tuple (_core.Result._fields); every
    field must equal the same-named attribute of the compiled Result (enums by name), so that a field added
    to or reordered in either side cannot shift the values silently."""
    import dataclasses

    from dsrsic_cpp import _convert

    ula, smp = small_setup()
    grid = small_grid()
    x = ds.simulate(ula, smp, [ds.Target(10.0, 0.05, 1500.0, 3.0, 2.0 + 1.0j), ds.Target(-20.0, 0.0, -900.0, 0.0, 1.0)],
                    noise_power=0.5, seed=3)
    est = ds.Estimator(ula, smp, grid, uncertainty=uncertainty)
    raw = est._impl.estimate(x, 2)
    res = _convert(raw)

    def plain(v):
        if hasattr(v, "name") and hasattr(v, "value"):  # pybind11 enum
            return v.name
        if isinstance(v, (list, tuple)):
            return tuple(plain(e) for e in v)
        return v

    for f in dataclasses.fields(res):
        if f.name in ("targets", "diagnostics"):
            continue
        assert getattr(res, f.name) == plain(getattr(raw, f.name)), f.name
    assert len(res.targets) == len(raw.targets) == 2
    for got, want in zip(res.targets, raw.targets):
        for f in dataclasses.fields(got):
            if f.name == "crb":
                for p in ("theta0_deg", "omega_e", "v_r", "a_r"):
                    assert getattr(got.crb, p) == getattr(want.crb, p), p
                assert (got.crb.reference_epoch, got.crb.reference_element) == (raw.reference_epoch,
                                                                                raw.reference_element)
                continue
            assert getattr(got, f.name) == plain(getattr(want, f.name)), f.name
        assert isinstance(got.grid_index, tuple) and isinstance(got.unobservable, tuple)
        assert all(type(i) is int for i in got.grid_index) and all(type(b) is bool for b in got.unobservable)
        assert type(got.amplitude) is complex and type(got.refine_status) is str
    if uncertainty:
        assert all(t.crb.theta0_deg > 0 for t in res.targets)  # the bounds were carried, not left at 0


def test_fast_result_builders_make_the_objects_of_the_dataclass_constructors():
    """_convert builds Result / TargetEstimate / TargetCrb by storing into __dict__ (results._builder); the
    objects must be those of the dataclasses' own constructors: equal, same hash, repr, pickle round trip,
    dataclasses.replace and frozen attributes."""
    import dataclasses
    import pickle

    from dsrsic_cpp import _convert
    from dsrsic_cpp.results import _builder

    ula, smp = small_setup()
    x = ds.simulate(ula, smp, [ds.Target(10.0, 0.05, 1500.0, 3.0, 2.0 + 1.0j)], noise_power=0.5, seed=4)
    res = _convert(ds.Estimator(ula, smp, small_grid())._impl.estimate(x, 1))

    def rebuilt(obj):
        values = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
        if isinstance(obj, ds.Result):
            values["targets"] = [rebuilt(t) for t in obj.targets]
        elif isinstance(obj, ds.TargetEstimate):
            values["crb"] = rebuilt(obj.crb)
        return type(obj)(**values)

    want = rebuilt(res)
    assert res == want and repr(res) == repr(want)
    for got, exp in [(res.targets[0], want.targets[0]), (res.targets[0].crb, want.targets[0].crb)]:
        assert got == exp and hash(got) == hash(exp) and repr(got) == repr(exp)
        assert vars(got) == vars(exp)
        assert pickle.loads(pickle.dumps(got)) == exp
        with pytest.raises(dataclasses.FrozenInstanceError):
            got.v_r = 0.0
    assert pickle.loads(pickle.dumps(res)) == want
    moved = dataclasses.replace(res, residual_energy=1.0)
    assert moved.residual_energy == 1.0 and moved.targets == want.targets
    # every field is positional and required
    build = _builder(ds.TargetCrb)
    assert build(1.0, 2.0, 3.0, 4.0, 5.0, 6.0) == ds.TargetCrb(1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    with pytest.raises(TypeError):
        build(1.0, 2.0)


def test_estimator_n_threads_reports_the_resolved_count():
    """Estimator.n_threads: the option, with 0 resolved to OpenMP's default (>= 1)."""
    ula, sampling = ds.ULA(4, 0.1, 0.2), ds.Sampling(1e6, 500)
    assert ds.Estimator(ula, sampling, n_threads=2).n_threads == 2
    assert ds.Estimator(ula, sampling, n_threads=0).n_threads >= 1
