"""Points measured in depth, one way for every caller: ``bevel-taichi
point`` (:mod:`bevel_taichi.point`), the representative points of a run
(:mod:`bevel_taichi.representative`) and the spectra of
``analysis.spectrum_at`` (:func:`bevel_taichi.measure.spectra`).

* :func:`in_depth` -- the window of each point (with the largest exponent)
  classified as a grid point is, and its full Lyapunov spectrum with the
  Kaplan–Yorke dimension, every point of a batch in one launch family;
* :func:`exponents` -- full spectra from given states
  (:func:`bevel_taichi.engine.lyapunov_spectra`), as JSON values;
* :func:`floquet_pairs` -- Floquet multipliers of periodic points, one
  monodromy batch per period;
* :func:`impact_statistics` -- what a dense record of x_n and dx_n/dt
  says of its impacts, counted as the sweep kernels count them (its
  spectrum is :func:`bevel_taichi.analysis.spectra.amplitude_spectrum`).
"""

from __future__ import annotations

import numpy as np

from .. import engine
from ..analysis import floquet
from ..analysis.lyapunov import kaplan_yorke
from . import classification

__all__ = ["SPECTRUM_ALIGN", "exponents", "floquet_pairs", "impact_statistics", "in_depth"]

#: Periods aligning the tangent vectors before a full spectrum is summed.
SPECTRUM_ALIGN = 20


def impact_statistics(x_n: np.ndarray, v_n: np.ndarray, b: float, periods: float) -> dict:
    """The sweep kernels' impact statistics of a dense record (uniform
    samples over ``periods`` whole periods): entries into contact between
    consecutive samples per period, front (x_n rising through b) and back
    (falling through -b), the share of samples with x_n < -b, and the
    largest and mean |v_n| at an entry, interpolated linearly to the
    crossing (None without an entry)."""
    x0, x1, v0, v1 = x_n[:-1], x_n[1:], v_n[:-1], v_n[1:]
    front, back = (x0 <= b) & (x1 > b), (x0 >= -b) & (x1 < -b)
    hit = front | back
    edge = np.where(front, b, -b)
    speed = np.abs(v0 + (edge - x0) / np.where(hit, x1 - x0, 1.0) * (v1 - v0))[hit]
    return {"impacts_front": float(front.sum() / periods), "impacts_back": float(back.sum() / periods),
            "back_contact_fraction": float(np.mean(x_n < -b)),
            "impact_velocity_max": float(speed.max()) if speed.size else None,
            "impact_velocity_mean": float(speed.mean()) if speed.size else None}


def exponents(study, rows: np.ndarray, states: np.ndarray, periods: int, progress=None) -> list[tuple]:
    """Per row: (its 14 exponents descending as floats, Kaplan–Yorke
    dimension), or (None, None) where the spectrum failed; all rows in one
    batch over ``periods`` periods after :data:`SPECTRUM_ALIGN`."""
    spectra = engine.lyapunov_spectra(study, rows, states, periods, SPECTRUM_ALIGN, progress=progress)
    return [([float(x) for x in exps], kaplan_yorke(exps)) if np.isfinite(exps).all() else (None, None)
            for exps in spectra]


def floquet_pairs(study, rows: np.ndarray, states: np.ndarray, periods: np.ndarray) -> list:
    """Per trajectory: its 14 Floquet multipliers as [re, im] pairs by
    descending modulus for a period > 0 (one monodromy batch per period),
    else None."""
    out: list = [None] * len(rows)
    for p in np.unique(periods[periods > 0]):
        idx = np.flatnonzero(periods == p)
        mu = floquet.multipliers(engine.monodromy(study, rows[idx], states[idx], int(p)))
        for i, values in zip(idx, mu):
            if np.isfinite(values).all():
                values = values[np.argsort(-np.abs(values), kind="stable")]
                out[i] = [[float(v.real), float(v.imag)] for v in values]
    return out


def in_depth(study, rows: np.ndarray, periods: int, states: np.ndarray | None = None, *,
             carry_tangent: bool = True) -> dict:
    """Points in depth, all rows in one batch: their window (with the
    largest exponent) integrated from ``states`` (default the study's
    initial state; a continuation sweep's point starts from its
    predecessor's final state), classified (:func:`.classification.classify`),
    and the full spectrum over ``periods`` periods from the final state of
    every row that finished its window. ``carry_tangent`` False classifies
    the windows as a run classifies its grid points, whose stored windows
    keep no tangent vector: an extension aligns a new one first. Returns
    {"run": the integration's dict, "classes": classify's dict,
    "exponents", "kaplan_yorke": a list each, None where failed}."""
    run = engine.integrate_rows(study, rows, None if states is None else np.asarray(states, float),
                                lyapunov=True)
    if not carry_tangent:
        run["final_tangent"] = None
    classes = classification.classify(study, rows, run, lyapunov=True)
    found = [(None, None)] * len(rows)
    ok = np.flatnonzero(run["status"] == 0)
    if ok.size:
        for i, got in zip(ok, exponents(study, rows[ok], run["final_state"][ok], periods)):
            found[i] = got
    return {"run": run, "classes": classes, "exponents": [e for e, _ in found],
            "kaplan_yorke": [d for _, d in found]}
