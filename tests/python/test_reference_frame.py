"""Reference epoch / element (tracker issue 4 (b)): exact conversion, its Jacobian, the CRB at a reference
(against an independently parametrised Fisher information), and the estimator's reported frame."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import random_targets, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import _reference_frame as rf
from dsrsic_cpp import reference

CENTRE = {"reference_epoch": "centre", "reference_element": "centre"}


def _random_target(rng) -> ds.Target:
    return ds.Target(float(rng.uniform(-70, 70)), float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-8e3, 8e3)),
                     float(rng.uniform(-100, 100)), complex(rng.normal() + 1j * rng.normal()))


def _row(t):
    return (t.theta0_deg, t.omega_e, t.v_r, t.a_r, complex(t.amplitude))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize(("t_ref", "m_ref"), [(0.0, 0.0), (5e-4, 0.0), (0.0, 7.5), (4.9995e-4, 3.5), (-2e-3, 15.0)])
def test_phase_identity(seed, t_ref, m_ref):
    """alpha A(m, t) == alpha_c exp(-j k0 (mu d (s_c + w tau) + v_c tau + a tau^2/2)) at every (m, t)."""
    rng = np.random.default_rng(seed)
    ula, sampling = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 250)
    tgt = _random_target(rng)
    c = ds.to_reference(ula, tgt, reference_epoch=t_ref, reference_element=m_ref)
    k0 = 2 * np.pi / 0.2
    m = np.arange(16.0)[:, None]
    t = np.arange(250.0)[None, :] / 25e6
    mu, tau = m - m_ref, t - t_ref
    sc = math.sin(math.radians(c.theta0_deg))
    model_c = c.amplitude * np.exp(-1j * k0 * (mu * 0.1 * (sc + c.omega_e * tau) + c.v_r * tau
                                                + 0.5 * c.a_r * tau**2))
    model = tgt.amplitude * ds.full_atom(ula, sampling, tgt.theta0_deg, tgt.omega_e, tgt.v_r, tgt.a_r)
    np.testing.assert_allclose(model_c, model, rtol=0, atol=1e-9 * abs(tgt.amplitude))
    assert c.omega_e == tgt.omega_e
    assert c.a_r == tgt.a_r


@pytest.mark.parametrize("seed", range(3))
def test_round_trip_and_numpy_transcription(seed):
    rng = np.random.default_rng(seed)
    ula = ds.ULA(16, 0.1, 0.2)
    tgt = _random_target(rng)
    t_ref, m_ref = float(rng.uniform(-1e-3, 2e-3)), float(rng.uniform(0, 15))
    c = ds.to_reference(ula, tgt, reference_epoch=t_ref, reference_element=m_ref)
    back = ds.from_reference(ula, c, reference_epoch=t_ref, reference_element=m_ref)
    np.testing.assert_allclose(_row(back)[:4], _row(tgt)[:4], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(back.amplitude, tgt.amplitude, rtol=1e-9)
    np.testing.assert_allclose(reference.to_reference(0.1, 0.2, _row(tgt), t_ref, m_ref), _row(c), rtol=1e-12,
                               atol=1e-10)
    np.testing.assert_allclose(reference.from_reference(0.1, 0.2, _row(c), t_ref, m_ref), _row(back),
                               rtol=1e-12, atol=1e-10)


def test_centre_strings_resolve():
    ula, sampling = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000)
    assert ds.cpi_centre(sampling) == pytest.approx(24999 / 50e6, rel=1e-15)
    assert ds.phase_centre(ula) == 7.5
    tgt = ds.Target(10.0, 0.1, 1500.0, 3.0)
    a = ds.to_reference(ula, tgt, sampling=sampling, **CENTRE)
    b = ds.to_reference(ula, tgt, reference_epoch=ds.cpi_centre(sampling), reference_element=7.5)
    assert _row(a) == _row(b)
    est = ds.Estimator(ula, sampling, **CENTRE)
    assert est.options.reference_epoch == ds.cpi_centre(sampling)
    assert est.options.reference_element == 7.5


def test_jacobian_matches_finite_differences():
    """G = d eta_c / d eta (theta in rad, Re/Im alpha) against central differences of to_reference."""
    d, lam, t_ref, m_ref = 0.1, 0.2, 4e-4, 5.5
    row = (23.0, 0.3, 2500.0, 40.0, 0.7 - 0.4j)

    def eta(r):
        return np.array([math.radians(r[0]), r[1], r[2], r[3], r[4].real, r[4].imag])

    def row_of(e):
        return (math.degrees(e[0]), e[1], e[2], e[3], complex(e[4], e[5]))

    G = rf.jacobian(d, lam, row, t_ref, m_ref)
    e0 = eta(row)
    h = np.array([1e-6, 1e-6, 1e-3, 1e-3, 1e-7, 1e-7])
    num = np.empty((6, 6))
    for j in range(6):
        ep, em = e0.copy(), e0.copy()
        ep[j] += h[j]
        em[j] -= h[j]
        num[:, j] = (eta(rf.to_reference(d, lam, row_of(ep), t_ref, m_ref))
                     - eta(rf.to_reference(d, lam, row_of(em), t_ref, m_ref))) / (2 * h[j])
    np.testing.assert_allclose(G, num, rtol=1e-6, atol=1e-7 * np.abs(G).max())


def _direct_reference_fim(ula, sampling, targets, t_ref, m_ref, known=()):
    """FIM parametrised directly at the reference: eta_c = (theta_c, w, v_c, a, Re alpha_c, Im alpha_c),
    mean alpha_c exp(-j k0 (mu d (s_c + w tau) + v_c tau + a tau^2/2)) with mu = m - m_ref, tau = t - t_ref
    (an independent parametrisation of the same model; J built explicitly)."""
    M, d, lam = ula.n_sensors, ula.spacing, ula.wavelength
    k0 = 2 * np.pi / lam
    mu = np.arange(M)[:, None] - m_ref
    tau = np.arange(sampling.n_snapshots)[None, :] / sampling.fs - t_ref
    cols = []
    for t in targets:
        c = ds.to_reference(ula, t, reference_epoch=t_ref, reference_element=m_ref)
        th = math.radians(c.theta0_deg)
        A = np.exp(-1j * k0 * (mu * d * (math.sin(th) + c.omega_e * tau) + c.v_r * tau + 0.5 * c.a_r * tau**2))
        a = c.amplitude
        cols += [-1j * k0 * d * math.cos(th) * a * mu * A, -1j * k0 * d * a * mu * tau * A,
                 -1j * k0 * a * tau * A, -0.5j * k0 * a * tau**2 * A, A, 1j * A]
    J = np.stack([np.broadcast_to(cc, (M, sampling.n_snapshots)).ravel() for cc in cols], axis=1)
    F = 2.0 * (J.conj().T @ J).real
    keep = [i for i in range(F.shape[0]) if not (i % 6 < 4 and ("theta0_deg", "omega_e", "v_r", "a_r")[i % 6] in known)]
    C = np.linalg.inv(F[np.ix_(keep, keep)])
    var = np.zeros(F.shape[0])
    var[keep] = np.diag(C)
    std = np.sqrt(var)
    return [(math.degrees(std[6 * p]), std[6 * p + 1], std[6 * p + 2], std[6 * p + 3])
            for p in range(len(targets))]


@pytest.mark.parametrize("known", [(), ("omega_e", "a_r")])
@pytest.mark.parametrize(("t_ref", "m_ref"), [(5e-4, 3.5), (1.3e-3, 0.0), (0.0, 7.0)])
def test_crb_at_reference_matches_direct_parametrisation(known, t_ref, m_ref):
    ula, sampling = small_setup(M=8, K=400, fs=4e5)
    truth = [ds.Target(12.0, 0.2, 1500.0, 30.0, 1.0 + 0.5j), ds.Target(14.0, -0.3, 1900.0, -50.0, 0.8j)]
    want = _direct_reference_fim(ula, sampling, truth, t_ref, m_ref, known)
    for impl in (ds.crb, reference.crb):
        got = impl(ula, sampling, truth, known=known, reference_epoch=t_ref, reference_element=m_ref)
        for g, w in zip(got, want):
            assert (g.reference_epoch, g.reference_element) == (t_ref, m_ref)
            np.testing.assert_allclose((g.theta0_deg, g.omega_e, g.v_r, g.a_r), w, rtol=1e-6)


def test_centre_reference_decouples_single_target():
    """At the CPI and phase centre a single target's theta and v_r bounds equal those with omega_e and a_r
    known (the FIM is block diagonal); at the paper reference they are about twice as large."""
    ula, sampling = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 25000)
    truth = [ds.Target(10.0, 0.1, 1500.0, 0.0, 0.1)]
    allu = ds.crb(ula, sampling, truth, **CENTRE)[0]
    kn = ds.crb(ula, sampling, truth, known=("omega_e", "a_r"), **CENTRE)[0]
    np.testing.assert_allclose((allu.theta0_deg, allu.v_r), (kn.theta0_deg, kn.v_r), rtol=1e-7)
    paper = ds.crb(ula, sampling, truth)[0]
    assert paper.theta0_deg > 1.9 * allu.theta0_deg
    assert paper.v_r > 3.0 * allu.v_r


@pytest.mark.parametrize("impl", [ds.crb, reference.crb])
@pytest.mark.parametrize(("kwargs", "match"), [
    ({"reference_epoch": float("nan")}, "reference_epoch"),
    ({"reference_epoch": "middle"}, "reference_epoch"),
    ({"reference_element": -0.5}, "reference_element"),
    ({"reference_element": 16.0}, "reference_element"),
    ({"reference_epoch": 1.0}, r"targets\[0\].*reference_epoch"),  # sin(theta) + 0.5 * 1 s > 1
])
def test_crb_bad_reference_raises(impl, kwargs, match):
    ula, sampling = ds.ULA(16, 0.1, 0.2), ds.Sampling(25e6, 100)
    with pytest.raises(ValueError, match=match):
        impl(ula, sampling, [ds.Target(80.0, 0.5)], **kwargs)


def test_conversion_past_endfire_raises():
    ula = ds.ULA(16, 0.1, 0.2)
    with pytest.raises(ValueError, match="reference_epoch"):
        ds.to_reference(ula, ds.Target(89.0, 0.5), reference_epoch=1.0)
    with pytest.raises(ValueError, match="reference_epoch"):
        ds.from_reference(ula, ds.Target(-89.0, 0.5), reference_epoch=1.0)
    with pytest.raises(ValueError, match="sampling"):
        ds.to_reference(ula, ds.Target(0.0), reference_epoch="centre")
    with pytest.raises(TypeError, match="reference_element"):
        ds.to_reference(ula, ds.Target(0.0), reference_element=None)


@pytest.mark.parametrize("cls", [ds.Estimator, reference.Estimator])
@pytest.mark.parametrize(("kwargs", "exc", "match"), [
    ({"reference_epoch": float("inf")}, ValueError, "reference_epoch"),
    ({"reference_element": 8.0}, ValueError, r"reference_element.*\[0, 7\]"),
    ({"reference_element": "phase"}, ValueError, "reference_element"),
    ({"reference_epoch": None}, TypeError, "reference_epoch"),
    ({"uncertainty": 1}, TypeError, "uncertainty"),
])
def test_estimator_bad_reference_raises(cls, kwargs, exc, match):
    ula, sampling = small_setup()
    with pytest.raises(exc, match=match):
        cls(ula, sampling, small_grid(), **kwargs)


@pytest.mark.parametrize("cls", [ds.Estimator, reference.Estimator])
def test_estimates_are_converted_exactly(cls):
    """The estimator works in the paper convention: its centre-reference output is to_reference of its
    paper-convention output (same search, same refinement)."""
    rng = np.random.default_rng(3)
    ula, sampling = small_setup()
    grid = small_grid()
    truth = random_targets(rng, 2, grid)
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=3)
    paper = cls(ula, sampling, grid).estimate(X, 2)
    centre = cls(ula, sampling, grid, **CENTRE).estimate(X, 2)
    assert (paper.reference_epoch, paper.reference_element) == (0.0, 0.0)
    assert centre.reference_epoch == pytest.approx(ds.cpi_centre(sampling), rel=1e-15)
    assert centre.reference_element == 3.5
    for p, c in zip(paper.targets, centre.targets):
        want = ds.to_reference(ula, ds.Target(p.theta0_deg, p.omega_e, p.v_r, p.a_r, p.amplitude),
                               sampling=sampling, **CENTRE)
        np.testing.assert_allclose(_row(c)[:4], _row(want)[:4], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(c.amplitude, want.amplitude, rtol=1e-9)
        assert c.grid_index == p.grid_index


@pytest.mark.parametrize("cls", [ds.Estimator, reference.Estimator])
def test_estimator_clamps_past_endfire(cls):
    """An algorithmic outcome never throws: when sin(theta0) + omega_e t_ref leaves [-1, 1] the estimator
    reports theta = +-90 deg, with an infinite (not observable) theta bound."""
    ula, sampling = small_setup()
    grid = ds.SearchGrid(ds.Grid(60.0, 90.0, 31), ds.Grid(0.5, 0.5, 1), ds.Grid(-8000.0, 8000.0, 41),
                         ds.Grid(0.0, 0.0, 1))
    X = ds.simulate(ula, sampling, [ds.Target(89.5, 0.5, 1000.0, 0.0, 3.0)], noise_power=1.0, seed=5)
    t = cls(ula, sampling, grid, reference_epoch=1.0).estimate(X, 1).targets[0]
    assert t.theta0_deg == 90.0
    assert t.crb.theta0_deg == np.inf
    assert t.unobservable[0]
    assert np.isfinite(t.crb.v_r)
