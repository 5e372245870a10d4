"""Textbook NumPy versions of the baselines (oracles of ``dsrsic_cpp.methods``; nothing from ``_core``).

Short and literal: the sample covariance ``Xs Xs^H / K_s``, ``np.linalg.eigh``, the spectrum on a grid as a
matrix product, TLS-ESPRIT by ``np.linalg.eig``, the joint dictionary as an explicit matrix (small sizes
only), OMP with ``np.linalg.lstsq``, SPICE with an explicit covariance and ``np.linalg.solve``. The equations
are those of the C++ headers ``cpp/include/dsrsic/methods/*.hpp``; conventions (SPEC section 1):
``a(theta)_m = exp(-j k0 m d sin theta)``, atoms
``a_j[m, k] = exp(-j k0 (m d (sin theta0 + omega_e t_k) + v_r t_k + a_r t_k^2 / 2))`` at ``t_k = k D / fs``.

``ula``, ``sampling`` and ``grid`` are any objects with the attributes of ``ULA``/``Sampling``/``SearchGrid``
(``grid`` axes with ``lo``, ``hi``, ``n``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["steering", "sample_covariance", "refined_peaks", "music_spectrum", "music", "cbf_spectrum", "cbf",
           "esprit", "joint_dictionary", "joint_omp", "joint_spice", "joint_spice_peaks"]

#: Largest explicit dictionary (complex entries) the reference builds: 2e7 (320 MB).
MAX_DICTIONARY_ENTRIES = 20_000_000


def _points(axis) -> np.ndarray:
    return np.array([axis.lo + i * (axis.hi - axis.lo) / (axis.n - 1) if axis.n > 1 else axis.lo
                     for i in range(axis.n)])


def steering(ula, theta_deg) -> np.ndarray:
    """``a[m, g] = exp(-j k0 m d sin theta_g)``, shape (M, G)."""
    k0 = 2 * np.pi / ula.wavelength
    m = np.arange(ula.n_sensors)[:, None]
    return np.exp(-1j * k0 * m * ula.spacing * np.sin(np.deg2rad(np.atleast_1d(theta_deg)))[None, :])


def sample_covariance(X, sub_cpi=1, decimation=1) -> np.ndarray:
    """``R = Xs Xs^H / K_s`` over ``Xs = X[:, :K // sub_cpi : decimation]``."""
    Xs = np.asarray(X)[:, : X.shape[1] // sub_cpi : decimation]
    return Xs @ Xs.conj().T / Xs.shape[1]


def refined_peaks(g_grid, theta, n, refinements, g):
    """The ``n`` largest local maxima of ``g_grid`` (ties: lower index), each refined by successive parabolic
    interpolation of ``g`` (step h = grid step, then h/8 ``refinements`` times, |move| <= h, inside the grid).
    Returns a list of (grid index, refined theta)."""
    g_grid = np.asarray(g_grid, dtype=float)
    N = len(g_grid)
    left = np.concatenate([[-np.inf], g_grid[:-1]])
    right = np.concatenate([g_grid[1:], [-np.inf]])
    maxima = np.flatnonzero((g_grid > left) & (g_grid >= right))
    maxima = maxima[np.argsort(-g_grid[maxima], kind="stable")][:n]
    out = []
    for i in maxima:
        th = theta[i]
        if 0 < i < N - 1:
            h = theta[1] - theta[0]
            fm, f0, fp = g_grid[i - 1], g_grid[i], g_grid[i + 1]
            for r in range(refinements + 1):
                if r > 0:
                    h /= 8.0
                    fm, f0, fp = g(th - h), g(th), g(th + h)
                curv = fm - 2 * f0 + fp
                if not curv < 0:
                    break
                th = float(np.clip(th + np.clip(0.5 * h * (fm - fp) / curv, -h, h), theta[0], theta[-1]))
        out.append((int(i), float(th)))
    return out


def _noise_subspace(X, n_sources, sub_cpi, decimation):
    R = sample_covariance(X, sub_cpi, decimation)
    _, E = np.linalg.eigh(R)  # ascending
    return E[:, : R.shape[0] - n_sources]


def _null(ula, En, theta_deg):
    return np.sum(np.abs(En.conj().T @ steering(ula, theta_deg)) ** 2, axis=0) / ula.n_sensors


def music_spectrum(ula, X, theta_axis, n_sources, sub_cpi=1, decimation=1):
    """(theta grid, ``1 / ||E_n^H a||^2 / M``)."""
    theta = _points(theta_axis)
    En = _noise_subspace(X, n_sources, sub_cpi, decimation)
    return theta, 1.0 / np.maximum(_null(ula, En, theta), np.finfo(float).tiny)


def music(ula, X, theta_axis, n_targets, sub_cpi=1, decimation=1, peak_refinements=3):
    """List of (grid index, theta_deg) of the refined MUSIC peaks, strongest first."""
    theta = _points(theta_axis)
    En = _noise_subspace(X, n_targets, sub_cpi, decimation)
    return refined_peaks(-_null(ula, En, theta), theta, n_targets, peak_refinements,
                         lambda th: -_null(ula, En, th)[0])


def _beam(ula, R, theta_deg):
    A = steering(ula, theta_deg)
    return np.real(np.sum(A.conj() * (R @ A), axis=0)) / ula.n_sensors


def cbf_spectrum(ula, X, theta_axis, sub_cpi=1, decimation=1):
    """(theta grid, ``a^H R a / M``)."""
    theta = _points(theta_axis)
    return theta, _beam(ula, sample_covariance(X, sub_cpi, decimation), theta)


def cbf(ula, X, theta_axis, n_targets, sub_cpi=1, decimation=1, peak_refinements=3):
    theta = _points(theta_axis)
    R = sample_covariance(X, sub_cpi, decimation)
    return refined_peaks(_beam(ula, R, theta), theta, n_targets, peak_refinements, lambda th: _beam(ula, R, th)[0])


def esprit(ula, X, n_targets, sub_cpi=1, decimation=1):
    """TLS-ESPRIT angles [deg], ordered by the LS source power (largest first); returns (theta, power)."""
    M, P = ula.n_sensors, n_targets
    R = sample_covariance(X, sub_cpi, decimation)
    lam, E = np.linalg.eigh(R)
    Es = E[:, M - P:]
    E12 = np.hstack([Es[:-1], Es[1:]])
    _, V = np.linalg.eigh(E12.conj().T @ E12)
    V = V[:, ::-1]
    Psi = -V[:P, P:] @ np.linalg.inv(V[P:, P:])
    phi = np.linalg.eigvals(Psi)
    u = np.clip(-np.angle(phi) / (2 * np.pi / ula.wavelength * ula.spacing), -1, 1)
    theta = np.rad2deg(np.arcsin(u))
    A = steering(ula, theta)
    Ap = np.linalg.pinv(A)
    power = np.real(np.diag(Ap @ (R - lam[: M - P].mean() * np.eye(M)) @ Ap.conj().T))
    order = np.lexsort((theta, -power))
    return theta[order], power[order]


def joint_dictionary(ula, sampling, grid, decimation=1) -> np.ndarray:
    """Explicit dictionary, shape (M K', L), columns = row-major vec of the atoms, flat index
    ``((i_theta N_omega + i_omega) N_a + i_a) N_v + i_v``."""
    M, K = ula.n_sensors, sampling.n_snapshots
    t = np.arange(0, K, decimation) / sampling.fs
    k0 = 2 * np.pi / ula.wavelength
    th, om, vr, ar = (_points(a) for a in (grid.theta0_deg, grid.omega_e, grid.v_r, grid.a_r))
    L = len(th) * len(om) * len(vr) * len(ar)
    if L * M * len(t) > MAX_DICTIONARY_ENTRIES:
        raise ValueError(f"joint_dictionary: {L} atoms x {M * len(t)} samples is too large for the reference")
    m = np.arange(M)[:, None]
    cols = []
    for u in np.sin(np.deg2rad(th)):
        for w in om:
            for a in ar:
                for v in vr:
                    phase = m * ula.spacing * (u + w * t[None, :]) + v * t[None, :] + 0.5 * a * t[None, :] ** 2
                    cols.append(np.exp(-1j * k0 * phase).ravel())
    return np.array(cols).T


def _working(X, decimation):
    return np.asarray(X)[:, ::decimation].ravel()


def joint_omp(ula, sampling, grid, X, n_targets, decimation=1):
    """OMP with the LS re-fit at every step; returns (support indices, final amplitudes, residual norms^2)."""
    A = joint_dictionary(ula, sampling, grid, decimation)
    y = _working(X, decimation)
    r, support, res = y.copy(), [], []
    s = np.zeros(0, complex)
    for _ in range(n_targets):
        c = np.abs(A.conj().T @ r)
        c[support] = -1.0
        support.append(int(np.argmax(c)))
        s = np.linalg.lstsq(A[:, support], y, rcond=None)[0]
        r = y - A[:, support] @ s
        res.append(float(np.vdot(r, r).real))
    return support, s, res


def joint_spice(ula, sampling, grid, X, decimation=1, max_iterations=50, tol=1e-3):
    """Single-snapshot SPICE (Stoica & Babu 2012) with per-sample noise powers, explicit R = A P A^H +
    diag(sigma). Returns (p, objective history y^H R^{-1} y / ||y||^2 before each update, iterations,
    converged)."""
    A = joint_dictionary(ula, sampling, grid, decimation)
    y = _working(X, decimation)
    N = y.size
    y2 = float(np.vdot(y, y).real)
    p = np.abs(A.conj().T @ y) ** 2 / N**2
    sigma = np.abs(y) ** 2
    scale = (N * p.sum() + sigma.sum()) / y2
    p, sigma = p / scale, sigma / scale
    wk, wn = np.sqrt(N / y2), np.sqrt(1 / y2)
    objective = []
    for it in range(max_iterations):
        R = (A * p) @ A.conj().T + np.diag(sigma)
        x = np.linalg.solve(R, y)
        objective.append(float(np.vdot(y, x).real) / y2)
        beta = np.abs(A.conj().T @ x)
        rho = wk * p @ beta + wn * sigma @ np.abs(x)
        p_new = p * beta / (wk * rho)
        sigma = sigma * np.abs(x) / (wn * rho)
        change = np.linalg.norm(p_new - p) / np.linalg.norm(p)
        p = p_new
        if change <= tol:
            return p, objective, it + 1, True
    return p, objective, max_iterations, False


def joint_spice_peaks(p, grid, n_targets):
    """Flat indices of the ``n_targets`` largest local maxima of ``p`` over the 4-D grid (neighbours +-1 on
    every axis; ties: lower flat index wins), largest first."""
    shape = (grid.theta0_deg.n, grid.omega_e.n, grid.a_r.n, grid.v_r.n)  # flat order of joint_dictionary
    P = np.asarray(p).reshape(shape)
    peaks = []
    for j in range(P.size):
        idx = np.unravel_index(j, shape)
        if not P[idx] > 0:
            continue
        ok = True
        for off in np.ndindex(3, 3, 3, 3):
            nb = tuple(i + o - 1 for i, o in zip(idx, off))
            if nb == idx or any(q < 0 or q >= s for q, s in zip(nb, shape)):
                continue
            jn = np.ravel_multi_index(nb, shape)
            if (jn < j and not P[idx] > P[nb]) or (jn > j and not P[idx] >= P[nb]):
                ok = False
                break
        if ok:
            peaks.append(j)
    peaks.sort(key=lambda j: -np.asarray(p)[j])
    return peaks[:n_targets]
