"""Result types shared by the compiled estimator and the NumPy reference.

Both :class:`dsrsic_cpp.Estimator` and :class:`dsrsic_cpp.reference.Estimator` return a :class:`Result`;
the fields and their meaning are identical (see ``docs/algorithm.md`` section 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from ._crb import TargetCrb

__all__ = ["Result", "TargetEstimate"]

#: Values of :attr:`TargetEstimate.refine_status` and :attr:`Result.status`.
REFINE_STATUSES = ("converged", "max_iterations", "not_refined")


@dataclass(frozen=True)
class TargetEstimate:
    """One extracted target, in extraction order (strongest matched-filter peak first).

    Every parameter is reported at ``Result.reference_epoch`` / ``Result.reference_element`` (0 / 0: the
    paper convention, t = 0 and sensor 0; see :func:`dsrsic_cpp.to_reference`).

    Attributes
    ----------
    theta0_deg : float
        DOA at the reference epoch from broadside [deg].
    omega_e : float
        Drift rate of the direction cosine sin(theta) [1/s].
    v_r : float
        Bistatic range rate [m/s] at the reference epoch seen from the reference element (positive: range grows).
    a_r : float
        Bistatic range acceleration [m/s^2].
    amplitude : complex
        Complex amplitude alpha at full rate (same scale as ``simulate``'s ``Target.amplitude``), with the
        constant phase of the reference.
    residual_energy : float
        ||residual||_F^2 / D of the working data after this target's cancellation (Eq. 31).
    peak : float
        Matched-filter cost J(u) = |<A(u), R>|^2 / (M K') at the final parameters, working units.
    detection_statistic : float
        Step-1 peak of the residual when the target was detected, divided by the map's noise estimate
        (unit mean for noise alone); the automatic target count compares it with ``Result.threshold``.
    beam_theta_deg : float
        Steering angle [deg] of the Step-1 beam that won (0 for the broadside sum).
    grid_index : tuple of int
        Coarse grid indices (i_theta0, i_omega_e, i_v_r, i_a_r) of the search peak.
    refine_status : str
        ``"converged"``, ``"max_iterations"`` or ``"not_refined"``.
    refine_iterations : int
        Levenberg-Marquardt iterations spent on this target (0 when not refined).
    crb : TargetCrb
        CRB standard deviations (same units and reference as the estimates) at the final estimates of all
        detected targets jointly, with the estimated ``Result.noise_power`` (docs/algorithm.md section 8).
        0 for a parameter pinned by a one-point grid, inf if unidentifiable; all 0 with ``uncertainty=False``.
    unobservable : tuple of bool
        Per parameter (theta0_deg, omega_e, v_r, a_r): not observable in this CPI, i.e. its grid range
        ``hi - lo`` is > 0 and ``crb`` is not below it (the estimate is set by the search box, not the data).
    """

    theta0_deg: float
    omega_e: float
    v_r: float
    a_r: float
    amplitude: complex
    residual_energy: float
    peak: float
    detection_statistic: float
    beam_theta_deg: float
    grid_index: tuple[int, int, int, int]
    refine_status: str
    refine_iterations: int
    crb: TargetCrb = field(default_factory=lambda: TargetCrb(0.0, 0.0, 0.0, 0.0))
    unobservable: tuple[bool, bool, bool, bool] = (False, False, False, False)


@dataclass(frozen=True)
class Result:
    """Output of ``Estimator.estimate``.

    Attributes
    ----------
    targets : list of TargetEstimate
        Extracted targets, strongest first.

    The stage record (which stages ran; docs/algorithm.md, "Profiles"):

    profile : str
        ``"engineered"`` or ``"paper"``: the estimator's profile.
    decimation : int
        Block-sum factor D actually used by the front end (1 = exact full rate).
    search_decimation : int
        Search-stream factor D2 of the Step-1 maps (1: Step 1 on the working data); 0 if no Step-1 map was
        computed (the Direct-4D search with a fixed count, or ``n_targets=0``).
    searched_grid : tuple of int
        Grid sizes (theta0, omega_e, v_r, a_r) the coarse search evaluated: Steps 1-2 search all theta0 and
        v_r points and the omega_e and a_r points left by the thinning; the Direct-4D search the full grid.
        All 0 if no target was searched.
    map_updates : int
        Step-1 maps obtained by the series update of the previous map (``map_series``) instead of being
        recomputed from the residual (Eq. 26).
    backfit_cycles : int
        RELAX backfitting cycles run, summed over the refit passes (the automatic count refits after every
        extraction from the second on); 0 without refinement or with fewer than two targets.
    joint_clusters : int
        Clusters whose final estimates come from the (last) joint refinement.

    The estimates:

    input_energy : float
        ||Y||_F^2 / D of the working data before any cancellation (same units as residual_energy).
    residual_energy : float
        ||R||_F^2 / D of the working data after all cancellations (and backfitting cycles).
    noise_power : float
        Noise power per full-rate sample estimated from the final residual, ||R||^2 / (D (M K' - 6 P)).
    threshold : float
        Detection threshold ln(N_cells / false_alarm) of the stopping rule (docs/algorithm.md section 5).
    automatic_count : bool
        True when the number of targets was chosen by the stopping rule (``n_targets=None``).
    status : str
        ``"not_refined"`` if refinement was off, ``"max_iterations"`` if any target's refinement hit the
        iteration limit, else ``"converged"``.
    joint_status : str
        Joint refinement: ``"not_refined"`` if no cluster was refined jointly (``joint_refine="off"``, no
        cluster, or every result rejected), ``"max_iterations"`` if a cluster hit ``max_joint_iterations``,
        else ``"converged"``.
    joint_iterations : int
        Joint Levenberg-Marquardt iterations, summed over clusters (and extractions of the automatic count).
    joint_targets : int
        Targets whose final estimates come from the (last) joint refinement.
    reference_epoch : float
        Epoch t_ref [s] at which the targets are reported (0: start of the CPI, paper convention).
    reference_element : float
        Reference element m_ref (sensor index) of the reported targets (0: sensor 0).
    diagnostics : dsrsic_cpp.diagnostics.Diagnostics or None
        The Step-1 radial map and the compensated spatial spectra (``estimate(..., diagnostics=True)``),
        else None.
    """

    targets: list[TargetEstimate] = field(default_factory=list)
    profile: str = "engineered"
    decimation: int = 1
    search_decimation: int = 0
    searched_grid: tuple[int, int, int, int] = (0, 0, 0, 0)
    map_updates: int = 0
    backfit_cycles: int = 0
    joint_clusters: int = 0
    input_energy: float = 0.0
    residual_energy: float = 0.0
    noise_power: float = 0.0
    threshold: float = 0.0
    automatic_count: bool = False
    status: str = "not_refined"
    joint_status: str = "not_refined"
    joint_iterations: int = 0
    joint_targets: int = 0
    reference_epoch: float = 0.0
    reference_element: float = 0.0
    diagnostics: object = field(default=None, compare=False, repr=False)


def _builder(cls):
    """A fast constructor of the frozen dataclass ``cls`` from all its field values, in field order.

    The generated ``__init__`` of a frozen dataclass sets every field through ``object.__setattr__``
    (about 20 us for one Table-1 Result with its 4 targets, 2 % of a CPI). This one stores the values
    into the new instance's ``__dict__`` directly, as ``pickle`` and ``copy`` restore such an instance, so
    the object is the one ``cls(*values)`` makes (equality, hash, repr and ``dataclasses.replace``
    unchanged; tests/python/test_api.py compares both). Like ``dataclasses`` itself, it is generated code
    (one store per field). For the compiled results only: no defaults, every field must be given.
    """
    names = [f.name for f in fields(cls)]
    if not all(n.isidentifier() for n in names):  # cannot happen for a dataclass; guards the exec below
        raise TypeError(f"{cls.__name__}: field names must be identifiers")
    args = ", ".join(names)
    stores = "".join(f"    d[{n!r}] = {n}\n" for n in names)
    src = f"def build({args}):\n    obj = new(cls)\n    d = obj.__dict__\n{stores}    return obj\n"
    scope = {"new": object.__new__, "cls": cls}
    exec(src, scope)  # noqa: S102 - fixed source built from the class's own field names
    build = scope["build"]
    build.__qualname__ = build.__name__ = f"_build_{cls.__name__}"
    return build
