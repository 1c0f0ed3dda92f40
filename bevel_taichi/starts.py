"""Where the starts of a multi-start run begin (pure numpy).

Start 0 is the study's ``initial_state``; starts 1..S-1 are uniform draws
in the static equilibrium +- ``analysis.start_box`` (per-coordinate
half-widths, named by state variable). The draws are one table of offsets
from ``numpy.random.default_rng(start_seed)``, the same at every grid
point and independent of chunking, so a start means the same displacement
from the rest state along a whole sweep and a rerun reproduces it.
"""

from __future__ import annotations

import numpy as np

from . import model

__all__ = ["DEFAULT_BOX", "box", "offsets", "start_offsets", "start_states"]

#: Default half-width of the start box: 3 length units (three half-backlashes
#: at the default b = 1) for the seven displacements, 1 for the velocities.
DEFAULT_BOX = {name: (3.0 if i < 7 else 1.0) for i, name in enumerate(model.STATE_NAMES)}


def box(overrides: dict | None = None) -> np.ndarray:
    """The 14 half-widths: :data:`DEFAULT_BOX` with ``overrides`` applied."""
    merged = {**DEFAULT_BOX, **(overrides or {})}
    return np.array([float(merged[name]) for name in model.STATE_NAMES])


def offsets(starts: int, seed: int, half_widths: np.ndarray) -> np.ndarray:
    """(starts, 14) offsets from the static state; row 0 is zero (start 0
    begins at the study's initial state, not at an offset)."""
    rng = np.random.default_rng(seed)
    draws = rng.uniform(-1.0, 1.0, size=(max(starts - 1, 0), model.N_STATE)) * half_widths
    return np.concatenate([np.zeros((1, model.N_STATE)), draws])


def start_offsets(study) -> np.ndarray:
    """The study's (S, 14) offset table (``analysis.starts``, ``start_seed``, ``start_box``)."""
    a = study.analysis
    return offsets(a.starts, a.start_seed, box(a.start_box))


def start_states(params: np.ndarray, first: np.ndarray, table: np.ndarray) -> np.ndarray:
    """(n, S, 14) starting states of ``params``' rows: ``first`` (the study's
    initial states, (n, 14)) for start 0, the static state plus the offset
    table's row s for start s >= 1."""
    cols = {name: params[:, i] for i, name in enumerate(model.PARAM_NAMES)}
    static = model.static_equilibrium(cols)
    out = static[:, None, :] + table[None, :, :]
    out[:, 0] = first
    return out
