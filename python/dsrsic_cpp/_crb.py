"""Exact deterministic Cramer-Rao bound of the SPEC signal model (compiled path).

The NumPy oracle with the same signature is :mod:`dsrsic_cpp.reference.bounds`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core
from ._core import Sampling, Target, ULA
from ._reference_frame import resolve_reference
from ._validate import as_bool, as_real, check_instance, target_list

__all__ = ["TargetCrb", "crb", "PARAM_NAMES"]

#: Names accepted in ``known`` (the order of the FIM blocks, after which come Re and Im of alpha).
PARAM_NAMES = ("theta0_deg", "omega_e", "v_r", "a_r")

_DEFAULTS = _core.CrbOptions()


@dataclass(frozen=True)
class TargetCrb:
    """CRB standard deviations of one target, in the API units.

    A parameter declared known is reported as ``0.0``; a parameter the data do not determine (e.g.
    ``theta0_deg`` and ``omega_e`` with a single sensor) as ``inf``.

    Attributes
    ----------
    theta0_deg : float
        Standard deviation of the DOA at t = 0 [deg].
    omega_e : float
        Standard deviation of the drift rate of sin(theta) [1/s].
    v_r : float
        Standard deviation of the bistatic range rate [m/s].
    a_r : float
        Standard deviation of the bistatic range acceleration [m/s^2].

    reference_epoch : float
        Epoch t_ref [s] at which the bounds hold (0: start of the CPI, paper convention).
    reference_element : float
        Reference element m_ref (sensor index) of the bounds (0: sensor 0).
    """

    theta0_deg: float
    omega_e: float
    v_r: float
    a_r: float
    reference_epoch: float = 0.0
    reference_element: float = 0.0


def check_known(known) -> tuple[str, ...]:
    """Validate ``known``: a tuple/list/set of distinct names from :data:`PARAM_NAMES`."""
    if isinstance(known, (str, bytes)) or not isinstance(known, (tuple, list, set, frozenset)):
        raise TypeError(
            f"known: expected a tuple of parameter names from {PARAM_NAMES}, got {type(known).__name__}")
    names = tuple(known)
    for name in names:
        if not isinstance(name, str):
            raise TypeError(f"known: expected parameter names (str), got {type(name).__name__} {name!r}")
    unknown = [name for name in names if name not in PARAM_NAMES]
    if unknown:
        raise ValueError(f"known: unknown parameter name(s) {unknown}; valid names are {list(PARAM_NAMES)}")
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise ValueError(f"known: duplicate parameter name(s) {duplicates}")
    return names


def check_noise_power(noise_power) -> float:
    """``noise_power`` as a float, finite and > 0 (TypeError/ValueError naming the argument)."""
    value = as_real(noise_power, "noise_power")
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"noise_power: expected a finite value > 0, got {value!r}")
    return value


def crb(ula, sampling, targets, *, noise_power=_DEFAULTS.noise_power, known=(),
        reference_epoch=_DEFAULTS.reference_epoch, reference_element=_DEFAULTS.reference_element,
        return_fim=False):
    r"""Exact deterministic Cramer-Rao bound of the SPEC signal model (paper Sec. 4, Eq. 14).

    The data model is ``x_m[k] = sum_p alpha_p A_p[m, k] + n_m[k]`` with
    ``A_p[m, k] = exp(-j k0 (m d (sin theta0_p + omega_e_p t_k) + v_r_p t_k + a_r_p t_k**2 / 2))``,
    ``t_k = k / fs``, ``k0 = 2 pi / lambda`` and white circular Gaussian noise of variance ``noise_power``.
    With the real parameters ``eta_p = (theta0 [rad], omega_e, v_r, a_r, Re alpha_p, Im alpha_p)`` per
    target, the Slepian-Bangs formula gives

    .. math:: F = \frac{2}{\sigma^2} \operatorname{Re}\{J^H J\}, \qquad J = \partial\mu/\partial\eta^T,

    with closed-form columns, e.g. ``d mu/d theta0_p = -j k0 d cos(theta0_p) alpha_p m A_p`` and
    ``d mu/d v_r_p = -j k0 alpha_p t_k A_p``. Rows and columns of the parameters in ``known`` are removed
    and the reduced FIM is inverted (scaled to unit diagonal, then LDLT; the amplitudes are always
    unknown). Cost ``O(P**2 M K)``.

    At a reference epoch ``t_ref`` and element ``m_ref`` other than ``(0, 0)`` (the paper convention) the
    bound is that of the converted parameters ``theta_c = asin(sin theta0 + omega_e t_ref)``, ``omega_e``,
    ``v_c = v_r + a_r t_ref + m_ref d omega_e``, ``a_r`` (see :func:`dsrsic_cpp.to_reference`), computed
    exactly as ``G C G^T`` with the Jacobian ``G`` of the conversion. ``targets`` stay in the paper
    convention, as for ``simulate``.

    Parameters
    ----------
    ula : ULA
        Array geometry.
    sampling : Sampling
        Sampling rate and number of snapshots K (full rate, no decimation).
    targets : sequence of Target
        The true parameters and amplitudes (at least one target); SNR_p = ``|amplitude_p|**2 / noise_power``.
    noise_power : float
        Noise variance per complex sample, finite and > 0.
    known : tuple of str
        Parameters known for every target, distinct names from ``("theta0_deg", "omega_e", "v_r", "a_r")``,
        in the paper convention (``omega_e`` and ``a_r`` are the same at every reference).
    reference_epoch : float or "centre"
        Epoch ``t_ref`` [s] of the reported bounds, any finite value (0: start of the CPI); ``"centre"`` is the
        mean sample time ``(K-1)/(2 fs)``.
    reference_element : float or "centre"
        Reference element ``m_ref``, a sensor index in ``[0, M-1]`` (may be fractional; 0: sensor 0);
        ``"centre"`` is the phase centre ``(M-1)/2``.
    return_fim : bool
        Also return the full Fisher information matrix.

    Returns
    -------
    list of TargetCrb
        Per target (input order), the square roots of the CRB diagonal in the API units (deg, 1/s, m/s,
        m/s^2); ``0.0`` for known parameters; ``inf`` (never NaN) for unidentifiable ones, i.e. parameters
        in the numerical null space of the FIM (theta0 and omega_e when M = 1, all four parameters of a
        zero-amplitude target, ...).
    numpy.ndarray, shape (6P, 6P)
        Only with ``return_fim=True``: the full FIM, order ``(theta0 [rad], omega_e, v_r, a_r, Re alpha,
        Im alpha)`` per target, known parameters included.

    Raises
    ------
    TypeError, ValueError
        For arguments of the wrong type or value; the message names the argument.
    """
    check_instance(ula, ULA, "ula")
    check_instance(sampling, Sampling, "sampling")
    targets = target_list(targets, allow_empty=False)
    for i, t in enumerate(targets):
        check_instance(t, Target, f"targets[{i}]")
    opts = _core.CrbOptions()
    opts.noise_power = check_noise_power(noise_power)
    opts.known = [getattr(_core.Param, name) for name in check_known(known)]
    opts.reference_epoch, opts.reference_element = resolve_reference(
        reference_epoch, reference_element, ula.n_sensors, sampling.fs, sampling.n_snapshots)
    return_fim = as_bool(return_fim, "return_fim")

    res = _core.crb(ula, sampling, targets, opts)
    bounds = [TargetCrb(theta0_deg=b.theta0_deg, omega_e=b.omega_e, v_r=b.v_r, a_r=b.a_r,
                        reference_epoch=res.reference_epoch, reference_element=res.reference_element)
              for b in res.targets]
    if return_fim:
        return bounds, np.asarray(res.fim)
    return bounds
