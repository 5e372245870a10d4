"""Tests of the exact deterministic CRB: compiled ``dsrsic_cpp._crb.crb`` against the NumPy reference
``dsrsic_cpp.reference.bounds.crb``, against closed-form bounds, invariances, and argument validation.

Model and parameterisation: ``dsrsic/crb.hpp``. All scenarios are small (M <= 16, K <= 2000) so the
explicit-Jacobian reference is fast.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import dsrsic_cpp as ds
from dsrsic_cpp import _core
from dsrsic_cpp._crb import PARAM_NAMES, TargetCrb, crb
from dsrsic_cpp.reference.bounds import crb as crb_ref

IMPLS = [pytest.param(crb, id="cpp"), pytest.param(crb_ref, id="numpy")]
KNOWN_SUBSETS = [s for r in range(3) for s in itertools.combinations(PARAM_NAMES, r)]
LAM, D = 0.2, 0.1
K0 = 2 * math.pi / LAM
CROSS_TOL = 1e-9      # compiled vs reference, relative
CLOSED_TOL = 1e-6     # against closed forms, relative


def as_array(bounds) -> np.ndarray:
    return np.array([[b.theta0_deg, b.omega_e, b.v_r, b.a_r] for b in bounds])


def random_scenario(rng: np.random.Generator):
    """1..3 targets, M in {1, 3, 5}, K in [40, 300], T = K/fs in [0.5, 2] ms, SNR in [-10, 10] dB."""
    M = int(rng.choice([1, 3, 5]))
    K = int(rng.integers(40, 301))
    fs = K / rng.uniform(0.5e-3, 2e-3)
    P = int(rng.integers(1, 4))
    targets = [
        ds.Target(float(rng.uniform(-60, 60)), float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-5000, 5000)),
                  float(rng.uniform(-100, 100)),
                  complex(10 ** (rng.uniform(-10, 10) / 20) * np.exp(2j * np.pi * rng.uniform())))
        for _ in range(P)
    ]
    return ds.ULA(M, D, LAM), ds.Sampling(fs, K), targets, float(rng.uniform(0.1, 3.0))


# ----------------------------------------------------------------------------------------------------------
# (a) compiled vs NumPy reference
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("known", KNOWN_SUBSETS, ids=lambda k: "+".join(k) or "none")
def test_cpp_matches_reference(seed, known):
    ula, smp, targets, noise = random_scenario(np.random.default_rng(1000 + seed))
    b_cpp, F_cpp = crb(ula, smp, targets, noise_power=noise, known=known, return_fim=True)
    b_ref, F_ref = crb_ref(ula, smp, targets, noise_power=noise, known=known, return_fim=True)
    assert F_cpp.shape == F_ref.shape == (6 * len(targets), 6 * len(targets))
    assert np.linalg.norm(F_cpp - F_ref) <= CROSS_TOL * np.linalg.norm(F_ref)
    np.testing.assert_allclose(F_cpp, F_cpp.T, rtol=0, atol=0)
    a_cpp, a_ref = as_array(b_cpp), as_array(b_ref)
    assert not np.isnan(a_cpp).any()
    np.testing.assert_allclose(a_cpp, a_ref, rtol=CROSS_TOL, atol=0)
    for name in known:  # known parameters are reported as 0
        assert all(getattr(b, name) == 0.0 for b in b_cpp)
    if ula.n_sensors == 1:  # theta0 and omega_e do not enter the model
        for name in ("theta0_deg", "omega_e"):
            assert all(getattr(b, name) == (0.0 if name in known else math.inf) for b in b_cpp)


def test_cpp_matches_reference_reference_array():
    """The reference array (M = 16) with the Table-1-like targets over a 1 ms CPI at fs = 2 MHz."""
    ula, smp = ds.ULA(16, D, LAM), ds.Sampling(2e6, 2000)
    targets = [ds.Target(25, 0.2, 4500, 85, 0.56), ds.Target(-10, -0.1, 2000, -40, 0.32j),
               ds.Target(-12, 0.15, 2500, 10, -0.32), ds.Target(50, 0.05, 1500, 5, 0.18 + 0.1j)]
    for known in [(), ("omega_e", "a_r")]:
        np.testing.assert_allclose(as_array(crb(ula, smp, targets, known=known)),
                                   as_array(crb_ref(ula, smp, targets, known=known)), rtol=CROSS_TOL)


def test_result_types():
    ula, smp = ds.ULA(4, D, LAM), ds.Sampling(1e5, 100)
    out = crb(ula, smp, [ds.Target(5.0, v_r=100.0)])
    assert isinstance(out, list) and len(out) == 1 and isinstance(out[0], TargetCrb)
    with pytest.raises(AttributeError):
        out[0].v_r = 1.0  # frozen
    bounds, F = crb(ula, smp, [ds.Target(5.0), ds.Target(-20.0)], return_fim=True)
    assert isinstance(F, np.ndarray) and F.shape == (12, 12) and F.dtype == np.float64
    assert all(isinstance(getattr(bounds[0], n), float) for n in PARAM_NAMES)


def test_defaults_match_cpp_options():
    import inspect

    for f in (crb, crb_ref):
        params = inspect.signature(f).parameters
        assert params["noise_power"].default == _core.CrbOptions().noise_power
        assert params["known"].default == ()
        assert params["return_fim"].default is False


# ----------------------------------------------------------------------------------------------------------
# (b) closed-form static-ULA DOA bound
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize(("M", "theta0_deg"), [(2, 0.0), (5, -40.0), (16, 25.0), (16, 70.0)])
def test_static_doa_bound(impl, M, theta0_deg):
    r"""One target, omega_e, v_r and a_r known (they may be non-zero: then the time phase is known).

    With the time phase known, ``x_m[k] = alpha exp(-j k0 d m s) c_m[k] + n`` with ``|c_m[k]| = 1`` known,
    so the K snapshots add coherently and the problem is the spatial frequency ``w = k0 d s`` of one complex
    tone of unknown amplitude sampled at m = 0..M-1, observed K times: the classical bound
    ``var(w) = 6 sigma^2 / (|alpha|^2 K M (M^2 - 1))`` (Rife & Boorstyn), hence

        var(sin theta0) = 6 sigma^2 / (|alpha|^2 K (k0 d)^2 M (M^2 - 1)),
        std(theta0) = sqrt(var(sin theta0)) / cos(theta0)   [rad], converted to degrees.
    """
    K, sigma2, alpha = 300, 0.7, 0.4 * np.exp(0.3j)
    ula, smp = ds.ULA(M, D, LAM), ds.Sampling(3e5, K)
    tgt = ds.Target(theta0_deg, 0.2, -1700.0, 40.0, complex(alpha))
    (b,) = impl(ula, smp, [tgt], noise_power=sigma2, known=("omega_e", "v_r", "a_r"))
    var_s = 6 * sigma2 / (abs(alpha) ** 2 * K * (K0 * D) ** 2 * M * (M**2 - 1))
    expected = math.degrees(math.sqrt(var_s) / math.cos(math.radians(theta0_deg)))
    assert b.theta0_deg == pytest.approx(expected, rel=CLOSED_TOL)
    assert (b.omega_e, b.v_r, b.a_r) == (0.0, 0.0, 0.0)


# ----------------------------------------------------------------------------------------------------------
# (c) single-tone frequency bound
# ----------------------------------------------------------------------------------------------------------


def tone_bound_v(K, fs, sigma2, alpha, M=1):
    r"""``std(v_r)`` of one tone: phase ``-k0 v t_k = -w k`` with ``w = 2 pi v / (lambda fs)`` rad/sample.

    ``var(w) = 6 sigma^2 / (|alpha|^2 K (K^2 - 1))`` per sensor, so ``var(f) = var(w) fs^2 / (2 pi)^2`` and
    ``var(v_r) = lambda^2 var(f)``; M sensors with known (theta0, omega_e) phases divide it by M.
    """
    var_f = 6 * sigma2 * fs**2 / ((2 * math.pi) ** 2 * abs(alpha) ** 2 * M * K * (K**2 - 1))
    return LAM * math.sqrt(var_f)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("known", [("theta0_deg", "omega_e", "a_r"), ("a_r",)])
def test_single_tone_bound_one_sensor(impl, known):
    """M = 1: theta0 and omega_e do not enter the model (reported inf unless known); a_r known."""
    K, fs, sigma2, alpha = 500, 5e5, 2.0, 1.3 - 0.4j
    (b,) = impl(ds.ULA(1, D, LAM), ds.Sampling(fs, K), [ds.Target(12.0, 0.3, 2500.0, -30.0, alpha)],
                noise_power=sigma2, known=known)
    assert b.v_r == pytest.approx(tone_bound_v(K, fs, sigma2, alpha), rel=CLOSED_TOL)
    assert b.a_r == 0.0
    for name in ("theta0_deg", "omega_e"):
        assert getattr(b, name) == (0.0 if name in known else math.inf)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("M", [2, 7])
def test_single_tone_bound_many_sensors(impl, M):
    """M sensors, theta0, omega_e, a_r known: the M known-phase copies divide var(v_r) by M."""
    K, fs, sigma2, alpha = 400, 2e5, 0.5, 0.8j
    (b,) = impl(ds.ULA(M, D, LAM), ds.Sampling(fs, K), [ds.Target(-33.0, 0.4, -900.0, 70.0, alpha)],
                noise_power=sigma2, known=("theta0_deg", "omega_e", "a_r"))
    assert b.v_r == pytest.approx(tone_bound_v(K, fs, sigma2, alpha, M), rel=CLOSED_TOL)


# ----------------------------------------------------------------------------------------------------------
# (d) invariances
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("known", [(), ("omega_e", "a_r")])
def test_scaling_with_noise_and_amplitude(impl, known):
    """Every std scales as sqrt(noise_power) / |c| when all amplitudes are multiplied by c."""
    ula, smp = ds.ULA(6, D, LAM), ds.Sampling(4e5, 400)
    amps = [1.0, 0.5j, -0.3 + 0.2j]
    params = [(10, 0.1, 1500, 0), (8, 0.15, 4500, 20), (-30, -0.2, -2000, -50)]
    base = as_array(impl(ula, smp, [ds.Target(*p, a) for p, a in zip(params, amps)], known=known))
    c, sigma2 = 3.0 * np.exp(1.1j), 4.0
    scaled = as_array(impl(ula, smp, [ds.Target(*p, complex(c * a)) for p, a in zip(params, amps)],
                           noise_power=sigma2, known=known))
    np.testing.assert_allclose(scaled, base * math.sqrt(sigma2) / abs(c), rtol=1e-9)


@pytest.mark.parametrize("impl", IMPLS)
def test_single_target_phase_invariance(impl):
    ula, smp = ds.ULA(5, D, LAM), ds.Sampling(2e5, 200)
    a = as_array(impl(ula, smp, [ds.Target(20, 0.1, 300, 10, 1.0)]))
    b = as_array(impl(ula, smp, [ds.Target(20, 0.1, 300, 10, complex(np.exp(2.0j)))]))
    np.testing.assert_allclose(a, b, rtol=1e-9)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("known", [(), ("omega_e", "a_r")])
def test_far_apart_targets_decouple(impl, known):
    """Two targets 40 deg and 27 Doppler cells (lambda/T = 200 m/s) apart: each bound as if alone (1%)."""
    ula, smp = ds.ULA(16, D, LAM), ds.Sampling(2e6, 2000)
    t1, t2 = ds.Target(10, 0.1, 1500, 5, 1.0), ds.Target(-30, -0.2, -4000, -20, 0.5j)
    both = as_array(impl(ula, smp, [t1, t2], known=known))
    alone = np.vstack([as_array(impl(ula, smp, [t], known=known)) for t in (t1, t2)])
    np.testing.assert_allclose(both, alone, rtol=0.01)
    assert np.all(both >= alone * (1 - 1e-9))  # nuisance targets never decrease the bound


# ----------------------------------------------------------------------------------------------------------
# (e) bad input
# ----------------------------------------------------------------------------------------------------------

ULA0, SMP0, TGT0 = ds.ULA(4, D, LAM), ds.Sampling(1e5, 100), [ds.Target(5.0, 0.0, 100.0)]

BAD_INPUTS = [
    (dict(noise_power=0.0), ValueError, "noise_power"),
    (dict(noise_power=-1.0), ValueError, "noise_power"),
    (dict(noise_power=math.nan), ValueError, "noise_power"),
    (dict(noise_power=math.inf), ValueError, "noise_power"),
    (dict(noise_power="1"), TypeError, "noise_power"),
    (dict(known="v_r"), TypeError, "known"),
    (dict(known=None), TypeError, "known"),
    (dict(known=(1,)), TypeError, "known"),
    (dict(known=("v_r", "theta", "speed")), ValueError, r"known.*'theta'.*'speed'"),
    (dict(known=("v_r", "a_r", "v_r")), ValueError, r"known.*duplicate.*v_r"),
    (dict(return_fim=1), TypeError, "return_fim"),
    (dict(targets=[]), ValueError, "targets"),
    (dict(targets=ds.Target(1.0)), TypeError, "targets"),
    (dict(targets=5), TypeError, "targets"),
    (dict(targets=[ds.Target(1.0), 3.0]), TypeError, r"targets\[1\]"),
    (dict(ula="ula"), TypeError, "ula"),
    (dict(sampling=None), TypeError, "sampling"),
]


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize(("kwargs", "exc", "match"), BAD_INPUTS, ids=[b[2] for b in BAD_INPUTS])
def test_bad_input_raises(impl, kwargs, exc, match):
    args = dict(ula=ULA0, sampling=SMP0, targets=TGT0)
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        impl(args.pop("ula"), args.pop("sampling"), args.pop("targets"), **args)


def test_core_validation_names_field():
    opts = _core.CrbOptions()
    opts.known = [_core.Param.v_r, _core.Param.v_r]
    with pytest.raises(ValueError, match="known: duplicate"):
        _core.crb(ULA0, SMP0, TGT0, opts)
    opts = _core.CrbOptions()
    opts.noise_power = -2.0
    with pytest.raises(ValueError, match="noise_power"):
        _core.crb(ULA0, SMP0, TGT0, opts)
    with pytest.raises(ValueError, match="targets"):
        _core.crb(ULA0, SMP0, [], _core.CrbOptions())


def test_param_enum_names():
    assert [_core.Param.__members__[n].name for n in PARAM_NAMES] == list(PARAM_NAMES)


# ----------------------------------------------------------------------------------------------------------
# (f) rank deficiency: inf, never NaN
# ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("impl", IMPLS)
def test_one_sensor_theta_is_inf(impl):
    bounds, F = impl(ds.ULA(1, D, LAM), ds.Sampling(1e5, 100), [ds.Target(10.0, 0.1, 500.0, 3.0),
                                                                 ds.Target(-5.0, 0.0, -800.0, 0.0, 0.5)],
                     return_fim=True)
    assert np.isfinite(F).all()
    for b in bounds:
        assert b.theta0_deg == math.inf and b.omega_e == math.inf
        assert math.isfinite(b.v_r) and math.isfinite(b.a_r) and b.v_r > 0 and b.a_r > 0


@pytest.mark.parametrize("impl", IMPLS)
def test_degenerate_cases_never_nan(impl):
    ula, smp = ds.ULA(4, D, LAM), ds.Sampling(1e5, 100)
    # zero amplitude: no motion parameter enters the data
    (b,) = impl(ula, smp, [ds.Target(10.0, 0.1, 500.0, 3.0, 0.0)])
    assert as_array([b]).tolist() == [[math.inf] * 4]
    # a single snapshot: t = 0, only theta0 is observable
    (b,) = impl(ula, ds.Sampling(1e5, 1), [ds.Target(10.0, 0.1, 500.0, 3.0)])
    assert math.isfinite(b.theta0_deg) and (b.omega_e, b.v_r, b.a_r) == (math.inf,) * 3
    # two identical targets with equal amplitudes: not separable
    pair = impl(ula, smp, [ds.Target(10.0, 0.1, 500.0, 3.0)] * 2)
    assert np.all(np.isinf(as_array(pair)))


def test_identical_targets_with_independent_amplitudes():
    """Identical motion, amplitudes not real multiples of each other: only Re/Im are rank deficient
    (the pseudo-inverse branch); the motion parameters stay finite and both implementations agree."""
    ula, smp = ds.ULA(4, D, LAM), ds.Sampling(1e5, 100)
    targets = [ds.Target(10.0, 0.1, 500.0, 3.0, 1.0), ds.Target(10.0, 0.1, 500.0, 3.0, 1.0j)]
    a, b = as_array(crb(ula, smp, targets)), as_array(crb_ref(ula, smp, targets))
    assert np.isfinite(a).all()
    np.testing.assert_allclose(a, b, rtol=1e-6)


def test_moment_form_equals_explicit_jacobian():
    """The reference estimator's FIM (moment form) equals the literal explicit-Jacobian FIM."""
    from dsrsic_cpp.reference import bounds as _reference_crb

    rng = np.random.default_rng(5)
    ula, sampling = ds.ULA(6, 0.1, 0.2), ds.Sampling(2e5, 300)
    truth = [ds.Target(float(rng.uniform(-60, 60)), float(rng.uniform(-1, 1)), float(rng.uniform(-3e3, 3e3)),
                       float(rng.uniform(-100, 100)), complex(rng.normal(), rng.normal())) for _ in range(3)]
    a = _reference_crb.fisher_information_moments(ula, sampling, truth, 0.5)
    b = _reference_crb.fisher_information(ula, sampling, truth, 0.5)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-10 * np.abs(b).max())
