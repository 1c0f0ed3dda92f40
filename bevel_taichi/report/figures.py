"""The report's figures: matplotlib Figures (Agg canvas, no pyplot state).

Each public function takes the results Dataset (layout in
:mod:`bevel_taichi.store`) and what :mod:`bevel_taichi.report.render` chose to
show (which lines, which marks), and returns a Figure; :func:`png` turns one
into PNG bytes. Nothing here reads files, classifies motion or locates
bifurcations: the figures only draw what the results and the summary hold.

One style for every figure (:data:`STYLE`, applied by :func:`_styled`), the
Okabe–Ito colour-blind-safe palette, and axis labels built from
:data:`bevel_taichi.model.SYMBOLS`; every quantity is dimensionless.
"""

from __future__ import annotations

import functools
import io
import re
from dataclasses import dataclass, field

import matplotlib as mpl
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..model import SYMBOLS

#: Okabe & Ito (2008): blue, vermillion, bluish green, reddish purple,
#: orange, sky blue, yellow, black; distinguishable under colour-vision deficiency.
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
#: Continuation branches: up and down in two colours; "" is a run with one direction.
DIRECTION_COLOURS = {"up": OKABE_ITO[0], "down": OKABE_ITO[1], "": "#1a1a1a"}
DIVERGED_COLOUR = OKABE_ITO[3]
#: Motion classes on maps: P1..P4 each, every longer period as one group
#: (eight groups: one palette colour each), then other labels in grey.
_PERIODIC_COLOURS = (OKABE_ITO[0], OKABE_ITO[5], OKABE_ITO[2], OKABE_ITO[6])
_LONG_PERIOD_COLOUR = OKABE_ITO[4]
_CLASS_COLOURS = {"QP": OKABE_ITO[3], "CH": OKABE_ITO[1], "DIV": OKABE_ITO[7], "FAIL": OKABE_ITO[7]}
#: Bifurcation marks: their numbers sit in a strip above the panel (ticks of
#: a secondary x axis at the top), one style on every panel; a number closer
#: than LABEL_GAP (fraction of the x range) to the previous one is left out
#: (the table lists every mark).
LABEL_GAP = 0.02
MARK_LABEL_SIZE = 6.5
#: gid of the secondary axis that carries the mark numbers.
MARK_STRIP = "bifurcation-marks"
#: Poincaré clouds: y limits span the 1-99 % quantiles plus this many times
#: their spread on each side; samples beyond are flagged at the panel edge.
OUTLIER_SPREADS = 2.0

WIDTH = 9.0   # inches; figures are shown at the page width
DPI = 130
STYLE = {
    "font.family": ["DejaVu Sans", "STIXGeneral"],   # STIX: the glyphs DejaVu lacks (𝓏)
    "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 8,
    "xtick.labelsize": 8, "ytick.labelsize": 8,
    "axes.prop_cycle": mpl.cycler(color=OKABE_ITO),
    "axes.grid": True, "grid.color": "#d9d9d9", "grid.linewidth": 0.5,
    "axes.spines.top": False, "axes.spines.right": False,
    "lines.linewidth": 1.1, "legend.frameon": False,
    "savefig.dpi": DPI, "figure.dpi": DPI, "image.cmap": "cividis",
}


@dataclass(frozen=True)
class Line:
    """One combination of the non-omega axes: a panel of a diagram."""

    label: str                     # e.g. "ξₚ = 0.08", "" when omega is the only axis
    isel: dict                     # {axis: index} selecting it in the Dataset
    values: dict                   # {axis: value}
    marks: tuple = field(default=())   # summary bifurcations on this line, each with "n"


def label(name: str, unit: str = " (dimensionless)") -> str:
    """Axis label of a parameter or quantity, from the one glossary."""
    return f"{SYMBOLS.get(name, name)}{unit}"


def _styled(fn):
    """Run a figure function inside the report style."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with mpl.rc_context(STYLE):
            return fn(*args, **kwargs)
    return wrapper


def png(fig: Figure) -> bytes:
    """PNG bytes of ``fig`` (no software tag, so no URL hides in the image)."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return buf.getvalue()


def directions(ds) -> list[tuple[str, dict]]:
    """(name, isel) of each continuation direction; one unnamed entry without one."""
    if "direction" not in ds.dims:
        return [("", {})]
    return [(str(d), {"direction": i}) for i, d in enumerate(ds["direction"].values)]


def _figure(rows: int, cols: int = 1, height: float = 2.4, ratios=None, sharey=False) -> tuple:
    fig = Figure(figsize=(WIDTH, 0.7 + rows * height), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, sharey=sharey, squeeze=False,
                        gridspec_kw={"height_ratios": ratios} if ratios else None)
    return fig, axes


def _mark_diverged(ax, xs, diverged, colour) -> bool:
    hit = np.asarray(diverged, bool)
    if hit.any():
        ax.plot(xs[hit], np.full(hit.sum(), 0.03), ls="none", marker="x", ms=4, mew=1,
                color=colour, transform=ax.get_xaxis_transform(), clip_on=False)
    return bool(hit.any())


def _mark_bifurcations(ax, marks, xs, with_text: bool, by_direction: bool) -> None:
    """Dashed line and shaded bracket per mark; with ``with_text``, the marks'
    numbers (as in the report's table) as tick labels of a secondary x axis
    along the top edge, so no label covers the data."""
    gap, last = LABEL_GAP * float(np.ptp(xs) or 1.0), -np.inf
    ticks, texts, colours = [], [], []
    for m in sorted(marks, key=lambda m: m["omega"]):
        colour = DIRECTION_COLOURS.get(m.get("direction") or "", DIRECTION_COLOURS[""]) if by_direction \
            else DIRECTION_COLOURS[""]
        if m.get("omega_lo") is not None and m.get("omega_hi") is not None:
            ax.axvspan(m["omega_lo"], m["omega_hi"], color="#999999", alpha=0.25, lw=0)
        ax.axvline(m["omega"], color=colour, ls="--", lw=0.6, alpha=0.8)
        if with_text and m["omega"] - last >= gap:
            last = m["omega"]
            ticks.append(m["omega"]), texts.append(str(m["n"])), colours.append(colour)
    if ticks:
        strip = ax.secondary_xaxis("top")
        strip.set_gid(MARK_STRIP)
        strip.set_xticks(ticks, texts)
        strip.tick_params(axis="x", length=2, pad=1, labelsize=MARK_LABEL_SIZE)
        for text, colour in zip(strip.get_xticklabels(), colours):
            text.set_color(colour)


def _robust_ylim(ax, xs, y) -> bool:
    """Keep a few wild samples (a trajectory near divergence) from flattening
    the panel: clip the y range to the bulk of ``y`` (rows: xs) and flag the
    x values with samples beyond it by triangles on the panel edge."""
    finite = y[np.isfinite(y)]
    if finite.size < 2:
        return False
    q1, q99 = np.quantile(finite, [0.01, 0.99])
    spread = (q99 - q1) or max(abs(q99), 1.0) * 0.05
    lo, hi = max(finite.min(), q1 - OUTLIER_SPREADS * spread), min(finite.max(), q99 + OUTLIER_SPREADS * spread)
    if lo <= finite.min() and hi >= finite.max():
        return False
    pad = 0.05 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
    ok = np.isfinite(y)
    above, below = np.where(ok, y, -np.inf).max(axis=1) > hi, np.where(ok, y, np.inf).min(axis=1) < lo
    for beyond, edge, marker in ((above, 1.0, "^"), (below, 0.0, "v")):
        if beyond.any():
            ax.plot(xs[beyond], np.full(beyond.sum(), edge), ls="none", marker=marker, ms=4,
                    color="#666666", transform=ax.get_xaxis_transform(), clip_on=False)
    return True


@_styled
def bifurcation(ds, var: str, x: str, lines: list[Line]) -> Figure:
    """Poincaré samples of ``var`` against ``x``, one panel per line on one x
    axis; up and down branches in two colours; an lle panel under each
    diagram when the results hold ``lle``; diverged points as crosses on the
    x axis; summary bifurcations as dashed lines over their bracket."""
    has_lle = "lle" in ds
    per = 2 if has_lle else 1
    fig, axes = _figure(per * len(lines), height=1.9 if has_lle else 2.5,
                        ratios=[3, 1] * len(lines) if has_lle else None)
    xs = ds[x].values
    size = float(np.clip(300.0 / xs.size, 1.0, 3.0))   # thin markers for dense sweeps
    by_direction = "direction" in ds.dims
    handles = {}
    for i, line in enumerate(lines):
        ax = axes[per * i, 0]
        sub = ds.isel(line.isel)
        clouds, lles = [], []
        for k, (name, sel) in enumerate(directions(ds)):
            colour = DIRECTION_COLOURS[name]
            y = sub[f"poincare_{var}"].isel(sel).transpose(x, "sample").values
            clouds.append(y)
            xx = np.broadcast_to(xs[:, None], y.shape)
            # the second branch is drawn smaller, so the first shows around it where they agree
            ax.plot(xx.ravel(), y.ravel(), ls="none", marker="o", ms=size * (0.5 if k else 1.0), mew=0,
                    alpha=0.8, color=colour, rasterized=True)
            if name:
                handles[name] = Line2D([], [], ls="none", marker="o", ms=4, color=colour, label=f"{name} sweep")
            if _mark_diverged(ax, xs, sub["failed"].isel(sel).values, DIVERGED_COLOUR):
                handles["diverged"] = Line2D([], [], ls="none", marker="x", color=DIVERGED_COLOUR, label="failed")
            if has_lle:
                lles.append(sub["lle"].isel(sel).values[:, None])
                axes[per * i + 1, 0].plot(xs, lles[-1][:, 0], color=colour, lw=0.9)
        if _robust_ylim(ax, xs, np.concatenate(clouds, axis=1)):
            handles["clipped"] = Line2D([], [], ls="none", marker="^", ms=4, color="#666666",
                                        label="samples beyond the range shown")
        _mark_bifurcations(ax, line.marks, xs, with_text=True, by_direction=by_direction)
        if line.marks:
            handles["bifurcation"] = Line2D([], [], ls="--", lw=0.6, color="#1a1a1a",
                                            label="bifurcation, numbered above as in the table (bracket shaded)")
        ax.set_ylabel(f"{SYMBOLS.get(var, var)}(kT)")
        if line.label:
            ax.set_title(line.label, loc="left", fontweight="bold")
        if has_lle:
            lax = axes[per * i + 1, 0]
            lax.axhline(0.0, color="#666666", lw=0.6)
            _robust_ylim(lax, xs, np.concatenate(lles, axis=1))
            _mark_bifurcations(lax, line.marks, xs, with_text=False, by_direction=by_direction)
            lax.set_ylabel("λ₁")
    axes[-1, 0].set_xlabel(label(x))
    if handles:
        fig.legend(handles=list(handles.values()), loc="outside upper right", ncols=len(handles))
    return fig


def _period(cls: str) -> int | None:
    m = re.fullmatch(r"P(\d+)", cls)
    return int(m.group(1)) if m else None


def motion_groups(classes) -> dict[str, tuple[str, list[str]]]:
    """Map colour groups of motion classes: {group label: (colour, classes)},
    in legend order: P1..P4 each, then all longer periods as one group
    ("P5–P24"), QP, CH, DIV, then any other label in grey."""
    order = list(_CLASS_COLOURS)
    names = sorted(set(map(str, classes)),
                   key=lambda c: (_period(c) is None, _period(c) or 0, order.index(c) if c in order else len(order), c))
    short = [c for c in names if (_period(c) or 0) in range(1, len(_PERIODIC_COLOURS) + 1)]
    long = [c for c in names if (_period(c) or 0) > len(_PERIODIC_COLOURS)]
    out = {c: (_PERIODIC_COLOURS[_period(c) - 1], [c]) for c in short}
    if long:
        out[long[0] if len(long) == 1 else f"{long[0]}–{long[-1]}"] = (_LONG_PERIOD_COLOUR, long)
    out.update({c: (_CLASS_COLOURS.get(c, "#999999"), [c]) for c in names if _period(c) is None})
    return out


def _motion_map(ax, xs, ys, classes) -> list[Patch]:
    groups = motion_groups(classes.ravel())
    group_of = {c: i for i, (_, members) in enumerate(groups.values()) for c in members}
    index = np.vectorize(group_of.__getitem__)(classes)
    norm = BoundaryNorm(np.arange(len(groups) + 1) - 0.5, len(groups))
    ax.pcolormesh(xs, ys, index.T, cmap=ListedColormap([c for c, _ in groups.values()]), norm=norm,
                  shading="nearest", rasterized=True)
    return [Patch(color=colour, label=name) for name, (colour, _) in groups.items()]


@_styled
def parameter_maps(ds, x: str, y: str, fixed: dict, title: str) -> Figure:
    """Two-parameter maps over (``x``, ``y``) with the other axes at ``fixed``
    (isel): motion class and lle when the results hold them, else the
    peak-to-peak x_n; one row per continuation direction."""
    sub = ds.isel(fixed)
    panels = [v for v in ("motion", "lle") if v in ds] or ["x_n_pp"]
    dirs = directions(ds)
    fig, axes = _figure(len(dirs), len(panels), height=2.8, sharey=True)
    xs, ys = ds[x].values, ds[y].values
    for r, (name, sel) in enumerate(dirs):
        for c, var in enumerate(panels):
            ax = axes[r, c]
            ax.grid(False)
            if var == "motion":
                classes = sub["motion"].isel(sel).transpose(x, y).values.astype(str)
                ax.legend(handles=_motion_map(ax, xs, ys, classes), loc="upper left",
                          bbox_to_anchor=(1.0, 1.0), title="motion", frameon=False)
            else:
                if var == "lle":
                    z = sub["lle"].isel(sel).transpose(x, y).values
                    bound = np.nanmax(np.abs(z)) if np.isfinite(z).any() else 1.0
                    kw, what = {"cmap": "PuOr_r", "vmin": -bound, "vmax": bound}, "λ₁"
                else:
                    z = (sub["x_n_max"] - sub["x_n_min"]).isel(sel).transpose(x, y).values
                    kw, what = {"cmap": "cividis"}, f"{SYMBOLS['x_n']} peak-to-peak"
                mesh = ax.pcolormesh(xs, ys, z.T, shading="nearest", rasterized=True, **kw)
                fig.colorbar(mesh, ax=ax, label=what, pad=0.01)
            ax.set_title(f"{title}{' — ' + name + ' sweep' if name else ''}", loc="left")
            if r == len(dirs) - 1:
                ax.set_xlabel(label(x))
            if c == 0:
                ax.set_ylabel(label(y))
    return fig


@_styled
def amplitudes(ds, x: str, lines: list[Line], f_g: list[float]) -> Figure:
    """RMS (solid) and peak (dashed) of x_n and F against ``x``, one colour per
    line, and the dynamic load factor max(F)/f_g (``f_g`` per line; the row
    is left out when any f_g is 0); one column per continuation direction."""
    with_dlf = all(g != 0 for g in f_g)
    dirs = directions(ds)
    rows = [("x_n_rms", "x_n_max", SYMBOLS["x_n"]), ("F_rms", "F_max", SYMBOLS["F"])]
    fig, axes = _figure(len(rows) + with_dlf, len(dirs), height=2.0, sharey="row")
    xs = ds[x].values
    for c, (name, sel) in enumerate(dirs):
        for i, line in enumerate(lines):
            sub = ds.isel({**line.isel, **sel})
            colour = OKABE_ITO[i % len(OKABE_ITO)]
            for r, (rms, peak, _) in enumerate(rows):
                axes[r, c].plot(xs, sub[rms].values, color=colour, label=line.label or None)
                axes[r, c].plot(xs, sub[peak].values, color=colour, ls="--", lw=0.8)
            if with_dlf:
                axes[-1, c].plot(xs, sub["F_max"].values / f_g[i], color=colour)
        if name:
            axes[0, c].set_title(f"{name} sweep", loc="left")
        axes[-1, c].set_xlabel(label(x))
    for r, (_, _, sym) in enumerate(rows):
        axes[r, 0].set_ylabel(f"{sym}: RMS, peak")
    if with_dlf:
        axes[-1, 0].set_ylabel(f"max {SYMBOLS['F']} / {SYMBOLS['f_g']}")
    handles = [Line2D([], [], color="#1a1a1a", label="RMS"),
               Line2D([], [], color="#1a1a1a", ls="--", lw=0.8, label="peak")]
    handles += [Line2D([], [], color=OKABE_ITO[i % len(OKABE_ITO)], label=line.label)
                for i, line in enumerate(lines) if line.label]
    fig.legend(handles=handles, loc="outside upper right", ncols=min(len(handles), 6))
    return fig


@_styled
def point(data: dict, title: str, b: float | None = None) -> Figure:
    """One trajectory in a 2x2 grid: time history (x_n, and F on a second
    axis when given), phase portrait (x_n, dx_n/dt) with the backlash lines
    x_n = ±b when ``b`` is given, Poincaré map and the amplitude spectrum of
    x_n against frequency in multiples of the mesh frequency (orders).
    ``data`` as prepared by render.point_data."""
    fig = Figure(figsize=(WIDTH, 5.6), layout="constrained")
    (th, ph), (pm, sp) = fig.subplots(2, 2)
    pm.sharex(ph)   # the section's points lie on the orbit: same scales, orbit shown faintly
    pm.sharey(ph)
    xn, vn = SYMBOLS["x_n"], SYMBOLS["v_n"]
    th.plot(data["t"], data["x_n"], color=OKABE_ITO[0], lw=0.8)
    th.set(xlabel=label("t", " (dimensionless time)"), ylabel=xn, title="time history")
    th.yaxis.label.set_color(OKABE_ITO[0])
    if "F" in data:
        tf = th.twinx()
        tf.plot(data["t"], data["F"], color=OKABE_ITO[1], lw=0.6, alpha=0.8)
        tf.set_ylabel(SYMBOLS["F"], color=OKABE_ITO[1])
        tf.grid(False)
        tf.spines["right"].set_visible(True)
    ph.plot(data["x_n"], data["v_n"], color=OKABE_ITO[0], lw=0.5)
    ph.set(xlabel=xn, ylabel=vn, title="phase portrait")
    if b is not None:
        for edge in (-b, b):
            ph.axvline(edge, color=OKABE_ITO[7], ls=":", lw=0.8)
        ph.annotate(f"±{SYMBOLS['b']}", (b, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -2),
                    textcoords="offset points", ha="left", va="top", fontsize=7)
    pm.plot(data["x_n"], data["v_n"], color="#cccccc", lw=0.4)
    pm.plot(data["poincare_x_n"], data["poincare_v_n"], ls="none", marker="o", ms=3,
            color=OKABE_ITO[1], rasterized=True)
    pm.set(xlabel=xn, ylabel=vn, title="Poincaré map (t = kT)")
    sp.semilogy(data["order"], data["amplitude"], color=OKABE_ITO[2], lw=0.8)
    sp.set(xlabel="order: frequency / mesh frequency ω/2π", ylabel=f"|{xn}| amplitude",
           title="amplitude spectrum", xlim=(0, min(8.0, data["order"][-1])))
    top = float(np.nanmax(data["amplitude"][1:])) if data["amplitude"].size > 1 else 1.0
    if top > 0:
        sp.set_ylim(top * 1e-6, top * 2.0)   # six decades: harmonics show, leakage floor does not
    fig.suptitle(title, x=0.01, ha="left", fontweight="bold")
    return fig
