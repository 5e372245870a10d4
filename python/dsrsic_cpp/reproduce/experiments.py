"""Imports every experiment module, which registers its experiments with the engine."""

from . import exp1, exp2, exp3, exp4, exp5, exp6, exp7  # noqa: F401
