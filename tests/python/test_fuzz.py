"""Property-based fuzzing of the bindings (issue 12): hypothesis draws the arguments of every public entry
point -- scalars of every kind (huge, tiny, non-finite, bool, NumPy, wrong type), sizes, array shapes,
dtypes, strides and values -- and each call may only return a valid result or raise ValueError / TypeError /
MemoryError with a message; anything else (a crash ends the run, any other exception, NaN in a result) fails.

Bounded for CI: derandomized (the same cases every run), no example database, `max_examples` per test as
below (6 tests x 150 = 900 cases in all), and small arrays (at most 6 x 96 samples), so the file runs in well under a minute.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import dsrsic_cpp as ds
from dsrsic_cpp import _core

CI = settings(max_examples=150, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])

ALLOWED = (ValueError, TypeError, MemoryError)

#: Any float, non-finite, denormal and extreme values included.
floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True),
                   st.sampled_from([0.0, -0.0, 5e-324, 1e-320, 1e-300, 1e300, 1e308, -1e308, 2.0**31, 0.1, 0.2]))
#: Integers around every boundary the library has (int32, uint64, 2^24 grid points, 0/1).
ints = st.one_of(st.integers(-3, 40),
                 st.sampled_from([2**24, 2**24 + 1, 2**31 - 1, 2**31, -2**31 - 1, 2**63, 2**64, 10**12, -1]),
                 st.integers())
#: Scalars of every kind a user may pass where a number is expected.
scalars = st.one_of(
    floats, ints, st.booleans(), st.complex_numbers(allow_nan=True, allow_infinity=True),
    floats.map(np.float64), floats.map(lambda x: np.float32(x) if abs(x) < 3e38 or not math.isfinite(x) else x),
    st.integers(-2**63, 2**63 - 1).map(np.int64), st.integers(0, 255).map(np.uint8), st.booleans().map(np.bool_),
    st.sampled_from([None, "1", b"1", [1.0], (1.0,), {}, object()]),
)


def _check_message(e: BaseException) -> None:
    assert isinstance(e, ALLOWED), f"{type(e).__name__}: {e}"
    msg = str(e)
    assert msg and "incompatible" not in msg, msg


def _call(fn, *args, **kwargs):
    """fn(...) or None when it raised an allowed exception with a message."""
    try:
        return fn(*args, **kwargs)
    except ALLOWED as e:
        _check_message(e)
        return None


@CI
@given(n=scalars, d=scalars, lam=scalars, fs=scalars, k=scalars)
def test_ula_and_sampling(n, d, lam, fs, k):
    ula = _call(ds.ULA, n, d, lam)
    if ula is not None:
        assert ula.n_sensors >= 1 and math.isfinite(ula.wavenumber) and ula.wavenumber > 0
        assert math.isfinite((ula.n_sensors - 1) * ula.spacing * ula.wavenumber)
    smp = _call(ds.Sampling, fs, k)
    if smp is not None:
        assert smp.n_snapshots >= 1 and math.isfinite(1.0 / smp.fs) and math.isfinite(smp.duration)


@CI
@given(lo=scalars, hi=scalars, n=st.one_of(st.integers(-2, 50), scalars))
def test_grid(lo, hi, n):
    g = _call(ds.Grid, lo, hi, n)
    if g is None:
        return
    p = np.asarray(g.points())
    assert p.shape == (g.n,) and np.all(np.isfinite(p)) and math.isfinite(g.step)
    assert p[0] == g.lo and p[-1] == g.hi and np.all(np.diff(p) > 0)
    sg = _call(ds.SearchGrid, ds.Grid(-10.0, 10.0, 3), g, g, g)
    if sg is not None:
        assert sg.size == 3 * g.n**3


targets = st.builds(
    lambda th, w, v, a, amp: _call(ds.Target, th, w, v, a, amp),
    st.one_of(st.floats(-90, 90), scalars), st.one_of(st.floats(-1, 1), scalars),
    st.one_of(st.floats(-5000, 5000), scalars), st.one_of(st.floats(-200, 200), scalars),
    st.one_of(st.complex_numbers(max_magnitude=10), scalars))
small_ulas = st.builds(ds.ULA, st.integers(1, 6), st.floats(0.01, 1.0), st.floats(0.05, 1.0))
small_samplings = st.builds(ds.Sampling, st.floats(1e3, 1e7), st.integers(1, 96))


@CI
@given(ula=small_ulas, smp=small_samplings, ts=st.lists(targets, min_size=0, max_size=4), noise=scalars,
       epoch=st.one_of(st.floats(-1, 1), scalars), seed=st.one_of(st.integers(0, 2**64 - 1), scalars))
def test_crb_and_simulate(ula, smp, ts, noise, epoch, seed):
    ts = [t for t in ts if t is not None]
    out = _call(ds.crb, ula, smp, ts, noise_power=noise, reference_epoch=epoch)
    if out is not None:
        for b in out:
            v = np.array([b.theta0_deg, b.omega_e, b.v_r, b.a_r])
            assert not np.any(np.isnan(v)) and np.all(v >= 0)
    X = _call(ds.simulate, ula, smp, ts, noise_power=noise, seed=seed)
    if X is not None:
        assert X.shape == (ula.n_sensors, smp.n_snapshots) and np.all(np.isfinite(X))


@CI
@given(ula=small_ulas, smp=small_samplings, th=scalars, w=scalars, v=scalars, a=scalars)
def test_atoms(ula, smp, th, w, v, a):
    for fn, args, shape in ((_core.time_atom, (v, a), (smp.n_snapshots,)),
                            (_core.steering_atom, (th, w), (ula.n_sensors, smp.n_snapshots)),
                            (_core.full_atom, (th, w, v, a), (ula.n_sensors, smp.n_snapshots))):
        A = _call(fn, ula, smp, *args)
        if A is not None:
            assert A.shape == shape and np.all(np.isfinite(A))


ULA, SAMPLING = ds.ULA(4, 0.1, 0.2), ds.Sampling(2e5, 64)
GRID = ds.SearchGrid(ds.Grid(-60.0, 60.0, 13), ds.Grid(0.0, 0.0, 1), ds.Grid(-3000.0, 3000.0, 9),
                     ds.Grid(0.0, 0.0, 1))
ESTIMATOR = ds.Estimator(ULA, SAMPLING, grid=GRID, refine=False, backfit_cycles=0)

dtypes = st.sampled_from([np.complex128, np.complex64, np.float64, np.float32, np.int32, np.int8, np.uint16,
                          np.bool_, np.float16, "<c16", ">c16", ">f8", "U3", "O", "M8[s]"])
shapes = st.one_of(st.just((4, 64)), st.just((1, 4, 64)), st.just((2, 4, 64)),
                   hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=8))


@st.composite
def arrays(draw):
    dtype = np.dtype(draw(dtypes))
    shape = draw(shapes)
    if dtype.kind in "UOM":
        return np.zeros(shape, dtype=dtype)
    elements = None
    if dtype.kind in "fc":
        width = 16 if dtype == np.float16 else 32  # every drawn value representable in the dtype
        elements = st.one_of(st.just(0.0), st.floats(-1e3, 1e3, width=width), st.sampled_from([np.nan, np.inf]))
    X = draw(hnp.arrays(dtype, shape, elements=elements))
    layout = draw(st.sampled_from(["c", "f", "strided", "readonly", "broadcast"]))
    if layout == "f":
        X = np.asfortranarray(X)
    elif layout == "strided" and X.ndim >= 1:
        X = np.repeat(X, 2, axis=-1)[..., ::2]
    elif layout == "readonly":
        X.setflags(write=False)
    elif layout == "broadcast" and X.ndim >= 1 and X.size:
        X = np.broadcast_to(X[..., :1], X.shape)
    return X


#: n_targets of estimate(): integers outside the int32 range are left out -- the facade (__init__.py, estimator
#: side of issue 12, a later session) has no upper bound yet; test_n_targets_int32_overflow below records it.
n_targets = st.one_of(st.none(), st.integers(-1, 3), scalars).filter(
    lambda n: not (isinstance(n, (int, np.integer)) and not isinstance(n, (bool, np.bool_)) and abs(int(n)) >= 2**31))


def test_n_targets_int32_overflow():
    with pytest.raises(ALLOWED) as info:
        ESTIMATOR.estimate(np.zeros((4, 64), complex), n_targets=2**31)
    _check_message(info.value)


@CI
@given(X=arrays(), n=n_targets)
def test_estimate_arrays(X, n):
    batch = X.ndim == 3
    res = _call(ESTIMATOR.estimate_batch if batch else ESTIMATOR.estimate, X, n_targets=n)
    if res is None:
        return
    for r in res if batch else [res]:
        for t in r.targets:
            assert math.isfinite(t.theta0_deg) and -90.0 <= t.theta0_deg <= 90.0
            assert math.isfinite(t.v_r) and np.isfinite(t.amplitude)


@CI
@given(data=st.data())
def test_value_type_pickles_roundtrip(data):
    import pickle

    value = data.draw(st.one_of(small_ulas, small_samplings, st.builds(ds.Grid, st.just(-1.0), st.just(1.0),
                                                                       st.integers(2, 9)),
                                st.builds(ds.Target, st.floats(-90, 90), st.floats(-1, 1))))
    back = pickle.loads(pickle.dumps(value, protocol=data.draw(st.integers(0, pickle.HIGHEST_PROTOCOL))))
    assert type(back) is type(value) and repr(back) == repr(value)
