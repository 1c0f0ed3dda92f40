"""What ``bevel-taichi continue`` writes: ``OUT/continuation.json`` (the
record: branches, special points, counts) and ``OUT/branches.zarr`` (an
xarray Dataset, one entry per branch point on dimension ``point``).

branches.zarr: per point ``branch_index`` (its branch id), the parameter's
value (a variable named like the parameter), ``state`` (the orbit's state at
a period start; dimension ``component``, the state variables' names),
``poincare_x_n`` (x_n at the orbit's n period starts, NaN past n),
``x_n_min``/``x_n_max`` over the orbit (the kernels' statistics at
the RK step starts, from integrating the orbit's n periods), ``stable``,
``multipliers_real``/``multipliers_imag`` and ``iterations`` (Newton
corrector steps). Per branch (dimension ``branch``): ``period``, ``status``
and the other axes' values. Per special point (dimension ``special``):
``kind``, the parameter value, ``special_branch``, ``smooth`` and
``special_poincare_x_n``. Both files are written atomically and claimed in
the directory's marker (writer ``continue``) before they are written.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from .. import engine, model, outdir, store
from ..errors import RunError
from ..layout import stat

__all__ = ["BRANCHES", "CURVES", "NOT_WRITTEN", "RECORD", "dataset", "read", "record", "stable_intervals", "write"]

BRANCHES = "branches.zarr"
RECORD = "continuation.json"
CURVES = "curves.zarr"
#: Entries of the continuation record that hold objects, not results.
NOT_WRITTEN = ("lines", "report", "report_error", "followed_curves")


def stable_intervals(branch) -> list[list[float]]:
    """[low, high] of every run of consecutive stable points."""
    out, run = [], []
    for p, ok in zip(branch.p, branch.stable):
        if ok:
            run.append(p)
        elif run:
            out.append([min(run), max(run)])
            run = []
    if run:
        out.append([min(run), max(run)])
    return out


def _pairs(mu) -> list[list[float]]:
    return [[float(np.real(m)), float(np.imag(m))] for m in mu]


def record(study, parameter: str, span, lines, trajectories: int, seconds: float) -> dict:
    """continuation.json's mapping for the followed ``lines``."""
    branches, specials, ids = [], [], {}
    for line in lines:
        for b in line.branches:
            ids[id(b)] = len(branches)
            iters = b.iterations[1:] if b.origin is None else b.iterations[2:]
            branches.append({"id": len(branches), "period": b.period, "n_points": len(b), **line.values,
                             f"{parameter}_min": min(b.p) if len(b) else None,
                             f"{parameter}_max": max(b.p) if len(b) else None,
                             "stable_intervals": stable_intervals(b), "status": b.status,
                             "from_special": None, "newton_iterations_mean":
                                 float(np.mean(iters)) if iters else None})
    for line in lines:
        for b in line.branches:
            for s in b.special:
                specials.append({"kind": s.kind, parameter: s.p, "branch": ids[id(b)], "period": b.period,
                                 **line.values, "multipliers": _pairs(s.multipliers),
                                 "critical": _pairs([s.critical])[0], "smooth": s.smooth,
                                 "converged": s.converged, "evidence": s.evidence})
                for nb in line.branches:
                    if nb.origin is s:
                        branches[ids[id(nb)]]["from_special"] = len(specials) - 1
    batches = [n for line in lines for n in line.problem.batches]
    points = [n for b in branches for n in [b["n_points"]]]
    return {
        "study": study.name, "spec_hash": study.hash, "parameter": parameter, "range": list(span),
        "line_keys": list(lines[0].values) if lines else [],
        "branches": branches, "special_points": specials,
        "missing_start": [line.values for line in lines if line.missing_start],
        "probe_trajectories": trajectories, "points": int(sum(points)),
        "flow_calls": len(batches), "batch_rows_mean": float(np.mean(batches)) if batches else None,
        "batch_rows_max": int(max(batches)) if batches else None,
        "seconds": seconds,
    }


def _orbit_stats(problem, states, rows, periods) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x_n_min, x_n_max, x_n at the period starts) of each orbit, one engine
    batch per period."""
    m, width = len(states), max([1, *periods])
    lo, hi, pts = np.full(m, np.nan), np.full(m, np.nan), np.full((m, width), np.nan)
    periods = np.asarray(periods)
    for q in np.unique(periods):
        sel = np.flatnonzero(periods == q)
        out = engine.integrate_rows(problem.study_for(int(q)), rows[sel], states[sel])
        lo[sel], hi[sel] = stat(out["stats"], "x_n_min"), stat(out["stats"], "x_n_max")
        pts[sel, :q] = out["poincare"][:, 0, :q]
    return lo, hi, pts


def _rows(problem, branch, ps) -> np.ndarray:
    rows = np.tile(branch.params, (len(ps), 1))
    rows[:, problem.parameter_index] = ps
    return rows


def _collect(lines) -> tuple[dict, dict]:
    """Per branch point and per special point, the arrays of branches.zarr
    as lists (branch ids in record order, orbit statistics integrated)."""
    acc = {k: [] for k in ("branch", "p", "state", "stable", "mu", "iterations", "lo", "hi", "pts")}
    sp = {k: [] for k in ("kind", "p", "branch", "smooth", "pts")}
    bid = 0
    for line in lines:
        pr = line.problem
        for b in line.branches:
            if len(b):
                n = len(b)
                states = np.array(b.states + [s.state for s in b.special])
                ps = np.array(b.p + [s.p for s in b.special])
                lo, hi, pts = _orbit_stats(pr, states, _rows(pr, b, ps), [b.period] * len(ps))
                for key, values in (("branch", [bid] * n), ("p", b.p), ("state", states[:n]),
                                    ("stable", b.stable), ("mu", b.multipliers), ("iterations", b.iterations),
                                    ("lo", lo[:n]), ("hi", hi[:n]), ("pts", pts[:n])):
                    acc[key] += list(values)
                for k, s in enumerate(b.special):
                    for key, value in (("kind", s.kind), ("p", s.p), ("branch", bid), ("smooth", s.smooth),
                                       ("pts", pts[n + k])):
                        sp[key].append(value)
            bid += 1
    return acc, sp


def dataset(study, result: dict, lines) -> xr.Dataset:
    """branches.zarr's Dataset (module docs)."""
    parameter = result["parameter"]
    acc, sp = _collect(lines)
    width = max([1] + [len(x) for x in acc["pts"] + sp["pts"]])

    def pad(rows):
        return np.array([np.pad(r, (0, width - len(r)), constant_values=np.nan) for r in rows]
                        ).reshape(len(rows), width)

    mu = np.array(acc["mu"]).reshape(-1, model.N_STATE)
    data = {
        "branch_index": ("point", np.array(acc["branch"], int)),
        parameter: ("point", np.array(acc["p"], float)),
        "state": (("point", "component"), np.array(acc["state"], float).reshape(-1, model.N_STATE)),
        "stable": ("point", np.array(acc["stable"], bool)),
        "multipliers_real": (("point", "multiplier"), mu.real),
        "multipliers_imag": (("point", "multiplier"), mu.imag),
        "iterations": ("point", np.array(acc["iterations"], int)),
        "x_n_min": ("point", np.array(acc["lo"], float)),
        "x_n_max": ("point", np.array(acc["hi"], float)),
        "poincare_x_n": (("point", "sample"), pad(acc["pts"])),
        "period": ("branch", np.array([b["period"] for b in result["branches"]], int)),
        "status": ("branch", np.array([b["status"] for b in result["branches"]], dtype=str)),
        "special_kind": ("special", np.array(sp["kind"], dtype=str)),
        f"special_{parameter}": ("special", np.array(sp["p"], float)),
        "special_branch": ("special", np.array(sp["branch"], int)),
        "special_smooth": ("special", np.array(sp["smooth"], bool)),
        "special_poincare_x_n": (("special", "sample"), pad(sp["pts"])),
    }
    for key in result["line_keys"]:
        data[key] = ("branch", np.array([b[key] for b in result["branches"]], float))
    ds = xr.Dataset(data, coords={"component": list(model.STATE_NAMES)})
    ds.attrs.update({"study": study.name, "spec_hash": study.hash, "parameter": parameter,
                     "spec": json.dumps(study.to_dict())})
    return ds


def write(out, study, result: dict, lines, curves: xr.Dataset | None = None) -> None:
    """Write branches.zarr and continuation.json into ``out`` (module docs),
    and curves.zarr when ``curves`` is given
    (:mod:`bevel_taichi.continuation.curves`), all together
    (:func:`bevel_taichi.outdir.replace_together`): a failed write leaves the
    previous set in place."""
    out = Path(out)
    outdir.check_out(out)
    outdir.check_writable(out)
    ds = dataset(study, result, lines)

    def zarr_entry(data: xr.Dataset):
        def write_zarr(path: Path) -> None:
            data.to_zarr(path, mode="w", consolidated=True, zarr_format=store.ZARR_FORMAT)
        return write_zarr

    def record_file(path: Path) -> None:
        body = {k: v for k, v in result.items() if k not in NOT_WRITTEN}
        path.write_text(json.dumps(body, indent=1, allow_nan=False, default=float) + "\n", encoding="utf-8")

    entries = {BRANCHES: zarr_entry(ds), RECORD: record_file}
    if curves is not None:
        entries[CURVES] = zarr_entry(curves)
    try:
        outdir.replace_together(out, entries, by="continue")
    except OSError as exc:
        raise RunError(f"writing the continuation to {out} failed: {exc.strerror or exc}") from exc


def read(out) -> tuple[dict, xr.Dataset] | None:
    """(continuation.json, branches.zarr) of ``out``; None when either is missing."""
    out = Path(out)
    if not ((out / RECORD).is_file() and (out / BRANCHES).is_dir()):
        return None
    body = json.loads((out / RECORD).read_text(encoding="utf-8"))
    return body, xr.open_zarr(out / BRANCHES, consolidated=True).load()
