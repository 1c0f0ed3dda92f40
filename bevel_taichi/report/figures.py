"""The report's figures: matplotlib Figures (Agg canvas, no pyplot state).

Each public function takes the results Dataset (layout in
:mod:`bevel_taichi.store`) and what :mod:`bevel_taichi.report.render` chose to
show (which lines, which marks), and returns a Figure; :func:`png` and
:func:`svg` turn one into file bytes, :func:`mark_links` says where the
located points' numbers landed on it. Nothing here reads files, classifies
motion or locates bifurcations: the figures only draw what the results and
the summary hold. The bifurcation diagram lives in :mod:`.diagram`.

One style for every figure (:data:`STYLE`, applied by :func:`styled`), one
colour-blind-safe palette (Okabe–Ito) with one colour per motion-class group
(:data:`MOTION_PALETTE`, :func:`motion_group`) in every figure, and axis
labels built from :data:`bevel_taichi.model.SYMBOLS`; every quantity is
dimensionless.
"""

from __future__ import annotations

import dataclasses
import functools
import io
from dataclasses import dataclass, field

import matplotlib as mpl
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import FuncFormatter, Locator, LogFormatter, MaxNLocator
from PIL import Image

from .. import vocabulary
from ..model import SYMBOLS, Units
from ..vocabulary import MAX_COLOURED_PERIOD, OKABE_ITO, period_of

__all__ = ["BAND_ALPHA", "BAND_COLOUR", "DEFAULT_KIND_MARKER", "DIRECTION_STYLES", "DIVERGED_COLOUR", "DPI",
           "HYSTERESIS_COLOUR", "HYSTERESIS_HATCH", "IMPACT_LABELS", "IMPACT_PALETTE", "KIND_GLYPHS", "KIND_MARKERS",
           "LABEL_GAP", "MARK_LABEL_SIZE", "MARK_STRIP", "MOTION_PALETTE", "OUTLIER_SPREADS", "PNG_COMPRESS_LEVEL",
           "POINT_MARGINS", "SPEED_AXIS", "STYLE", "WIDTH", "Line", "amplitudes", "directions", "fitted_legend",
           "group_label", "label", "mark_links", "motion_group", "motion_groups", "motion_handles", "new_figure",
           "parameter_maps", "png", "padded", "PhysicalFirst", "PointFigure", "physical_first", "point", "span",
           "speed_axis", "styled", "svg"]

#: The motion-class palette of every figure, in legend order: one colour per
#: group of classes (:func:`motion_group`), colour-vision-deficiency safe
#: (:data:`bevel_taichi.vocabulary.MOTION_COLOURS`).
MOTION_PALETTE = vocabulary.MOTION_COLOURS
#: Impact regimes (results variable ``impact``): three grey levels, told apart
#: by lightness alone, so the band under a diagram never competes with the
#: motion colours above it.
IMPACT_PALETTE = {"no_impact": "#f7f7f7", "single_sided": "#c4c4c4", "double_sided": "#4a4a4a"}
IMPACT_LABELS = {"no_impact": "no impact", "single_sided": "single-sided impacts",
                 "double_sided": "double-sided impacts"}
#: A continuation run both ways: up as filled markers and solid lines, down as
#: rings and dashed lines (colour stays the motion class); "" is one direction.
DIRECTION_STYLES = {"up": {"filled": True, "ls": "-"}, "down": {"filled": False, "ls": "--"},
                    "": {"filled": True, "ls": "-"}}
#: Marker of each kind of located point (summary ``bifurcations``); any other
#: kind takes DEFAULT_KIND_MARKER.
KIND_MARKERS = {k: vocabulary.KIND[k].marker for k in vocabulary.SWEEP_KINDS}
DEFAULT_KIND_MARKER = "P"
#: The same symbols as text, for the located-points table beside the figures.
KIND_GLYPHS = {k: vocabulary.KIND[k].glyph for k in vocabulary.SWEEP_KINDS}
#: Shading of chaotic bands (the CH colour, faint) and of hysteresis intervals (hatched).
BAND_COLOUR, BAND_ALPHA = OKABE_ITO[1], 0.12
HYSTERESIS_HATCH, HYSTERESIS_COLOUR = "////", "#8a8a8a"
DIVERGED_COLOUR = OKABE_ITO[7]
#: Bifurcation marks: their numbers sit in a strip above the panel (ticks of
#: a secondary x axis at the top), one style on every panel, at least
#: LABEL_GAP (fraction of the x range) apart: close ones are spread apart
#: and a leader line ties each to its place on the axis.
LABEL_GAP = 0.02
MARK_LABEL_SIZE = 6.5
#: gid of the secondary axis that carries the mark numbers.
MARK_STRIP = "bifurcation-marks"
#: Poincaré clouds: y limits span the 1-99 % quantiles plus this many times
#: their spread on each side; samples beyond are flagged at the panel edge.
OUTLIER_SPREADS = 2.0

WIDTH = 9.0   # inches; figures are shown at the page width
#: The trajectory figure's fixed grid (fractions of the figure): its four
#: panels never change shape, so their margins are set once instead of
#: solved by the constrained layout at every draw (the largest share of the
#: report's render time, six such figures a report).
POINT_MARGINS = {"left": 0.085, "right": 0.985, "bottom": 0.085, "top": 0.90, "wspace": 0.45, "hspace": 0.42}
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
    "svg.hashsalt": "bevel-taichi",   # the same figure gives the same SVG (ids do not change)
}


@dataclass(frozen=True)
class Line:
    """One combination of the non-omega axes: a panel of a diagram."""

    label: str                     # e.g. "ξₚ = 0.08", "" when omega is the only axis
    isel: dict                     # {axis: index} selecting it in the Dataset
    values: dict                   # {axis: value}
    marks: tuple = field(default=())   # summary bifurcations on this line, each with "n"
    bands: tuple = field(default=())   # summary chaotic bands on this line
    hysteresis: tuple = field(default=())   # summary hysteresis intervals on this line


def label(name: str, unit: str = " (dimensionless)") -> str:
    """Axis label of a parameter or quantity, from the one glossary."""
    return f"{SYMBOLS.get(name, name)}{unit}"


#: gid of the second omega axis (:func:`speed_axis`).
SPEED_AXIS = "pinion-speed"


@dataclass(frozen=True)
class PhysicalFirst(Units):
    """Units whose pinion speed leads the omega figures (``report.units:
    physical``): the main axis in rpm, omega on the second one."""


def physical_first(units: Units) -> PhysicalFirst:
    """``units`` as :class:`PhysicalFirst`."""
    return PhysicalFirst(**dataclasses.asdict(units))


def _speed_label(units: Units) -> str:
    return f"pinion speed (rpm); mesh frequency (Hz) = rpm × {units.pinion_teeth}/60"


def speed_axis(ax, units) -> None:
    """A second omega axis under ``ax`` (``units``: a
    :class:`bevel_taichi.model.Units`; nothing when None): in pinion rpm,
    its label giving the mesh frequency in Hz as a multiple of the speed;
    with :class:`PhysicalFirst` the main axis (and every axis sharing it)
    is labelled in rpm at round speeds instead, and the second one in omega."""
    if units is None:
        return
    first = isinstance(units, PhysicalFirst)
    if first:
        omega_label = ax.get_xlabel() or label("omega")
        ax.xaxis.set_major_locator(_RpmLocator(units))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda w, _: f"{float(units.rpm(w)):.0f}"))
        ax.set_xlabel(_speed_label(units))
        sec = ax.secondary_xaxis("bottom", functions=(lambda w: w, lambda w: w))
        sec.set_xlabel(omega_label, fontsize=8.5)
    else:
        sec = ax.secondary_xaxis("bottom", functions=(units.rpm, units.omega))
        sec.set_xlabel(_speed_label(units), fontsize=8.5)
    sec.spines["bottom"].set_position(("outward", 30))
    sec.set_gid(SPEED_AXIS)
    sec.tick_params(labelsize=7.5)


class _RpmLocator(Locator):
    """Ticks of an omega axis at round pinion speeds (rpm)."""

    def __init__(self, units: Units):
        self.units, self.rounded = units, MaxNLocator(nbins=8, steps=[1, 2, 2.5, 5, 10])

    def __call__(self):
        lo, hi = self.axis.get_view_interval()
        return self.tick_values(lo, hi)

    def tick_values(self, vmin, vmax):
        speeds = self.rounded.tick_values(float(self.units.rpm(vmin)), float(self.units.rpm(vmax)))
        return np.asarray(self.units.omega(speeds), float)


def span(xs) -> tuple[float, float]:
    """The x range of a figure over the grid values ``xs``: from the first
    to the last, so every figure against omega shows the same range."""
    lo, hi = float(np.nanmin(xs)), float(np.nanmax(xs))
    pad = 0.0 if hi > lo else 0.05 * abs(lo) or 0.5     # one value: a small range around it
    return lo - pad, hi + pad


def styled(fn):
    """Run a figure function inside the report style."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with mpl.rc_context(STYLE):
            return fn(*args, **kwargs)
    return wrapper


#: zlib level of the PNGs: 3 encodes an opaque report figure in about half
#: the time of zlib's default 6 and, with the alpha channel left out, in
#: fewer bytes than level 6 on RGBA.
PNG_COMPRESS_LEVEL = 3


def png(fig: Figure) -> bytes:
    """PNG bytes of ``fig`` (no software tag, so no URL hides in the image),
    from one draw of its Agg canvas (its constrained layout, if any, solved
    inside that draw; ``savefig`` would draw such a figure twice: once to
    solve the layout, once to paint). A figure drawn again keeps its canvas,
    so matplotlib's text extents, cached per renderer, are measured once.
    An opaque canvas is written as RGB (the alpha channel would say 255 at
    every pixel), at zlib level PNG_COMPRESS_LEVEL."""
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    opaque = bool((rgba[..., 3] == 255).all())
    buf = io.BytesIO()
    Image.fromarray(rgba[..., :3] if opaque else rgba).save(buf, format="png", compress_level=PNG_COMPRESS_LEVEL,
                                                            dpi=(fig.dpi, fig.dpi))
    return buf.getvalue()


def svg(fig: Figure) -> bytes:
    """SVG bytes of ``fig`` from one draw (its constrained layout solved
    inside it, as in :func:`png`): text as paths (no font needed to view
    it), rasterized artists embedded as images at the figure's DPI, no date
    and no URL in the metadata, so one figure gives one file."""
    buf = io.BytesIO()
    dpi = fig.dpi
    try:
        with mpl.rc_context({"svg.hashsalt": STYLE["svg.hashsalt"]}):
            FigureCanvasSVG(fig).print_svg(buf, metadata={"Creator": "bevel-taichi", "Date": None, "Format": None,
                                                          "Type": None})
    finally:
        fig.dpi = dpi           # the SVG canvas draws at 72 dpi and leaves the figure there
    return buf.getvalue()


def mark_links(fig: Figure, pad: float = 3.0) -> list[dict]:
    """Where the located points' numbers sit on a drawn ``fig`` (call after
    :func:`png` or :func:`svg`): per number on a MARK_STRIP axis, {"n",
    "left", "top", "width", "height"} in percent of the figure's width and
    height, the box grown by ``pad`` pixels at the figure's DPI, so the page
    can lay a link over each number; in the order of the numbers."""
    strips = [c for ax in fig.axes for c in ax.child_axes if c.get_gid() == MARK_STRIP]
    if not strips:
        return []
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    renderer = canvas.get_renderer()
    width, height = fig.bbox.width, fig.bbox.height
    links = []
    for strip in strips:
        for text in strip.get_xticklabels():
            label = text.get_text()
            parts = label.split(",")
            if not all(p.isdigit() for p in parts):
                continue
            box = text.get_window_extent(renderer)
            start = 0       # a grouped label "4,5": each number its share of the box, by characters
            for part in parts:
                x0 = box.x0 + box.width * start / len(label)
                w = box.width * len(part) / len(label)
                start += len(part) + 1
                links.append({"n": int(part),
                              "left": 100 * (x0 - pad) / width, "top": 100 * (1 - (box.y1 + pad) / height),
                              "width": 100 * (w + 2 * pad) / width,
                              "height": 100 * (box.height + 2 * pad) / height})
    return sorted(links, key=lambda link: link["n"])


def fitted_legend(fig: Figure, handles, loc: str, ncols: int):
    """A figure legend of ``handles`` at ``loc`` in as many columns as fit
    the figure's width (at most ``ncols``): a legend wider than its figure
    is clipped at the edge, so columns are taken away until it fits."""
    renderer = FigureCanvasAgg(fig).get_renderer()
    room = fig.bbox.width * 0.98
    for n in range(max(ncols, 1), 0, -1):
        legend = fig.legend(handles=handles, loc=loc, ncols=n)
        if n == 1 or legend.get_window_extent(renderer).width <= room:
            return legend
        legend.remove()


def directions(ds) -> list[tuple[str, dict]]:
    """(name, isel) of each continuation direction; one unnamed entry without one."""
    if "direction" not in ds.dims:
        return [("", {})]
    return [(str(d), {"direction": i}) for i, d in enumerate(ds["direction"].values)]


def new_figure(rows: int, cols: int = 1, height: float = 2.4, ratios=None, sharey=False) -> tuple:
    fig = Figure(figsize=(WIDTH, 0.7 + rows * height), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, sharey=sharey, squeeze=False,
                        gridspec_kw={"height_ratios": ratios} if ratios else None)
    return fig, axes


def motion_group(cls) -> str:
    """The palette group of a motion class: P1 .. P8 (each its own), P9+
    (every longer period), QP, CH, UN; DIV, FAIL and an empty label (a
    failed point) are DIV/FAIL; any other label counts as unresolved."""
    cls = str(cls)
    n = period_of(cls)
    if n >= 1:
        return f"P{n}" if n <= MAX_COLOURED_PERIOD else f"P{MAX_COLOURED_PERIOD + 1}+"
    if cls in ("QP", "CH", "UN"):
        return cls
    return "DIV/FAIL" if cls in ("DIV", "FAIL", "") else "UN"


def motion_groups(classes) -> dict[str, tuple[str, list[str]]]:
    """The palette groups present among ``classes``: {group: (colour, the
    classes in it, sorted)}, in legend order (:data:`MOTION_PALETTE`)."""
    members: dict[str, set] = {}
    values = classes if isinstance(classes, (set, frozenset, list, tuple)) else np.asarray(classes).ravel()
    for c in {str(c) for c in values}:
        members.setdefault(motion_group(c), set()).add(c)
    return {g: (colour, sorted(members[g], key=lambda c: (period_of(c), c)))
            for g, colour in MOTION_PALETTE.items() if g in members}


def group_label(group: str, classes: list[str]) -> str:
    """Legend text of a palette group: ``P9+ (P14, P16)`` names the periods it holds."""
    return f"{group} ({', '.join(classes)})" if group.endswith("+") or group == "DIV/FAIL" else group


def motion_handles(classes) -> list[Patch]:
    """Legend patches of the palette groups present among ``classes``."""
    return [Patch(color=colour, label=group_label(g, members))
            for g, (colour, members) in motion_groups(classes).items()]


def _motion_map(ax, xs, ys, classes) -> list[Patch]:
    groups = motion_groups(classes)
    index_of = {g: i for i, g in enumerate(groups)}
    index = np.vectorize(lambda c: index_of[motion_group(c)])(classes)
    norm = BoundaryNorm(np.arange(len(groups) + 1) - 0.5, len(groups))
    ax.pcolormesh(xs, ys, index.T, cmap=ListedColormap([c for c, _ in groups.values()]), norm=norm,
                  shading="nearest", rasterized=True)
    return motion_handles(classes)


@styled
def parameter_maps(ds, x: str, y: str, fixed: dict, title: str) -> Figure:
    """Two-parameter maps over (``x``, ``y``) with the other axes at ``fixed``
    (isel): motion class and lle when the results hold them, else the
    peak-to-peak x_n; one row per continuation direction."""
    sub = ds.isel(fixed)
    panels = [v for v in ("motion", "lle") if v in ds] or ["x_n_pp"]
    dirs = directions(ds)
    fig, axes = new_figure(len(dirs), len(panels), height=2.8, sharey=True)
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


def _physical_scale(ax, to_physical, per_unit: float, unit: str) -> None:
    """A right-hand axis on ``ax`` reading its dimensionless values in
    ``unit`` (``to_physical``: the conversion of :class:`Units`, ``per_unit``
    its factor, for the inverse)."""
    side = ax.secondary_yaxis("right", functions=(to_physical, lambda v: np.asarray(v, float) / per_unit))
    side.set_ylabel(unit, fontsize=8)
    side.tick_params(labelsize=7.5)


@styled
def amplitudes(ds, x: str, lines: list[Line], f_g: list[float], units=None) -> Figure:
    """RMS (solid) and peak (dashed) of x_n and F against ``x``, one colour per
    line, and the dynamic load factor max(F)/f_g (``f_g`` per line; the row
    is left out when any f_g is 0); one column per continuation direction.
    With ``units`` (:class:`bevel_taichi.model.Units`): x_n also in µm and F
    in N on the right, and a pinion-speed axis under the omega one."""
    with_dlf = all(g != 0 for g in f_g)
    dirs = directions(ds)
    rows = [("x_n_rms", "x_n_max", SYMBOLS["x_n"]), ("F_rms", "F_max", SYMBOLS["F"])]
    fig, axes = new_figure(len(rows) + with_dlf, len(dirs), height=2.0, sharey="row")
    xs = ds[x].values
    axes[0, 0].set_xlim(span(xs))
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
        speed_axis(axes[-1, c], units if x == "omega" else None)
    for r, (_, _, sym) in enumerate(rows):
        axes[r, 0].set_ylabel(f"{sym}: RMS, peak")
    if units is not None:
        _physical_scale(axes[0, -1], units.micrometres, units.b_c * 1e6, "µm")
        _physical_scale(axes[1, -1], units.newtons, units.force_scale, "N")
    if with_dlf:
        axes[-1, 0].set_ylabel(f"max {SYMBOLS['F']} / {SYMBOLS['f_g']}")
    handles = [Line2D([], [], color="#1a1a1a", label="RMS"),
               Line2D([], [], color="#1a1a1a", ls="--", lw=0.8, label="peak")]
    handles += [Line2D([], [], color=OKABE_ITO[i % len(OKABE_ITO)], label=line.label)
                for i, line in enumerate(lines) if line.label]
    fitted_legend(fig, handles, "outside upper right", min(len(handles), 6))
    return fig


#: Room around a trajectory's data in its panels, as a share of the data's range.
DATA_PAD = 0.06


def padded(*arrays) -> tuple[float, float]:
    """Axis limits around the finite values of ``arrays`` (DATA_PAD of their
    range each side; a small range around a single value): a panel scales to
    its data, so a small orbit fills it."""
    values = np.concatenate([np.ravel(np.asarray(a, float)) for a in arrays])
    values = values[np.isfinite(values)]
    if values.size == 0:
        return -1.0, 1.0
    lo, hi = float(values.min()), float(values.max())
    pad = DATA_PAD * (hi - lo) or 0.05 * max(abs(lo), 1e-9)
    return lo - pad, hi + pad


def _backlash_lines(ax, b: float) -> list:
    """The backlash edges x_n = ±b where they fall inside the panel's x
    range; the edges outside are named at the side they lie beyond. Returns
    the artists drawn (a redraw of the panel removes them)."""
    lo, hi = ax.get_xlim()
    beyond: dict[bool, list[str]] = {True: [], False: []}      # left of the panel?
    artists = []
    for edge, sign in ((-b, "−"), (b, "+")):
        if lo <= edge <= hi:
            artists.append(ax.axvline(edge, color=OKABE_ITO[7], ls=":", lw=0.8))
            artists.append(ax.annotate(f"{sign}{SYMBOLS['b']}", (edge, 1.0), xycoords=("data", "axes fraction"),
                                       xytext=(2, -2), textcoords="offset points", ha="left", va="top", fontsize=7))
        else:
            beyond[edge < lo].append(f"{sign}{SYMBOLS['b']} = {sign}{b:g}")
    for left, names in beyond.items():
        if names:
            artists.append(ax.annotate(("← " if left else "") + ", ".join(names) + ("" if left else " →"),
                                       (0.0 if left else 1.0, 1.0), xycoords="axes fraction",
                                       xytext=(3 if left else -3, -2), textcoords="offset points",
                                       ha="left" if left else "right", va="top", fontsize=7, color="#555555"))
    return artists


def point(data: dict, title: str, b: float | None = None) -> Figure:
    """One trajectory in a 2x2 grid: time history (x_n, and F on a second
    axis when given), phase portrait (x_n, dx_n/dt) with the backlash lines
    x_n = ±b when ``b`` is given (both scaled to the orbit; an edge outside
    it named at the side), Poincaré map and the amplitude spectrum of
    x_n against frequency in multiples of the mesh frequency (orders).
    ``data`` as prepared by render.point_data."""
    return PointFigure("F" in data).show(data, title, b)


class PointFigure:
    """The trajectory figure of :func:`point`, kept to draw the next
    trajectory on: the report's trajectories share one shape, so their axes,
    ticks and texts are made once (most of a figure's drawing time is
    making its ticks at the first draw) and :meth:`show` only sets the new
    data, limits, backlash lines and title. A trajectory shown on a kept
    figure is the picture a new figure gives, pixel for pixel
    (tests/report/test_point_figure.py)."""

    @styled
    def __init__(self, force: bool):
        self.force = force
        self.fig = fig = Figure(figsize=(WIDTH, 5.6))
        with mpl.rc_context({"axes.titley": 1.0}):   # titles at a fixed height: no top ticks to clear
            (th, ph), (pm, sp) = fig.subplots(2, 2, gridspec_kw=POINT_MARGINS)
        pm.sharex(ph)   # the section's points lie on the orbit: same scales, orbit shown faintly
        pm.sharey(ph)
        self.axes = th, ph, pm, sp
        xn, vn = SYMBOLS["x_n"], SYMBOLS["v_n"]
        self.history, = th.plot([], [], color=OKABE_ITO[0], lw=0.8)
        th.set(xlabel=label("t", " (dimensionless time)"), ylabel=xn, title="time history")
        th.yaxis.label.set_color(OKABE_ITO[0])
        self.twin = self.force_line = None
        if force:
            self.twin = tf = th.twinx()
            self.force_line, = tf.plot([], [], color=OKABE_ITO[1], lw=0.6, alpha=0.8)
            tf.set_ylabel(SYMBOLS["F"], color=OKABE_ITO[1])
            tf.grid(False)
            tf.spines["right"].set_visible(True)
        self.phase, = ph.plot([], [], color=OKABE_ITO[0], lw=0.5)
        ph.set(xlabel=xn, ylabel=vn, title="phase portrait")
        self.orbit, = pm.plot([], [], color="#cccccc", lw=0.4)
        self.section, = pm.plot([], [], ls="none", marker="o", ms=3, color=OKABE_ITO[1], rasterized=True)
        pm.set(xlabel=xn, ylabel=vn, title="Poincaré map (t = kT)")
        self.spectrum, = sp.semilogy([], [], color=OKABE_ITO[2], lw=0.8)
        sp.yaxis.set_major_formatter(LogFormatter(labelOnlyBase=True))   # "1e-05": plain text, no mathtext
        sp.set(xlabel="order: frequency / mesh frequency ω/2π", ylabel=f"|{xn}| amplitude",
               title="amplitude spectrum")
        self.edges: list = []

    @styled
    def show(self, data: dict, title: str, b: float | None = None) -> Figure:
        """The figure showing ``data`` (as :func:`point`), on this figure."""
        if ("F" in data) != self.force:
            raise ValueError("a trajectory with a force history on a figure without its axis, or the reverse")
        th, ph, pm, sp = self.axes
        self.history.set_data(data["t"], data["x_n"])
        _rescale(th)
        if self.force:
            self.force_line.set_data(data["t"], data["F"])
            _rescale(self.twin)
        self.phase.set_data(data["x_n"], data["v_n"])
        ph.set(xlim=padded(data["x_n"], data["poincare_x_n"]), ylim=padded(data["v_n"], data["poincare_v_n"]))
        for artist in self.edges:
            artist.remove()
        self.edges = _backlash_lines(ph, b) if b is not None else []
        self.orbit.set_data(data["x_n"], data["v_n"])
        self.section.set_data(data["poincare_x_n"], data["poincare_v_n"])
        self.spectrum.set_data(data["order"], data["amplitude"])
        sp.set_autoscaley_on(True)
        _rescale(sp)
        sp.set_xlim(0, min(8.0, data["order"][-1]))
        top = float(np.nanmax(data["amplitude"][1:])) if data["amplitude"].size > 1 else 1.0
        if top > 0:
            sp.set_ylim(top * 1e-6, top * 2.0)   # six decades: harmonics show, leakage floor does not
        self.fig.suptitle(title, x=0.01, ha="left", fontweight="bold")
        return self.fig


def _rescale(ax) -> None:
    """``ax``'s limits from its data again, as a new plot would set them."""
    ax.relim()
    ax.autoscale_view()
