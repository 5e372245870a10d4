"""A small task runner: in-process, on a local Dask cluster (``jobs``) or on a running Dask scheduler.

:func:`map_chunks` applies a picklable function to a list of tasks and returns the results **in task order**
whatever order they finish in, so a parallel run prints exactly what the serial run prints. Workers are
separate processes started by Dask's nanny with the ``spawn`` method (never ``fork``: a fork after an
OpenMP region can hang the child), one thread each; give each task a contiguous chunk of work
(:func:`chunks`) and let it build its own state (e.g. an ``Estimator`` from a picklable recipe) once.
Dask is the ``[dask]`` extra; it is imported only when ``jobs`` or ``scheduler`` is given.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

__all__ = ["map_chunks", "chunks"]


def chunks(n_items: int, n_chunks: int) -> list[tuple[int, int]]:
    """Split ``range(n_items)`` into at most ``n_chunks`` contiguous ``(first, count)`` pieces (sizes differ
    by at most one, empty pieces dropped). ``n_items >= 0``, ``n_chunks >= 1``."""
    for name, v, lo in (("n_items", n_items, 0), ("n_chunks", n_chunks, 1)):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ValueError(f"{name}: expected an integer >= {lo}, got {v!r}")
    n_items, n_chunks = int(n_items), int(n_chunks)
    base, extra = divmod(n_items, n_chunks)
    out, first = [], 0
    for i in range(n_chunks):
        count = base + (1 if i < extra else 0)
        if count:
            out.append((first, count))
        first += count
    return out


def map_chunks(fn: Callable, tasks: Sequence, *, jobs: int | None = None, scheduler: str | None = None,
               progress: bool = False) -> list:
    """``[fn(t) for t in tasks]``, possibly in parallel, results in task order.

    Parameters
    ----------
    fn : callable
        A module-level (picklable) function of one task.
    tasks : sequence
        Picklable task descriptions.
    jobs : int or None
        Run on a ``LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True)`` started and stopped
        here, ``jobs >= 1``. ``None`` (and no ``scheduler``): in this process, one task after the other.
    scheduler : str or None
        Address of a running Dask scheduler (``tcp://host:8786``); the client connects to it instead of
        starting a cluster. Not together with ``jobs``.
    progress : bool
        A tqdm bar (stderr) counting finished tasks.

    Raises
    ------
    ValueError
        Bad ``jobs`` / ``scheduler`` or both given; ``ImportError`` with the install hint when Dask is missing.
        Exceptions raised by ``fn`` propagate unchanged.
    """
    tasks = list(tasks)
    if jobs is not None and (isinstance(jobs, (bool, np.bool_)) or not isinstance(jobs, (int, np.integer))
                             or jobs < 1):
        raise ValueError(f"jobs: expected an integer >= 1, got {jobs!r}")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise ValueError(f"scheduler: expected an address such as tcp://host:8786, got {scheduler!r}")
    if jobs is not None and scheduler is not None:
        raise ValueError("jobs and scheduler: give one of them, not both")
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), unit="task", desc="dsrsic", leave=False)
    try:
        if jobs is None and scheduler is None:
            out = []
            for t in tasks:
                out.append(fn(t))
                if bar is not None:
                    bar.update(1)
            return out
        return _run_dask(fn, tasks, jobs, scheduler, bar)
    finally:
        if bar is not None:
            bar.close()


def _run_dask(fn, tasks, jobs, scheduler, bar) -> list:
    try:
        import dask
        from distributed import Client, LocalCluster, as_completed
    except ImportError as e:
        raise ImportError(f"jobs/scheduler need Dask: pip install 'dsrsic[dask]' ({e})") from None
    with dask.config.set({"distributed.worker.multiprocessing-method": "spawn",
                          "distributed.worker.daemon": False}):
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout="3s")
            except (OSError, TimeoutError, ValueError) as e:
                raise ValueError(f"scheduler: cannot connect to {scheduler} ({e})") from None
            cluster = None
        else:
            cluster = LocalCluster(n_workers=int(jobs), threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=50)
            client = Client(cluster)
        try:
            futures = client.map(fn, tasks, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            out = [None] * len(tasks)
            for f in as_completed(futures):
                out[index[f.key]] = f.result()  # re-raises the task's exception
                if bar is not None:
                    bar.update(1)
            return out
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
