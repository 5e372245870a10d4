"""dsrsic_cpp.parallel: contiguous chunks, in-process runs, and a real Dask LocalCluster (2 spawned worker
processes, and the same cluster through --scheduler) giving output identical to the serial run."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import small_setup

import dsrsic_cpp as ds
from dsrsic_cpp import cli, io, parallel


@pytest.mark.parametrize(("n", "k"), [(0, 3), (1, 4), (7, 3), (10, 10), (11, 4), (5, 1)])
def test_chunks_cover_in_order(n, k):
    c = parallel.chunks(n, k)
    assert len(c) == min(n, k)
    flat = [i for f, cnt in c for i in range(f, f + cnt)]
    assert flat == list(range(n))
    sizes = [cnt for _, cnt in c]
    assert not sizes or max(sizes) - min(sizes) <= 1


@pytest.mark.parametrize(("args", "match"), [((-1, 2), "n_items"), ((3, 0), "n_chunks"), ((2.0, 2), "n_items")])
def test_chunks_errors(args, match):
    with pytest.raises(ValueError, match=match):
        parallel.chunks(*args)


def test_map_chunks_in_process_and_argument_errors():
    assert parallel.map_chunks(abs, [-3, 1, -2]) == [3, 1, 2]
    for kw, match in (({"jobs": 0}, "jobs"), ({"jobs": 1.5}, "jobs"), ({"scheduler": ""}, "scheduler"),
                      ({"jobs": 2, "scheduler": "tcp://x:1"}, "not both")):
        with pytest.raises(ValueError, match=match):
            parallel.map_chunks(abs, [1], **kw)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    ula, sampling = small_setup(K=2000)
    rng = np.random.default_rng(11)
    X = np.concatenate([ds.simulate(ula, sampling, [ds.Target(float(rng.uniform(-30, 30)), 0.0,
                                                              float(rng.uniform(-3000, 3000)), 0.0, 3.0)],
                                    seed=i) for i in range(6)], axis=1)
    p = tmp_path_factory.mktemp("par") / "r.sigmf-meta"
    io.write_sigmf(p, X, sampling.fs, ula.spacing, ula.wavelength, datatype="cf64_le")
    return p


def test_dask_local_cluster_and_scheduler_match_serial(recording):
    """2 spawned workers (LocalCluster, processes=True) and the same cluster reached by its address: the
    estimate rows equal the serial run's exactly, in order."""
    distributed = pytest.importorskip("distributed")
    base = ["estimate", str(recording), "--n-targets", "1", "--grid", "theta=-60:60:61,v=-8000:8000:81",
            "--format", "json"]
    serial = subprocess.run([sys.executable, "-m", "dsrsic_cpp.cli", *base], capture_output=True, text=True,
                            check=True, timeout=300).stdout
    jobs = subprocess.run([sys.executable, "-m", "dsrsic_cpp.cli", *base, "--jobs", "2"], capture_output=True,
                          text=True, timeout=300)
    assert jobs.returncode == 0, jobs.stderr
    assert jobs.stdout == serial
    assert len(json.loads(serial)) == 6
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster:
        via = subprocess.run([sys.executable, "-m", "dsrsic_cpp.cli", *base, "--scheduler",
                              cluster.scheduler_address], capture_output=True, text=True, timeout=300)
    assert via.returncode == 0, via.stderr
    assert via.stdout == serial


def test_scheduler_unreachable_is_a_clear_error():
    pytest.importorskip("distributed")
    with pytest.raises(ValueError, match="scheduler: cannot connect to tcp://127.0.0.1:9"):
        parallel.map_chunks(abs, [1], scheduler="tcp://127.0.0.1:9")


def test_estimate_task_is_picklable(recording):
    import pickle

    rec = io.read(recording)
    args = cli._parser().parse_args(["estimate", str(recording)])
    recipe, _ = cli._build_recipe(args, rec)
    task = {"path": str(recording), "read": {}, "recipe": recipe, "n_targets": 1, "hop": 2000, "batch": 2,
            "first": 1, "count": 2, "progress": False}
    again = pickle.loads(pickle.dumps(task))
    assert cli._estimate_task(again) == cli._estimate_task(task)
