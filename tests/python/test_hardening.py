"""Hardened inputs (issue 12, first half): value types, crb, atoms, bindings, fork safety.

Each case is one hostile input of the campaign and its siblings: it must give a result or a ValueError /
TypeError / MemoryError whose message names the argument, never a crash, a hang, inf/NaN or pybind11's
generic "incompatible function arguments". Fork cases run the child in a subprocess with a timeout, so a
regression fails the test instead of hanging the suite.
"""

from __future__ import annotations

import copy
import multiprocessing
import os
import pickle
import struct
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from conftest import small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import _core
from dsrsic_cpp._validate import as_bool, as_int, as_real

ULA, SAMPLING = small_setup(M=4, K=200, fs=2e5)


def _crb_options(**fields) -> _core.CrbOptions:
    o = _core.CrbOptions()
    for k, v in fields.items():
        setattr(o, k, v)
    return o


# --- derived quantities must be finite -----------------------------------------------------------------------

@pytest.mark.parametrize("call, name", [
    (lambda: ds.ULA(16, 0.1, 5e-324), "wavelength"),  # 2 pi / lambda = inf
    (lambda: ds.ULA(16, 1e308, 0.2), "spacing"),  # aperture (M-1) d = inf
    (lambda: ds.ULA(2, 1e300, 1e-10), "spacing"),  # largest phase k0 (M-1) d = inf
    (lambda: ds.Sampling(5e-324, 100), "fs"),  # 1 / fs = inf
    (lambda: ds.Sampling(1e-307, 2**31 - 1), "fs"),  # K / fs = inf
    (lambda: ds.Target(0.0, amplitude=1e200), "amplitude"),  # |alpha|^2 = inf
    (lambda: ds.Grid(-1e308, 1e308, 3), "Grid"),  # hi - lo = inf, step inf, NaN points
    (lambda: ds.Grid(1.0, 1.0 + 1e-15, 100), "Grid"),  # points not distinct in double
    (lambda: ds.Grid(0.0, 1.0, 2**24 + 1), r"^Grid.n: expected an integer in \[1, 16777216\]"),
], ids=["ula-lambda", "ula-aperture", "ula-phase", "fs-period", "fs-duration", "amplitude", "grid-span",
        "grid-distinct", "grid-n"])
def test_non_finite_derived_quantities_refused(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_grid_edges_still_accepted():
    g = ds.Grid(-1e307, 1e307, 3)
    assert np.all(np.isfinite(g.points())) and np.isfinite(g.step)
    assert ds.Grid(0.0, 1.0, 2**24).n == 2**24
    assert ds.ULA(16, 0.1, 1e-300).wavenumber == pytest.approx(2 * np.pi / 1e-300, rel=1e-15)


def test_search_grid_size_overflow_refused_fast():
    axis = ds.Grid(-80.0, 80.0, 10**6)
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="SearchGrid: the number of grid points"):
        ds.SearchGrid(axis, ds.Grid(-1.0, 1.0, 10**6), ds.Grid(-1.0, 1.0, 10**6), ds.Grid(-1.0, 1.0, 10**6))
    assert time.perf_counter() - t0 < 1.0
    # 10^6 * 10^6 * 10^3 * 3 fits 64 bits: size is exact, no wrap-around
    g = ds.SearchGrid(axis, ds.Grid(-1.0, 1.0, 10**6), ds.Grid(-1.0, 1.0, 1000), ds.Grid(-1.0, 1.0, 3))
    assert g.size == 10**6 * 10**6 * 1000 * 3


@pytest.mark.parametrize("target, name", [
    (ds.Target(0.0, a_r=1e308), "a_r"),
    (ds.Target(0.0, v_r=1e308), "v_r"),
    (ds.Target(0.0, omega_e=1e308), "omega_e"),
])
def test_target_phase_overflow_refused(target, name):
    for call in (lambda: ds.crb(ULA, SAMPLING, [target]),
                 lambda: ds.simulate(ULA, SAMPLING, [target], noise_power=1.0, seed=1),
                 lambda: _core.full_atom(ULA, SAMPLING, target.theta0_deg, target.omega_e, target.v_r, target.a_r)):
        with pytest.raises(ValueError, match=name):
            call()


@pytest.mark.parametrize("noise_power", [1e-320, 5e-324])
def test_crb_tiny_noise_power_refused(noise_power):
    with pytest.raises(ValueError, match="noise_power"):
        ds.crb(ULA, SAMPLING, [ds.Target(10.0)], noise_power=noise_power)
    with pytest.raises(ValueError, match="noise_power"):
        _core.crb(ULA, SAMPLING, [ds.Target(10.0)], _crb_options(noise_power=noise_power))


def test_crb_fim_overflow_refused():
    # each input finite, but |alpha|^2 / sigma^2 k0^2 ... overflows the FIM
    with pytest.raises(ValueError, match="crb: the Fisher information overflows"):
        ds.crb(ULA, SAMPLING, [ds.Target(10.0, amplitude=1e150)], noise_power=1e-150)


def test_crb_huge_sizes_answer_fast():
    big = ds.ULA(2**31 - 1, 0.1, 0.2)
    two = [ds.Target(10.0), ds.Target(-20.0, v_r=100.0)]
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="phasor steps"):
        ds.crb(big, SAMPLING, two)
    with pytest.raises(ValueError, match="n_snapshots"):
        ds.Sampling(25e6, 10**12)
    with pytest.raises(ValueError, match="targets: expected at most 256"):
        ds.crb(ULA, SAMPLING, [ds.Target(0.0)] * 257)
    # one target: the closed-form moments, no per-sample work; the answer is finite and positive or refused
    try:
        bound = ds.crb(big, SAMPLING, [ds.Target(10.0)])[0]
        assert np.isfinite(bound.v_r) and bound.v_r > 0
    except ValueError as e:
        assert "crb" in str(e) or "noise_power" in str(e)
    assert time.perf_counter() - t0 < 1.0


# --- bools, NumPy scalars, integer range, wrong types ---------------------------------------------------------

@pytest.mark.parametrize("call, name", [
    (lambda: ds.ULA(True, 0.1, 0.2), "n_sensors"),
    (lambda: ds.ULA(np.bool_(True), 0.1, 0.2), "n_sensors"),
    (lambda: ds.ULA(4, True, 0.2), "spacing"),
    (lambda: ds.Sampling(1e6, True), "n_snapshots"),
    (lambda: ds.Sampling(np.bool_(True), 10), "fs"),
    (lambda: ds.Target(True), "theta0_deg"),
    (lambda: ds.Target(0.0, amplitude=True), "amplitude"),
    (lambda: ds.Grid(0.0, 1.0, True), "Grid.n"),
    (lambda: ds.simulate(ULA, SAMPLING, [], noise_power=True, seed=1), "noise_power"),
    (lambda: _core.simulate(ULA, SAMPLING, [], True, 1), "noise_power"),
    (lambda: _core.simulate(ULA, SAMPLING, [], 1.0, True), "seed"),
    (lambda: _core.time_atom(ULA, SAMPLING, True, 0.0), "v_r"),
    (lambda: ds.crb(ULA, SAMPLING, [ds.Target(0.0)], noise_power=np.bool_(True)), "noise_power"),
    (lambda: setattr(_core.CrbOptions(), "noise_power", True), "noise_power"),
])
def test_bool_refused_where_a_number_is_expected(call, name):
    with pytest.raises(TypeError, match=name):
        call()


def test_numpy_scalars_accepted_where_python_ones_are():
    u = ds.ULA(np.int64(4), np.float32(0.1), np.float64(0.2))
    assert (u.n_sensors, u.wavelength) == (4, 0.2)
    assert u.spacing == pytest.approx(0.1, rel=1e-7)  # float32(0.1) widened
    s = ds.Sampling(np.int32(200000), np.uint16(200))
    assert (s.fs, s.n_snapshots) == (2e5, 200)
    t = ds.Target(np.float64(5.0), np.int8(0), v_r=np.float16(2.0), amplitude=np.complex64(1 + 1j))
    assert (t.theta0_deg, t.v_r, t.amplitude) == (5.0, 2.0, 1 + 1j)
    g = ds.Grid(np.int64(-1), np.int64(1), np.int64(3))
    assert g.points() == [-1.0, 0.0, 1.0]
    X = ds.simulate(u, s, [t], noise_power=np.float32(1.0), seed=np.uint64(3))
    np.testing.assert_allclose(X, _core.simulate(u, s, [t], 1.0, 3), rtol=0, atol=0)
    assert as_bool(np.bool_(True), "refine") is True
    assert as_int(np.int64(7), "n") == 7 and as_real(np.float32(0.5), "x") == 0.5
    est = ds.Estimator(u, s, grid=small_grid(), refine=np.bool_(False), backfit_cycles=np.int64(0))
    assert isinstance(est.estimate(X, n_targets=np.int64(1)).targets, list)


@pytest.mark.parametrize("call, exc, name", [
    (lambda: as_bool(1, "refine"), TypeError, "refine"),
    (lambda: as_int(np.bool_(True), "n"), TypeError, "n"),
    (lambda: as_int(2.0, "n"), TypeError, "n"),
    (lambda: as_int(np.float64(2.0), "n"), TypeError, "n"),
    (lambda: as_real(np.bool_(False), "x"), TypeError, "x"),
    (lambda: as_real(10**400, "x"), ValueError, "x"),
])
def test_facade_converters(call, exc, name):
    with pytest.raises(exc, match=f"^{name}: "):
        call()


@pytest.mark.parametrize("call, name", [
    (lambda: ds.ULA(2**31, 0.1, 0.2), "n_sensors"),
    (lambda: ds.ULA(-2**70, 0.1, 0.2), "n_sensors"),
    (lambda: ds.Sampling(1e6, 2**31), "n_snapshots"),
    (lambda: ds.Grid(0.0, 1.0, 2**40), "Grid.n"),
    (lambda: ds.ULA(4, 10**400, 0.2), "spacing"),
    (lambda: _core.simulate(ULA, SAMPLING, [], 1.0, 2**64), "seed"),
    (lambda: _core.simulate(ULA, SAMPLING, [], 1.0, -1), "seed"),
    (lambda: _core.simulate(ULA, SAMPLING, [], 1.0, 1, 2**31), "n_threads"),
])
def test_out_of_range_integers_name_the_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name}: expected"):
        call()


@pytest.mark.parametrize("call, name", [
    (lambda: ds.ULA("4", 0.1, 0.2), "n_sensors"),
    (lambda: ds.ULA(4.0, 0.1, 0.2), "n_sensors"),
    (lambda: ds.ULA(4, "0.1", 0.2), "spacing"),
    (lambda: ds.ULA(4, 0.1, 1j), "wavelength"),
    (lambda: ds.ULA(4, 0.1, None), "wavelength"),
    (lambda: ds.Sampling([1e6], 10), "fs"),
    (lambda: ds.Sampling(1e6, 10.5), "n_snapshots"),
    (lambda: ds.Target("a"), "theta0_deg"),
    (lambda: ds.Target(0.0, amplitude="1"), "amplitude"),
    (lambda: ds.Grid(0.0, 1.0, 3.0), "Grid.n"),
    (lambda: ds.SearchGrid(theta0_deg=(0.0, 1.0, 3)), "theta0_deg"),
    (lambda: ds.SearchGrid(a_r=None), "a_r"),
    (lambda: _core.crb("ula", SAMPLING, [ds.Target(0.0)], _core.CrbOptions()), "ula"),
    (lambda: _core.crb(ULA, ULA, [ds.Target(0.0)], _core.CrbOptions()), "sampling"),
    (lambda: _core.crb(ULA, SAMPLING, ds.Target(0.0), _core.CrbOptions()), "targets"),
    (lambda: _core.crb(ULA, SAMPLING, [ds.Target(0.0), 3], _core.CrbOptions()), r"targets\[1\]"),
    (lambda: _core.crb(ULA, SAMPLING, [ds.Target(0.0)], {}), "options"),
    (lambda: _core.simulate(ULA, SAMPLING, "targets", 1.0, 1), "targets"),
    (lambda: _core.simulate(ULA, SAMPLING, [], 1.0, 1.5), "seed"),
    (lambda: _core.time_atom(ULA, None, 0.0, 0.0), "sampling"),
    (lambda: _core.steering_atom(ULA, SAMPLING, "0", 0.0), "theta0_deg"),
    (lambda: _core.full_atom(ULA, SAMPLING, 0.0, 0.0, 0.0, []), "a_r"),
    (lambda: _core.decimation_factor(ULA, SAMPLING, ds.Grid(0, 1, 2), 1.0), "grid"),
    (lambda: _core.to_reference(ULA, ULA, 0.0, 0.0), "target"),
    (lambda: _core.from_reference(ULA, ds.Target(0.0), "0", 0.0), "reference_epoch"),
    (lambda: _core.cpi_centre(ULA), "sampling"),
    (lambda: _core.phase_centre(SAMPLING), "ula"),
    (lambda: setattr(_core.CrbOptions(), "reference_epoch", "0"), "reference_epoch"),
])
def test_wrong_types_name_the_argument(call, name):
    with pytest.raises(TypeError, match=f"^{name}: expected") as info:
        call()
    assert "incompatible" not in str(info.value)


@pytest.mark.parametrize("call", [
    lambda: _core.simulate(ds.ULA(2**31 - 1, 1e-9, 0.2), ds.Sampling(1e6, 2**31 - 1), [], 1.0, 1),
    lambda: ds.simulate(ds.ULA(2**31 - 1, 1e-9, 0.2), ds.Sampling(1e6, 2**31 - 1), [], noise_power=1.0, seed=1),
    lambda: _core.full_atom(ds.ULA(2**30, 1e-9, 0.2), ds.Sampling(1e6, 2**30), 0.0, 0.0, 0.0, 0.0),
    lambda: _core.steering_atom(ds.ULA(2**30, 1e-9, 0.2), ds.Sampling(1e6, 2**30), 0.0, 0.0),
], ids=["simulate", "ds.simulate", "full_atom", "steering_atom"])
def test_outputs_larger_than_memory_refused(call):
    t0 = time.perf_counter()
    with pytest.raises(MemoryError, match=r"cannot allocate an array of shape \(\d+, \d+\)"):
        call()
    assert time.perf_counter() - t0 < 1.0


# --- objects whose __init__ never ran -------------------------------------------------------------------------

BOUND_CLASSES = [getattr(_core, n) for n in dir(_core) if isinstance(getattr(_core, n), type)
                 and getattr(_core, n).__module__.startswith("dsrsic_cpp")]


def test_every_bound_class_is_covered():
    names = {c.__name__ for c in BOUND_CLASSES}
    assert {"ULA", "Sampling", "Target", "Grid", "SearchGrid", "Options", "Estimator", "CrbOptions"} <= names


@pytest.mark.parametrize("cls", BOUND_CLASSES, ids=lambda c: c.__name__)
def test_new_without_init_refused(cls):
    with pytest.raises(TypeError, match=rf"{cls.__name__}\.__new__: refused"):
        cls.__new__(cls)


@pytest.mark.parametrize("value", [
    ds.ULA(4, 0.1, 0.2), ds.Sampling(2e5, 200), ds.Target(10.0, 0.1, 5.0, 1.0, 2 - 1j), ds.Grid(-1.0, 1.0, 5),
    small_grid(), _core.Param.v_r,
], ids=lambda v: type(v).__name__)
def test_pickle_and_copy_still_work(value):
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(value, protocol=protocol))
        assert type(back) is type(value) and repr(back) == repr(value)
    assert repr(copy.copy(value)) == repr(value) and repr(copy.deepcopy(value)) == repr(value)


def test_pickled_state_is_validated_again():
    # a pickle whose state was edited is rebuilt through the constructor, hence validated
    good = pickle.dumps(ds.ULA(4, 0.1, 0.2), protocol=2)
    data = good.replace(b"G" + struct.pack(">d", 0.1), b"G" + struct.pack(">d", -0.1))
    assert data != good
    assert ds.ULA.__reduce__(ds.ULA(4, 0.1, 0.2)) == (ds.ULA, (4, 0.1, 0.2))
    with pytest.raises(ValueError, match="spacing"):
        pickle.loads(data)


# --- fork safety ----------------------------------------------------------------------------------------------

_FORK_CHILD = textwrap.dedent("""
    import os, sys
    import numpy as np
    import dsrsic_cpp as ds
    ula, smp = ds.ULA(8, 0.1, 0.2), ds.Sampling(2e6, 2000)
    t = [ds.Target(12.0, 0.1, 1200.0, 20.0, 2.0)]
    X = ds.simulate(ula, smp, t, noise_power=1.0, seed=5, n_threads=2)
    grid = ds.SearchGrid(ds.Grid(-60.0, 60.0, 61), ds.Grid(-0.5, 0.5, 3), ds.Grid(-8000.0, 8000.0, 41),
                         ds.Grid(-100.0, 100.0, 3))
    est = ds.Estimator(ula, smp, grid=grid, n_threads=2)
    parent = est.estimate(X, n_targets=1).targets[0].theta0_deg
    pid = os.fork()
    if pid == 0:
        Y = ds.simulate(ula, smp, t, noise_power=1.0, seed=5, n_threads=2)
        child = ds.Estimator(ula, smp, grid=grid, n_threads=2).estimate(Y, n_targets=1).targets[0].theta0_deg
        inherited = est.estimate(Y, n_targets=1).targets[0].theta0_deg  # the parent's 2-thread plan
        os._exit(0 if np.array_equal(X, Y) and child == parent and inherited == parent else 3)
    _, status = os.waitpid(pid, 0)
    sys.exit(os.waitstatus_to_exitcode(status))
""")


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_fork_child_after_two_thread_call_finishes_its_estimate():
    r = subprocess.run([sys.executable, "-c", _FORK_CHILD], capture_output=True, text=True, timeout=60,
                       env={**os.environ, "OMP_NUM_THREADS": "2"})
    assert r.returncode == 0, r.stderr


def _pool_task(seed: int) -> float:
    ula, smp = small_setup()
    X = ds.simulate(ula, smp, [ds.Target(12.0, 0.1, 1200.0, 20.0, 2.0)], noise_power=1.0, seed=seed,
                    n_threads=2)
    return ds.Estimator(ula, smp, grid=small_grid(), n_threads=2).estimate(X, n_targets=1).targets[0].theta0_deg


_POOL_SCRIPT = textwrap.dedent("""
    import multiprocessing, sys
    sys.path.insert(0, {tests!r})
    from test_hardening import _pool_task
    expected = [_pool_task(s) for s in (1, 2)]      # parent: multi-threaded OpenMP first
    with multiprocessing.get_context("fork").Pool(2) as pool:
        got = pool.map(_pool_task, [1, 2])
    sys.exit(0 if got == expected else 3)
""")


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="needs the fork start method")
def test_multiprocessing_fork_pool_works():
    script = _POOL_SCRIPT.format(tests=os.path.dirname(__file__))
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=90,
                       env={**os.environ, "OMP_NUM_THREADS": "2"})
    assert r.returncode == 0, r.stderr


def test_members_returned_by_reference_are_initialised_objects():
    # a SearchGrid's axes are references into it (no holder of their own): they must pass as arguments
    g = ds.SearchGrid()
    s = ds.SearchGrid(ds.Grid(-60.0, 60.0, 241), g.omega_e, g.v_r, g.a_r)
    assert (s.theta0_deg.n, s.omega_e.n, s.v_r.n, s.a_r.n) == (241, g.omega_e.n, g.v_r.n, g.a_r.n)


@pytest.mark.parametrize("n", [10**3, 10**6, 2**31 - 1])
def test_absurd_thread_counts_are_refused_before_any_thread_starts(n):
    # at most 4 OpenMP threads per processor: results do not depend on the count, and libgomp ends the process
    # when it cannot create the threads (issue 12)
    ula, sampling = ds.ULA(4, 0.1, 0.2), ds.Sampling(1e6, 1000)
    cap = 4 * (os.cpu_count() or 1)
    msg = r"n_threads: expected an integer in \[0, \d+\]"
    if n <= cap:
        pytest.skip("a machine with this many processors accepts the count")
    with pytest.raises(ValueError, match=msg):
        ds.Estimator(ula, sampling, n_threads=n)
    with pytest.raises(ValueError, match=msg):
        ds.simulate(ula, sampling, [], n_threads=n)
    with pytest.raises(ValueError, match=msg):
        ds.methods.create("music", ula, sampling, n_threads=n)
    with pytest.raises(ValueError, match=msg):
        ds.methods.create("joint_omp", ula, sampling, n_threads=n)
    ds.Estimator(ula, sampling, n_threads=4)  # always within the cap (4 per processor)
