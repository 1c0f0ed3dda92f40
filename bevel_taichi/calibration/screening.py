"""Screening: where can the targets be met at all?

Every candidate of a coarse grid (``screen.levels`` values per free
parameter, evenly spaced between its bounds; geometrically when the bounds
span a factor of 10 or more) is scored on a cheap version of the study:
the screen's integration settings (few periods, fewer steps), a coarser
omega grid, coarse refinement and no Floquet typing. Batches of
``screen.batch`` candidates; after each one ``OUT/screening.json`` holds
every candidate scored so far (values, score, per-target details), sorted
by score, so an interrupted screening resumes. The best ``screen.keep``
candidates seed the search's first population.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .population import cheap_study
from .search import Scorer, identity, read_owned, write_owned

__all__ = ["SCREENING", "axis", "candidates", "screen", "seeds"]

SCREENING = "screening.json"


def axis(lo: float, hi: float, levels: int) -> np.ndarray:
    """``levels`` values from lo to hi: geometric when 0 < lo and hi >= 10 lo."""
    if lo > 0 and hi >= 10 * lo:
        return np.geomspace(lo, hi, levels)
    return np.linspace(lo, hi, levels)


def candidates(spec) -> np.ndarray:
    """The screening grid, (levels ** n_free, n_free), in product order."""
    axes = [axis(lo, hi, spec.screen.levels) for lo, hi in spec.free.values()]
    return np.array(list(itertools.product(*axes)), dtype=float)


def screen(study, spec, out: Path, *, progress: Callable[[str], None] | None = None) -> dict:
    """Score the whole screening grid (resuming a screening of the same
    calibration in OUT); returns the screening.json mapping."""
    ident = identity(study, spec)
    grid = candidates(spec)
    data = read_owned(out, SCREENING, ident) or {"identity": ident, "free": list(spec.free),
                                                  "size": len(grid), "seconds": 0.0, "candidates": []}
    done = len(data["candidates"])
    if done and progress:
        progress(f"resuming the screening after {done} of {len(grid)} candidates ({SCREENING})")
    scorer = Scorer(cheap_study(study, spec.screen), spec)
    t0 = time.perf_counter() - data["seconds"]
    for a in range(done, len(grid), spec.screen.batch):
        values = grid[a:a + spec.screen.batch]
        for k, (v, (total, details)) in enumerate(zip(values, scorer(values))):
            data["candidates"].append({"index": a + k, "values": v.tolist(), "score": total,
                                       "targets": details})
        data["candidates"].sort(key=lambda c: c["score"])
        data["seconds"] = time.perf_counter() - t0
        write_owned(out, SCREENING, data)
        if progress is not None:
            n = len(data["candidates"])
            left = data["seconds"] / n * (len(grid) - n)
            progress(f"screening: {n}/{len(grid)} candidates, best score {data['candidates'][0]['score']:.5g}, "
                     f"{data['seconds']:.0f} s (about {left:.0f} s to go)")
    return data


def seeds(study, spec, out: Path) -> list[list[float]]:
    """The best screened candidates of this calibration in OUT (none without a screening)."""
    data = read_owned(out, SCREENING, identity(study, spec))
    return [] if data is None else [c["values"] for c in data["candidates"][: spec.screen.keep]]
