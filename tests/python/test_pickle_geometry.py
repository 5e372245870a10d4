"""ULA, Sampling, Target, Grid, SearchGrid pickle round trip (the parallel runner ships them to workers)."""

from __future__ import annotations

import copy
import pickle

import pytest

import dsrsic_cpp as ds

VALUES = [
    ds.ULA(16, 0.1, 0.2),
    ds.ULA(3, 0.0123456789012345, 0.3),
    ds.Sampling(25e6, 25000),
    ds.Sampling(1.0, 1),
    ds.Target(-12.5, 0.15, 2500.0, 10.0, 0.3 - 0.7j),
    ds.Target(90.0),
    ds.Grid(-1.0, 1.0, 7),
    ds.Grid(2.5, 2.5, 1),
    ds.SearchGrid(),
    ds.SearchGrid(ds.Grid(-60, 60, 121), ds.Grid(0, 0, 1), ds.Grid(-5e3, 5e3, 101), ds.Grid(-50, 50, 3)),
]
FIELDS = {ds.ULA: ("n_sensors", "spacing", "wavelength"), ds.Sampling: ("fs", "n_snapshots"),
          ds.Target: ("theta0_deg", "omega_e", "v_r", "a_r", "amplitude"), ds.Grid: ("lo", "hi", "n")}


def _state(v):
    if isinstance(v, ds.SearchGrid):
        return tuple(_state(getattr(v, a)) for a in ("theta0_deg", "omega_e", "v_r", "a_r"))
    return tuple(getattr(v, f) for f in FIELDS[type(v)])


@pytest.mark.parametrize("value", VALUES, ids=repr)
@pytest.mark.parametrize("protocol", [2, pickle.HIGHEST_PROTOCOL])
def test_pickle_round_trip_is_exact(value, protocol):
    back = pickle.loads(pickle.dumps(value, protocol=protocol))
    assert type(back) is type(value)
    assert _state(back) == _state(value)  # bit-exact floats
    assert repr(back) == repr(value)
    assert _state(copy.deepcopy(value)) == _state(value)


def test_unpickled_values_are_usable():
    ula, s = pickle.loads(pickle.dumps((ds.ULA(4, 0.1, 0.2), ds.Sampling(1e6, 64))))
    X = ds.simulate(ula, s, [pickle.loads(pickle.dumps(ds.Target(5.0, 0.0, 100.0, 0.0, 1.0)))], noise_power=0,
                    seed=1)
    assert X.shape == (4, 64)
