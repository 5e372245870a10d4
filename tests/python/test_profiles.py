"""profile="paper" (Algorithm 1 exactly) vs the engineered default, and the stage record of Result.

Both implementations (compiled facade and NumPy reference) take the same options through one validation
path (``dsrsic_cpp._validate.estimator_options``); the tests run on the small scenario (M = 8, K = 2000).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import TOL, small_grid, small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import reference
from dsrsic_cpp._validate import PAPER_STAGES

EXACT = {"decimation": 1, "max_thinning_loss_db": 0.0, "search_decimation": 1, "map_series": False,
         "backfit_cycles": 0, "joint_refine": "off",
         "refine_compression": 1}
IMPLEMENTATIONS = {"cpp": ds.Estimator, "reference": reference.Estimator}


@pytest.fixture(scope="module")
def scene():
    ula, sampling = small_setup()
    grid = small_grid()
    truth = [ds.Target(12.0, 0.1, 1200.0, 20.0, 3.0), ds.Target(-25.0, -0.2, -2800.0, -40.0, 2.0 + 1.0j)]  # on the 400-m/s v_r grid
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=21)
    return ula, sampling, grid, X


def test_paper_stage_table_matches_cpp_paper_options():
    o = ds._core.paper_options(ds.Options())
    assert o.profile.name == "paper"
    for name, (value, _) in PAPER_STAGES.items():
        got = getattr(o, name)
        assert (got.name if hasattr(got, "name") else got) == value, name
    assert EXACT == {k: v for k, (v, _) in PAPER_STAGES.items()}


@pytest.mark.parametrize("refine", [True, False])
@pytest.mark.parametrize("beams", [None, 15.0, "auto"])
@pytest.mark.parametrize("n_targets", [2, None])
def test_paper_profile_equals_explicit_exact_settings(scene, refine, beams, n_targets):
    """Bit for bit: same estimates, same record except the profile name."""
    ula, sampling, grid, X = scene
    a = ds.Estimator(ula, sampling, grid, profile="paper", refine=refine, beam_spacing_deg=beams)
    b = ds.Estimator(ula, sampling, grid, refine=refine, beam_spacing_deg=beams, **EXACT)
    ra, rb = a.estimate(X, n_targets), b.estimate(X, n_targets)
    assert a.profile == ra.profile == "paper" and b.profile == rb.profile == "engineered"
    assert dataclasses.replace(ra, profile="engineered") == rb


@pytest.mark.parametrize("module", list(IMPLEMENTATIONS))
@pytest.mark.parametrize("n_targets", [2, None])
def test_stage_record_of_the_paper_profile(scene, module, n_targets):
    ula, sampling, grid, X = scene
    # multi-beam: the broadside sum of M = 8 sensors is in a sidelobe at -25 deg
    r = IMPLEMENTATIONS[module](ula, sampling, grid, profile="paper", beam_spacing_deg=15.0).estimate(X, n_targets)
    assert len(r.targets) == 2
    assert (r.profile, r.decimation, r.search_decimation) == ("paper", 1, 1)
    assert r.searched_grid == (grid.theta0_deg.n, grid.omega_e.n, grid.v_r.n, grid.a_r.n)  # full grids
    assert (r.map_updates, r.backfit_cycles, r.joint_clusters, r.joint_targets) == (0, 0, 0, 0)


@pytest.mark.parametrize("n_targets", [3, None])
def test_stage_record_of_the_engineered_profile_matches_the_reference(n_targets):
    """Reference array (decimation, thinning and search stream all act): the compiled record equals the
    NumPy reference's (its thinned subsets and stream factor are computed independently), except
    map_updates, which the reference never uses (it recomputes every map)."""
    ula, sampling = ds.scenarios.reference_array()
    truth = [ds.Target(12.0, 0.1, 1200.0, 20.0, 1.0), ds.Target(14.0, 0.0, 1300.0, 0.0, 0.8j),
             ds.Target(-40.0, -0.2, -3000.0, -40.0, 0.5)]
    X = ds.simulate(ula, sampling, truth, noise_power=1.0, seed=22)
    got = ds.Estimator(ula, sampling).estimate(X, n_targets)
    ref = reference.Estimator(ula, sampling)
    want = ref.estimate(X, n_targets)
    assert len(got.targets) == len(want.targets) == 3
    assert got.profile == want.profile == "engineered"
    assert got.decimation == want.decimation > 1
    assert got.search_decimation == want.search_decimation == ref.search_decimation > 1
    assert got.searched_grid == want.searched_grid == (361, ref.w_search.size, 321, ref.a_search.size)
    assert got.searched_grid[1] < 5 and got.searched_grid[3] < 3  # thinned
    assert got.backfit_cycles == want.backfit_cycles == (1 if n_targets else 2)
    assert got.joint_clusters == want.joint_clusters
    assert got.joint_targets == want.joint_targets
    assert got.map_updates == (2 if n_targets else 1) and want.map_updates == 0


@pytest.mark.parametrize("module", list(IMPLEMENTATIONS))
def test_paper_profile_agrees_with_the_reference(scene, module):
    """Both implementations run Algorithm 1 (the compiled one with the map recomputed): same grid peaks,
    estimates within the cross-validation tolerances."""
    ula, sampling, grid, X = scene
    got = ds.Estimator(ula, sampling, grid, profile="paper", beam_spacing_deg=15.0,
                       refine_step_tol=1e-9).estimate(X, 2)
    want = reference.Estimator(ula, sampling, grid, profile="paper", beam_spacing_deg=15.0,
                               refine_step_tol=1e-9).estimate(X, 2)
    for g, w in zip(got.targets, want.targets):
        assert g.grid_index == w.grid_index
        np.testing.assert_allclose(g.theta0_deg, w.theta0_deg, rtol=0, atol=TOL["theta0_deg"])
        np.testing.assert_allclose(g.v_r, w.v_r, rtol=0, atol=TOL["v_r"])
    np.testing.assert_allclose(got.residual_energy, want.residual_energy, rtol=TOL["energy_rel"])


@pytest.mark.parametrize("module", list(IMPLEMENTATIONS))
@pytest.mark.parametrize(("name", "value"), [("decimation", 0), ("decimation", 2), ("max_thinning_loss_db", 0.01),
                                             ("search_decimation", 0), ("map_series", True),
                                             ("backfit_cycles", 2), ("joint_refine", "auto")])
def test_paper_profile_refuses_contradictions(scene, module, name, value):
    ula, sampling, grid, _ = scene
    with pytest.raises(ValueError, match=rf"{name}=.*contradicts profile='paper'"):
        IMPLEMENTATIONS[module](ula, sampling, grid, profile="paper", **{name: value})


@pytest.mark.parametrize("module", list(IMPLEMENTATIONS))
def test_paper_profile_accepts_its_own_values_and_free_options(scene, module):
    ula, sampling, grid, _ = scene
    est = IMPLEMENTATIONS[module](ula, sampling, grid, profile="paper", refine=False, beam_spacing_deg="auto",
                                  min_beam_gain=0.6, max_targets=2, **EXACT)
    assert est.profile == "paper"


@pytest.mark.parametrize("module", list(IMPLEMENTATIONS))
def test_direct4d_with_a_fixed_count_computes_no_step1_map(module):
    ula, sampling = small_setup()
    grid = ds.SearchGrid(ds.Grid(0.0, 30.0, 16), ds.Grid(-0.2, 0.2, 3), ds.Grid(0.0, 3000.0, 16),
                         ds.Grid(0.0, 0.0, 1))
    X = ds.simulate(ula, sampling, [ds.Target(12.0, 0.0, 1200.0, 0.0, 3.0)], noise_power=1.0, seed=23)
    est = IMPLEMENTATIONS[module](ula, sampling, grid, search="direct4d")
    fixed = est.estimate(X, 1)
    assert fixed.search_decimation == 0 and fixed.targets[0].detection_statistic == 0.0
    assert fixed.searched_grid == (16, 3, 16, 1)
    automatic = est.estimate(X)  # the stopping rule needs Step 1
    assert automatic.search_decimation == est.search_decimation >= 1
    assert automatic.targets[0].detection_statistic > automatic.threshold
