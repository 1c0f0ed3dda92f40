"""Hysteresis loops from a continuation run in both directions.

With ``mode: continuation, direction: both`` every omega line is swept up
and down, each point starting from its predecessor's final state, so each
sweep stays on its attractor until that attractor ends (a fold) and then
jumps. Where two attractors coexist, the up and down sweeps sit on
different ones: :func:`loops` compares the two sweeps point by point and
returns the intervals where they differ, and at each interval end the
sweep that jumps there. Two points differ when

* both are periodic: their classes differ, or the window's x_n range
  (``x_n_min``, ``x_n_max``) differs by more than :data:`MARGIN` times the
  samples' accuracy, ``period_atol + period_rtol * range`` (the period
  test's tolerance, docs/analysis.md);
* one of them is not periodic (``QP``, ``CH``, ``UN``): the extremes of a
  window of such motion are not reproducible to the samples' accuracy, so
  only a step of the range above ``jump_threshold`` counts (or one side
  periodic, the other quasi-periodic or chaotic: the classes differ); when
  neither is periodic a step between one and two ``jump_threshold`` is
  evidence of neither (two windows of one chaotic attractor differ so);
* a point that diverged, or is not finite, is evidence of neither.

``summary.json`` ``hysteresis`` lists one entry per interval:
``{<line keys>, "omega_lo", "omega_hi", "jump_up", "jump_down"}``;
``jump_up`` is where the up sweep jumps (the interval's upper end in an
ordinary loop), ``jump_down`` where the down sweep jumps. Each jump lies in
the grid step just outside the interval; it is the located point of that
sweep there (a refined record of its line) when there is one, else the
middle of that grid step. ``omega_lo`` and ``omega_hi`` are the jumps at
the lower and upper ends; where no jump is seen at an end (the interval
reaches a line end, or the sweeps do not agree again just beyond it) they
are the interval's outermost differing point there, and that sweep's jump
is None. :func:`type_folds` then types every ``jump`` record at an end as a
``fold``, with the interval as evidence.
"""

from __future__ import annotations

import numpy as np

from .. import model
from ..analysis import bifurcations as bif
from ..layout import stat
from ..vocabulary import ATTRACTOR_KINDS

__all__ = ["MARGIN", "differ", "entries", "hysteresis", "hysteresis_of_run", "loops", "type_folds"]

#: Accuracies of the samples by which two periodic orbits' x_n ranges must
#: differ to be different orbits (the period test's margin).
MARGIN = 10.0
#: Kinds whose record can stand for the jump of a sweep (not contact events).
_JUMP_KINDS = ATTRACTOR_KINDS


def differ(a: dict, b: dict, *, atol: float, rtol: float, jump_threshold: float) -> np.ndarray:
    """Per omega, 1 where sweeps ``a`` and ``b`` (arrays ``motion``,
    ``x_n_min``, ``x_n_max`` in the same omega order) are on different
    attractors, 0 where on the same, -1 where unknown (module docs)."""
    ma, mb = np.asarray(a["motion"]).astype(str), np.asarray(b["motion"]).astype(str)
    lo_a, hi_a = np.asarray(a["x_n_min"], float), np.asarray(a["x_n_max"], float)
    lo_b, hi_b = np.asarray(b["x_n_min"], float), np.asarray(b["x_n_max"], float)
    step = np.maximum(np.abs(lo_a - lo_b), np.abs(hi_a - hi_b))
    size = np.maximum(hi_a - lo_a, hi_b - lo_b)
    per_a = np.array([bif.period_of(m) > 0 for m in ma])
    per_b = np.array([bif.period_of(m) > 0 for m in mb])
    both = per_a & per_b
    out = np.where(both, (ma != mb) | (step > MARGIN * (atol + rtol * size)), step > jump_threshold)
    classes = (per_a & np.isin(mb, ("QP", "CH"))) | (per_b & np.isin(ma, ("QP", "CH")))
    out = (out | classes).astype(int)
    neither = ~per_a & ~per_b & ~classes & (step > jump_threshold) & (step <= 2 * jump_threshold)
    unknown = (ma == "DIV") | (mb == "DIV") | ~np.isfinite(step) | neither
    out[unknown] = -1
    return out


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of every maximal run of differing points."""
    out, start = [], None
    for k, f in enumerate(flags):
        if f == 1 and start is None:
            start = k
        if f != 1 and start is not None:
            out.append((start, k - 1))
            start = None
    if start is not None:
        out.append((start, len(flags) - 1))
    return out


def _change(sweep: dict, i: int, j: int) -> float:
    """How much one sweep's attractor changes between omega indices i and j:
    inf for a change of class, else the step of its x_n range."""
    if str(sweep["motion"][i]) != str(sweep["motion"][j]):
        return np.inf
    return max(abs(sweep["x_n_min"][i] - sweep["x_n_min"][j]), abs(sweep["x_n_max"][i] - sweep["x_n_max"][j]))


def _jumper(up: dict, down: dict, i: int, j: int) -> str | None:
    """Which sweep jumps between omega indices i and j (the one whose own
    attractor changes more there), None when neither changes."""
    cu, cd = _change(up, i, j), _change(down, i, j)
    if cu == cd == 0:
        return None
    return "up" if cu >= cd else "down"


def loops(omegas, up: dict, down: dict, *, atol: float, rtol: float,
          jump_threshold: float) -> list[dict]:
    """The intervals of one line where the up and down sweeps differ
    (arrays in ascending omega, as :func:`differ` takes them). Each:
    ``first``/``last`` (indices of its differing points) and, per end,
    ``lower``/``upper``: (sweep that jumps there, (i, j) the grid step it
    jumps in), or None at a line end or where no sweep changes."""
    w = np.asarray(omegas, float)
    flags = differ(up, down, atol=atol, rtol=rtol, jump_threshold=jump_threshold)
    out = []
    for first, last in _runs(flags):
        ends = {}
        for name, (i, j), outside in (("lower", (first - 1, first), first - 1),
                                      ("upper", (last, last + 1), last + 1)):
            agree = 0 <= outside < len(w) and flags[outside] == 0    # the sweeps meet again there
            who = _jumper(up, down, i, j) if agree else None
            ends[name] = (who, (i, j)) if who else None
        out.append({"first": first, "last": last, **ends})
    return out


def _located(records: list[dict], direction: str, lo: float, hi: float) -> float | None:
    """The omega of a located point of the ``direction`` sweep inside [lo, hi]."""
    hits = [r["omega"] for r in records
            if r.get("direction") == direction and r["kind"] in _JUMP_KINDS and lo <= r["omega"] <= hi]
    return float(hits[0]) if hits else None


def entries(omegas, loops_: list[dict], records: list[dict], line_key: dict) -> list[dict]:
    """summary.json entries of one line's loops; ``records``: that line's
    located points (both directions, with ``direction``)."""
    w = np.asarray(omegas, float)
    out = []
    for loop in loops_:
        jumps = {"up": None, "down": None}
        at = {"lower": float(w[loop["first"]]), "upper": float(w[loop["last"]])}   # no jump seen there
        for end in ("lower", "upper"):
            if loop[end] is None:
                continue
            who, (i, j) = loop[end]
            lo, hi = float(w[i]), float(w[j])
            found = _located(records, who, lo, hi)
            at[end] = found if found is not None else 0.5 * (lo + hi)
            jumps[who] = at[end] if jumps[who] is None else jumps[who]
        out.append({**line_key, "omega_lo": at["lower"], "omega_hi": at["upper"],
                    "jump_up": jumps["up"], "jump_down": jumps["down"],
                    "_steps": [[float(w[i]), float(w[j])] for end in ("lower", "upper")
                               if loop[end] is not None for i, j in [loop[end][1]]]})
    return out


def type_folds(records: list[dict], loop_entries: list[dict], line_key: dict) -> None:
    """Type every ``jump`` (or multiplier-typed ``fold``) record of the line
    whose omega lies in the grid step of an end of a loop as a ``fold``,
    with ``evidence["hysteresis"] = [omega_lo, omega_hi]`` (in place)."""
    for rec in records:
        if rec["kind"] not in ("jump", "fold") or any(rec.get(k) != v for k, v in line_key.items()):
            continue
        for loop in loop_entries:
            if not any(lo <= rec["omega"] <= hi for lo, hi in loop["_steps"]):
                continue
            span = [loop["omega_lo"], loop["omega_hi"]]
            said = f"an end of the hysteresis loop [{span[0]:.6g}, {span[1]:.6g}] of the two sweeps"
            evidence = rec.setdefault("evidence", {"reading": bif.LABEL_CHANGE, "smooth": None})
            evidence["hysteresis"] = span
            evidence["reading"] = bif.join_readings(evidence.get("reading"), said)
            rec["kind"] = "fold"
            break



def hysteresis(study, lines, omega, motion, x_n_min, x_n_max, records: list[dict]) -> list[dict]:
    """The ``hysteresis`` entries of a run (empty unless it is a continuation
    in both directions), its ``jump`` records at the loops' ends typed as
    folds in place. ``lines``: the grid's omega lines (:meth:`Grid.lines`);
    ``omega``, ``motion``, ``x_n_min``, ``x_n_max``: per grid point;
    ``records``: the run's located points."""
    if study.integration.mode != "continuation" or study.integration.direction != "both":
        return []
    a = study.analysis
    columns = {"motion": np.asarray(motion).astype(str), "x_n_min": np.asarray(x_n_min, float),
               "x_n_max": np.asarray(x_n_max, float)}
    pairs: dict = {}
    for line in lines:
        pairs.setdefault(tuple(line.values.items()), {})[line.direction] = line
    out = []
    for key, both in pairs.items():
        rows = [both[d].rows[np.argsort(np.asarray(omega)[both[d].rows], kind="stable")] for d in ("up", "down")]
        omegas = np.asarray(omega, float)[rows[0]]
        up, down = ({name: col[r] for name, col in columns.items()} for r in rows)
        line_key = dict(key)
        mine = [r for r in records if all(r.get(k) == v for k, v in line_key.items())]
        found = entries(omegas, loops(omegas, up, down, atol=a.period_atol, rtol=a.period_rtol,
                                      jump_threshold=a.jump_threshold), mine, line_key)
        type_folds(mine, found, line_key)
        out += found
    return [{k: v for k, v in e.items() if k != "_steps"} for e in out]


def hysteresis_of_run(study, grid, run, motion, records: list[dict]) -> list[dict]:
    """:func:`hysteresis` of a finished, measured run: its grid's omega lines,
    the deciding windows' x_n range (``run.stats``), ``motion`` per grid
    point and the located points (``records``, typed in place)."""
    lines = grid.lines() if len(grid.axes.get("omega", ())) >= 2 else []
    return hysteresis(study, lines, grid.parameters()[:, model.PARAM_INDEX["omega"]], motion,
                      stat(run.stats, "x_n_min"), stat(run.stats, "x_n_max"), records)
