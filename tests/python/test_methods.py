"""The method registry (dsrsic_cpp.methods) and the compiled baselines against the NumPy references
(dsrsic_cpp.reference.baselines) and textbook implementations written here (issue 9, acceptance 1-3, 5).

Tolerances: spectra 1e-9 relative (2-norm; same maths, other eigensolver: the noise projector agrees to
~1e-14, the largest MUSIC values 1/Q amplify that by <1e4 at 0 dB); angles of the same algorithm 1e-9 deg;
vs the textbook implementations: MUSIC peaks 1e-6 deg, ESPRIT 1e-6 deg; Joint-SPICE powers 1e-7 relative
(CG to 1e-12 vs a direct solve, 30 multiplicative updates); amplitudes 1e-9.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

import dsrsic_cpp as ds
from dsrsic_cpp import methods
from dsrsic_cpp.reference import baselines as ref

ULA = ds.ULA(8, 0.1, 0.2)
SMP = ds.Sampling(1e6, 1000)
#: the 0.5-deg theta grid the textbook comparisons below use (the default grid of M = 8 has 1-deg steps)
HALF_DEG = ds.SearchGrid()
THETA = ds.Grid(-90.0, 90.0, 361)
STATIC = [(-40.0, 1200.0, 1 + 0.3j), (-7.3, -800.0, 1.0), (18.2, 300.0, 0.8j), (51.7, 2300.0, 1.0)]


def static_cpi(noise, seed, sampling=SMP, ula=ULA):
    return ds.simulate(ula, sampling, [ds.Target(t, 0.0, v, 0.0, a) for t, v, a in STATIC], noise_power=noise,
                       seed=seed)


def spectral_grid(theta=THETA):
    return ds.SearchGrid(theta, ds.Grid(0.0, 0.0, 1), ds.Grid(0.0, 0.0, 1), ds.Grid(0.0, 0.0, 1))


def joint_grid():
    return ds.SearchGrid(ds.Grid(-30.0, 30.0, 21), ds.Grid(0.0, 0.0, 1), ds.Grid(-2000.0, 2000.0, 11),
                         ds.Grid(0.0, 0.0, 1))


def rel_err(actual, desired):
    return np.linalg.norm(np.asarray(actual) - desired) / np.linalg.norm(desired)


@pytest.mark.parametrize(("cls", "options"), [
    (methods.Music, ds._core.MusicOptions()), (methods.Cbf, ds._core.CbfOptions()),
    (methods.Esprit, ds._core.EspritOptions()), (methods.JointOmp, ds._core.JointOmpOptions()),
    (methods.JointSpice, ds._core.JointSpiceOptions())])
def test_python_defaults_are_the_cpp_defaults(cls, options):
    import inspect

    params = {k: v.default for k, v in inspect.signature(cls).parameters.items() if v.kind == v.KEYWORD_ONLY}
    assert params == {k: getattr(options, k) for k in params}
    assert set(params) == {k for k in dir(options) if not k.startswith("_") and k != "validate"}


def test_names_and_create():
    assert methods.names() == ["dsrsic", "music", "cbf", "esprit", "joint_omp", "joint_spice", "grid4d"]
    for name in methods.names():
        assert methods.create(name, ULA, SMP, joint_grid() if "joint" in name else None).name == name
    with pytest.raises(ValueError, match="name: expected one of"):
        methods.create("lasso", ULA, SMP)
    with pytest.raises(TypeError, match="name: expected a str"):
        methods.create(3, ULA, SMP)


# --- acceptance 1: C++ vs the NumPy reference ---------------------------------------------------------------

@pytest.mark.parametrize(("sub_cpi", "decimation"), [(1, 1), (10, 1), (1, 3), (4, 7)])
@pytest.mark.parametrize("name", ["music", "cbf"])
def test_spectral_methods_match_reference(name, sub_cpi, decimation):
    X = static_cpi(1.0, 100 + sub_cpi + decimation)
    m = methods.create(name, ULA, SMP, spectral_grid(), sub_cpi=sub_cpi, decimation=decimation)
    s = m.spectrum(X, 4)
    if name == "music":
        theta, values = ref.music_spectrum(ULA, X, THETA, 4, sub_cpi, decimation)
        peaks = ref.music(ULA, X, THETA, 4, sub_cpi, decimation)
    else:
        theta, values = ref.cbf_spectrum(ULA, X, THETA, sub_cpi, decimation)
        peaks = ref.cbf(ULA, X, THETA, 4, sub_cpi, decimation)
    np.testing.assert_allclose(s.theta_deg, theta, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rel_err(s.values, values), 0, atol=1e-9)
    r = m.estimate(X, 4)
    assert [t.grid_index[0] for t in r.targets] == [i for i, _ in peaks]
    np.testing.assert_allclose([t.theta0_deg for t in r.targets], [th for _, th in peaks], rtol=0, atol=1e-9)
    assert r.n_snapshots_used == len(range(0, SMP.n_snapshots // sub_cpi, decimation))


@pytest.mark.parametrize(("sub_cpi", "decimation"), [(1, 1), (10, 1), (2, 5)])
def test_esprit_matches_reference(sub_cpi, decimation):
    X = static_cpi(1.0, 7)
    r = methods.create("esprit", ULA, SMP, sub_cpi=sub_cpi, decimation=decimation).estimate(X, 4)
    theta, power = ref.esprit(ULA, X, 4, sub_cpi, decimation)
    np.testing.assert_allclose([t.theta0_deg for t in r.targets], theta, rtol=0, atol=1e-9)
    np.testing.assert_allclose([t.peak for t in r.targets], power, rtol=1e-9)


@pytest.mark.parametrize("use_fft", [True, False])
def test_joint_omp_matches_reference(use_fft):
    rng = np.random.default_rng(3)
    X = ds.simulate(ULA, ds.Sampling(1e6, 300), [ds.Target(7.0, 0.0, 650.0, 0.0, 1.0), ds.Target(-13.0, 0.0, -900.0,
                    0.0, 0.7j)], noise_power=0.5, seed=int(rng.integers(2**32)))
    grid = ds.SearchGrid(ds.Grid(-30, 30, 21), ds.Grid(-0.2, 0.2, 2), ds.Grid(-2000, 2000, 11), ds.Grid(-50, 50, 2))
    m = methods.create("joint_omp", ULA, ds.Sampling(1e6, 300), grid, decimation=2, use_fft=use_fft)
    assert m.fft_len == (250 if use_fft else 0)  # lambda fs / (D dv) = 0.2 * 1e6 / (2 * 400)
    r = m.estimate(X, 3)
    support, s, res = ref.joint_omp(ULA, ds.Sampling(1e6, 300), grid, X, 3, decimation=2)
    shape = (21, 2, 2, 11)  # flat order (theta, omega, a_r, v_r)
    assert [np.ravel_multi_index((g[0], g[1], g[3], g[2]), shape) for g in (t.grid_index for t in r.targets)] \
        == support
    np.testing.assert_allclose([t.amplitude for t in r.targets], s, rtol=1e-9)
    np.testing.assert_allclose([t.residual_energy / 2 for t in r.targets], res, rtol=1e-9)
    assert not math.isnan(r.targets[0].omega_e) and not math.isnan(r.targets[0].a_r)  # grid axes given


def test_joint_spice_matches_reference():
    smp = ds.Sampling(1e6, 160)
    X = ds.simulate(ULA, smp, [ds.Target(6.0, 0.0, 400.0, 0.0, 1.0), ds.Target(-12.0, 0.0, -800.0, 0.0, 0.5)],
                    noise_power=0.3, seed=11)
    m = methods.create("joint_spice", ULA, smp, joint_grid(), decimation=2, max_iterations=30, tol=1e-9,
                       cg_tol=1e-12)
    p, info = m.powers(X)
    p_ref, obj_ref, it_ref, _ = ref.joint_spice(ULA, smp, joint_grid(), X, decimation=2, max_iterations=30,
                                                tol=1e-9)
    assert info.iterations == it_ref
    np.testing.assert_allclose(rel_err(p, p_ref), 0, atol=1e-7)
    np.testing.assert_allclose(info.objective, obj_ref, rtol=1e-9)
    r = m.estimate(X, 2)
    peaks = ref.joint_spice_peaks(p_ref, joint_grid(), 2)
    assert [t.grid_index[0] * 11 + t.grid_index[2] for t in r.targets] == peaks


# --- acceptance 2: noise-free recovery ------------------------------------------------------------------------

def test_noise_free_static_sources():
    X = static_cpi(0.0, 0)
    truth = sorted(t for t, _, _ in STATIC)
    music = methods.create("music", ULA, SMP).estimate(X, 4)  # default grid 0.5 deg, 3 parabolic refinements
    np.testing.assert_allclose(sorted(t.theta0_deg for t in music.targets), truth, rtol=0, atol=1e-3)
    esprit = methods.create("esprit", ULA, SMP).estimate(X, 4)
    np.testing.assert_allclose(sorted(t.theta0_deg for t in esprit.targets), truth, rtol=0, atol=1e-6)


@pytest.mark.parametrize("name", ["joint_omp", "joint_spice"])
def test_joint_methods_recover_on_grid_atoms(name):
    smp = ds.Sampling(1e6, 200)
    X = ds.simulate(ULA, smp, [ds.Target(12.0, 0.0, 800.0, 0.0, 1.0 + 0.5j), ds.Target(-18.0, 0.0, -1200.0, 0.0,
                    -0.6)], noise_power=0.0)
    opts = {"max_iterations": 60, "tol": 1e-6} if name == "joint_spice" else {}
    r = methods.create(name, ULA, smp, joint_grid(), decimation=2, **opts).estimate(X, 2)
    assert {(t.theta0_deg, t.v_r) for t in r.targets} == {(12.0, 800.0), (-18.0, -1200.0)}
    amps = {round(t.theta0_deg): t.amplitude for t in r.targets}
    np.testing.assert_allclose([amps[12], amps[-18]], [1.0 + 0.5j, -0.6], rtol=0, atol=1e-9)
    assert all(math.isnan(t.omega_e) and math.isnan(t.a_r) for t in r.targets)  # one-point axes: not estimated


@pytest.mark.parametrize(("noise", "seed"), [(0.0, 0), (0.1, 1), (1.0, 2), (10.0, 3)])
def test_spice_objective_non_increasing(noise, seed):
    smp = ds.Sampling(1e6, 200)
    X = ds.simulate(ULA, smp, [ds.Target(3.3, 0.0, 500.0), ds.Target(-21.0, 0.0, -700.0, 0.0, 0.3)],
                    noise_power=noise, seed=seed)
    _, info = methods.create("joint_spice", ULA, smp, joint_grid(), decimation=2, max_iterations=25,
                             tol=1e-9).powers(X)
    obj = np.asarray(info.objective)
    assert len(obj) == 25 and info.status == "max_iterations"
    # Non-increasing up to the CG tolerance (1e-9 relative residual).
    assert np.all(np.diff(obj) <= 1e-9 * obj[:-1]), np.diff(obj).max()


# --- acceptance 3: textbook implementations written here ------------------------------------------------------

def _textbook_music(X, n_src, theta):
    R = X @ X.conj().T / X.shape[1]
    w, V = np.linalg.eigh(R)
    En = V[:, : ULA.n_sensors - n_src]
    A = np.exp(-2j * np.pi / ULA.wavelength * ULA.spacing * np.outer(np.arange(ULA.n_sensors),
                                                                      np.sin(np.deg2rad(theta))))
    return np.sum(np.abs(En.conj().T @ A) ** 2, axis=0) / ULA.n_sensors


def test_music_and_esprit_against_textbook_on_noisy_data():
    X = static_cpi(2.0, 42)
    theta = np.linspace(-90, 90, 361)
    q = _textbook_music(X, 4, theta)
    s = methods.create("music", ULA, SMP, HALF_DEG).spectrum(X, 4)
    np.testing.assert_allclose(rel_err(s.values, 1 / q), 0, atol=1e-9)
    # Peaks: the local maxima, refined as music.hpp documents (parabola on Q, step h, then h/8 three times).
    peaks = []
    for i in np.flatnonzero((q[1:-1] < q[:-2]) & (q[1:-1] <= q[2:])) + 1:
        th, h = theta[i], 0.5
        for _ in range(4):
            fm, f0, fp = (_textbook_music(X, 4, np.array([th - h, th, th + h])))
            th += np.clip(0.5 * h * (fm - fp) / (fm - 2 * f0 + fp), -h, h)  # vertex of the parabola
            h /= 8
        peaks.append((q[i], th))
    expected = [th for _, th in sorted(peaks)[:4]]
    got = [t.theta0_deg for t in methods.create("music", ULA, SMP, HALF_DEG).estimate(X, 4).targets]
    np.testing.assert_allclose(sorted(got), sorted(expected), rtol=0, atol=1e-6)
    # TLS-ESPRIT via the SVD of [E1 E2] (the library uses the eigenvectors of its Gram matrix).
    _, V = np.linalg.eigh(X @ X.conj().T / X.shape[1])
    Es = V[:, -4:]
    _, _, Wh = np.linalg.svd(np.hstack([Es[:-1], Es[1:]]))
    W = Wh.conj().T
    phi = np.linalg.eigvals(-W[:4, 4:] @ np.linalg.inv(W[4:, 4:]))
    tb = np.rad2deg(np.arcsin(-np.angle(phi) / (2 * np.pi / ULA.wavelength * ULA.spacing)))
    got = [t.theta0_deg for t in methods.create("esprit", ULA, SMP).estimate(X, 4).targets]
    np.testing.assert_allclose(sorted(got), sorted(tb), rtol=0, atol=1e-6)


# --- acceptance 5: threads and the GIL ------------------------------------------------------------------------

def _cases():
    # Sizes above the parallel thresholds (spectra: grid x M^2 >= 2e5; joint operators >= 2e6 multiply-adds).
    smp = ds.Sampling(1e6, 2000)
    X = ds.simulate(ULA, smp, [ds.Target(3.3, 0.0, 500.0), ds.Target(-21.0, 0.0, -700.0, 0.0, 0.3)],
                    noise_power=0.5, seed=9)
    fine = spectral_grid(ds.Grid(-90.0, 90.0, 3601))
    wide = ds.SearchGrid(ds.Grid(-60.0, 60.0, 61), ds.Grid(0.0, 0.0, 1), ds.Grid(-4000.0, 4000.0, 41),
                         ds.Grid(0.0, 0.0, 1))
    return [("music", smp, fine, {}), ("cbf", smp, fine, {"sub_cpi": 10}), ("joint_omp", smp, wide, {}),
            ("joint_spice", smp, wide, {"max_iterations": 2, "max_cg_iterations": 10})], X


def test_results_independent_of_thread_count():
    cases, X = _cases()
    for name, smp, grid, opts in cases:
        r1 = methods.create(name, ULA, smp, grid, n_threads=1, **opts).estimate(X, 2)
        r2 = methods.create(name, ULA, smp, grid, n_threads=2, **opts).estimate(X, 2)
        assert repr(r1) == repr(r2), name  # repr: exact (shortest round-trip floats) and NaN-safe


def test_estimate_releases_the_gil():
    """The main thread keeps running Python while another thread is inside estimate()."""
    smp = ds.Sampling(1e6, 2000)
    X = ds.simulate(ULA, smp, [ds.Target(3.3, 0.0, 500.0)], noise_power=1.0, seed=1)
    m = methods.create("joint_spice", ULA, smp, joint_grid(), max_iterations=8, tol=1e-9, n_threads=1)
    t0 = time.perf_counter()
    m.estimate(X, 1)
    duration = time.perf_counter() - t0
    worker = threading.Thread(target=m.estimate, args=(X, 1))
    stamps = []
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    gaps = np.diff(stamps) if len(stamps) > 1 else np.array([duration])
    assert gaps.max() < 0.5 * duration, (gaps.max(), duration)


# --- bad input, NaN fields, memory ----------------------------------------------------------------------------

def test_fields_not_estimated_are_nan():
    X = static_cpi(1.0, 5)
    for name in ("music", "cbf", "esprit"):
        r = methods.create(name, ULA, SMP).estimate(X, 2)
        t = r.targets[0]
        assert all(math.isnan(v) for v in (t.omega_e, t.v_r, t.a_r, t.amplitude.real, t.detection_statistic,
                                           t.crb.theta0_deg, r.noise_power))
        assert not math.isnan(t.theta0_deg)
        assert isinstance(r, ds.Result) and r.method == name


@pytest.mark.parametrize("name", ["music", "cbf", "esprit", "joint_omp", "joint_spice"])
def test_bad_inputs_named(name):
    grid = joint_grid() if "joint" in name else None
    m = methods.create(name, ULA, SMP, grid, **({"max_iterations": 2, "max_cg_iterations": 5} if name == "joint_spice" else {}))
    X = static_cpi(1.0, 6)
    with pytest.raises(ValueError, match=r"X: expected shape \(8, 1000\)"):
        m.estimate(X[:, :999], 2)
    with pytest.raises(ValueError, match="X: expected a 2-D array"):
        m.estimate(X[None], 2)
    with pytest.raises(TypeError, match="X: expected a complex array"):
        m.estimate(np.full((8, 1000), "a"), 2)
    Xn = X.copy()
    Xn[2, 5] = np.nan
    with pytest.raises(ValueError, match=r"X: contains NaN or Inf at \(2, 5\)"):
        m.estimate(Xn, 2)
    with pytest.raises(ValueError, match="n_targets"):
        m.estimate(X, None)
    with pytest.raises(ValueError, match="n_targets"):
        m.estimate(X, 0)
    with pytest.raises(TypeError, match="n_targets: expected an integer"):
        m.estimate(X, 1.5)
    with pytest.raises(ValueError, match="decimation"):
        methods.create(name, ULA, SMP, grid, decimation=0)
    with pytest.raises(TypeError, match="decimation: expected an integer"):
        methods.create(name, ULA, SMP, grid, decimation=2.0)
    with pytest.raises(TypeError, match="unexpected keyword"):
        methods.create(name, ULA, SMP, grid, bogus=1)
    with pytest.raises(TypeError, match="ula: expected ULA"):
        methods.create(name, "ula", SMP, grid)
    with pytest.raises(TypeError, match="grid: expected SearchGrid"):
        methods.create(name, ULA, SMP, ds.Grid(0, 1, 2))
    # complex64 input is accepted (converted) and gives the complex128 answer within float rounding.
    r64 = m.estimate(X.astype(np.complex64), 2)
    r128 = m.estimate(X.astype(np.complex64).astype(np.complex128), 2)
    assert [t.theta0_deg for t in r64.targets] == [t.theta0_deg for t in r128.targets]


@pytest.mark.parametrize(("name", "opts", "match"), [
    ("music", {"sub_cpi": 1001}, "sub_cpi"), ("music", {"peak_refinements": 21}, "peak_refinements"),
    ("cbf", {"decimation": 1001}, "decimation"), ("esprit", {"sub_cpi": 0}, "sub_cpi"),
    ("joint_spice", {"tol": 0.0}, "tol"), ("joint_spice", {"cg_tol": 0.5}, "cg_tol"),
    ("joint_spice", {"max_iterations": 0}, "max_iterations"), ("joint_omp", {"n_threads": -1}, "n_threads")])
def test_bad_options_named(name, opts, match):
    with pytest.raises(ValueError, match=match):
        methods.create(name, ULA, SMP, joint_grid() if "joint" in name else None, **opts)


def test_n_targets_limits_and_spectrum_argument():
    X = static_cpi(1.0, 8)
    with pytest.raises(ValueError, match="n_targets: MUSIC needs 1 <= n_targets < M = 8"):
        methods.create("music", ULA, SMP).estimate(X, 8)
    with pytest.raises(ValueError, match="n_targets"):
        methods.create("music", ULA, SMP).spectrum(X)
    assert methods.create("cbf", ULA, SMP).spectrum(X).values.shape == (ds.default_grid(ULA, SMP).theta0_deg.n,)


def test_aliasing_and_memory_refused_before_allocation():
    big = ds.SearchGrid(ds.Grid(-90, 90, 3601), ds.Grid(-0.5, 0.5, 101), ds.Grid(-2000, 2000, 1601),
                        ds.Grid(-100, 100, 3))
    with pytest.raises(ValueError, match=r"MiB, over the memory budget of 1024 MiB"):
        methods.create("joint_spice", ULA, SMP, big)
    # a theta grid whose MUSIC spectrum would not fit is refused already by Grid (at most 2^24 points)
    with pytest.raises(ValueError, match=r"Grid.n: expected an integer in \[1, 16777216\]"):
        methods.create("music", ULA, SMP, spectral_grid(ds.Grid(-90.0, 90.0, 2_000_000_000)))
    # v_r band 4000 m/s / 0.2 m = 20 kHz; fs / 50 = 20 kHz aliases.
    with pytest.raises(ValueError, match=r"decimation: D = 50 .* atoms would alias"):
        methods.create("joint_omp", ULA, SMP, joint_grid(), decimation=50)


def test_dsrsic_and_grid4d_wrap_the_estimator():
    X = ds.simulate(ULA, SMP, [ds.Target(10.0, 0.0, 1000.0, 0.0, 3.0)], noise_power=1.0, seed=4)
    grid = ds.SearchGrid(ds.Grid(-30, 30, 31), ds.Grid(0, 0, 1), ds.Grid(-2000, 2000, 21), ds.Grid(0, 0, 1))
    a = methods.create("dsrsic", ULA, SMP, grid).estimate(X, 1)
    b = ds.Estimator(ULA, SMP, grid).estimate(X, 1)
    assert repr(a) == repr(b)
    c = methods.create("grid4d", ULA, SMP, grid).estimate(X, 1)
    assert repr(c) == repr(ds.Estimator(ULA, SMP, grid, search="direct4d").estimate(X, 1))
    with pytest.raises(TypeError, match="search"):
        methods.create("grid4d", ULA, SMP, grid, search="decomposed")
