"""Shared helpers (small setups, random targets) and tolerances of the Python test suite."""

from __future__ import annotations

import os
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

import dsrsic_cpp as ds

# Cross-validation tolerances, compiled vs NumPy reference, per quantity (see test_cross_validation.py).
# Refinement stops on a scaled step of 1e-3 in both implementations (the last Newton step is taken: the
# error left is ~1e-6), so parameters agree closely; omega_e and a_r are weakly observable, loosely.
TOL = {
    "theta0_deg": 1e-5,
    "v_r": 1e-3,
    "omega_e": 5e-3,
    "a_r": 5.0,
    "amplitude_rel": 1e-6,
    "energy_rel": 1e-6,  # the compiled Step-1 map is updated by a series truncated at 1e-4 of an atom
    "crb_rel": 1e-4,  # per-target CRB: working-axis cross moments (< 1e-6) at estimates agreeing to TOL
}


def small_setup(M: int = 8, K: int = 2000, fs: float = 2e6):
    """A small array/sampling (lambda = 0.2 m, d = lambda/2) for fast tests."""
    return ds.ULA(M, 0.1, 0.2), ds.Sampling(fs, K)


def small_grid(n_theta: int = 61, n_omega: int = 3, n_v: int = 41, n_a: int = 3) -> ds.SearchGrid:
    return ds.SearchGrid(ds.Grid(-60.0, 60.0, n_theta), ds.Grid(-0.5, 0.5, n_omega),
                         ds.Grid(-8000.0, 8000.0, n_v), ds.Grid(-100.0, 100.0, n_a))


def random_targets(rng: np.random.Generator, n: int, grid: ds.SearchGrid, snr_db=(-5.0, 5.0),
                   on_grid: bool = False) -> list[ds.Target]:
    """n targets with distinct v_r cells, random phases; on_grid snaps every parameter to the grid."""
    th, om, vr, ar = (np.asarray(g.points()) for g in (grid.theta0_deg, grid.omega_e, grid.v_r, grid.a_r))
    v_idx = rng.choice(np.arange(2, len(vr) - 2), size=n, replace=False)
    out = []
    for i in range(n):
        snr = rng.uniform(*snr_db)
        amp = 10 ** (snr / 20) * np.exp(2j * np.pi * rng.uniform())
        if on_grid:
            t = ds.Target(float(rng.choice(th[2:-2])), float(rng.choice(om)), float(vr[v_idx[i]]),
                          float(rng.choice(ar)), complex(amp))
        else:
            t = ds.Target(float(rng.uniform(th[2], th[-3])), float(rng.uniform(om[0], om[-1])),
                          float(vr[v_idx[i]] + rng.uniform(-0.5, 0.5) * grid.v_r.step),
                          float(rng.uniform(ar[0], ar[-1])), complex(amp))
        out.append(t)
    return out


@pytest.fixture
def rng(request):
    """A generator seeded by the test's id (crc32: the same seed in every run, unlike ``hash``)."""
    return np.random.default_rng(zlib.crc32(request.node.nodeid.encode()))


# --- memory hygiene: per-test peak-RSS guard and the session's peak RSS -------------------------------------
#
# Linux resets a process's resident-set high-water mark (VmHWM) when "5" is written to /proc/self/clear_refs,
# so the peak of each test is measured exactly: reset before the test, read VmHWM after it. The session peak
# is the largest VmHWM seen before any reset (plus the final one). Where clear_refs cannot be written (not
# Linux), the guard falls back to the growth of getrusage's ru_maxrss, which only sees new process maxima.
# With DSRSIC_RSS_DIR set (ctest does it), the session peak is written to <DSRSIC_RSS_DIR>/<file stem>.txt,
# and scripts/run.sh prints the largest one.

#: A test whose peak RSS exceeds its starting RSS by more than this fails (bytes).
TEST_RSS_LIMIT = 1 << 30

_rss_state = {"session_peak": 0, "worst": (0, "")}


def _status_bytes(field: str) -> int | None:
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) * 1024  # kB
    except OSError:
        pass
    return None


def _maxrss_bytes() -> int:
    import resource  # POSIX only: the fallback where /proc/self/clear_refs is unavailable

    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r if sys.platform == "darwin" else r * 1024  # bytes on macOS, kB on Linux


def _reset_peak() -> bool:
    """Record the current high-water mark into the session peak, then reset it; False if unsupported."""
    hwm = _status_bytes("VmHWM")
    if hwm is None:
        return False
    _rss_state["session_peak"] = max(_rss_state["session_peak"], hwm)
    try:
        with open("/proc/self/clear_refs", "w", encoding="ascii") as f:
            f.write("5")
    except OSError:
        return False
    return True


def _session_peak() -> int:
    hwm = _status_bytes("VmHWM")
    return _maxrss_bytes() if hwm is None else max(_rss_state["session_peak"], hwm)


@pytest.fixture(autouse=True)
def _rss_guard(request):
    """Fail a test whose peak resident memory grows by more than TEST_RSS_LIMIT above its start."""
    exact = _reset_peak()
    start = _status_bytes("VmRSS") if exact else _maxrss_bytes()
    yield
    peak = _status_bytes("VmHWM") if exact else _maxrss_bytes()
    growth = max(0, (peak or 0) - (start or 0))
    if growth > _rss_state["worst"][0]:
        _rss_state["worst"] = (growth, request.node.nodeid)
    if growth > TEST_RSS_LIMIT:
        pytest.fail(f"peak RSS grew by {growth / 2**20:.0f} MiB during the test (limit "
                    f"{TEST_RSS_LIMIT / 2**20:.0f} MiB)", pytrace=False)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    peak = _session_peak()
    growth, nodeid = _rss_state["worst"]
    terminalreporter.write_line(f"peak RSS of this pytest process: {peak / 2**20:.0f} MiB; largest per-test "
                                f"growth {growth / 2**20:.0f} MiB ({nodeid or 'no test'})")
    out = os.environ.get("DSRSIC_RSS_DIR")
    if out:
        stems = sorted({Path(str(a).split("::")[0]).stem for a in config.args}) or ["session"]
        path = Path(out) / ("+".join(stems)[:100] + ".txt")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f"{peak} {growth} {nodeid}\n", encoding="utf-8")
