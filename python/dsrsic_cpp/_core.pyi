"""Type stubs of the private compiled module dsrsic_cpp._core (use the dsrsic_cpp facade)."""

from enum import Enum

import numpy as np
import numpy.typing as npt

__version__: str

class ULA:
    n_sensors: int
    spacing: float
    wavelength: float
    wavenumber: float
    def __init__(self, n_sensors: int, spacing: float, wavelength: float) -> None: ...

class Sampling:
    fs: float
    n_snapshots: int
    duration: float
    def __init__(self, fs: float, n_snapshots: int) -> None: ...

class Target:
    theta0_deg: float
    omega_e: float
    v_r: float
    a_r: float
    amplitude: complex
    j_r: float
    def __init__(self, theta0_deg: float, omega_e: float = 0.0, v_r: float = 0.0, a_r: float = 0.0,
                 amplitude: complex = 1.0, j_r: float = 0.0) -> None: ...

class Grid:
    lo: float
    hi: float
    n: int
    step: float
    def __init__(self, lo: float, hi: float, n: int) -> None: ...
    def points(self) -> list[float]: ...

class SearchGrid:
    theta0_deg: Grid
    omega_e: Grid
    v_r: Grid
    a_r: Grid
    size: int
    def __init__(self, theta0_deg: Grid = ..., omega_e: Grid = ..., v_r: Grid = ...,
                 a_r: Grid = ...) -> None: ...

class Search(Enum):
    decomposed = ...
    direct4d = ...

class Profile(Enum):
    engineered = ...
    paper = ...

class JointRefine(Enum):
    off = ...
    auto = ...
    on = ...

class RefineStatus(Enum):
    not_refined = ...
    converged = ...
    max_iterations = ...

class Options:
    profile: Profile
    beam_spacing_deg: float | None
    auto_beam_spacing: bool
    min_beam_gain: float
    refine: bool
    backfit_cycles: int
    joint_refine: JointRefine
    joint_cluster_cells: float
    max_joint_iterations: int
    joint_step_tol: float
    decimation: int
    max_decimation_loss_db: float
    max_thinning_loss_db: float
    map_series: bool
    use_fft: bool
    search_decimation: int
    max_search_loss_db: float
    max_refine_iterations: int
    refine_step_tol: float
    search: Search
    false_alarm: float
    max_targets: int
    n_threads: int
    reference_epoch: float
    reference_element: float
    uncertainty: bool
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

def paper_options(base: Options) -> Options: ...

class TargetEstimate:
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
    refine_status: RefineStatus
    refine_iterations: int
    crb: TargetBound
    unobservable: tuple[bool, bool, bool, bool]

class Result:
    targets: list[TargetEstimate]
    profile: Profile
    decimation: int
    search_decimation: int
    searched_grid: tuple[int, int, int, int]
    map_updates: int
    backfit_cycles: int
    input_energy: float
    residual_energy: float
    noise_power: float
    threshold: float
    automatic_count: bool
    joint_status: RefineStatus
    joint_iterations: int
    joint_targets: int
    joint_clusters: int
    status: RefineStatus
    reference_epoch: float
    reference_element: float

class Estimator:
    n_threads: int
    decimation: int
    search_decimation: int
    search_loss_db: float
    beam_angles_deg: list[float]
    beam_gain: float
    ula: ULA
    sampling: Sampling
    grid: SearchGrid
    options: Options
    def __init__(self, ula: ULA, sampling: Sampling, grid: SearchGrid, options: Options) -> None: ...
    def estimate(self, X: npt.ArrayLike, n_targets: int | None) -> Result: ...
    def estimate_batch(self, X: npt.ArrayLike, n_targets: int | None) -> list[Result]: ...

def time_atom(ula: ULA, sampling: Sampling, v_r: float, a_r: float) -> npt.NDArray[np.complex128]: ...
def steering_atom(ula: ULA, sampling: Sampling, theta0_deg: float,
                  omega_e: float) -> npt.NDArray[np.complex128]: ...
def full_atom(ula: ULA, sampling: Sampling, theta0_deg: float, omega_e: float, v_r: float,
              a_r: float) -> npt.NDArray[np.complex128]: ...
def simulate(ula: ULA, sampling: Sampling, targets: list[Target], noise_power: float, seed: int,
             n_threads: int = 0) -> npt.NDArray[np.complex128]: ...
def worst_beam_gain(ula: ULA, theta: Grid, beams_deg: list[float]) -> float: ...
def auto_beams(ula: ULA, theta: Grid, min_beam_gain: float) -> tuple[list[float], float]: ...
def decimation_factor(ula: ULA, sampling: Sampling, grid: SearchGrid, max_loss_db: float) -> int: ...
def default_grid(ula: ULA, sampling: Sampling) -> SearchGrid: ...
def _set_interrupt_polling(on: bool) -> None: ...
def deinterleave(raw: npt.NDArray[np.int16] | npt.NDArray[np.int8] | npt.NDArray[np.complex64]
                 | npt.NDArray[np.complex128], channels: list[int],
                 out: npt.NDArray[np.complex64] | npt.NDArray[np.complex128]) -> bool: ...
def grid_resolution(ula: ULA, sampling: Sampling, grid: SearchGrid) -> list[tuple[str, float, float, float]]: ...

class Param(Enum):
    theta0_deg = ...
    omega_e = ...
    v_r = ...
    a_r = ...

class CrbOptions:
    noise_power: float
    known: list[Param]
    reference_epoch: float
    reference_element: float
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class TargetBound:
    theta0_deg: float
    omega_e: float
    v_r: float
    a_r: float

class CrbResult:
    targets: list[TargetBound]
    reference_epoch: float
    reference_element: float
    fim: npt.NDArray[np.float64]
    covariance: npt.NDArray[np.float64]

def crb(ula: ULA, sampling: Sampling, targets: list[Target], options: CrbOptions) -> CrbResult: ...
def cpi_centre(sampling: Sampling) -> float: ...
def phase_centre(ula: ULA) -> float: ...
def to_reference(ula: ULA, target: Target, reference_epoch: float, reference_element: float) -> Target: ...
def from_reference(ula: ULA, target: Target, reference_epoch: float, reference_element: float) -> Target: ...

# --- baselines (bindings/bind_methods.cpp; cpp/include/dsrsic/methods/*.hpp) ---------------------------------

class MethodStatus(Enum):
    not_iterative = ...
    converged = ...
    max_iterations = ...

class MethodTarget:
    theta0_deg: float
    omega_e: float
    v_r: float
    a_r: float
    amplitude: complex
    peak: float
    residual_energy: float
    grid_index: tuple[int, int, int, int]

class MethodResult:
    targets: list[MethodTarget]
    status: MethodStatus
    iterations: int
    inner_iterations: int
    objective: list[float]
    n_snapshots_used: int

class MusicOptions:
    sub_cpi: int
    decimation: int
    peak_refinements: int
    n_threads: int
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class CbfOptions:
    sub_cpi: int
    decimation: int
    peak_refinements: int
    n_threads: int
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class EspritOptions:
    sub_cpi: int
    decimation: int
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class JointOmpOptions:
    decimation: int
    use_fft: bool
    n_threads: int
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class JointSpiceOptions:
    decimation: int
    max_iterations: int
    tol: float
    cg_tol: float
    max_cg_iterations: int
    use_fft: bool
    n_threads: int
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class Music:
    def __init__(self, ula: ULA, sampling: Sampling, theta_deg: Grid, options: MusicOptions) -> None: ...
    def estimate(self, X: npt.ArrayLike, n_targets: int) -> MethodResult: ...
    def spectrum(self, X: npt.ArrayLike, n_sources: int) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class Cbf:
    def __init__(self, ula: ULA, sampling: Sampling, theta_deg: Grid, options: CbfOptions) -> None: ...
    def estimate(self, X: npt.ArrayLike, n_targets: int) -> MethodResult: ...
    def spectrum(self, X: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class Esprit:
    def __init__(self, ula: ULA, sampling: Sampling, options: EspritOptions) -> None: ...
    def estimate(self, X: npt.ArrayLike, n_targets: int) -> MethodResult: ...

class JointOmp:
    def __init__(self, ula: ULA, sampling: Sampling, grid: SearchGrid, options: JointOmpOptions) -> None: ...
    def estimate(self, X: npt.ArrayLike, n_targets: int) -> MethodResult: ...
    @property
    def n_atoms(self) -> int: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def fft_len(self) -> int: ...

class JointSpice:
    def __init__(self, ula: ULA, sampling: Sampling, grid: SearchGrid, options: JointSpiceOptions) -> None: ...
    def estimate(self, X: npt.ArrayLike, n_targets: int) -> MethodResult: ...
    def powers(self, X: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], MethodResult]: ...
    @property
    def n_atoms(self) -> int: ...
    @property
    def n_samples(self) -> int: ...
    @property
    def fft_len(self) -> int: ...
