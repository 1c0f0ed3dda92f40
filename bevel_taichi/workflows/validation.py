"""Is a spec valid, and what will it cost (``bevel-taichi validate``): the
study loaded and refused as a run would refuse it, with the work and time
estimate of :func:`bevel_taichi.estimate.estimate`."""

from __future__ import annotations

from ..errors import InputError
from ..estimate import cores, estimate, size_problem
from ..spec import Study, load_study

__all__ = ["validate"]


def validate(path) -> tuple[Study, dict]:
    """Load and validate ``path``; return the study and its work estimate.
    InputError when run would refuse the grid as too large."""
    study = load_study(path)
    problem = size_problem(study, cores())
    if problem is not None:
        raise InputError(f"{path}: {problem}; run refuses it (unless --force): shrink the grid")
    return study, estimate(study, cores())
