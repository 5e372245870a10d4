"""Reference scenarios of the paper (SPEC section 3): array, sampling and target sets.

SNRs are per sensor, ``SNR = |alpha|^2 / noise_power`` (paper Sec. 4.1).
"""

from __future__ import annotations

import math

import numpy as np

from ._core import Sampling, Target, ULA

__all__ = ["reference_array", "table1", "exp2", "exp6", "exp7", "amplitude_for_snr", "TABLE1"]

#: Table 1 of the paper: (theta0 [deg], omega_e [1/s], v_r [m/s], a_r [m/s^2], SNR [dB]).
TABLE1 = (
    (25.0, 0.2, 4500.0, 85.0, -5.0),
    (-10.0, -0.1, 2000.0, -40.0, -10.0),
    (-12.0, 0.15, 2500.0, 10.0, -10.0),
    (50.0, 0.05, 1500.0, 5.0, -15.0),
)


def reference_array(n_snapshots: int = 25000) -> tuple[ULA, Sampling]:
    """fc = 1.5 GHz (lambda = 0.2 m), M = 16, d = lambda/2, fs = 25 MHz, K = 25000 (T = 1 ms)."""
    return ULA(16, 0.1, 0.2), Sampling(25e6, n_snapshots)


def amplitude_for_snr(snr_db: float, noise_power: float = 1.0, phase: float = 0.0) -> complex:
    """Complex amplitude with |alpha|^2 / noise_power = 10**(snr_db/10)."""
    return complex(math.sqrt(noise_power * 10.0 ** (snr_db / 10.0)) * np.exp(1j * phase))


def table1(noise_power: float = 1.0, rng: np.random.Generator | None = None) -> list[Target]:
    """The four targets of Table 1 (Exp. 1). ``rng`` draws random amplitude phases (else phase 0)."""
    out = []
    for th, w, v, a, snr in TABLE1:
        phase = 0.0 if rng is None else float(rng.uniform(0, 2 * np.pi))
        out.append(Target(th, w, v, a, amplitude_for_snr(snr, noise_power, phase)))
    return out


def exp2(snr_db: float, noise_power: float = 1.0, rng: np.random.Generator | None = None,
         offgrid: bool = False) -> list[Target]:
    """Experiment 2: targets at 10 and 8 deg, omega_0 = 0.1 and 0.15 rad/s (omega_e = omega_0 cos theta0),
    v_r = 1500 and 4500 m/s, a_r = 0, both at ``snr_db``.

    With ``offgrid=True`` (needs ``rng``) theta0 moves by U(-0.25, 0.25) deg and v_r by U(-25, 25) m/s, as in
    the acceptance test of the core issue; ``rng`` also draws the amplitude phases.
    """
    base = ((10.0, 0.1, 1500.0), (8.0, 0.15, 4500.0))
    out = []
    for th, w0, v in base:
        phase = 0.0
        if rng is not None:
            if offgrid:
                th += float(rng.uniform(-0.25, 0.25))
                v += float(rng.uniform(-25.0, 25.0))
            phase = float(rng.uniform(0, 2 * np.pi))
        elif offgrid:
            raise ValueError("exp2: offgrid=True needs an rng")
        out.append(Target(th, w0 * math.cos(math.radians(th)), v, 0.0,
                          amplitude_for_snr(snr_db, noise_power, phase)))
    return out


def exp6(gap_db: float = 30.0, strong_snr_db: float = 10.0, noise_power: float = 1.0,
         rng: np.random.Generator | None = None) -> list[Target]:
    """Experiment 6 (SPEC section 3): a strong target (10 deg, 0, 3000 m/s, 0, ``strong_snr_db``) and an
    off-grid weak one (5.7 deg, 0, 1750 m/s, 0, ``strong_snr_db - gap_db``); the paper uses gaps of 20, 30
    and 40 dB. ``rng`` draws the amplitude phases (else phase 0)."""
    out = []
    for th, v, snr in ((10.0, 3000.0, strong_snr_db), (5.7, 1750.0, strong_snr_db - gap_db)):
        phase = 0.0 if rng is None else float(rng.uniform(0, 2 * np.pi))
        out.append(Target(th, 0.0, v, 0.0, amplitude_for_snr(snr, noise_power, phase)))
    return out


def exp7(theta0_deg: float, snr_db: float = -30.0, noise_power: float = 1.0,
         rng: np.random.Generator | None = None) -> list[Target]:
    """Experiment 7 (SPEC section 3, wide field of view): one target (``theta0_deg``, 0, 3000 m/s, 0,
    ``snr_db``); the paper sweeps theta0 over [-60, 60] deg. ``rng`` draws the amplitude phase."""
    phase = 0.0 if rng is None else float(rng.uniform(0, 2 * np.pi))
    return [Target(float(theta0_deg), 0.0, 3000.0, 0.0, amplitude_for_snr(snr_db, noise_power, phase))]
