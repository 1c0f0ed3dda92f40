"""Poincaré (stroboscopic) samples as points, and the order of motion labels.

A sweep records, per grid point, samples x_k of one or more variables at
t = (transient + k) T. :func:`as_points` brings them to one shape
(points, variables, samples) for the period test
(:mod:`bevel_taichi.analysis.resolution`) and the decision
(:mod:`bevel_taichi.analysis.decision`); :func:`attractor_size` is the
peak-to-peak size they compare with; :func:`motion_sort_key` orders the
labels ``"P1"``, ``"P2"``, ..., ``"QP"``, ``"CH"``, ``"DIV"`` as the
report lists them. Pure numpy (no taichi): usable on stored results
anywhere.
"""

from __future__ import annotations

import numpy as np

from ..vocabulary import is_periodic, period_of

__all__ = ["MOTION_ORDER", "as_points", "attractor_size", "diverged_mask", "motion_sort_key", "sort_motions"]

MOTION_ORDER = ("P", "QP", "CH", "DIV")  # label families in report order


def as_points(samples, var_axis):
    """samples -> float array (..., n_vars, n_samples)."""
    x = np.asarray(samples, dtype=float)
    if x.ndim == 0:
        raise ValueError("samples must have a sample axis (the last one)")
    if var_axis is None:
        return x[..., None, :]
    ax = var_axis + x.ndim if var_axis < 0 else var_axis
    if not 0 <= ax < x.ndim - 1:
        raise ValueError(f"var_axis {var_axis} must name an axis other than the last "
                         f"(sample) axis of a {x.ndim}-d array")
    return np.moveaxis(x, ax, -2)


def attractor_size(samples) -> np.ndarray:
    """Peak-to-peak of the samples along the last axis (NaN where any is NaN)."""
    x = np.asarray(samples, dtype=float)
    if x.shape[-1] == 0:
        return np.full(x.shape[:-1], np.nan)
    return np.ptp(x, axis=-1)


def diverged_mask(points: np.ndarray, diverged=None) -> np.ndarray:
    """Points (``(..., n_vars, n_samples)``) whose samples are not all finite,
    or that ``diverged`` (bool, broadcastable, or None) flags."""
    div = ~np.isfinite(points).all(axis=(-2, -1))
    if diverged is not None:
        div = div | np.broadcast_to(np.asarray(diverged, dtype=bool), div.shape)
    return div


def motion_sort_key(label: str) -> tuple[int, int, str]:
    """Sort key for labels in report order: P1, P2, ..., QP, CH, DIV, others."""
    label = str(label)
    if is_periodic(label):
        return (0, period_of(label), label)
    if label in MOTION_ORDER:
        return (MOTION_ORDER.index(label), 0, label)
    return (len(MOTION_ORDER), 0, label)


def sort_motions(labels) -> list[str]:
    """The distinct labels of ``labels`` (any iterable or array) in report order."""
    return sorted({str(v) for v in np.asarray(labels).ravel()}, key=motion_sort_key)
