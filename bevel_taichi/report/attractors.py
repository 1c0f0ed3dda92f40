"""The report's section on coexisting attractors: figures and context for
``templates/_attractors.html.j2``.

Shown when the results come from a multi-start run (``n_attractors`` in the
Dataset) or ``OUT/basins.zarr`` holds basins of the same spec:

* the multistability strip: the number of attractors against omega, per line;
* every attractor's Poincaré samples against omega, coloured by attractor
  index (the data: :func:`overlay_points`), over start 0's diagram;
* the basin plane, each cell coloured by its attractor, labelled with the
  attractor's motion class and basin fraction;
* the table of multistable points, each attractor noted as a family (with
  the spread of its members' x_n range), rare, or merged from several
  first-pass groups (:mod:`bevel_taichi.attractors.merging`).
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Patch

from ..attractors.merging import MISS_PROBABILITY
from ..model import SYMBOLS
from . import figures

__all__ = ["BASINS", "BASINS_TEMPLATE", "COLOURS", "FAILED_COLOUR", "MAX_TABLE_POINTS", "basin", "overlay",
           "overlay_points", "render_alone", "section", "strip"]

BASINS = "basins.zarr"
#: Attractor colours (index 0, 1, ...), then grey for failed cells.
COLOURS = figures.OKABE_ITO
FAILED_COLOUR = "#bbbbbb"


def _colour(k: int) -> str:
    return FAILED_COLOUR if k < 0 else COLOURS[k % len(COLOURS)]


def _line_selections(ds) -> list[tuple[str, dict]]:
    """(label, isel) of every omega line of a multi-start Dataset."""
    others = [d for d in ds["n_attractors"].dims if d != "omega"]
    if not others:
        return [("", {})]
    out = []
    for index in np.ndindex(*(ds.sizes[d] for d in others)):
        sel = dict(zip(others, index))
        out.append((", ".join(f"{SYMBOLS.get(d, d)} = {float(ds[d].values[i]):g}" for d, i in sel.items()), sel))
    return out


def overlay_points(ds, var: str = "x_n", isel: dict | None = None) -> dict[str, np.ndarray]:
    """Flat arrays (omega, value, attractor) of every start's Poincaré
    samples of ``var`` on one line (``isel`` picks it): the "every
    attractor" overlay of the bifurcation diagram."""
    line = ds.isel(isel or {})
    samples = line[f"start_poincare_{var}"].transpose("omega", "start", "sample").values
    omega = np.broadcast_to(line["omega"].values[:, None, None], samples.shape)
    attractor = np.broadcast_to(line["attractor"].transpose("omega", "start").values[:, :, None], samples.shape)
    keep = np.isfinite(samples)
    return {"omega": omega[keep], "value": samples[keep], "attractor": attractor[keep]}


@figures.styled
def strip(ds, units=None):
    """n_attractors against omega, one step line per omega line (a
    pinion-speed axis under it when ``units`` is given)."""
    fig, axes = figures.new_figure(1, height=1.6)
    ax = axes[0, 0]
    for label, sel in _line_selections(ds):
        n = ds["n_attractors"].isel(sel)
        ax.step(n["omega"].values, n.values, where="mid", label=label or None)
    ax.set_xlabel(figures.label("omega"))
    figures.speed_axis(ax, units)
    ax.set_ylabel("attractors")
    ax.yaxis.get_major_locator().set_params(integer=True)
    if len(_line_selections(ds)) > 1:
        ax.legend(ncols=2)
    return fig


@figures.styled
def overlay(ds, var: str = "x_n", isel: dict | None = None, title: str = "", units=None):
    """Every start's Poincaré samples of ``var`` against omega, coloured by
    attractor (a pinion-speed axis under it when ``units`` is given)."""
    fig, axes = figures.new_figure(1, height=2.6)
    ax = axes[0, 0]
    pts = overlay_points(ds, var, isel)
    kinds = sorted(set(pts["attractor"].tolist()))
    for k in kinds:
        at = pts["attractor"] == k
        ax.scatter(pts["omega"][at], pts["value"][at], s=1.5, color=_colour(int(k)), linewidths=0,
                   label="failed" if k < 0 else f"attractor {int(k)}")
    ax.set_xlabel(figures.label("omega"))
    figures.speed_axis(ax, units)
    ax.set_ylabel(figures.label(var))
    if title:
        ax.set_title(title)
    ax.legend(markerscale=5, ncols=min(4, len(kinds)))
    return fig


@figures.styled
def basin(bds):
    """The basin plane, each cell coloured by its attractor."""
    first, second = json.loads(bds.attrs["plane"])
    table = json.loads(bds.attrs["attractors"])
    fig, axes = figures.new_figure(1, height=3.6)
    ax = axes[0, 0]
    n = len(table)
    cmap = ListedColormap([FAILED_COLOUR] + [_colour(k) for k in range(n)])
    norm = BoundaryNorm(np.arange(-1.5, n + 0.5), cmap.N)
    ax.pcolormesh(bds[first].values, bds[second].values, bds["attractor"].values, cmap=cmap, norm=norm,
                  shading="nearest")
    ax.set_xlabel(figures.label(first))
    ax.set_ylabel(figures.label(second))
    handles = [Patch(color=_colour(k), label=f"{a['motion']} ({100 * a['fraction']:.0f} %{_tags(a)})")
               for k, a in enumerate(table)]
    if bds.attrs.get("failed_fraction", 0) > 0:
        handles.append(Patch(color=FAILED_COLOUR, label=f"failed ({100 * bds.attrs['failed_fraction']:.0f} %)"))
    ax.legend(handles=handles, loc="upper right", ncols=min(3, len(handles)))
    return fig


def _tags(att: dict) -> str:
    """", family", ", rare" where they apply (a legend's note)."""
    return "".join(f", {tag}" for tag in ("family", "rare") if att.get(tag))


def _basins_of(out: Path, spec_hash: str | None):
    path = Path(out) / BASINS
    if not path.is_dir():
        return None
    bds = xr.open_zarr(path, consolidated=True).load()
    return bds if bds.attrs.get("spec_hash") == spec_hash else None


#: Multistable points listed in the report's table (summary.json lists them all).
MAX_TABLE_POINTS = 60


def _multi_start(add, ds, summary: dict, units=None) -> dict:
    """The multi-start part of the section: strip, overlays (at most 4 lines), table."""
    starts = summary.get("starts")
    figs = [add("attractors_strip", functools.partial(strip, ds, units),
                f"Number of coexisting attractors the {starts} starts found at each grid point",
                "attractors against omega")]
    var = next(v.removeprefix("start_poincare_") for v in ds.data_vars if v.startswith("start_poincare_"))
    for i, (label, sel) in enumerate(_line_selections(ds)[:4]):
        caption = (f"Poincaré samples of {SYMBOLS.get(var, var)} of every start, coloured by attractor"
                   + (f" at {label}" if label else ""))
        figs.append(add(f"attractors_overlay_{i}", functools.partial(overlay, ds, var, sel, label, units), caption,
                        "every attractor against omega"))
    listed = summary.get("attractors", [])
    return {"figures": figs, "points": listed[:MAX_TABLE_POINTS], "n_points": len(listed),
            "multistable": summary.get("multistable", [])}


def section(out: Path, add, ds, summary: dict, units=None) -> dict | None:
    """The template context of the section (None when there is nothing to
    show); ``add(name, fig, caption, alt)`` registers a figure; ``units``
    (:class:`bevel_taichi.model.Units`) adds pinion-speed axes."""
    bds = _basins_of(out, ds.attrs.get("spec_hash"))
    multi = "n_attractors" in ds and "omega" in ds["n_attractors"].dims
    if not multi and bds is None:
        return None
    ctx = {"starts": summary.get("starts"), "figures": [], "points": [], "basins": None,
           "miss_percent": f"{100 * MISS_PROBABILITY:g} %"}
    if multi:
        ctx.update(_multi_start(add, ds, summary, units))
    if bds is not None:
        at, plane = json.loads(bds.attrs["at"]), ", ".join(json.loads(bds.attrs["plane"]))
        caption = f"Basins of attraction at {SYMBOLS['omega']} = {at['omega']:g} over ({plane})"
        ctx["basins"] = {"figure": add("basins", functools.partial(basin, bds), caption, "basins of attraction"),
                         "attractors": json.loads(bds.attrs["attractors"])}
    return ctx


BASINS_TEMPLATE = "basins.html.j2"


def render_alone(out: Path) -> Path:
    """Write OUT/report.html for a folder that holds basins of attraction
    (``bevel-taichi basins``) and no sweep: the basin figure, and the
    attractors with their basin fractions; figures in OUT/figures/ as for
    every report. InputError when OUT holds no basins either."""
    import datetime as dt

    from .._version import __version__
    from ..errors import InputError
    from .environment import environment
    from .render import FigureSet, write_page

    path = Path(out) / BASINS
    if not path.is_dir():
        raise InputError(f"{out}: no results here; run `bevel-taichi run STUDY.yaml -o {out}` first")
    try:
        bds = xr.open_zarr(path, consolidated=True).load()
        at, plane = json.loads(bds.attrs["at"]), json.loads(bds.attrs["plane"])
        table = json.loads(bds.attrs["attractors"])
    except (OSError, KeyError, ValueError) as exc:
        raise InputError(f"{path}: not readable as basins of bevel-taichi ({exc})") from exc
    figs = FigureSet()
    caption = (f"Basins of attraction at {SYMBOLS['omega']} = {at['omega']:g} over ({', '.join(plane)}): "
               f"each initial state coloured by the attractor it settles on")
    figure = figs.add("basins", basin(bds), caption, "basins of attraction")
    shown = {k: at[k] for k in ("omega", "xi_p", "b", "b_j", "eps", "f_g") if k in at}
    html = environment().get_template(BASINS_TEMPLATE).render({
        "study": bds.attrs.get("study", Path(out).name), "figure": figure, "attractors": table,
        "at": shown, "plane": plane, "cells": int(bds["attractor"].size),
        "failed_fraction": float(bds.attrs.get("failed_fraction", 0.0)),
        "periods": (bds.attrs.get("transient_periods"), bds.attrs.get("record_periods")),
        "version": __version__, "rendered": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")})
    return write_page(out, html, figs.files)
