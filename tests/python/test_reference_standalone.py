"""Tests of the NumPy reference estimator (``dsrsic_cpp.reference``) on its own.

The compiled module is not needed: array, sampling, grid and target descriptions are ``SimpleNamespace``
stand-ins with the attribute names of the pybind11 classes. Problems are small (M = 8, K = 2000,
fs = 2 MHz, i.e. T = 1 ms) so the whole file runs in a few seconds.
"""

from __future__ import annotations

import cmath
import math
import types

import numpy as np
import pytest

from dsrsic_cpp import reference
from dsrsic_cpp.results import Result, TargetEstimate

# ----------------------------------------------------------------------------------------------------------
# Stand-ins for the compiled parameter classes
# ----------------------------------------------------------------------------------------------------------


def make_ula(n_sensors=8, spacing=0.1, wavelength=0.2):
    return types.SimpleNamespace(n_sensors=n_sensors, spacing=spacing, wavelength=wavelength)


def make_sampling(fs=2e6, n_snapshots=2000):
    return types.SimpleNamespace(fs=fs, n_snapshots=n_snapshots)


def make_axis(lo, hi, n):
    return types.SimpleNamespace(lo=lo, hi=hi, n=n)


def make_grid(theta=(-90.0, 90.0, 361), omega=(-0.5, 0.5, 5), v=(-8000.0, 8000.0, 321), a=(-100.0, 100.0, 3)):
    """SearchGrid stand-in; the defaults are the documented defaults of ``SearchGrid()``."""
    return types.SimpleNamespace(
        theta0_deg=make_axis(*theta), omega_e=make_axis(*omega), v_r=make_axis(*v), a_r=make_axis(*a)
    )


def small_grid():
    """1 deg x 0.25 1/s x 50 m/s x 100 m/s^2 over a reduced box (fast)."""
    return make_grid(theta=(-30.0, 30.0, 61), v=(-2000.0, 2000.0, 81))


def make_target(theta0_deg, omega_e=0.0, v_r=0.0, a_r=0.0, amplitude=1.0):
    return types.SimpleNamespace(theta0_deg=theta0_deg, omega_e=omega_e, v_r=v_r, a_r=a_r, amplitude=amplitude)


def axis_value(axis, i):
    return axis.lo + i * (axis.hi - axis.lo) / (axis.n - 1) if axis.n > 1 else axis.lo


K0 = 2 * np.pi / 0.2  # wavenumber of the default wavelength


# ----------------------------------------------------------------------------------------------------------
# Atoms
# ----------------------------------------------------------------------------------------------------------


def test_time_atom_closed_form():
    rng = np.random.default_rng(1)
    ula, smp = make_ula(), make_sampling(fs=1e5, n_snapshots=9)
    v, a = rng.uniform(-5000, 5000), rng.uniform(-100, 100)
    t = np.sort(rng.uniform(0, 1e-3, 7))
    expected = np.array([cmath.exp(-1j * K0 * (v * tk + 0.5 * a * tk * tk)) for tk in t])
    np.testing.assert_allclose(reference.time_atom(ula, smp, v, a, t), expected, rtol=0, atol=1e-12)
    # default times t_k = k/fs
    expected = np.array([cmath.exp(-1j * K0 * (v * k / 1e5 + 0.5 * a * (k / 1e5) ** 2)) for k in range(9)])
    np.testing.assert_allclose(reference.time_atom(ula, smp, v, a), expected, rtol=0, atol=1e-12)


def test_steering_atom_closed_form():
    rng = np.random.default_rng(2)
    ula, smp = make_ula(n_sensors=5, spacing=0.07), make_sampling(fs=1e5, n_snapshots=6)
    theta, omega = rng.uniform(-80, 80), rng.uniform(-0.5, 0.5)
    s0 = math.sin(math.radians(theta))
    expected = np.array(
        [[cmath.exp(-1j * K0 * m * 0.07 * (s0 + omega * k / 1e5)) for k in range(6)] for m in range(5)]
    )
    np.testing.assert_allclose(reference.steering_atom(ula, smp, theta, omega), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("n_sensors", [1, 2, 5])
def test_full_atom_closed_form_and_factorisation(n_sensors):
    rng = np.random.default_rng(3 + n_sensors)
    ula, smp = make_ula(n_sensors=n_sensors), make_sampling(fs=2e6, n_snapshots=2000)
    theta, omega, v, a = rng.uniform(-60, 60), rng.uniform(-0.5, 0.5), rng.uniform(-8e3, 8e3), rng.uniform(-1e2, 1e2)
    A = reference.full_atom(ula, smp, theta, omega, v, a)
    assert A.shape == (n_sensors, 2000)
    assert A.dtype == np.complex128
    s0 = math.sin(math.radians(theta))
    for m, k in [(0, 0), (n_sensors - 1, 1999), (n_sensors // 2, 777)]:
        tk = k / 2e6
        psi = K0 * (m * 0.1 * (s0 + omega * tk) + v * tk + 0.5 * a * tk * tk)
        assert abs(A[m, k] - cmath.exp(-1j * psi)) < 1e-12
    A_SA = reference.steering_atom(ula, smp, theta, omega)
    d_TA = reference.time_atom(ula, smp, v, a)
    np.testing.assert_allclose(A, A_SA * d_TA[None, :], rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.abs(A), 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.vdot(A, A).real, n_sensors * 2000, rtol=1e-12)


def test_simulate_signal_and_noise():
    ula, smp = make_ula(), make_sampling()
    targets = [make_target(12.0, 0.1, 300.0, -20.0, 0.5 + 0.5j), make_target(-40.0, 0.0, -1500.0, 0.0, 2.0)]
    X0 = reference.simulate(ula, smp, targets, noise_power=0.0)
    expected = sum(tg.amplitude * reference.full_atom(ula, smp, tg.theta0_deg, tg.omega_e, tg.v_r, tg.a_r)
                   for tg in targets)
    np.testing.assert_allclose(X0, expected, rtol=0, atol=1e-12)
    X1 = reference.simulate(ula, smp, targets, noise_power=3.0, seed=7)
    X2 = reference.simulate(ula, smp, targets, noise_power=3.0, seed=7)
    np.testing.assert_array_equal(X1, X2)
    N = X1 - X0
    # 16000 samples: the sample variances are within a few percent of 3.0 (total) and 1.5 (each part).
    np.testing.assert_allclose(np.mean(np.abs(N) ** 2), 3.0, rtol=0.05)
    np.testing.assert_allclose(np.var(N.real), 1.5, rtol=0.05)
    np.testing.assert_allclose(np.var(N.imag), 1.5, rtol=0.05)
    assert abs(np.mean(N.real * N.imag)) < 0.05  # circular: real and imaginary parts uncorrelated


# ----------------------------------------------------------------------------------------------------------
# Decimation front end
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("D", [1, 2, 5, 8])
@pytest.mark.parametrize("f", [0.0, 1234.5, -37000.0, 90000.0])
def test_decimate_pure_tone_dirichlet_gain_and_block_centre_phase(D, f):
    fs, K = 1e6, 40
    k = np.arange(K)
    x = np.exp(2j * np.pi * f * k / fs)
    X = np.vstack([x, 2 * x])
    Y, t = reference.decimate(X, D, fs)
    assert Y.shape == (2, K // D)
    np.testing.assert_allclose(t, (np.arange(K // D) * D + (D - 1) / 2) / fs, rtol=1e-15, atol=0)
    G = 1.0 if f == 0 or D == 1 else math.sin(math.pi * f * D / fs) / (D * math.sin(math.pi * f / fs))
    expected = D * G * np.exp(2j * np.pi * f * t)
    np.testing.assert_allclose(Y[0], expected, rtol=0, atol=1e-12 * D)
    np.testing.assert_allclose(Y[1], 2 * expected, rtol=0, atol=2e-12 * D)


def test_decimate_full_rate_is_identity():
    rng = np.random.default_rng(4)
    X = rng.standard_normal((3, 10)) + 1j * rng.standard_normal((3, 10))
    Y, t = reference.decimate(X, 1, 5.0)
    np.testing.assert_array_equal(Y, X)
    np.testing.assert_array_equal(t, np.arange(10) / 5.0)


def _expected_auto_D(M, d, lam, fs, K, v_max, a_max, w_max, max_loss_db):
    f = (v_max + a_max * (K - 1) / fs + (M - 1) * d * w_max) / lam
    best = 1
    for D in range(1, K + 1):
        if K % D:
            continue
        G = 1.0 if D == 1 else math.sin(math.pi * f * D / fs) / (D * math.sin(math.pi * f / fs))
        if G > 0 and -20 * math.log10(G) <= max_loss_db:
            best = D
    return best


@pytest.mark.parametrize(("max_loss_db", "expected"), [(1e-4, 1), (1e-3, 5), (0.01, 10), (0.05, 25), (0.06, 40), (0.1, 50)])
def test_decimation_factor_reference_scenario(max_loss_db, expected):
    # Metadata only: M = 16, d = 0.1, lambda = 0.2, fs = 25 MHz, K = 25000, default grid (f_max = 40.0 kHz).
    ula, smp, grid = make_ula(16, 0.1, 0.2), make_sampling(25e6, 25000), make_grid()
    assert _expected_auto_D(16, 0.1, 0.2, 25e6, 25000, 8000, 100, 0.5, max_loss_db) == expected
    assert reference.decimation_factor(ula, smp, grid, max_loss_db) == expected
    est = reference.Estimator(ula, smp, grid, max_decimation_loss_db=max_loss_db)
    assert est.decimation == expected


@pytest.mark.parametrize(("n_snapshots", "expected"), [(1, 1), (7, 1), (8, 2), (2000, 500)])
def test_decimation_factor_without_dynamics_keeps_four_samples(n_snapshots, expected):
    # v_r = a_r = omega_e = 0 only: f_max = 0, every divisor has zero loss; the largest divisor that leaves
    # at least 4 working samples wins at any budget (K' = 1 would leave no time axis)
    grid = make_grid(theta=(-30.0, 30.0, 61), omega=(0.0, 0.0, 1), v=(0.0, 0.0, 1), a=(0.0, 0.0, 1))
    assert reference.decimation_factor(make_ula(), make_sampling(n_snapshots=n_snapshots), grid, 1e-6) == expected


def test_decimation_factor_default_is_25_for_reference_scenario():
    ula, smp, grid = make_ula(16, 0.1, 0.2), make_sampling(25e6, 25000), make_grid()
    assert reference.decimation_factor(ula, smp, grid) == 25
    assert reference.Estimator(ula, smp, grid).decimation == 25
    assert reference.Estimator(ula, smp, grid, decimation=1).decimation == 1
    assert reference.Estimator(ula, smp, grid, decimation=50).decimation == 50


def test_default_grid_is_used_when_grid_is_none(monkeypatch):
    import dsrsic_cpp

    if not hasattr(dsrsic_cpp, "SearchGrid"):  # compiled module not built yet: provide the documented default
        monkeypatch.setattr(dsrsic_cpp, "SearchGrid", make_grid, raising=False)
    est = reference.Estimator(make_ula(16, 0.1, 0.2), make_sampling(25e6, 25000))
    assert est.decimation == 25


# ----------------------------------------------------------------------------------------------------------
# Beams
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("theta", "spacing", "expected"),
    [
        ((-90.0, 90.0, 361), None, [0.0]),
        ((-90.0, 90.0, 361), 10.0, np.arange(-90.0, 90.1, 10.0)),
        ((-30.0, 30.0, 61), 7.0, np.linspace(-30.0, 30.0, 10)),  # ceil(60/7) + 1 = 10 beams
        ((-30.0, 30.0, 61), 100.0, [-30.0, 30.0]),
        ((12.5, 12.5, 1), 5.0, [12.5]),
    ],
)
def test_beam_layout(theta, spacing, expected):
    est = reference.Estimator(make_ula(), make_sampling(), make_grid(theta=theta), beam_spacing_deg=spacing)
    np.testing.assert_allclose(est.beam_angles_deg, expected, rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------------------------------------
# Planted targets
# ----------------------------------------------------------------------------------------------------------

# (target parameters, expected coarse indices in small_grid()). With omega_e != 0 the Step-1 beam output carries
# the sensor-average drift phase -k0*d*(M-1)/2*omega_e*t, which Step 1 can trade against a neighbouring a_r
# (a_r moves the phase by only 1.6 mrad over 1 ms): the third entry is on grid in every parameter but its
# coarse a_r index is 0, not 1 (omega_e > 0 pushes the other way). The refinement recovers the truth in every
# case. (theta0 = 30 deg with omega_e = 0 is avoided: it is an exact null of the 8-sensor broadside sum.)
ON_GRID = [
    ((10.0, 0.25, 500.0, 100.0), (40, 3, 50, 2)),
    ((-23.0, -0.5, -1350.0, -100.0), (7, 0, 13, 0)),
    ((24.0, -0.25, 2000.0, 0.0), (54, 1, 80, 0)),
    ((24.0, 0.0, 2000.0, 0.0), (54, 2, 80, 1)),
    ((-30.0, 0.5, -2000.0, 100.0), (0, 4, 0, 2)),
    ((0.0, 0.0, 0.0, 0.0), (30, 2, 40, 1)),
]


@pytest.mark.parametrize(("params", "index"), ON_GRID)
@pytest.mark.parametrize("beam_spacing_deg", [None, 10.0])
def test_planted_on_grid_target_noise_free(params, index, beam_spacing_deg):
    ula, smp, grid = make_ula(), make_sampling(), small_grid()
    alpha = 0.7 - 0.2j
    X = reference.simulate(ula, smp, [make_target(*params, amplitude=alpha)], noise_power=0.0)
    # coarse only, paper-literal grids (no thinning of the unresolvable omega_e / a_r): exact grid indices
    res = reference.Estimator(ula, smp, grid, beam_spacing_deg=beam_spacing_deg, refine=False,
                              decimation=1, max_thinning_loss_db=0.0, search_decimation=1,
                              refine_step_tol=1e-10).estimate(X, 1)
    (tg,) = res.targets
    assert tg.grid_index == index
    coarse = [axis_value(getattr(grid, name), i) for name, i in zip(("theta0_deg", "omega_e", "v_r", "a_r"), index)]
    np.testing.assert_allclose([tg.theta0_deg, tg.omega_e, tg.v_r, tg.a_r], coarse, rtol=0, atol=1e-9)
    assert tg.refine_status == "not_refined" and tg.refine_iterations == 0 and res.status == "not_refined"
    # with refinement: still the truth
    res = reference.Estimator(ula, smp, grid, beam_spacing_deg=beam_spacing_deg, decimation=1,
                              max_thinning_loss_db=0.0, search_decimation=1, refine_step_tol=1e-10).estimate(X, 1)
    (tg,) = res.targets
    assert tg.grid_index == index
    # default thinning: omega_e and a_r are searched at the grid centre only, the refinement still recovers
    # the truth over the full box
    thin = reference.Estimator(ula, smp, grid, beam_spacing_deg=beam_spacing_deg, decimation=1, refine_step_tol=1e-10)
    assert list(thin.a_search) == [1] and list(thin.w_search) == [2]
    (tt,) = thin.estimate(X, 1).targets
    assert (tt.grid_index[0], tt.grid_index[2]) == (index[0], index[2])
    assert abs(tt.theta0_deg - params[0]) < 1e-6 and abs(tt.v_r - params[2]) < 1e-4
    assert abs(tg.theta0_deg - params[0]) < 1e-6
    assert abs(tg.omega_e - params[1]) < 1e-6
    assert abs(tg.v_r - params[2]) < 1e-4
    assert abs(tg.a_r - params[3]) < 1e-3
    assert abs(tg.amplitude - alpha) < 1e-6 * abs(alpha)
    np.testing.assert_allclose(tg.peak, abs(alpha) ** 2 * 8 * 2000, rtol=1e-9)
    assert tg.residual_energy < 1e-9 * res.input_energy
    assert tg.refine_status == "converged" and res.status == "converged"
    assert tg.refine_iterations >= 1
    if beam_spacing_deg is None:
        assert tg.beam_theta_deg == 0.0
    else:  # beams at -30, -20, ..., 30: the beam nearest to the target wins
        assert tg.beam_theta_deg == pytest.approx(10.0 * round(params[0] / 10.0), abs=1e-12)


@pytest.mark.parametrize("decimation", [1, 0])
def test_off_grid_target_refined_to_truth(decimation):
    ula, smp, grid = make_ula(), make_sampling(), small_grid()
    params, alpha = (10.37, 0.13, 512.3, 37.0), 1.0 + 0.5j
    X = reference.simulate(ula, smp, [make_target(*params, amplitude=alpha)], noise_power=0.0)
    est = reference.Estimator(ula, smp, grid, decimation=decimation, refine_step_tol=1e-10)
    res = est.estimate(X, 1)
    (tg,) = res.targets
    assert res.decimation == est.decimation
    if decimation == 0:
        assert res.decimation > 1
    assert abs(tg.theta0_deg - params[0]) < 1e-6
    assert abs(tg.omega_e - params[1]) < 1e-6
    assert abs(tg.v_r - params[2]) < 1e-4
    assert abs(tg.a_r - params[3]) < 1e-3
    # the back-conversion alpha_work / (D G_D(f_bar)) restores the full-rate amplitude
    assert abs(tg.amplitude - alpha) < 1e-6 * abs(alpha)
    assert tg.refine_status == "converged"
    # peak = J(u) in working units: |alpha|^2 * D^2 G_D^2 * M K' ~= |alpha|^2 M K D
    np.testing.assert_allclose(tg.peak, abs(alpha) ** 2 * 8 * 2000 * res.decimation, rtol=1e-3)


@pytest.mark.parametrize("decimation", [1, 0])
def test_two_well_separated_targets_noise_free(decimation):
    ula, smp, grid = make_ula(), make_sampling(), small_grid()
    truth = [(20.0, 0.0, 1000.0, 0.0, 1.0), (-15.0, 0.25, -600.0, -100.0, 0.5j)]
    X = reference.simulate(ula, smp, [make_target(*p) for p in truth], noise_power=0.0)
    for refine in (False, True):
        res = reference.Estimator(ula, smp, grid, decimation=decimation, refine=refine).estimate(X, 2)
        assert len(res.targets) == 2
        for tg, (theta, _, v, _, amp) in zip(res.targets, truth):  # strongest first
            assert abs(tg.theta0_deg - theta) < 0.05
            assert abs(tg.v_r - v) < 1.0
            assert abs(tg.amplitude - amp) < 0.02 * abs(amp)
        # a_r (1.6 mrad of phase over 1 ms) is not resolved between the two; theta and v indices are exact
        assert [tg.grid_index[0] for tg in res.targets] == [50, 15]
        assert [tg.grid_index[2] for tg in res.targets] == [60, 28]


@pytest.mark.parametrize("decimation", [1, 0])
def test_residual_energy_non_increasing_with_noise(decimation):
    ula, smp, grid = make_ula(), make_sampling(), small_grid()
    targets = [make_target(5.3, 0.1, 777.0, 20.0, 0.3), make_target(-17.0, -0.2, -1234.0, -50.0, 0.2j)]
    X = reference.simulate(ula, smp, targets, noise_power=1.0, seed=11)
    X_copy = X.copy()
    # backfit_cycles=0 and no joint refinement: the SIC pass alone (peak and residual energy are then those of
    # Eqs. 30-31; the noise "targets" 3-5 may be close enough to form a joint-refinement cluster)
    res = reference.Estimator(ula, smp, grid, decimation=decimation, backfit_cycles=0,
                              joint_refine="off").estimate(X, 5)
    np.testing.assert_array_equal(X, X_copy)  # the input is not modified
    D = res.decimation
    Y, _ = reference.decimate(X, D, smp.fs)
    np.testing.assert_allclose(res.input_energy, np.vdot(Y, Y).real / D, rtol=1e-12)
    if D == 1:
        np.testing.assert_allclose(res.input_energy, np.linalg.norm(X) ** 2, rtol=1e-12)
    energies = [res.input_energy] + [tg.residual_energy for tg in res.targets]
    assert res.residual_energy == energies[-1]
    assert all(e1 <= e0 * (1 + 1e-12) for e0, e1 in zip(energies, energies[1:]))
    # ||R - alpha A||^2 = ||R||^2 - |<A, R>|^2/(M K'), i.e. each step removes peak / D (working units / D)
    for e0, e1, tg in zip(energies, energies[1:], res.targets):
        np.testing.assert_allclose(e0 - e1, tg.peak / D, rtol=1e-8, atol=1e-9 * res.input_energy)
    # the two real targets come first
    assert abs(res.targets[0].v_r - 777.0) < 5 and abs(res.targets[1].v_r + 1234.0) < 5
    # backfitting re-optimises every target with the others cancelled: the final residual can only be lower
    bf = reference.Estimator(ula, smp, grid, decimation=decimation, backfit_cycles=2).estimate(X, 5)
    assert [t.grid_index for t in bf.targets] == [t.grid_index for t in res.targets]
    assert bf.residual_energy <= res.residual_energy * (1 + 1e-12)


# ----------------------------------------------------------------------------------------------------------
# Exact derivatives of the refinement cost
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("decimation", [1, 4])
def test_cost_derivatives_match_central_differences(decimation):
    rng = np.random.default_rng(21)
    ula, smp = make_ula(), make_sampling()
    X = reference.simulate(ula, smp, [make_target(12.0, 0.1, 500.0, 20.0, 0.8)], noise_power=0.5, seed=22)
    R, t = reference.decimate(X, decimation, smp.fs)
    u = np.array([math.sin(math.radians(12.3)), 0.21, 523.0, 41.0]) + rng.normal(0, 1e-6, 4)
    J, grad, hess = reference.engineered._cost_derivatives(R, t, ula, u)
    assert grad.shape == (4,) and hess.shape == (4, 4)
    np.testing.assert_allclose(J, reference.engineered._cost(R, t, ula, u), rtol=1e-12)
    np.testing.assert_allclose(hess, hess.T, rtol=1e-12, atol=1e-12 * np.max(np.abs(hess)))
    # steps giving ~1e-4 rad of phase at the end of the array / CPI
    T, Md = t[-1], 7 * 0.1
    h = 1e-4 / (K0 * np.array([Md, Md * T, T, T * T / 2]))
    fd_grad = np.empty(4)
    fd_hess = np.empty((4, 4))
    for p in range(4):
        e = np.zeros(4)
        e[p] = h[p]
        fd_grad[p] = (reference.engineered._cost(R, t, ula, u + e) - reference.engineered._cost(R, t, ula, u - e)) / (2 * h[p])
        fd_hess[:, p] = (reference.engineered._cost_derivatives(R, t, ula, u + e)[1]
                         - reference.engineered._cost_derivatives(R, t, ula, u - e)[1]) / (2 * h[p])
    # compare in the scaled coordinates u_p / h_p (all parameters on the same phase scale), relative 1e-5
    g_an, g_fd = grad * h, fd_grad * h
    np.testing.assert_allclose(g_fd, g_an, rtol=1e-5, atol=1e-5 * np.max(np.abs(g_an)))
    H_an, H_fd = hess * np.outer(h, h), fd_hess * np.outer(h, h)
    np.testing.assert_allclose(H_fd, H_an, rtol=1e-5, atol=1e-5 * np.max(np.abs(H_an)))


# ----------------------------------------------------------------------------------------------------------
# Direct 4-D search
# ----------------------------------------------------------------------------------------------------------

TINY_GRID = dict(theta=(-10.0, 10.0, 3), omega=(-20.0, 20.0, 3), v=(-100.0, 100.0, 5), a=(-20000.0, 20000.0, 3))


def test_direct4d_is_the_exhaustive_maximum():
    ula, smp = make_ula(), make_sampling()
    grid = make_grid(**TINY_GRID)
    X = reference.simulate(ula, smp, [make_target(3.0, 0.1, 40.0, 30.0, 0.2)], noise_power=1.0, seed=31)
    P4 = np.empty((3, 3, 5, 3))
    for idx in np.ndindex(P4.shape):
        u = [axis_value(getattr(grid, name), i) for name, i in zip(("theta0_deg", "omega_e", "v_r", "a_r"), idx)]
        A = reference.full_atom(ula, smp, *u)
        P4[idx] = abs(np.vdot(A, X)) ** 2 / A.size
    res = reference.Estimator(ula, smp, grid, search="direct4d", refine=False, decimation=1).estimate(X, 1)
    (tg,) = res.targets
    assert tg.grid_index == np.unravel_index(np.argmax(P4), P4.shape)
    np.testing.assert_allclose(tg.peak, P4.max(), rtol=1e-10)


@pytest.mark.parametrize("refine", [False, True])
def test_direct4d_agrees_with_decomposed_noise_free(refine):
    ula, smp = make_ula(), make_sampling()
    grid = make_grid(theta=(-20.0, 20.0, 9), omega=(-0.5, 0.5, 3), v=(-1000.0, 1000.0, 9), a=(-100.0, 100.0, 3))
    X = reference.simulate(ula, smp, [make_target(-5.0, 0.0, 250.0, -100.0, 1.0 - 1.0j)], noise_power=0.0)
    kw = dict(refine=refine, decimation=1)
    r_dec = reference.Estimator(ula, smp, grid, **kw, max_thinning_loss_db=0.0, refine_step_tol=1e-10).estimate(X, 1)
    r_4d = reference.Estimator(ula, smp, grid, search="direct4d", **kw, max_thinning_loss_db=0.0, refine_step_tol=1e-10).estimate(X, 1)
    a, b = r_dec.targets[0], r_4d.targets[0]
    assert a.grid_index == (3, 1, 5, 0)
    assert b.grid_index == (3, 1, 5, 0)
    # refined from different starts (grid point vs parabolic peak): the same maximum to within the
    # stopping tolerance, which is loose in the weakly observable omega_e and a_r
    np.testing.assert_allclose([b.theta0_deg, b.v_r], [a.theta0_deg, a.v_r], rtol=0, atol=1e-8)
    np.testing.assert_allclose([b.omega_e, b.a_r], [a.omega_e, a.a_r], rtol=0, atol=1e-5)
    np.testing.assert_allclose(b.amplitude, a.amplitude, rtol=1e-8)
    np.testing.assert_allclose(b.peak, 2 * 8 * 2000, rtol=1e-9)
    assert b.beam_theta_deg == 0.0  # the 4-D search has no Step-1 beam


def test_direct4d_and_decomposed_refine_to_the_same_point_when_coarse_a_differs():
    # omega_e != 0: Step 1 picks a_r = +100 (see ON_GRID) while the exhaustive search finds the true -100;
    # the refinements started from both coarse points reach the same maximiser of J.
    ula, smp = make_ula(), make_sampling()
    grid = make_grid(theta=(-20.0, 20.0, 9), omega=(-0.5, 0.5, 3), v=(-1000.0, 1000.0, 9), a=(-100.0, 100.0, 3))
    X = reference.simulate(ula, smp, [make_target(-5.0, 0.5, 250.0, -100.0, 1.0 - 1.0j)], noise_power=0.0)
    a = reference.Estimator(ula, smp, grid, decimation=1, max_thinning_loss_db=0.0, refine_step_tol=1e-10).estimate(X, 1).targets[0]
    b = reference.Estimator(ula, smp, grid, decimation=1, search="direct4d", max_thinning_loss_db=0.0, refine_step_tol=1e-10).estimate(X, 1).targets[0]
    assert a.grid_index == (3, 2, 5, 2)
    assert b.grid_index == (3, 2, 5, 0)
    np.testing.assert_allclose([a.theta0_deg, a.omega_e, a.v_r], [-5.0, 0.5, 250.0], rtol=0, atol=1e-6)
    np.testing.assert_allclose([b.theta0_deg, b.omega_e, b.v_r], [-5.0, 0.5, 250.0], rtol=0, atol=1e-6)
    np.testing.assert_allclose([a.a_r, b.a_r], [-100.0, -100.0], rtol=0, atol=1e-3)


def test_direct4d_agrees_with_decomposed_light_noise():
    # 3 x 3 x 5 x 3 grid whose omega_e / a_r steps are large enough to be observable over 1 ms.
    ula, smp = make_ula(), make_sampling()
    grid = make_grid(**TINY_GRID)
    X = reference.simulate(ula, smp, [make_target(9.0, 17.0, 45.0, 16000.0, 1.0)], noise_power=0.01, seed=32)
    for refine in (False, True):
        kw = dict(refine=refine, decimation=1)
        a = reference.Estimator(ula, smp, grid, **kw, max_thinning_loss_db=0.0, refine_step_tol=1e-10).estimate(X, 1).targets[0]
        b = reference.Estimator(ula, smp, grid, search="direct4d", **kw, max_thinning_loss_db=0.0, refine_step_tol=1e-10).estimate(X, 1).targets[0]
        # theta0 = 10 deg on the grid is best matched with omega_e = 0 (the drift partly absorbs the 1 deg offset)
        assert a.grid_index == b.grid_index == (2, 1, 3, 2)
        if refine:
            np.testing.assert_allclose([b.theta0_deg, b.omega_e, b.v_r, b.a_r],
                                       [a.theta0_deg, a.omega_e, a.v_r, a.a_r], rtol=1e-9, atol=1e-9)
            assert abs(a.theta0_deg - 9.0) < 0.05 and abs(a.v_r - 45.0) < 1.0


# ----------------------------------------------------------------------------------------------------------
# Edges
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("refine", [False, True])
def test_n_targets_zero(refine):
    ula, smp = make_ula(), make_sampling()
    X = reference.simulate(ula, smp, [make_target(0.0, amplitude=1.0)], noise_power=1.0, seed=41)
    res = reference.Estimator(ula, smp, small_grid(), refine=refine, max_thinning_loss_db=0.0).estimate(X, 0)
    assert isinstance(res, Result)
    assert res.targets == []
    assert res.residual_energy == res.input_energy
    assert res.status == ("converged" if refine else "not_refined")
    Y, _ = reference.decimate(X, res.decimation, smp.fs)
    np.testing.assert_allclose(res.input_energy, np.vdot(Y, Y).real / res.decimation, rtol=1e-12)


def test_zero_data_ties_go_to_smallest_indices():
    ula, smp = make_ula(), make_sampling()
    res = reference.Estimator(ula, smp, small_grid(), beam_spacing_deg=10.0, decimation=1, max_thinning_loss_db=0.0).estimate(
        np.zeros((8, 2000)), 1
    )
    (tg,) = res.targets
    assert tg.grid_index == (0, 0, 0, 0)
    assert tg.beam_theta_deg == -30.0
    assert tg.amplitude == 0 and tg.peak == 0 and tg.residual_energy == 0
    assert tg.refine_status == "converged"


@pytest.mark.parametrize("n_sensors", [1, 2])
def test_one_and_two_sensors(n_sensors):
    ula, smp, grid = make_ula(n_sensors=n_sensors), make_sampling(), small_grid()
    X = reference.simulate(ula, smp, [make_target(14.0, 0.0, -333.0, 0.0, 1.0)], noise_power=0.1, seed=51)
    res = reference.Estimator(ula, smp, grid, beam_spacing_deg=10.0, max_thinning_loss_db=0.0).estimate(X, 1)
    (tg,) = res.targets
    assert isinstance(tg, TargetEstimate)
    assert abs(tg.v_r + 333.0) < 1.0
    assert tg.refine_status == "converged"
    if n_sensors == 1:
        # theta0 and omega_e do not enter the model: every (theta, omega) ties, the smallest indices win,
        # the refinement leaves them untouched
        assert tg.grid_index[:2] == (0, 0)
        assert tg.theta0_deg == pytest.approx(-30.0, abs=1e-9) and tg.omega_e == -0.5
    else:
        assert abs(tg.theta0_deg - 14.0) < 1.0


def test_odd_number_of_snapshots():
    ula, smp, grid = make_ula(), make_sampling(n_snapshots=2001), small_grid()
    X = reference.simulate(ula, smp, [make_target(-7.0, 0.1, 1111.0, 10.0, 0.5)], noise_power=0.1, seed=61)
    est = reference.Estimator(ula, smp, grid)
    assert 2001 % est.decimation == 0 and est.decimation == 3  # f_max ~ 10 kHz: 3 passes, 23 does not
    (tg,) = est.estimate(X, 1).targets
    assert abs(tg.theta0_deg + 7.0) < 0.1 and abs(tg.v_r - 1111.0) < 1.0
    assert abs(abs(tg.amplitude) - 0.5) < 0.02


def test_complex64_input_gives_same_grid_indices():
    ula, smp, grid = make_ula(), make_sampling(), small_grid()
    targets = [make_target(8.2, 0.1, 720.0, 0.0, 0.3), make_target(-21.7, 0.0, -480.0, 0.0, 0.3j)]
    X = reference.simulate(ula, smp, targets, noise_power=1.0, seed=71)
    est = reference.Estimator(ula, smp, grid, beam_spacing_deg=10.0)
    r128 = est.estimate(X, 2)
    r64 = est.estimate(X.astype(np.complex64), 2)
    assert [tg.grid_index for tg in r64.targets] == [tg.grid_index for tg in r128.targets]
    # computed in double precision on the rounded data (a float32 accumulation would be off by ~1e-7)
    Y, _ = reference.decimate(X.astype(np.complex64).astype(np.complex128), est.decimation, smp.fs)
    np.testing.assert_allclose(r64.input_energy, np.vdot(Y, Y).real / est.decimation, rtol=1e-13)
    np.testing.assert_allclose([tg.v_r for tg in r64.targets], [tg.v_r for tg in r128.targets], atol=1e-2)
    # real float32 input is accepted too (converted to complex128)
    r_real = est.estimate(X.real.astype(np.float32), 1)
    assert len(r_real.targets) == 1


def test_refinement_stays_in_the_box():
    ula, smp, grid = make_ula(), make_sampling(), small_grid()
    # omega_e = 0.8 and a_r = 300 are outside the box [-0.5, 0.5] x [-100, 100]
    X = reference.simulate(ula, smp, [make_target(4.0, 0.8, 100.0, 300.0, 1.0)], noise_power=0.0)
    (tg,) = reference.Estimator(ula, smp, grid, decimation=1).estimate(X, 1).targets
    assert -0.5 <= tg.omega_e <= 0.5 and -100.0 <= tg.a_r <= 100.0
    assert tg.omega_e == 0.5 and tg.a_r == 100.0  # pinned at the bound the gradient points to
    assert abs(tg.theta0_deg - 4.0) < 0.05 and abs(tg.v_r - 100.0) < 0.5


def test_max_iterations_status():
    ula, smp, grid = make_ula(), make_sampling(), small_grid()
    X = reference.simulate(ula, smp, [make_target(10.37, 0.13, 512.3, 37.0, 1.0)], noise_power=0.0)
    # the exact LM (refine_compression=1): one iteration in all
    res = reference.Estimator(ula, smp, grid, max_refine_iterations=1, decimation=1,
                              refine_compression=1).estimate(X, 1)
    assert res.targets[0].refine_status == "max_iterations"
    assert res.targets[0].refine_iterations == 1
    assert res.status == "max_iterations"


# ----------------------------------------------------------------------------------------------------------
# Input validation
# ----------------------------------------------------------------------------------------------------------


def _good_X():
    return np.zeros((8, 2000), dtype=np.complex128)


@pytest.mark.parametrize(
    ("X", "exc", "match"),
    [
        (np.zeros((2000, 8)), ValueError, r"X: expected shape \(8, 2000\) \(sensors x snapshots\), got \(2000, 8\)"),
        (np.zeros(16000), ValueError, r"X: expected shape \(8, 2000\)"),
        (np.zeros((1, 8, 2000)), ValueError, r"X: expected shape \(8, 2000\)"),
        (np.zeros((8, 1999)), ValueError, r"got \(8, 1999\)"),
        (np.zeros((8, 2000), dtype=object), TypeError, "X: expected a numeric"),
        (np.full((8, 2000), "a"), TypeError, "X: expected a numeric"),
        (np.zeros((8, 2000), dtype=bool), TypeError, "X: expected a numeric"),
        (np.where(np.arange(16000).reshape(8, 2000) == 5, np.nan, 0.0), ValueError, "X contains NaN or Inf"),
        (np.full((8, 2000), np.inf + 0j), ValueError, "X contains NaN or Inf"),
    ],
)
def test_bad_data(X, exc, match):
    est = reference.Estimator(make_ula(), make_sampling(), small_grid(), decimation=1)
    with pytest.raises(exc, match=match):
        est.estimate(X, 1)


@pytest.mark.parametrize(
    ("n_targets", "exc", "match"),
    [
        (-1, ValueError, "n_targets"),
        (16001, ValueError, r"n_targets: expected 0 <= n_targets <= M\*K' = 16000"),
        (1.0, TypeError, "n_targets"),
        (True, TypeError, "n_targets"),
        ("2", TypeError, "n_targets"),
    ],
)
def test_bad_n_targets(n_targets, exc, match):
    est = reference.Estimator(make_ula(), make_sampling(), small_grid(), decimation=1)
    with pytest.raises(exc, match=match):
        est.estimate(_good_X(), n_targets)


def test_n_targets_bound_uses_decimated_length():
    est = reference.Estimator(make_ula(), make_sampling(), small_grid(), decimation=100)
    assert len(est.estimate(_good_X(), 160).targets) == 160  # M*K' = 8*20: all atoms may be extracted
    with pytest.raises(ValueError, match=r"M\*K' = 160"):
        est.estimate(_good_X(), 161)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(decimation=3), "decimation: .*divisor of n_snapshots = 2000, got 3"),
        (dict(decimation=-1), "decimation"),
        (dict(beam_spacing_deg=0.0), "beam_spacing_deg"),
        (dict(beam_spacing_deg=-5.0), "beam_spacing_deg"),
        (dict(beam_spacing_deg=float("nan")), "beam_spacing_deg"),
        (dict(beam_spacing_deg=float("inf")), "beam_spacing_deg"),
        (dict(max_refine_iterations=0), "max_refine_iterations"),
        (dict(search="direct3d"), "search"),
        (dict(max_decimation_loss_db=-0.1), "max_decimation_loss_db"),
        (dict(refine_step_tol=float("nan")), "refine_step_tol"),
        (dict(n_threads=-1), "n_threads"),
    ],
)
def test_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        reference.Estimator(make_ula(), make_sampling(), small_grid(), **kwargs)


@pytest.mark.parametrize("kwargs", [dict(decimation=1.5), dict(backfit_cycles=1.0), dict(refine=1),
                                    dict(n_threads=True), dict(beam_spacing_deg="10")])
def test_bad_option_types(kwargs):
    with pytest.raises(TypeError, match=next(iter(kwargs))):
        reference.Estimator(make_ula(), make_sampling(), small_grid(), **kwargs)


@pytest.mark.parametrize(
    ("grid_kwargs", "match"),
    [
        (dict(omega=(-0.5, float("inf"), 5)), r"grid\.omega_e\.hi"),
        (dict(v=(float("nan"), 100.0, 5)), r"grid\.v_r\.lo"),
        (dict(a=(-100.0, float("inf"), 3)), r"grid\.a_r\.hi"),
        (dict(theta=(-90.0, 91.0, 10)), r"grid\.theta0_deg\.hi: expected <= 90"),
        (dict(theta=(-95.0, 90.0, 10)), r"grid\.theta0_deg\.lo: expected >= -90"),
        (dict(v=(100.0, -100.0, 5)), r"grid\.v_r: expected lo <= hi"),
        (dict(a=(-100.0, 100.0, 1)), r"grid\.a_r: n = 1 requires lo == hi"),
        (dict(omega=(-0.5, 0.5, 0)), r"grid\.omega_e\.n"),
    ],
)
def test_bad_grid(grid_kwargs, match):
    with pytest.raises(ValueError, match=match):
        reference.Estimator(make_ula(), make_sampling(), make_grid(**grid_kwargs))


def test_refine_must_be_bool():
    with pytest.raises(TypeError, match="refine"):
        reference.Estimator(make_ula(), make_sampling(), small_grid(), refine="yes")


def test_decimate_rejects_non_divisor():
    with pytest.raises(ValueError, match="D: expected a divisor of K = 10, got 3"):
        reference.decimate(np.zeros((2, 10)), 3, 1.0)
