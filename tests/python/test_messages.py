"""Exception messages of the public API name the argument and carry no build or source path.

The compiled checks (``DSRSIC_CHECK``, cpp/include/dsrsic/detail/check.hpp) used to append
``[<absolute build dir>/cpp/src/<file>.cpp:<line>]``; now only ``[<file>.cpp:<line>]``. Every entry point is driven into a representative error,
once through the facade (``dsrsic_cpp``) and, where the facade validates first, once through the compiled
module ``dsrsic_cpp._core`` directly so that the C++ message itself is checked: every source file with a
``DSRSIC_CHECK`` (geometry, grid, options, estimator, plan, search stream, crb, reference frame, simulate,
atoms) is reached.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from conftest import small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import _core

ULA, SAMPLING = small_setup()  # M = 8, K = 2000
GRID = small_grid()

#: An absolute POSIX path (a slash followed by a name at the start, after a blank, "[" or "(") or a Windows
#: drive path; and the location "[file:line]" that check.hpp appends, whose file must be a bare base name.
_ABSOLUTE = re.compile(r"(^|[\s\[(])/\w|\b[A-Za-z]:[\\/]")
_LOCATION = re.compile(r"\[([^\]]*):\d+\]")


def _path_free(msg: str) -> bool:
    return (os.sep + "cpp" + os.sep not in msg and "/cpp/" not in msg and not _ABSOLUTE.search(msg)
            and all("/" not in f and "\\" not in f for f in _LOCATION.findall(msg)))


def _options(**fields) -> _core.Options:
    o = _core.Options()
    for k, v in fields.items():
        setattr(o, k, v)
    return o


def _crb_options(**fields) -> _core.CrbOptions:
    o = _core.CrbOptions()
    for k, v in fields.items():
        setattr(o, k, v)
    return o


def _data() -> np.ndarray:
    return ds.simulate(ULA, SAMPLING, [ds.Target(12.0, 0.1, 1200.0, 20.0, 2.0)], noise_power=1.0, seed=5)


# (id, call, expected exception, the argument the message must name)
CASES = [
    # geometry: ULA, Sampling, Target
    ("ULA", lambda: ds.ULA(0, 0.1, 0.2), ValueError, "n_sensors"),
    ("_core.ULA", lambda: _core.ULA(4, -0.1, 0.2), ValueError, "spacing"),
    ("Sampling", lambda: ds.Sampling(1e6, 0), ValueError, "n_snapshots"),
    ("_core.Sampling", lambda: _core.Sampling(0.0, 10), ValueError, "fs"),
    ("Target", lambda: ds.Target(91.0), ValueError, "theta0_deg"),
    ("_core.Target", lambda: _core.Target(0.0, v_r=float("nan")), ValueError, "v_r"),
    # grids
    ("Grid", lambda: ds.Grid(1.0, -1.0, 3), ValueError, "Grid"),
    ("_core.Grid", lambda: _core.Grid(-1.0, 1.0, 0), ValueError, "Grid.n"),
    ("SearchGrid", lambda: ds.SearchGrid(theta0_deg=ds.Grid(-95.0, 0.0, 5)), ValueError, "theta0_deg"),
    # estimator options (facade and compiled validation)
    ("Estimator.refine_step_tol", lambda: ds.Estimator(ULA, SAMPLING, GRID, refine_step_tol=-1.0), ValueError,
     "refine_step_tol"),
    ("Estimator.n_threads", lambda: ds.Estimator(ULA, SAMPLING, GRID, n_threads=True), TypeError, "n_threads"),
    ("_core.Options.validate", lambda: _options(max_targets=0).validate(), ValueError, "max_targets"),
    ("_core.Estimator.decimation", lambda: _core.Estimator(ULA, SAMPLING, GRID, _options(decimation=3)),
     ValueError, "decimation"),
    ("_core.Estimator.search_decimation",
     lambda: _core.Estimator(ULA, SAMPLING, GRID, _options(search_decimation=7)), ValueError, "search_decimation"),
    ("_core.Estimator.reference_element",
     lambda: _core.Estimator(ULA, SAMPLING, GRID, _options(reference_element=float("nan"))), ValueError,
     "reference_element"),
    # estimate / estimate_batch shapes and contents
    ("estimate.shape", lambda: ds.Estimator(ULA, SAMPLING, GRID, refine=False).estimate(_data().T.copy(), 1),
     ValueError, "X"),
    ("estimate.nan", lambda: ds.Estimator(ULA, SAMPLING, GRID, refine=False).estimate(
        np.full((8, 2000), np.nan, complex), 1), ValueError, "X"),
    ("estimate.n_targets", lambda: ds.Estimator(ULA, SAMPLING, GRID, refine=False).estimate(_data(), -1),
     ValueError, "n_targets"),
    ("_core.estimate.n_targets",
     lambda: _core.Estimator(ULA, SAMPLING, GRID, _options(refine=False)).estimate(_data(), -2), ValueError,
     "n_targets"),
    ("estimate_batch.ndim", lambda: ds.Estimator(ULA, SAMPLING, GRID, refine=False).estimate_batch(_data(), 1),
     ValueError, "X"),
    ("_core.estimate_batch.shape", lambda: _core.Estimator(ULA, SAMPLING, GRID, _options(refine=False))
     .estimate_batch(_data()[None, :, :-1], 1), ValueError, "X"),
    # crb
    ("crb", lambda: ds.crb(ULA, SAMPLING, [], noise_power=1.0), ValueError, "targets"),
    ("_core.crb", lambda: _core.crb(ULA, SAMPLING, [], _core.CrbOptions()), ValueError, "targets"),
    ("_core.CrbOptions.noise_power", lambda: _crb_options(noise_power=-1.0).validate(), ValueError, "noise_power"),
    ("_core.CrbOptions.known", lambda: _crb_options(known=[_core.Param.v_r, _core.Param.v_r]).validate(),
     ValueError, "known"),
    # reference frame
    ("to_reference", lambda: ds.to_reference(ULA, ds.Target(89.0, 5.0), reference_epoch=1.0), ValueError,
     "reference_epoch"),
    ("_core.to_reference", lambda: _core.to_reference(ULA, _core.Target(0.0), float("nan"), 0.0), ValueError,
     "reference_epoch"),
    ("_core.from_reference", lambda: _core.from_reference(ULA, _core.Target(0.0), 0.0, 99.0), ValueError,
     "reference_element"),
    # simulate
    ("simulate", lambda: ds.simulate(ULA, SAMPLING, [ds.Target(0.0)], noise_power=-1.0), ValueError,
     "noise_power"),
    ("_core.simulate", lambda: _core.simulate(ULA, SAMPLING, [_core.Target(0.0)], 1.0, 1, -5), ValueError,
     "n_threads"),
    # atoms and the decimation factor
    ("time_atom", lambda: ds.time_atom(ULA, SAMPLING, float("nan"), 0.0), ValueError, "v_r"),
    ("_core.steering_atom", lambda: _core.steering_atom(ULA, SAMPLING, 95.0, 0.0), ValueError, "theta0_deg"),
    ("_core.full_atom", lambda: _core.full_atom(ULA, SAMPLING, 0.0, float("inf"), 0.0, 0.0), ValueError,
     "omega_e"),
    ("decimation_factor", lambda: ds.decimation_factor(ULA, SAMPLING, GRID, max_loss_db=-1.0), ValueError,
     "max_decimation_loss_db"),
    ("_core.decimation_factor", lambda: _core.decimation_factor(ULA, SAMPLING, GRID, -1.0), ValueError,
     "max_decimation_loss_db"),
]


@pytest.mark.parametrize(("call", "exc", "name"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_message_names_argument_without_path(call, exc, name):
    with pytest.raises(exc) as info:
        call()
    msg = str(info.value)
    assert name in msg, msg
    assert _path_free(msg), msg


@pytest.mark.parametrize(("msg", "clean"), [
    ("x: got 1 [/home/ci/build/cpp/src/options.cpp:11]", False),  # what check.hpp used to append
    ("x: got 1 [build/cpp/src/options.cpp:11]", False),
    ("x: got 1 [C:\\build\\options.cpp:11]", False),
    ("x: see /usr/lib", False),
    ("x: got 1 [options.cpp:11]", True),
    ("v_r: expected a finite value [m/s], got nan", True),
    ("s_cell = lambda / (M d)", True),
])
def test_path_check_tells_paths_from_base_names(msg, clean):
    """The check above can fail: it rejects the old absolute locations and accepts base names and units."""
    assert _path_free(msg) == clean
