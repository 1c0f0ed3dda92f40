"""``bevel-taichi continue --two-parameter NAME``: the fold and
period-doubling curves of the omega continuation's special points in
(omega, NAME), and what they add to the results.

Per line of the continuation, every converged fold and period doubling
starts one curve in each direction of NAME (:func:`.two_parameter.start`);
all curves of a line advance in the same flow calls. After they stop their
fold-flip and resonance points are detected (:mod:`.codim2`).

continuation.json gains ``two_parameter`` (the parameter, its range and the
curves' timing), ``curves`` (per curve its kind, the parameter names, the
special point it came from, status and points: both parameter values, the
orbit's period in time units, the number of forcing periods, the
multipliers, the test function, the corrector's evaluations of it and
``located_to``, the width in z to which its zero was located, null at the
start point, which the omega continuation located; every point is a
converged corrector: Newton on G to ``tol`` and the zero to
``locate_tol``) and
``codim2_points`` (kind, both parameter values, the curve, the evidence).
``OUT/curves.zarr`` holds the points as arrays on dimension
``curve_point`` (``curve_index``, omega, NAME, ``state``, multipliers,
``test_function``, ``located_to``, ``event``) with per-curve ``curve_kind``,
``curve_period`` and ``curve_status`` and the codimension-2 points on
``codim2``; every variable carries ``long_name`` and ``units``.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from .. import model
from ..errors import InputError
from . import codim2, two_parameter as tp

__all__ = ["check_parameter", "curve_settings", "dataset", "follow_curves", "record"]


def curve_settings(study, name: str, omega_span) -> tp.CurveSettings:
    """The curves' settings from the continuation block's two_parameter sub-block."""
    c = study.continuation
    t = c.two_parameter
    low, high = (-np.inf, np.inf) if t.range is None else (float(t.range[0]), float(t.range[1]))
    if t.range is None and name in ("omega", "b", "b_j"):
        low = 0.0
    return tp.CurveSettings(ds=t.ds, ds_min=t.ds_min, ds_max=t.ds_max, max_points=t.max_points,
                            p_min=float(omega_span[0]), p_max=float(omega_span[1]), q_min=low, q_max=high,
                            tol=c.tol, max_iter=c.max_iter, locate_tol=t.locate_tol)


def check_parameter(study, name: str) -> None:
    """An unknown second parameter, omega itself, or a range that excludes
    its start value: InputError naming the key."""
    if name not in model.PARAM_INDEX:
        raise InputError(f"--two-parameter {name!r}: not a model parameter (one of {', '.join(model.PARAM_NAMES)})")
    if name == "omega":
        raise InputError("--two-parameter omega: the first parameter is omega already; name another one")
    t = study.continuation.two_parameter
    start = study.base_parameters[name]
    if t.range is not None and not t.range[0] <= start <= t.range[1]:
        where = f"{study.source}: " if getattr(study, "source", None) else ""
        raise InputError(f"{where}continuation.two_parameter.range: [{t.range[0]:g}, {t.range[1]:g}] excludes "
                         f"{name}'s start value {start:g}")


def follow_curves(lines, name: str, settings: tp.CurveSettings) -> list:
    """Start, advance and inspect the curves of every line; returns
    ``[(line, curves)]``. InputError when no line has a fold or doubling."""
    q_index = model.PARAM_INDEX[name]
    out = []
    for line in lines:
        points = [p for b in line.branches for p in b.special]
        curves = tp.start(line.problem, points, q_index, settings)
        tp.advance(line.problem, curves, settings)
        for c in curves:
            codim2.detect(c)
        out.append((line, curves))
    if not any(curves for _, curves in out):
        raise InputError(f"--two-parameter {name}: the omega continuation found no fold or period doubling to "
                         f"continue (its special points are in continuation.json)")
    return out


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _pairs(mu) -> list[list[float]]:
    return [[float(np.real(m)), float(np.imag(m))] for m in mu]


def record(name: str, settings, followed, special_ids: dict, seconds: float, at=()) -> dict:
    """The ``two_parameter``, ``curves`` and ``codim2_points`` entries of continuation.json."""
    curves, points = [], []
    for line, cs in followed:
        for c in cs:
            cid = len(curves)
            curves.append({
                "id": cid, "kind": c.kind, "parameters": ["omega", name], "period": c.period, **line.values,
                "from_special": special_ids.get(id(c.origin)), "direction": c.direction, "status": c.status,
                "n_points": len(c),
                "points": [{"omega": c.omega[k], name: c.q[k], "period_time": 2 * np.pi * c.period / c.omega[k],
                            "multipliers": _pairs(c.multipliers[k]), "test_function": c.sigma[k],
                            "evaluations": c.evaluations[k], "located_to": _finite(c.located[k])}
                           for k in range(len(c))]})
            for p in c.codim2:
                points.append({"kind": p.kind, "omega": p.omega, name: p.q, "curve": cid, "curve_kind": c.kind,
                               "period": c.period, **line.values, "evidence": p.evidence})
    span = [settings.q_min if np.isfinite(settings.q_min) else None,
            settings.q_max if np.isfinite(settings.q_max) else None]
    return {"two_parameter": {"parameter": name, "range": span, "seconds": seconds, "at": list(at),
                              "points": sum(c["n_points"] for c in curves)},
            "curves": curves, "codim2_points": points}


def _attrs(long_name: str, units: str) -> dict:
    return {"long_name": long_name, "units": units}


def dataset(study, name: str, followed) -> xr.Dataset:
    """curves.zarr's Dataset (module docs)."""
    rows = [(i, c, k) for i, c in enumerate(c for _, cs in followed for c in cs) for k in range(len(c))]
    every = [c for _, cs in followed for c in cs]
    mu = np.array([c.multipliers[k] for _, c, k in rows]).reshape(-1, model.N_STATE)
    special = [p for c in every for p in c.codim2]
    ids = {id(c): i for i, c in enumerate(every)}
    unit_q = "1"
    data = {
        "curve_index": ("curve_point", np.array([i for i, _, _ in rows], int), _attrs("curve of the point", "1")),
        "omega": ("curve_point", np.array([c.omega[k] for _, c, k in rows], float),
                  _attrs("mesh frequency omega (dimensionless)", "1")),
        name: ("curve_point", np.array([c.q[k] for _, c, k in rows], float),
               _attrs(f"second parameter {name}", unit_q)),
        "state": (("curve_point", "component"), np.array([c.states[k] for _, c, k in rows], float
                                                         ).reshape(-1, model.N_STATE),
                  _attrs("orbit state at a period start", "1")),
        "multipliers_real": (("curve_point", "multiplier"), mu.real, _attrs("Floquet multipliers, real part", "1")),
        "multipliers_imag": (("curve_point", "multiplier"), mu.imag, _attrs("Floquet multipliers, imaginary part",
                                                                             "1")),
        "test_function": ("curve_point", np.array([c.sigma[k] for _, c, k in rows], float),
                          _attrs("the curve's test function (fold: turning; doubling: sigma of M + I)", "1")),
        "located_to": ("curve_point", np.array([c.located[k] for _, c, k in rows], float),
                       _attrs("width to which the root search located the test function's zero", "1")),
        "event": ("curve_point", np.array([c.events[k] for _, c, k in rows], float),
                  _attrs("contact minimum min x_n - b over the orbit", "1")),
        "curve_kind": ("curve", np.array([c.kind for c in every], dtype=str), _attrs("curve kind", "")),
        "curve_period": ("curve", np.array([c.period for c in every], int),
                         _attrs("orbit period in forcing periods", "1")),
        "curve_status": ("curve", np.array([c.status for c in every], dtype=str), _attrs("why the curve stopped", "")),
        "codim2_kind": ("codim2", np.array([p.kind for p in special], dtype=str),
                        _attrs("codimension-2 point kind", "")),
        "codim2_omega": ("codim2", np.array([p.omega for p in special], float),
                         _attrs("omega of the codimension-2 point", "1")),
        f"codim2_{name}": ("codim2", np.array([p.q for p in special], float),
                           _attrs(f"{name} of the codimension-2 point", unit_q)),
        "codim2_curve": ("codim2", np.array([ids[id(p.curve)] for p in special], int),
                         _attrs("curve of the codimension-2 point", "1")),
    }
    ds = xr.Dataset({k: (dims, values, attrs) for k, (dims, values, attrs) in data.items()},
                    coords={"component": list(model.STATE_NAMES)})
    ds.attrs.update({"study": study.name, "spec_hash": study.hash, "parameters": json.dumps(["omega", name])})
    return ds
