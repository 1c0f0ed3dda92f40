"""The report's continuation section: the branches of ``bevel-taichi continue``.

:func:`section` reads ``OUT/continuation.json`` and ``OUT/branches.zarr``
(:mod:`bevel_taichi.continuation.output`) and returns the section's context
with its figure, or None when OUT holds no continuation. The figure
(:func:`diagram`) draws, per line (at most MAX_LINES), x_n at the orbit's
period starts against the parameter: stable points joined by solid lines,
unstable by dashed ones, the special points marked by kind, and the sweep's
Poincaré cloud of x_n underneath in grey when the sweep results in OUT come
from the same spec and the parameter is omega. :func:`render_alone` writes
``OUT/report.html`` as this section alone when OUT holds no sweep results.
"""

from __future__ import annotations

import datetime as dt
import functools
import json
from pathlib import Path

import numpy as np

from .. import store
from .._version import __version__
from ..continuation.output import read
from ..errors import InputError
from .. import model, vocabulary
from ..model import SYMBOLS
from ..spec import load_study
from . import design_chart, figures

__all__ = ["ALONE_TEMPLATE", "KIND_STYLE", "MAX_LINES", "diagram", "render_alone", "section"]

MAX_LINES = 6
ALONE_TEMPLATE = "continuation.html.j2"
#: Marker and colour of each special-point kind (Okabe-Ito palette).
KIND_STYLE = {k: (vocabulary.KIND[k].marker, vocabulary.KIND[k].colour) for k in vocabulary.CONTINUATION_KINDS}
_BRANCH_COLOURS = (figures.OKABE_ITO[0], figures.OKABE_ITO[5], figures.OKABE_ITO[2], figures.OKABE_ITO[4])


def _runs(stable: np.ndarray) -> list[tuple[int, int, bool]]:
    """(start, stop, stable) slices of every run of equal stability; an
    unstable run reaches one point into its stable neighbours, so the curve
    has no gaps and no stable stretch is drawn past its last stable point."""
    out, a, n = [], 0, len(stable)
    for k in range(1, n + 1):
        if k == n or stable[k] != stable[a]:
            ok = bool(stable[a])
            out.append((a, k, ok) if ok else (max(a - 1, 0), min(k + 1, n), ok))
            a = k
    return out


def _cloud(ax, sweep, line: dict) -> None:
    """The sweep's Poincaré samples of x_n on ``line``, in light grey."""
    sel = sweep["poincare_x_n"].sel({k: v for k, v in line.items() if k in sweep.dims}, method="nearest")
    sel = sel.transpose("omega", ...)          # a sweep in both directions keeps its direction axis
    omega = np.broadcast_to(sel["omega"].values.reshape((-1,) + (1,) * (sel.ndim - 1)), sel.shape)
    ax.plot(omega.ravel(), sel.values.ravel(), ".", ms=1.5, color="#9a9a9a", zorder=0)


def _draw_line(ax, bds, body: dict, ids: list[int]) -> None:
    """Branches ``ids`` and their special points on one panel."""
    par = body["parameter"]
    for i in ids:
        pts = np.flatnonzero(bds["branch_index"].values == i)
        if pts.size == 0:
            continue
        p, y = bds[par].values[pts], bds["poincare_x_n"].values[pts]
        colour = _BRANCH_COLOURS[(body["branches"][i]["period"].bit_length() - 1) % len(_BRANCH_COLOURS)]
        for a, b, ok in _runs(bds["stable"].values[pts]):
            ax.plot(p[a:b], y[a:b], "-" if ok else "--", color=colour, lw=1.3 if ok else 1.0)
    seen = set()
    for j in np.flatnonzero(np.isin(bds["special_branch"].values, ids)):
        kind = str(bds["special_kind"].values[j])
        marker, colour = KIND_STYLE.get(kind, ("o", "#000000"))
        y = bds["special_poincare_x_n"].values[j]
        y = y[np.isfinite(y)]
        ax.plot(np.full(len(y), bds[f"special_{par}"].values[j]), y, marker, color=colour, ms=6, ls="none",
                mec="white", mew=0.5, zorder=5, label=None if kind in seen else kind.replace("_", " "))
        seen.add(kind)


@figures.styled
def diagram(bds, body: dict, sweep=None, units=None):
    """The branches' bifurcation diagram (module docs); ``sweep``: the
    sweep's results Dataset to draw underneath, or None; ``units``
    (:class:`bevel_taichi.model.Units`): a pinion-speed axis under the last
    panel when the parameter is omega. Every panel spans the continuation's
    range."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    keys, par = body["line_keys"], body["parameter"]
    groups: dict[tuple, list[int]] = {}
    for b in body["branches"]:
        groups.setdefault(tuple(b[k] for k in keys), []).append(b["id"])
    lines = list(groups.items())[:MAX_LINES]
    fig = Figure(figsize=(figures.WIDTH, 2.8 * max(1, len(lines))), layout="constrained")
    axes = fig.subplots(max(1, len(lines)), 1, squeeze=False)[:, 0]
    for ax, (values, ids) in zip(axes, lines):
        line = dict(zip(keys, values))
        if sweep is not None:
            _cloud(ax, sweep, line)
        _draw_line(ax, bds, body, ids)
        ax.set_ylabel(figures.label("x_n"))
        title = ", ".join(f"{SYMBOLS.get(k, k)} = {v:g}" for k, v in line.items())
        if title:
            ax.set_title(title)
        handles, labels = ax.get_legend_handles_labels()
        handles += [Line2D([], [], color="#333", ls="-"), Line2D([], [], color="#333", ls="--")]
        labels += ["stable", "unstable"]
        ax.legend(handles, labels, loc="best", ncol=4)
        ax.set_xlim(figures.span(body["range"]))
    axes[-1].set_xlabel(figures.label(par))
    figures.speed_axis(axes[-1], units if par == "omega" else None)
    return fig


def _units_of(bds):
    """The physical scales of the spec the branches were computed from (the
    defaults when it cannot be read)."""
    try:
        study = load_study(json.loads(bds.attrs["spec"]))
    except (KeyError, ValueError, TypeError, InputError):
        return model.units()
    return model.units(model.PhysicalData(**study.spec.physical.model_dump()))


def _sweep_of(out: Path, body: dict):
    """The sweep's Dataset when OUT holds one of the same spec with x_n
    Poincaré samples and the parameter is omega; else None."""
    if body["parameter"] != "omega" or store.existing_hash(out) != body["spec_hash"]:
        return None
    try:
        ds, _ = store.read(out)
    except (OSError, ValueError, KeyError):
        return None
    return ds if "poincare_x_n" in ds and "omega" in ds.dims else None


def section(out: Path, add_figure, sweep=None, units=None) -> dict | None:
    """The continuation section's context (None without a continuation in
    OUT); ``add_figure(name, fig, caption, alt)`` embeds the figure; ``units``
    (:class:`bevel_taichi.model.Units`, default: those of the continuation's
    own spec) gives its pinion-speed axis."""
    found = read(out)
    if found is None:
        return None
    body, bds = found
    if sweep is None:
        sweep = _sweep_of(out, body)
    elif sweep.attrs.get("spec_hash") != body["spec_hash"] or body["parameter"] != "omega":
        sweep = None
    par = body["parameter"]
    if units is None:
        units = _units_of(bds)
    fig = add_figure("continuation", functools.partial(diagram, bds, body, sweep, units),
                     f"Branches of periodic orbits against {SYMBOLS.get(par, par)}: {SYMBOLS['x_n']} at the "
                     f"orbit's period starts, stable solid, unstable dashed, special points marked by kind"
                     + ("; the sweep's Poincaré samples in grey" if sweep is not None else ""),
                     f"continuation branches against {par}")
    return {"figure": fig, "parameter": par, "range": body["range"], "branches": body["branches"],
            "special": body["special_points"], "line_keys": body["line_keys"],
            "missing_start": body["missing_start"], "seconds": body["seconds"], "points": body["points"],
            "over_sweep": sweep is not None, "design_chart": design_chart.section(out, add_figure)}


def render_alone(out: Path) -> Path:
    """Write OUT/report.html as the continuation section alone (OUT holds
    no sweep results); InputError when OUT holds no continuation either."""
    from .environment import environment
    from .render import FigureSet, write_page

    figs = FigureSet()
    ctx = section(out, figs.add)
    if ctx is None:
        raise InputError(f"{out}: no results here; run `bevel-taichi run STUDY.yaml -o {out}` "
                         f"or `bevel-taichi continue STUDY.yaml -o {out}` first")
    found = read(out)
    html = environment().get_template(ALONE_TEMPLATE).render(
        {"study": found[0]["study"], "continuation": ctx, "version": __version__,
         "rendered": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")})
    return write_page(out, html, figs.files)
