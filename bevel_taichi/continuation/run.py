"""``bevel-taichi continue``: the periodic orbits of a study, continued over a range.

For each line (each combination of the sweep axes other than the
continuation parameter) :func:`continue_study` integrates
``transient_periods`` periods at ``probes`` evenly spaced values of the
range, classifies each end (:class:`~bevel_taichi.measure.Measurement`) and
starts an n-period branch from every Pn attractor at the range's first
value; it then follows them (:func:`~bevel_taichi.continuation.follow`:
located special points, switches onto the P2n branches). A later probe whose
attractor lies on no branch yet (its state, or one of its n iterates, within
``match_tol`` of a branch's state interpolated at that value) starts a new
branch in both directions, and the check repeats until every periodic probe
is on a branch. Results: ``OUT/branches.zarr`` and ``OUT/continuation.json``
(:mod:`.output`), and the report's continuation section. With
``two_parameter`` NAME the folds and doublings found are then continued in
(omega, NAME) (:mod:`.curves`: ``OUT/curves.zarr`` and continuation.json's
``curves`` and ``codim2_points``).
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import engine, model, outdir
from ..errors import InputError
from ..analysis.resolution import resolve_period
from ..spec import load_study
from .arclength import Branch, Settings, start
from .gear import GearProblem
from .special import follow

__all__ = ["PROBE_ATOL", "CountingProblem", "Line", "continue_line", "continue_study", "interpolated", "iterates",
           "make_lines", "on_branch", "probe", "probe_study", "resolve_range", "settings_of"]


class CountingProblem(GearProblem):
    """A GearProblem that counts its flow calls and their batch sizes
    (the rows each engine launch integrates)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.batches: list[int] = []

    def flow_states(self, states, params, periods):
        self.batches.append(len(states))
        return super().flow_states(states, params, periods)


@dataclass
class Line:
    """One continuation line: the other axes' values, its problem, its branches."""

    values: dict
    problem: CountingProblem
    branches: list = field(default_factory=list)
    missing_start: bool = False


def settings_of(study, low: float, high: float) -> Settings:
    """The library's Settings from the spec's continuation block and range."""
    c = study.continuation
    return Settings(p_min=low, p_max=high, ds=c.ds, ds_min=c.ds_min, ds_max=c.ds_max,
                    max_points=c.max_points, tol=c.tol, max_iter=c.max_iter, max_period=c.max_period,
                    locate_tol=c.locate_tol)


def resolve_range(study, parameter: str) -> tuple[float, float]:
    """The block's range (when the block names this parameter), else the
    span of the parameter's sweep axis."""
    c = study.continuation
    if c.range is not None and parameter == c.parameter:
        return float(c.range[0]), float(c.range[1])
    if parameter not in study.axes:
        raise InputError(f"--parameter {parameter}: not a sweep axis of {study.name}, so the continuation "
                         f"needs continuation.range: [low, high] in the spec")
    axis = study.axes[parameter]
    low, high = float(axis.min()), float(axis.max())
    if not low < high:
        raise InputError(f"the sweep axis {parameter} spans one value ({low:g}); give continuation.range")
    return low, high


def probe_study(study, parameter: str, values: np.ndarray):
    """A copy of ``study`` that integrates the probes: the continuation's
    transient, the parameter and the other axes as sweep axes, x_n recorded."""
    spec = study.to_dict()
    for key in ("expect", "calibrate", "output", "continuation"):
        spec.pop(key, None)
    spec["sweep"] = {parameter: [float(v) for v in values],
                     **{k: v for k, v in spec["sweep"].items() if k != parameter}}
    spec["integration"].update(transient_periods=study.continuation.transient_periods, mode="independent")
    spec["record"] = ["x_n"]
    return load_study(spec)


def make_lines(study, parameter: str) -> list[Line]:
    """One Line per combination of the other sweep axes' values."""
    others = [k for k in study.axes if k != parameter]
    combos = itertools.product(*(study.axes[k] for k in others))
    out = []
    for combo in combos:
        values = {k: float(v) for k, v in zip(others, combo)}
        out.append(Line(values, CountingProblem(study, parameter=parameter, fixed=values)))
    return out


#: A probe's samples repeating to this (in x_n units, plus period_rtol of the
#: orbit's size) give the period of the branch to start: only a guess, which
#: shooting then converges (or reports as not converging), so looser than the
#: sweep's classification, which must decide.
PROBE_ATOL = 1e-4


def probe(study, lines: list[Line], values: np.ndarray) -> dict:
    """Integrate every line at every probe value in one batch; per line and
    probe the final state, the period (0: not periodic) and the row."""
    copy = probe_study(study, lines[0].problem.parameter, values)
    rows = np.array([line.problem.row(v) for line in lines for v in values])
    states = engine.initial_states(copy, rows)
    out = engine.integrate_rows(copy, rows, states)
    period = resolve_period(out["poincare"], atol=PROBE_ATOL, rtol=study.analysis.period_rtol,
                            max_period=study.continuation.max_period, var_axis=-2)["period"]
    shape = (len(lines), len(values))
    return {"state": out["final_state"].reshape(shape + (-1,)), "period": period.reshape(shape),
            "row": rows.reshape(shape + (-1,)), "trajectories": len(rows)}


def interpolated(branch: Branch, p: float) -> list[np.ndarray]:
    """The branch's states interpolated linearly at parameter ``p``, one per
    segment of consecutive points that brackets ``p`` (several past folds);
    the end segments also reach one segment beyond the branch's ends (a
    branch stops at its last point inside the range, short of its edge)."""
    ps, xs = np.asarray(branch.p), np.asarray(branch.states)
    found, last = [], len(ps) - 2
    for k in range(len(ps) - 1):
        a, b = ps[k], ps[k + 1]
        if a == b:
            continue
        w = (p - a) / (b - a)
        if 0 <= w <= 1 or (k == 0 and -1 <= w < 0) or (k == last and 1 < w <= 2):
            found.append((1 - w) * xs[k] + w * xs[k + 1])
    return found


def iterates(problem, state: np.ndarray, row: np.ndarray, period: int) -> np.ndarray:
    """The n states of an n-period attractor at its period starts."""
    out = [np.asarray(state, float)]
    for _ in range(period - 1):       # one period at a time: each iterate from the previous one
        out.append(problem.flow_states(out[-1][None], row[None], 1)[0])
    return np.array(out)


def on_branch(branches: list[Branch], states: np.ndarray, p: float, period: int, tol: float) -> bool:
    """Whether one of ``states`` (an attractor's iterates) lies within ``tol``
    (relative) of a ``period``-period branch at ``p``."""
    for b in branches:
        if b.period != period or len(b) < 2:
            continue
        for x in interpolated(b, p):
            gap = np.abs(states - x).max(axis=1) / (1 + np.abs(states).max(axis=1))
            if (gap <= tol).any():
                return True
    return False


def _starts(line: Line, found: dict, j: int, directions, settings: Settings) -> list[Branch]:
    """Branches started at probe ``j`` of ``line``, one per direction."""
    period = int(found["period"][j])
    return [start(line.problem, found["state"][j], found["row"][j], periods=period, direction=d,
                  settings=settings) for d in directions]


def continue_line(line: Line, found: dict, values: np.ndarray, settings: Settings, tol: float) -> None:
    """Follow the attractors of one line's probes (module docs)."""
    p1 = found["period"]
    line.missing_start = p1[0] == 0
    queue = _starts(line, found, 0, (1.0,), settings) if p1[0] > 0 else []
    pending = [j for j in range(1, len(values)) if p1[j] > 0]
    while True:
        if queue:
            line.branches += follow(line.problem, queue, settings)
        queue = []
        while pending and not queue:
            j = pending.pop(0)
            states = iterates(line.problem, found["state"][j], found["row"][j], int(p1[j]))
            if not on_branch(line.branches, states, float(values[j]), int(p1[j]), tol):
                queue = _starts(line, found, j, (-1.0,) if j == len(values) - 1 else (1.0, -1.0), settings)
        if not queue:
            return


def continue_study(study, out=None, parameter: str | None = None, *, render=None,
                   two_parameter: str | None = None) -> dict:
    """Continue the periodic orbits of ``study`` over its continuation range
    (module docs); with ``out`` write branches.zarr and continuation.json
    there, then call ``render(out)`` when given (the report, passed in by the
    continue workflow: it returns the report's path and the error message,
    one of them None). Returns the continuation record (continuation.json's
    mapping) with the Branch objects under ``"lines"``, and after ``render``
    the report's path under ``"report"`` (or its error under
    ``"report_error"``); these three are not written. ``out`` is locked for the whole
    continuation (:func:`bevel_taichi.outdir.writing`). With
    ``two_parameter`` (module docs) the one-parameter results are written
    before the curves are followed, so an InputError there (no special
    point to continue) leaves them in ``out``."""
    t0 = time.perf_counter()
    parameter = parameter or study.continuation.parameter
    if parameter not in model.PARAM_INDEX:
        raise InputError(f"--parameter {parameter!r}: not a model parameter")
    low, high = resolve_range(study, parameter)
    if two_parameter is not None:
        from .curves import check_parameter

        if parameter != "omega":
            raise InputError(f"--two-parameter needs the continuation in omega (got --parameter {parameter})")
        check_parameter(study, two_parameter)
    if out is not None:
        outdir.check_out(Path(out))     # refuse a folder of someone else's before hours of work
    with outdir.writing(out):
        return _continue_locked(study, out, parameter, low, high, render, t0, two_parameter)


def _continue_locked(study, out, parameter: str, low: float, high: float, render, t0: float,
                     two_parameter: str | None = None) -> dict:
    """:func:`continue_study` once its inputs are checked and ``out`` (if
    any) is locked."""
    from .output import record, write

    settings = settings_of(study, low, high)
    values = np.linspace(low, high, study.continuation.probes)
    lines = make_lines(study, parameter)
    found = probe(study, lines, values)
    for i, line in enumerate(lines):
        continue_line(line, {k: v[i] for k, v in found.items() if k != "trajectories"}, values,
                      settings, study.continuation.match_tol)
    result = record(study, parameter, (low, high), lines, found["trajectories"], time.perf_counter() - t0)
    curves = None
    if two_parameter is not None:
        if out is not None:
            write(out, study, result, lines)            # kept should the curves find nothing to continue
        curves = _curves(study, lines, two_parameter, (low, high), result)
    if out is not None:
        write(out, study, result, lines, curves)
        if render is not None:
            result["report"], result["report_error"] = render(out)
    result["lines"] = lines
    return result


def _curves(study, lines, name: str, span, result: dict):
    """Follow the fold and doubling curves in (omega, ``name``), add their
    entries to ``result`` and return curves.zarr's Dataset."""
    from . import curves

    t0 = time.perf_counter()
    settings = curves.curve_settings(study, name, span)
    followed = curves.follow_curves(lines, name, settings)
    ids = {id(s): k for k, s in enumerate(s for line in lines for b in line.branches for s in b.special)}
    result.update(curves.record(name, settings, followed, ids, time.perf_counter() - t0,
                                study.continuation.two_parameter.at))
    result["followed_curves"] = followed
    return curves.dataset(study, name, followed)
