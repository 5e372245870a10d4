"""Paper-literal NumPy oracle of D-SR-SIC (Liu et al. 2026, Sec. 3.2, Eqs. 20-31, Algorithm 1 with fixed P).

Independent of the engineered path (no decimation, no grid thinning, no search stream, no backfitting, no
joint refinement): full rate ``t_k = k/fs``, the full ``(v_r, a_r)`` and ``(theta0, omega_e)`` grids, and

* Eq. 20  beams ``y_b[k] = w_b^H x[k]``, ``w_b = a(theta_b)/M``  (or Eq. 23, the broadside sum ``1_M^T x[k]``);
* Eq. 25  ``d_TA[k] = exp(-j k0 (v_r t_k + a_r t_k^2/2))``, ``k0 = 2 pi/lambda``;
* Eq. 26  ``(v, a) = argmax |d_TA^H y_in|^2 / ||d_TA||^2`` over the full grid, beam with the largest peak;
* Eq. 27  ``X_c = X diag(conj(d_TA))``;
* Eq. 28  ``A_SA[m, k] = exp(-j k0 m d (sin theta0 + omega_e t_k))``;
* Eq. 29  ``(theta0, omega_e) = argmax |<A_SA, X_c>_F|^2 / ||A_SA||_F^2`` over the full grid;
* (optional) local refinement: ``scipy.optimize.minimize`` (L-BFGS-B, analytic gradient) of the exact
  single-target cost ``-|<A(u), X>_F|^2 / (M K)`` over the grid box, started at the grid peak;
* Eq. 30  ``s = argmin ||y - s d||`` by ``np.linalg.lstsq``;   Eq. 31  ``y <- y - s d``.

Beam layouts (``beam_spacing_deg``): ``None`` -> Eq. 23; a spacing ``Delta`` -> ``N_b = ceil(span/Delta) + 1``
beams equally spaced over the grid's theta range ``[lo, hi]`` (one at ``lo`` if ``lo == hi``); ``"auto"`` ->
Eqs. 21-22: the smallest ``N_b >= 2`` (spacing ``span/(N_b - 1)``) whose worst-case normalised gain
``eta_min = min_{theta in F} max_b |w_b^H a(theta)|`` over ``F`` (step <= 0.01 deg over ``[lo, hi]``) is at
least ``min_beam_gain``. Results are in the paper convention (t = 0, sensor 0); what this oracle does not
compute (detection statistic, CRB, noise power, threshold) is NaN.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.optimize

from .._crb import TargetCrb
from .._validate import as_bool, as_int, as_real, check_sampling, check_ula, finite_float, is_int
from ..results import Result, TargetEstimate

__all__ = ["Estimator", "MIN_BEAM_GAIN", "beam_angles", "eta_min"]

#: Default worst-case normalised beam gain eta_0 of the automatic beam layout (Eq. 22), in (0, 1).
MIN_BEAM_GAIN = 0.5
#: Step [deg] of the FOV sample F of Eq. 21.
FOV_STEP_DEG = 0.01
#: Upper bound on the bytes of one block of generated atoms (every search stays well below 500 MB).
_CHUNK_BYTES = 64 * 2**20
#: Iteration limit of the refinement (L-BFGS-B).
_MAX_ITER = 200
#: Restarts of L-BFGS-B from its own result while ``J`` still increases (see ``_refine``).
_MAX_RESTARTS = 20
_AXES = ("theta0_deg", "omega_e", "v_r", "a_r")
_NAN_CRB = TargetCrb(math.nan, math.nan, math.nan, math.nan)


def _points(g, name: str) -> np.ndarray:
    """The ``n`` points ``lo + i (hi - lo)/(n - 1)`` of a ``Grid`` (``[lo]`` for ``n = 1``), validated."""
    lo, hi, n = finite_float(f"grid.{name}.lo", g.lo), finite_float(f"grid.{name}.hi", g.hi), g.n
    if not is_int(n) or n < 1:
        raise ValueError(f"grid.{name}.n: expected an integer >= 1, got {n!r}")
    if lo > hi or (n == 1 and lo != hi):
        raise ValueError(f"grid.{name}: expected lo <= hi (lo == hi for n = 1), got lo={lo!r}, hi={hi!r}, n={n}")
    if name == "theta0_deg" and (lo < -90.0 or hi > 90.0):
        raise ValueError(f"grid.theta0_deg: expected a range within [-90, 90] deg, got [{lo!r}, {hi!r}]")
    return np.array([lo]) if n == 1 else lo + np.arange(n) * (hi - lo) / (n - 1)


def _steering(M: int, d: float, lam: float, theta_deg) -> np.ndarray:
    """ULA steering vectors ``a(theta)[m] = exp(-j k0 m d sin theta)`` as columns, shape (M, len(theta))."""
    m = np.arange(M)[:, None]
    return np.exp(-2j * np.pi / lam * m * d * np.sin(np.radians(np.atleast_1d(theta_deg)))[None, :])


def eta_min(M: int, d: float, lam: float, beams_deg, lo: float, hi: float) -> float:
    """Eq. 21: ``min_{theta in F} max_b |w_b^H a(theta)|``, ``w_b = a(theta_b)/M``, ``F`` = the
    ``ceil((hi - lo)/0.01) + 1`` equally spaced angles over ``[lo, hi]`` (ends included) [deg]."""
    F = np.linspace(lo, hi, math.ceil((hi - lo) / FOV_STEP_DEG) + 1)
    W = _steering(M, d, lam, beams_deg) / M  # (M, N_b): the weights of Eq. 20
    cols = max(1, _CHUNK_BYTES // (16 * (W.shape[1] + M)))  # F in blocks: (N_b, cols) gains at a time
    return float(min(np.min(np.max(np.abs(W.conj().T @ _steering(M, d, lam, F[i:i + cols])), axis=0))
                     for i in range(0, F.size, cols)))


def beam_angles(M: int, d: float, lam: float, lo: float, hi: float, beam_spacing_deg,
                min_beam_gain: float = MIN_BEAM_GAIN) -> np.ndarray | None:
    """Beam directions [deg] of Eq. 20 for a spacing, ``"auto"`` (Eqs. 21-22), or None (Eq. 23)."""
    if beam_spacing_deg is None:
        return None
    if lo == hi:
        return np.array([lo])
    span = hi - lo
    if beam_spacing_deg == "auto":  # Eq. 22: the largest spacing span/(N_b - 1) with eta_min >= eta_0
        n_b = 2
        while eta_min(M, d, lam, np.linspace(lo, hi, n_b), lo, hi) < min_beam_gain:
            n_b += 1  # terminates: with N_b = |F| the beams are F itself and eta_min = 1
        return np.linspace(lo, hi, n_b)
    return np.linspace(lo, hi, math.ceil(span / beam_spacing_deg) + 1)  # N_b >= Theta_FOV / Delta + 1


class Estimator:
    """Paper-literal D-SR-SIC (same constructor and ``estimate`` as :class:`dsrsic_cpp.Estimator`).

    Parameters
    ----------
    ula, sampling : array geometry and sampling (duck-typed: ``n_sensors, spacing [m], wavelength [m]``;
        ``fs [Hz], n_snapshots``).
    grid : SearchGrid or None
        Search sets S_theta_omega and S_va (each axis ``.lo, .hi, .n``); None:
        ``dsrsic_cpp.default_grid(ula, sampling)``.
    beam_spacing_deg : None, float > 0 or "auto"
        Step-1 input: None the broadside sum (Eq. 23), a spacing [deg] the beams of Eq. 20, "auto" Eqs. 21-22.
    refine : bool
        Local refinement of each coarse peak before Eq. 30 (Algorithm 1 line 8).
    min_beam_gain : float
        eta_0 of Eq. 22 for ``beam_spacing_deg="auto"``, in (0, 1) (default :data:`MIN_BEAM_GAIN`).

    Any other keyword raises TypeError: the literal oracle has no decimation, thinning, backfitting, ...
    """

    def __init__(self, ula, sampling, grid=None, *, beam_spacing_deg=None, refine=True,
                 min_beam_gain=MIN_BEAM_GAIN, **unsupported):
        for name in unsupported:
            raise TypeError(f"the literal oracle has no option {name!r} (it accepts beam_spacing_deg, refine, "
                            "min_beam_gain)")
        self._M, self._d, self._lam = check_ula(ula)
        self._fs, self._K = check_sampling(sampling)
        if grid is None:
            from dsrsic_cpp import ULA, Sampling, default_grid  # lazy: the compiled module supplies it
            grid = default_grid(ULA(self._M, self._d, self._lam), Sampling(self._fs, self._K))
        if isinstance(grid, dict) or not all(hasattr(grid, a) for a in _AXES):
            raise TypeError(f"grid: expected SearchGrid, got {type(grid).__name__}")
        self._pts = [_points(getattr(grid, a), a) for a in _AXES]
        if isinstance(beam_spacing_deg, str):
            if beam_spacing_deg != "auto":
                raise ValueError(f"beam_spacing_deg: expected None, a spacing > 0 [deg] or 'auto', "
                                 f"got {beam_spacing_deg!r}")
        elif beam_spacing_deg is not None:
            beam_spacing_deg = as_real(beam_spacing_deg, "beam_spacing_deg")
            if not (math.isfinite(beam_spacing_deg) and beam_spacing_deg > 0):
                raise ValueError(f"beam_spacing_deg: expected None, a finite spacing > 0 [deg] or 'auto', "
                                 f"got {beam_spacing_deg!r}")
        self.min_beam_gain = as_real(min_beam_gain, "min_beam_gain")
        if not 0.0 < self.min_beam_gain < 1.0:
            raise ValueError(f"min_beam_gain: expected a normalised gain in (0, 1), got {self.min_beam_gain!r}")
        self.refine = as_bool(refine, "refine")
        self.beam_spacing_deg, self.grid, self.ula, self.sampling = beam_spacing_deg, grid, ula, sampling
        th = self._pts[0]
        self.beam_angles_deg = beam_angles(self._M, self._d, self._lam, th[0], th[-1], beam_spacing_deg,
                                           self.min_beam_gain)
        self._t = np.arange(self._K) / self._fs  # t_k = k T_s, k = 0 .. K-1 (Sec. 3.1)
        self._k0 = 2.0 * np.pi / self._lam

    def estimate(self, X, n_targets) -> Result:
        """Algorithm 1, fixed P = ``n_targets``: extract the targets of one CPI ``X`` of shape (M, K)."""
        M, K = self._M, self._K
        if n_targets is None:
            raise ValueError("n_targets: the literal oracle runs the fixed-P loop of Algorithm 1; expected an "
                             "integer >= 0, got None")
        P = as_int(n_targets, "n_targets", lo=0, hi=M * K)
        arr = np.asarray(X)
        if arr.dtype.kind not in "iufc":
            raise TypeError(f"X: expected a numeric (complex or real) array, got dtype {arr.dtype}")
        if arr.shape != (M, K):
            raise ValueError(f"X: expected shape ({M}, {K}) (sensors x snapshots), got {arr.shape}")
        R = np.array(arr, dtype=np.complex128)  # X^(1) = X (a copy)
        if not np.all(np.isfinite(R)):
            raise ValueError("X contains NaN or Inf")
        input_energy = float(np.vdot(R, R).real)
        targets = []
        for _ in range(P):  # Algorithm 1, lines 2-10
            b, iv, ia = self._step1(R)
            v, a = self._pts[2][iv], self._pts[3][ia]
            Xc = R * np.exp(1j * self._k0 * (v * self._t + 0.5 * a * self._t**2))[None, :]  # Eq. 27
            ith, iw = self._step2(Xc)
            u = np.array([self._pts[0][ith], self._pts[1][iw], v, a])
            status, n_iter = "not_refined", 0
            if self.refine:  # Algorithm 1 line 8
                u, status, n_iter = self._refine(R, u)
            d = self._atom(u).reshape(-1)  # d(Psi) = vec(A(Psi)) (Eq. 17); the C-order ravel is one
            y = R.reshape(-1)              # consistent ordering of the same M K entries as vec()
            peak = float(abs(np.vdot(d, y)) ** 2 / (M * K))
            s = complex(np.linalg.lstsq(d[:, None], y, rcond=None)[0][0])  # Eq. 30
            R = (y - s * d).reshape(M, K)  # Eq. 31
            beam = 0.0 if self.beam_angles_deg is None else float(self.beam_angles_deg[b])
            targets.append(TargetEstimate(
                theta0_deg=float(u[0]), omega_e=float(u[1]), v_r=float(u[2]), a_r=float(u[3]), amplitude=s,
                residual_energy=float(np.vdot(R, R).real), peak=peak, detection_statistic=math.nan,
                beam_theta_deg=beam, grid_index=(int(ith), int(iw), int(iv), int(ia)), refine_status=status,
                refine_iterations=int(n_iter), crb=_NAN_CRB))
        status = ("not_refined" if not self.refine else
                  "max_iterations" if any(t.refine_status == "max_iterations" for t in targets) else "converged")
        return Result(targets=targets, decimation=1, input_energy=input_energy,
                      residual_energy=float(np.vdot(R, R).real), noise_power=math.nan, threshold=math.nan,
                      automatic_count=False, status=status)

    def _step1(self, R: np.ndarray) -> tuple[int, int, int]:
        """Eqs. 20/23, 25, 26: ``(b, i_v, i_a)`` of the largest ``|d_TA^H y_b|^2 / K`` over beams and S_va."""
        if self.beam_angles_deg is None:
            Yin = R.sum(axis=0)[None, :]  # Eq. 23: y_sum[k] = sum_m x_m[k]
        else:
            W = _steering(self._M, self._d, self._lam, self.beam_angles_deg) / self._M  # w_b = a(theta_b)/M
            Yin = W.conj().T @ R  # Eq. 20: y_b[k] = w_b^H x[k], shape (N_b, K)
        v, a, t, K = self._pts[2], self._pts[3], self._t, self._K
        P1 = np.empty((Yin.shape[0], v.size, a.size))
        rows = max(1, _CHUNK_BYTES // (16 * K))
        for lo in range(0, v.size, rows):  # d_TA^H y = sum_k exp(+j k0 v t_k) exp(+j k0 a t_k^2/2) y[k]
            Ev = np.exp(1j * self._k0 * v[lo:lo + rows, None] * t[None, :])
            for ia in range(a.size):
                Z = (Yin * np.exp(0.5j * self._k0 * a[ia] * t**2)[None, :]) @ Ev.T  # (N_b, rows)
                P1[:, lo:lo + rows, ia] = np.abs(Z) ** 2 / K  # Eq. 26, ||d_TA||^2 = K
        b, iv, ia = np.unravel_index(int(np.argmax(P1)), P1.shape)
        return int(b), int(iv), int(ia)

    def _step2(self, Xc: np.ndarray) -> tuple[int, int]:
        """Eqs. 28, 29: ``(i_theta, i_omega)`` of the largest ``|<A_SA, X_c>_F|^2 / (M K)`` over S_theta_omega.

        ``<A_SA, X_c>_F = sum_m exp(+j k0 m d sin theta0) S[omega, m]`` with the time sums
        ``S[omega, m] = sum_k exp(+j k0 m d omega t_k) X_c[m, k]`` (the same double sum, regrouped)."""
        M, d, k0, t = self._M, self._d, self._k0, self._t
        m = np.arange(M)
        S = np.array([np.sum(np.exp(1j * k0 * m[:, None] * d * w * t[None, :]) * Xc, axis=1)
                      for w in self._pts[1]])  # (N_omega, M)
        P2 = np.abs(_steering(M, d, self._lam, self._pts[0]).conj().T @ S.T) ** 2 / (M * self._K)  # Eq. 29
        ith, iw = np.unravel_index(int(np.argmax(P2)), P2.shape)
        return int(ith), int(iw)

    def _atom(self, u) -> np.ndarray:
        """Full atom of Eq. 17, ``A[m, k] = exp(-j k0 (m d (sin theta0 + omega_e t_k) + v_r t_k + a_r t_k^2/2))``."""
        m, t = np.arange(self._M)[:, None], self._t[None, :]
        s0 = math.sin(math.radians(u[0]))
        return np.exp(-1j * self._k0 * (m * self._d * (s0 + u[1] * t) + u[2] * t + 0.5 * u[3] * t**2))

    def _refine(self, R: np.ndarray, u0: np.ndarray):
        """Maximise ``J(u) = |<A(u), R>_F|^2 / (M K)`` over the grid box from the grid peak ``u0``.

        L-BFGS-B on ``-J(u)/J(u0)`` with the exact gradient, in coordinates scaled by each parameter's
        curvature width ``1 / (k0 std_{m,k}(d psi / d u_p))``; one-point axes and parameters the cost does
        not depend on (theta0 and omega_e for M = 1) stay at ``u0``. The bounds are the whole box, as in the
        compiled refinement: a 1 ms CPI does not resolve omega_e and a_r, their maxima often lie on the box
        edges, and a one-step window around the grid peak gives another constrained maximum (up to 2.5 CRB
        apart in theta0 on Exp. 2 at 0 dB). L-BFGS-B is restarted from its result while ``J`` increases.
        Returns ``(u, status, iterations)`` (iterations summed over the restarts)."""
        M, K, d, k0, t = self._M, self._K, self._d, self._k0, self._t
        m = np.arange(M, dtype=np.float64)
        lo = np.array([p[0] for p in self._pts])
        hi = np.array([p[-1] for p in self._pts])
        c_th = math.cos(math.radians(u0[0])) * math.pi / 180.0  # d sin(theta)/d theta_deg at the peak
        mt = np.outer(m, t)
        sens = k0 * np.array([d * c_th * np.std(m), d * np.std(mt), np.std(t), 0.5 * np.std(t**2)])
        free = (hi > lo) & (sens > 0)
        if not np.any(free):
            return u0, "converged", 0
        scale = np.where(free, 1.0 / np.where(sens > 0, sens, 1.0), 0.0)  # one curvature width per unit
        J0 = max(float(abs(np.vdot(self._atom(u0), R)) ** 2) / (M * K), np.finfo(float).tiny)

        def cost(x):  # -J/J0 and its gradient in the scaled free coordinates
            u = u0.copy()
            u[free] += x * scale[free]
            E = R * np.conj(self._atom(u))  # R[m, k] exp(+j psi_m(t_k; u))
            e_m, et_m, c = E.sum(axis=1), E @ t, E.sum()
            dpsi = np.array([k0 * d * math.cos(math.radians(u[0])) * math.pi / 180.0 * (m @ e_m),
                             k0 * d * (m @ et_m), k0 * et_m.sum(), 0.5 * k0 * (E @ t**2).sum()])
            grad = 2.0 * np.real(np.conj(c) * 1j * dpsi) / (M * K)  # dJ/du_p = 2 Re(conj(c) dc/du_p)/(M K)
            return -abs(c) ** 2 / (M * K) / J0, -(grad * scale)[free] / J0

        bounds = list(zip((lo - u0)[free] / scale[free], (hi - u0)[free] / scale[free]))
        opts = {"maxiter": _MAX_ITER, "ftol": 1e-15, "gtol": 1e-12}
        res = scipy.optimize.minimize(cost, np.zeros(int(free.sum())), jac=True, method="L-BFGS-B",
                                      bounds=bounds, options=opts)
        nit = int(res.nit)
        # theta0 and omega_e are nearly collinear over a short CPI, and in that valley L-BFGS-B can stop on
        # its relative-reduction test with J still rising towards the box edge (seen on Exp. 2 at 0 dB:
        # 9e-6 of J, 0.6 CRB in theta0). Restarting from the result (fresh curvature memory) until J stops
        # increasing reaches the box maximum.
        for _ in range(_MAX_RESTARTS):
            if nit >= _MAX_ITER:
                break
            again = scipy.optimize.minimize(cost, res.x, jac=True, method="L-BFGS-B", bounds=bounds, options=opts)
            nit += int(again.nit)
            if not again.fun < res.fun:
                break
            res = again
        u = u0.copy()
        u[free] = np.clip(u0[free] + res.x * scale[free], lo[free], hi[free])
        # a line search that cannot improve J any more (rounding) also ends at the maximum: "converged"
        return u, ("max_iterations" if nit >= _MAX_ITER else "converged"), nit
