"""Reproduction of the paper's Section 4: every experiment, figure and table, with the paper's numbers beside
ours (``docs/reproduction.md``).

>>> from dsrsic_cpp import reproduce
>>> reproduce.names()  # doctest: +NORMALIZE_WHITESPACE
['exp1', 'exp2', 'exp3', 'exp4', 'exp5', 'exp6', 'table2', 'exp7', 'table3']

``reproduce.run(name, trials=None, seed=2026, out=DIR, jobs=None, scheduler=None, quick=False)`` runs one
(``dsrsic reproduce NAME`` from the shell); see :mod:`dsrsic_cpp.reproduce.engine` for the seeding and the
distributed execution.
"""

from .engine import EXPERIMENTS, Experiment, deterministic_part, names, replot, run, trial_rng
from .paper import PAPER

__all__ = ["EXPERIMENTS", "Experiment", "PAPER", "deterministic_part", "names", "replot", "run", "run_all", "trial_rng"]


def run_all(**kwargs) -> dict:
    """Runs every experiment (``dsrsic reproduce all``) with the same keyword arguments as :func:`run`."""
    return {name: run(name, **kwargs) for name in names()}
