"""The analysis of a multi-start run: every start classified, the starts of
each grid point grouped into attractors, and what the summary says of them.

The grid-level variables (``motion``, ``lle``, ``poincare_*``, ...) and
everything located from them stay those of start 0 (the study's initial
state), so bifurcation location, bands and ``check`` read as in a
single-start run. This module adds per-start variables with a ``start``
dimension, ``attractor`` (index per start, :mod:`.grouping`) and
``n_attractors`` per grid point, and to the summary ``attractors`` (grid
points with more than one attractor), ``multistable`` (per omega line, the
omega intervals where several attractors coexist, and where several that
are not rare do), ``starts`` and ``attractor_seconds`` (the time this
analysis took, the further integration of :func:`group_points` included).

The starts are grouped in two passes (:func:`group_points`): the first
links starts whose windows lie on each other's set (:mod:`.grouping`), the
second merges groups that are one set (:mod:`.merging`: one settled orbit,
a family of neutrally stable orbits, one chaotic set). The chaotic test
needs longer clouds than the window: the first member of every candidate
group is integrated further from its final state, whole windows of
``record_periods`` until its cloud holds :data:`.merging.CLOUD_SAMPLES`
samples (:func:`bevel_taichi.engine.extend_rows`,
the extension the classification uses), all candidates of the run in one
batch per window.

A located point whose left end's attractor (start 0 there) is still one of
the attractors the starts found at the grid point right of the bracket
(same class, amplitude nearer the left end's than the right end's) is an
attractor switch: start 0 changed basins, its attractor did not end. Such
records leave ``bifurcations`` for ``attractor_switches``
(:func:`move_switches`), with the grid point that showed the coexistence.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np

from .. import model
from ..analysis import impact_regime
from ..engine.runner import START_FIELDS
from ..grid import Grid
from ..layout import stat
from ..measure import classification
from ..vocabulary import ATTRACTOR_KINDS
from . import grouping, merging

__all__ = ["attractor_table", "group_points", "measure_starts", "move_switches", "multistable_intervals",
           "per_start_arrays", "persists_at"]

_B = model.PARAM_INDEX["b"]
_OMEGA = model.PARAM_INDEX["omega"]
#: Located kinds that are changes of attractor (not of contact).
_MOTION_KINDS = ATTRACTOR_KINDS


def _extra_starts(study, params: np.ndarray, run) -> tuple[dict, dict, np.ndarray]:
    """(raw fields, classification, row parameters) of starts 1..S-1, flat
    point-major (point i's start s at i (S - 1) + s - 1), classified and
    extended as grid points are."""
    n_extra = study.analysis.starts - 1
    raw = {}
    for name in START_FIELDS:
        values = run.starts.get(f"start_{name}")
        raw[name] = None if values is None else values.reshape((-1,) + values.shape[2:]).copy()
    raw["final_tangent"] = None
    rows = np.repeat(params, n_extra, axis=0)
    got = classification.classify(study, rows, raw, lyapunov=raw["lle"] is not None)
    return raw, got, rows


def per_start_arrays(study, params, run, variables) -> dict[str, np.ndarray]:
    """(n, S, ...) arrays of every start, start 0 from the grid-level results."""
    n, S = params.shape[0], study.analysis.starts
    raw, got, rows = _extra_starts(study, params, run)

    def join(first, rest):
        rest = np.asarray(rest).reshape((n, S - 1) + np.shape(first)[1:])
        return np.concatenate([np.asarray(first)[:, None], rest], axis=1)

    x_min0, x_max0 = stat(run.stats, "x_n_min"), stat(run.stats, "x_n_max")
    x_min, x_max = stat(raw["stats"], "x_n_min"), stat(raw["stats"], "x_n_max")
    out = {"motion": join(variables["motion"], got["motion"]), "period": join(variables["period"], got["period"]),
           "x_n_min": join(x_min0, x_min), "x_n_max": join(x_max0, x_max),
           "impact": join(variables["impact"], impact_regime(x_min, rows[:, _B])),
           "status": join(run.status, raw["status"]), "poincare": join(run.poincare, raw["poincare"]),
           "final_state": join(run.final_state, raw["final_state"])}
    if run.lle is not None:
        out["lle"] = join(run.lle, raw["lle"])
        out["lle_se"] = join(variables["lle_se"], got["lle_se"])
    return out


def _longer_clouds(study, params: np.ndarray, starts: dict, reps: list[tuple[int, int]]) -> dict:
    """{(point, start): samples (n_vars, W K)}: each representative's
    window followed by further ones, W windows of K samples in all, at
    least :data:`.merging.CLOUD_SAMPLES` samples; NaN where one failed."""
    if not reps:
        return {}
    from .. import engine

    p, s = np.array(reps).T
    rows, state = params[p], starts["final_state"][p, s].copy()
    parts = [starts["poincare"][p, s]]
    runner = engine.Runner(study)
    windows = -(-merging.CLOUD_SAMPLES // starts["poincare"].shape[-1])
    for _ in range(windows - 1):
        ext = engine.extend_rows(study, rows, state, lyapunov=False, runner=runner)
        parts.append(np.where((ext["status"] != 0)[:, None, None], np.nan, ext["poincare"]))
        state = ext["final_state"]
    clouds = np.concatenate(parts, axis=-1)
    return {rep: clouds[i] for i, rep in enumerate(reps)}


def group_points(study, params: np.ndarray, starts: dict, ok: np.ndarray) -> tuple[np.ndarray, list]:
    """(attractor index per start (n, S), per point the list of its
    attractors' {family, merged_from}): the two passes of the grouping
    (module docs)."""
    a = study.analysis
    first = grouping.group_grid(starts["poincare"], ok, starts["x_n_min"], starts["x_n_max"],
                                starts["period"], atol=a.period_atol, rtol=a.period_rtol)
    lle, se = starts.get("lle"), starts.get("lle_se")
    forcing = 2 * np.pi / params[:, _OMEGA]
    is_neutral = (merging.neutral(lle, se, forcing[:, None]) if lle is not None
                  else np.zeros(first.shape, dtype=bool))
    merges, pairs = [], {}
    for p in range(len(params)):
        m, pairs[p] = merging.first_stage(
            first[p], starts["poincare"][p], starts["period"][p], starts["motion"][p], starts["x_n_min"][p],
            starts["x_n_max"][p], is_neutral[p], None if lle is None else lle[p], None if se is None else se[p],
            atol=a.period_atol, rtol=a.period_rtol)
        merges.append(m)
    reps = [(p, s) for p, m in enumerate(merges) for s in merging.representatives(m, pairs[p])]
    clouds = _longer_clouds(study, params, starts, reps)
    for p, m in enumerate(merges):
        if pairs[p]:
            merging.last_stage(m, pairs[p], {s: c for (q, s), c in clouds.items() if q == p})
    results = [m.result(starts["x_n_min"][p], starts["x_n_max"][p]) for p, m in enumerate(merges)]
    attractor = np.stack([r[0] for r in results]) if results else first
    return attractor, [r[1] for r in results]


def attractor_table(starts: dict, p: int, attractor: np.ndarray, b: float, info: list | None = None) -> list[dict]:
    """The attractors of grid point ``p`` in canonical order: motion (the
    commonest class of its starts), fraction of the starts, lle (median),
    x_n_min/x_n_max (over its starts), impact class, ``rare``
    (:func:`.merging.is_rare`), and from the second pass's ``info``
    (:func:`group_points`; without it, none merged): ``family``, ``spread``
    (a family's, :func:`.merging.spread`; None otherwise) and
    ``merged_from`` (first-pass groups it holds)."""
    S = attractor.shape[-1]
    table = []
    for k in range(int(attractor[p].max(initial=-1)) + 1):
        members = attractor[p] == k
        extra = info[k] if info is not None else {"family": False, "merged_from": 1}
        final = starts.get("final_state")
        counts = Counter(str(m) for m in starts["motion"][p][members])
        motion = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[0][0]
        lle = starts.get("lle")
        lle_value = float(np.nanmedian(lle[p][members])) if lle is not None else None
        x_min, x_max = float(starts["x_n_min"][p][members].min()), float(starts["x_n_max"][p][members].max())
        table.append({"motion": motion, "fraction": float(members.sum() / S),
                      "lle": None if lle_value is None or not np.isfinite(lle_value) else lle_value,
                      "x_n_min": x_min, "x_n_max": x_max,
                      "impact": str(impact_regime(np.array([x_min]), np.array([b]))[0]),
                      "rare": merging.is_rare(int(members.sum()), S), "family": bool(extra["family"]),
                      "spread": merging.spread(np.nonzero(members)[0], starts["x_n_min"][p], starts["x_n_max"][p],
                                               None if final is None else final[p], model.STATE_NAMES)
                      if extra["family"] else None,
                      "merged_from": int(extra["merged_from"])})
    return table


def multistable_intervals(omegas: np.ndarray, several: np.ndarray) -> list[list[float]]:
    """[lo, hi] omega intervals of consecutive points (sorted by omega) where
    ``several`` is true; a single point gives [w, w]."""
    order = np.argsort(omegas)
    w, flag = np.asarray(omegas)[order], np.asarray(several)[order]
    out, start = [], None
    for i, f in enumerate(flag):
        if f and start is None:
            start = i
        if start is not None and (not f or i == len(flag) - 1):
            end = i if f else i - 1
            out.append([float(w[start]), float(w[end])])
            start = None
    return out


def measure_starts(study, grid: Grid, run, variables: dict, summary: dict) -> tuple[dict, dict]:
    """(per-start variables for the store, summary additions) of a finished
    multi-start run; moves attractor switches in ``summary`` (module docs).
    Store entries are ``name: (dims after the grid's, array)``."""
    from ..starts import start_offsets

    t0 = time.perf_counter()
    a = study.analysis
    params = grid.parameters()
    starts = per_start_arrays(study, params, run, variables)
    ok = (starts["status"] == 0) & ~np.isin(starts["motion"], ("DIV", "FAIL"))
    attractor, info = group_points(study, params, starts, ok)
    n_att = grouping.n_attractors(attractor)
    tables = [attractor_table(starts, p, attractor, params[p, _B], info[p]) for p in range(len(params))]
    n_common = np.array([sum(not t["rare"] for t in table) for table in tables], dtype=np.int64)
    store_vars = {"n_attractors": ((), n_att), "attractor": (("start",), attractor),
                  "start_offset": (None, start_offsets(study))}
    for name in ("motion", "lle", "x_n_min", "x_n_max", "impact"):
        if name in starts:
            store_vars[f"start_{name}"] = (("start",), starts[name])
    for r, var in enumerate(study.record):
        store_vars[f"start_poincare_{var}"] = (("start", "sample"), starts["poincare"][:, :, r, :])
    store_vars["start_final_state"] = (("start", "state"), starts["final_state"])
    names = grid.line_keys
    listed = [{"omega": float(params[p, _OMEGA]),
               **{k: float(params[p, model.PARAM_INDEX[k]]) for k in grid.axes if k != "omega"},
               "attractors": tables[p], "n_rare": int(n_att[p] - n_common[p]),
               "failed_fraction": float((attractor[p] < 0).mean())}
              for p in np.nonzero(n_att > 1)[0]]
    lines = grid.lines() if "omega" in grid.axes else []
    multistable = [{**{k: line.key[k] for k in names if k in line.key},
                    "intervals": multistable_intervals(params[line.rows, _OMEGA], n_att[line.rows] > 1),
                    "intervals_common": multistable_intervals(params[line.rows, _OMEGA], n_common[line.rows] > 1)}
                   for line in lines]
    move_switches(summary, lines, params, starts, attractor, tables, a.jump_threshold)
    return store_vars, {"starts": int(a.starts), "attractors": listed, "multistable": multistable,
                        "attractor_seconds": time.perf_counter() - t0}


def _line_of(record: dict, lines) -> object | None:
    for line in lines:
        if all(record.get(k) == v for k, v in line.values.items()):
            return line
    return None


def persists_at(left: tuple[str, float], right: tuple[str, float], found: list[dict],
                threshold: float) -> dict | None:
    """The attractor among ``found`` (a grid point's attractor table) that is
    the left end's (motion, amplitude) ``left`` carried to the right end,
    whose start 0 is on ``right``: the same class, an amplitude within
    ``threshold`` (the study's jump threshold) of the left's and nearer it
    than the right's. None when there is none."""
    for k, att in enumerate(found):
        amp = att["x_n_max"] - att["x_n_min"]
        if (att["motion"] == left[0] and abs(amp - left[1]) < threshold
                and abs(amp - left[1]) < abs(amp - right[1])):
            return {"attractor": k, **att}
    return None


def move_switches(summary: dict, lines, params, starts: dict, attractor, tables, threshold: float) -> None:
    """Move located changes of attractor whose left attractor coexists at
    the right grid point from ``bifurcations`` to ``attractor_switches``
    (in place; module docs)."""
    kept, moved = [], []
    for rec in summary.get("bifurcations", []):
        line = _line_of(rec, lines) if rec.get("kind") in _MOTION_KINDS else None
        if line is None:
            kept.append(rec)
            continue
        w = params[line.rows, _OMEGA]
        left = line.rows[np.nonzero(w <= rec["omega_lo"])[0][-1]] if (w <= rec["omega_lo"]).any() else None
        right = line.rows[np.nonzero(w >= rec["omega_hi"])[0][0]] if (w >= rec["omega_hi"]).any() else None
        hit = None
        if left is not None and right is not None:
            amp = starts["x_n_max"][:, 0] - starts["x_n_min"][:, 0]
            hit = persists_at((str(starts["motion"][left, 0]), amp[left]),
                              (str(starts["motion"][right, 0]), amp[right]), tables[right], threshold)
        if hit is None or hit["attractor"] == attractor[right, 0]:
            kept.append(rec)
        else:
            moved.append({**rec, "coexisting_at": {"omega": float(params[right, _OMEGA]),
                                                   "attractor": hit["attractor"], "motion": hit["motion"]}})
    summary["bifurcations"] = kept
    if moved:
        summary["attractor_switches"] = sorted(summary.get("attractor_switches", []) + moved,
                                               key=lambda r: r.get("omega", 0.0))
