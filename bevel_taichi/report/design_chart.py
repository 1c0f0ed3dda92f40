"""The design chart of ``bevel-taichi continue --two-parameter NAME``: the
(omega, NAME) plane with the fold and period-doubling curves, the grazing
ends, the codimension-2 points (cusp, fold-flip, resonances) marked, and the
hysteresis region of each loop shaded: between the two fold curves that
meet at its cusp (and their continuations the other way from the same two
folds), where two coexisting orbits make the response jump. A second omega axis gives the pinion speed in rpm
(:func:`.figures.speed_axis`, the study's physical units).

:func:`section` reads continuation.json's ``curves`` and ``codim2_points``
(:mod:`bevel_taichi.continuation.curves`) and returns the chart's context
(figure, curves, points), or None when OUT holds no two-parameter results.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np

from ..continuation.output import RECORD
from ..model import SYMBOLS, PhysicalData, units as physical_units
from . import figures

__all__ = [
    "CURVE_COLOUR", "HYSTERESIS_COLOUR", "POINT_STYLE", "SAME_CUSP", "chart", "crossings", "cusp_pairs",
    "fold_band", "hysteresis_bands", "section",
]

#: Colour of each curve kind, and marker and colour of each codimension-2 kind.
CURVE_COLOUR = {"fold": figures.OKABE_ITO[0], "period_doubling": figures.OKABE_ITO[1]}
POINT_STYLE = {"cusp": ("*", "#000000"), "fold_flip": ("D", figures.OKABE_ITO[4]),
               "resonance_1_1": ("s", figures.OKABE_ITO[3]), "resonance_1_2": ("s", figures.OKABE_ITO[2]),
               "grazing": ("v", figures.OKABE_ITO[4])}
HYSTERESIS_COLOUR = "#d9e8f5"


#: Two cusps closer than this in both parameters are one: where a pair of fold curves meets.
SAME_CUSP = 2e-3


def cusp_pairs(body: dict) -> list[set]:
    """The pairs of one-parameter folds (their special-point ids) whose fold
    curves meet at one cusp: the two ends of one hysteresis loop."""
    cusps = [p for p in body["codim2_points"] if p["kind"] == "cusp"]
    name = body["two_parameter"]["parameter"]
    origin = {c["id"]: c["from_special"] for c in body["curves"]}
    pairs: list[set] = []
    for i, a in enumerate(cusps):
        for b in cusps[i + 1:]:
            near = abs(a["omega"] - b["omega"]) < SAME_CUSP and abs(a[name] - b[name]) < SAME_CUSP
            pair = {origin[a["curve"]], origin[b["curve"]]}
            if near and len(pair) == 2 and pair not in pairs:
                pairs.append(pair)
    return pairs


def fold_band(curves: list[dict], name: str, samples: int = 400):
    """(q, omega_low, omega_high) of the region between the outermost
    crossings of ``curves`` at each of ``samples`` values of q; NaN where
    fewer than two curve points lie at that q; None without curves."""
    curves = [c for c in curves if c["n_points"] > 1]
    if not curves:
        return None
    q_all = np.concatenate([[p[name] for p in c["points"]] for c in curves])
    grid = np.linspace(q_all.min(), q_all.max(), samples)
    low, high = np.full(samples, np.nan), np.full(samples, np.nan)
    hits: list[list[float]] = [[] for _ in grid]
    for c in curves:
        q = np.array([p[name] for p in c["points"]])
        w = np.array([p["omega"] for p in c["points"]])
        for a in range(len(q) - 1):
            lo, hi = sorted((q[a], q[a + 1]))
            for i in np.flatnonzero((grid >= lo) & (grid <= hi)):
                t = 0.0 if hi == lo else (grid[i] - q[a]) / (q[a + 1] - q[a])
                hits[i].append(w[a] + t * (w[a + 1] - w[a]))
    for i, h in enumerate(hits):
        if len(h) >= 2 and max(h) > min(h):
            low[i], high[i] = min(h), max(h)
    return grid, low, high


def hysteresis_bands(body: dict) -> list:
    """One :func:`fold_band` per loop: the fold curves (both directions) of
    each pair of folds that meet at a cusp (:func:`cusp_pairs`)."""
    name = body["two_parameter"]["parameter"]
    bands = []
    for pair in cusp_pairs(body):
        band = fold_band([c for c in body["curves"] if c["kind"] == "fold" and c["from_special"] in pair], name)
        if band is not None:
            bands.append(band)
    return bands


@figures.styled
def chart(body: dict, units=None):
    """The design chart (module docs) of continuation.json's ``body``."""
    from matplotlib.figure import Figure

    name = body["two_parameter"]["parameter"]
    fig = Figure(figsize=(figures.WIDTH, 5.2), layout="constrained")
    ax = fig.subplots()
    seen = set()
    for q, low, high in hysteresis_bands(body):
        label = "hysteresis loop (two coexisting orbits)"
        ax.fill_betweenx(q, low, high, where=np.isfinite(low), color=HYSTERESIS_COLOUR, zorder=0,
                         label=None if label in seen else label)
        seen.add(label)
    for c in body["curves"]:
        w = [p["omega"] for p in c["points"]]
        q = [p[name] for p in c["points"]]
        label = f"{c['kind'].replace('_', ' ')} curve"
        ax.plot(w, q, "-", color=CURVE_COLOUR.get(c["kind"], "#333333"), lw=1.4,
                label=None if label in seen else label)
        seen.add(label)
    for p in body["codim2_points"]:
        marker, colour = POINT_STYLE.get(p["kind"], ("o", "#000000"))
        label = p["kind"].replace("_", " ")
        ax.plot([p["omega"]], [p[name]], marker, color=colour, ms=11 if marker == "*" else 7, mec="white",
                mew=0.6, zorder=5, ls="none", label=None if label in seen else label)
        seen.add(label)
    ax.set_xlabel(figures.label("omega"))
    ax.set_ylabel(figures.label(name))
    ax.legend(loc="best")
    figures.speed_axis(ax, units)
    return fig


def crossings(curve: dict, name: str, value: float) -> list[float]:
    """The omega values where ``curve`` passes ``name`` = ``value`` (linear between its points)."""
    q = np.array([p[name] for p in curve["points"]])
    w = np.array([p["omega"] for p in curve["points"]])
    out = []
    for a in range(len(q) - 1):
        if q[a] != q[a + 1] and min(q[a], q[a + 1]) <= value <= max(q[a], q[a + 1]):
            out.append(float(w[a] + (value - q[a]) / (q[a + 1] - q[a]) * (w[a + 1] - w[a])))
    return out


def _units(out: Path, body: dict):
    """The study's physical units, from the spec stored in branches.zarr (None when unreadable)."""
    try:
        import xarray as xr

        spec = json.loads(xr.open_zarr(out / "branches.zarr", consolidated=True).attrs["spec"])
        return physical_units(PhysicalData(**spec.get("physical", {})))
    except (OSError, KeyError, ValueError, TypeError):
        return None


def section(out: Path, add_figure) -> dict | None:
    """The design chart's context (None without two-parameter results in
    OUT); ``add_figure(name, fig, caption, alt)`` embeds the figure."""
    path = Path(out) / RECORD
    if not path.is_file():
        return None
    body = json.loads(path.read_text(encoding="utf-8"))
    if not body.get("curves"):
        return None
    name = body["two_parameter"]["parameter"]
    sym = SYMBOLS.get(name, name)
    fig = add_figure("design-chart", functools.partial(chart, body, _units(Path(out), body)),
                     f"Design chart in ({SYMBOLS['omega']}, {sym}): fold and period-doubling curves of the "
                     f"continuation's special points, codimension-2 points marked, each hysteresis loop shaded "
                     f"between the two fold curves that meet at its cusp; pinion speed in rpm below",
                     f"design chart: fold and doubling curves in omega and {name}")
    at = body["two_parameter"].get("at", [])
    where = [{"id": c["id"], "kind": c["kind"], "period": c["period"],
              "omega": [crossings(c, name, v) for v in at]} for c in body["curves"]]
    return {"figure": fig, "parameter": name, "curves": body["curves"], "points": body["codim2_points"],
            "at": at, "where": [w for w in where if any(w["omega"])],
            "seconds": body["two_parameter"]["seconds"], "n_points": body["two_parameter"]["points"]}
