"""The report's bifurcation diagram: one figure, one block of panels per line.

Each block, on one shared x axis:

- the Poincaré samples of one variable, coloured by motion class with the
  palette of every figure (:data:`.figures.MOTION_PALETTE`); a continuation
  run both ways overlays up (filled) and down (rings); chaotic bands
  (summary ``chaotic_bands``, periodic windows left clear) are shaded and
  hysteresis intervals (summary ``hysteresis``) hatched; each located point
  (summary ``bifurcations``) is a small symbol of its kind on the top axis,
  with its number above it (the page lays a link to the table's row over
  each number, see :func:`.figures.mark_links`);
- a thin band of the impact regime (results ``impact``), one row per direction;
- the largest Lyapunov exponent λ₁ with its uncertainty lle ± 2 se (``lle``,
  ``lle_se``) when the results hold it;
- the 0-1 test's K (``k01``) where it was computed (it is NaN elsewhere).

Like :mod:`.figures`, nothing here reads files or judges the dynamics: the
figure draws what the results and the summary hold.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.transforms import offset_copy

from ..model import SYMBOLS
from . import figures
from .figures import (BAND_ALPHA, BAND_COLOUR, DEFAULT_KIND_MARKER, DIRECTION_STYLES, DIVERGED_COLOUR,
                      HYSTERESIS_COLOUR, HYSTERESIS_HATCH, IMPACT_PALETTE, KIND_MARKERS,
                      LABEL_GAP, MARK_LABEL_SIZE, MARK_STRIP, MOTION_PALETTE, OUTLIER_SPREADS, Line)

__all__ = ["ENVELOPE_COLOUR", "HEIGHTS", "IMPACT_LEGEND", "INK", "LEADER", "MARK_SIZE", "UNDECIDED_ALPHA",
           "band_spans", "bifurcation", "spread", "strips"]

#: Height of each panel of a line's block, in inches, and of the empty row
#: between two blocks (so a line's title sits with its own panels).
HEIGHTS = {"samples": 2.5, "impact": 0.22, "lle": 0.95, "k01": 0.62, "gap": 0.3}
#: Colour of the clouds when the results hold no motion classes, and of the strips' curves.
INK = "#1a1a1a"
#: Colour of the window's peak and trough lines over the samples.
ENVELOPE_COLOUR = "#6e6e6e"
MARK_SIZE = 5.5
#: Height, in points, of the leader line from a located point's omega on the
#: axis up to its symbol.
LEADER = 5.0
#: Unresolved samples are drawn this faint (and in light grey), so the decided classes beside them lead the eye.
UNDECIDED_ALPHA = 0.5
#: Legend text of the impact band's regimes ("impacts: ..." tells them from the motion greys).
IMPACT_LEGEND = {"no_impact": "none", "single_sided": "single-sided", "double_sided": "double-sided"}


def strips(ds) -> list[str]:
    """The panels under each line's samples that ``ds`` has data for."""
    out = ["impact"] if "impact" in ds else []
    if "lle" in ds:
        out.append("lle")
    if "k01" in ds and np.isfinite(np.asarray(ds["k01"].values, float)).any():
        out.append("k01")
    return out


def _edges(xs: np.ndarray) -> np.ndarray:
    """Cell edges around the points ``xs`` (midpoints, ends mirrored)."""
    if xs.size == 1:
        return np.array([xs[0] - 0.5, xs[0] + 0.5])
    mid = 0.5 * (xs[1:] + xs[:-1])
    return np.concatenate([[2 * xs[0] - mid[0]], mid, [2 * xs[-1] - mid[-1]]])


def band_spans(band: dict) -> list[tuple[float, float]]:
    """The chaotic stretches of a band: [omega_start, omega_end] less its
    periodic windows."""
    spans, lo = [], band.get("omega_start")
    hi = band.get("omega_end")
    if lo is None or hi is None:
        return []
    for w in sorted(band.get("windows") or [], key=lambda w: w["omega_lo"]):
        if lo < w["omega_lo"] < hi:
            spans.append((lo, w["omega_lo"]))
        lo = max(lo, w["omega_hi"])
    if lo < hi:
        spans.append((lo, hi))
    return spans


def _shade(ax, line: Line, legend: dict) -> None:
    """Chaotic bands and hysteresis intervals of ``line`` behind the data."""
    for band in line.bands:
        for lo, hi in band_spans(band):
            ax.axvspan(lo, hi, color=BAND_COLOUR, alpha=BAND_ALPHA, lw=0, zorder=0)
            legend.setdefault("band", Patch(color=BAND_COLOUR, alpha=2 * BAND_ALPHA, label="chaotic band"))
    for h in line.hysteresis:
        ax.axvspan(h["omega_lo"], h["omega_hi"], facecolor="none", edgecolor=HYSTERESIS_COLOUR,
                   hatch=HYSTERESIS_HATCH, lw=0, zorder=0)
        legend.setdefault("hysteresis", Patch(facecolor="none", edgecolor=HYSTERESIS_COLOUR,
                                              hatch=HYSTERESIS_HATCH, label="hysteresis (up and down differ)"))


def _cloud(ax, xs, y, classes, name: str, size: float) -> None:
    """Samples ``y`` (rows: xs) coloured by the palette group of ``classes``
    (None: one colour); rings for a down sweep."""
    groups = np.array([figures.motion_group(c) for c in classes]) if classes is not None else None
    filled = DIRECTION_STYLES[name]["filled"]
    for group, colour in (MOTION_PALETTE.items() if groups is not None else [(None, INK)]):
        rows = groups == group if groups is not None else np.ones(xs.size, bool)
        if not rows.any():
            continue
        yy = y[rows]
        xx = np.broadcast_to(xs[rows, None], yy.shape)
        style = ({"ms": size, "mfc": colour, "mec": colour, "mew": 0} if filled
                 else {"ms": max(2.4, 1.6 * size), "mfc": "none", "mec": colour, "mew": 0.6})
        ax.plot(xx.ravel(), yy.ravel(), ls="none", marker="o", alpha=UNDECIDED_ALPHA if group == "UN" else 0.85,
                rasterized=True, **style)


def _mark_diverged(ax, xs, diverged) -> bool:
    hit = np.asarray(diverged, bool)
    if hit.any():
        ax.plot(xs[hit], np.full(hit.sum(), 0.03), ls="none", marker="x", ms=4, mew=1,
                color=DIVERGED_COLOUR, transform=ax.get_xaxis_transform(), clip_on=False)
    return bool(hit.any())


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


def _envelope(ax, xs, sub, var: str, dirs, legend: dict) -> list[np.ndarray]:
    """The largest and smallest ``var`` over each point's recorded window
    (results ``<var>_max``, ``<var>_min``) as thin lines beside the
    Poincaré samples, solid up and dashed down: a jump onto a larger orbit
    widens them even where the samples fall. Returns their values (rows:
    xs), for the panel's range."""
    if f"{var}_max" not in sub or f"{var}_min" not in sub:
        return []
    out = []
    for name, sel in dirs:
        for end in ("max", "min"):
            y = np.asarray(sub[f"{var}_{end}"].isel(sel).values, float)
            ax.plot(xs, y, color=ENVELOPE_COLOUR, lw=0.8, ls=DIRECTION_STYLES[name]["ls"], zorder=1)
            out.append(y[:, None])
    legend.setdefault("envelope", Line2D([], [], color=ENVELOPE_COLOUR, lw=0.8,
                                         label=f"{SYMBOLS.get(var, var)} peak and trough over the window"))
    return out


def _kind_style(m: dict) -> dict:
    filled = DIRECTION_STYLES.get(m.get("direction") or "", DIRECTION_STYLES[""])["filled"]
    return {"marker": KIND_MARKERS.get(m.get("kind"), DEFAULT_KIND_MARKER), "ms": MARK_SIZE,
            "mfc": INK if filled else "white", "mec": INK, "mew": 0.8, "ls": "none"}


def spread(xs, gap: float, lo: float, hi: float) -> list[float]:
    """Places for labels belonging at the sorted positions ``xs``: at least
    ``gap`` apart (less only when [lo, hi] cannot hold them so), each group
    that would crowd centred on its members' mean, all inside [lo, hi]
    (1-D label placement: merge crowding clusters, then clamp)."""
    if not xs:
        return []
    gap = min(gap, (hi - lo) / max(len(xs) - 1, 1))
    clusters: list[list[float]] = []          # [sum of members, count]
    for x in xs:
        clusters.append([x, 1])
        while len(clusters) > 1:
            (s1, n1), (s2, n2) = clusters[-2], clusters[-1]
            end1 = s1 / n1 + (n1 - 1) * gap / 2
            if s2 / n2 - (n2 - 1) * gap / 2 - end1 >= gap:
                break
            clusters[-2:] = [[s1 + s2, n1 + n2]]
    places = [s / n + (k - (n - 1) / 2) * gap for s, n in clusters for k in range(int(n))]
    for i in range(len(places)):               # clamp into [lo, hi], keeping the gaps
        places[i] = max(places[i], lo, places[i - 1] + gap if i else lo)
    for i in reversed(range(len(places))):
        places[i] = min(places[i], hi, places[i + 1] - gap if i + 1 < len(places) else hi)
    return places


def _marks(ax, marks, xs, legend: dict) -> bool:
    """Each located point as a symbol of its kind above the panel with its
    number (as in the table) over it, as a tick label of a secondary x axis
    (MARK_STRIP); close points are spread apart (:func:`spread`) and a
    leader line ties each symbol to its omega on the axis, so every number
    is shown and none overlaps. Returns whether there were any."""
    marks = sorted(marks, key=lambda m: m["omega"])
    if not marks:
        return False
    lo, hi = ax.get_xlim()
    places = spread([m["omega"] for m in marks], LABEL_GAP * (hi - lo), lo, hi)
    base = ax.get_xaxis_transform()
    lifted = offset_copy(base, fig=ax.figure, y=LEADER + MARK_SIZE / 2, units="points")
    foot = offset_copy(base, fig=ax.figure, y=LEADER, units="points")
    for m, at in zip(marks, places):
        style = _kind_style(m)
        ax.plot([at], [1.0], transform=lifted, clip_on=False, zorder=6, **style)
        ax.annotate("", xy=(m["omega"], 1.0), xycoords=base, xytext=(at, 1.0), textcoords=foot,
                    annotation_clip=False, arrowprops={"arrowstyle": "-", "lw": 0.6, "color": INK,
                                                       "shrinkA": 0, "shrinkB": 0})
        kind = m.get("kind") or "located point"
        legend.setdefault(f"kind:{kind}", Line2D([], [], **{**style, "mfc": INK}, label=kind.replace("_", " ")))
    strip = ax.secondary_xaxis("top")
    strip.set_gid(MARK_STRIP)
    strip.set_xticks(places, [str(m["n"]) for m in marks])
    strip.tick_params(axis="x", length=0, pad=LEADER + MARK_SIZE + 1, labelsize=MARK_LABEL_SIZE)
    return True


def _impact_strip(ax, xs, sub, dirs) -> set[str]:
    """The impact regime per point, one row per direction; the regimes seen."""
    codes = list(IMPACT_PALETTE)
    rows = [sub["impact"].isel(sel).values.astype(str) for _, sel in dirs]
    index = np.ma.masked_less([[codes.index(v) if v in codes else -1 for v in row] for row in rows], 0)
    cmap = ListedColormap(list(IMPACT_PALETTE.values()))
    ax.pcolormesh(_edges(xs), np.arange(len(rows) + 1) - 0.5, index, cmap=cmap, rasterized=True,
                  norm=BoundaryNorm(np.arange(len(codes) + 1) - 0.5, len(codes)))
    ax.grid(False)
    ax.set_yticks(range(len(rows)), [name for name, _ in dirs] if len(rows) > 1 else [""] * len(rows))
    ax.tick_params(axis="y", length=0, labelsize=6)
    ax.set_ylabel("impacts", rotation=0, ha="right", va="center", fontsize=7)
    ax.invert_yaxis()
    return {v for row in rows for v in row if v in codes}


def _lle_strip(ax, xs, sub, dirs) -> None:
    """λ₁ per direction (solid up, dashed down) and its band lle ± 2 se."""
    spans = []
    for name, sel in dirs:
        lle = np.asarray(sub["lle"].isel(sel).values, float)
        se = np.asarray(sub["lle_se"].isel(sel).values, float) if "lle_se" in sub else np.zeros_like(lle)
        ax.fill_between(xs, lle - 2 * se, lle + 2 * se, color=INK, alpha=0.18 if name != "down" else 0.10, lw=0)
        ax.plot(xs, lle, color=INK, ls=DIRECTION_STYLES[name]["ls"], lw=0.8)
        spans += [lle - 2 * se, lle + 2 * se]
    ax.axhline(0.0, color="#666666", lw=0.6)
    _robust_ylim(ax, xs, np.stack(spans, axis=1))
    ax.set_ylabel("λ₁ ± 2 se" if "lle_se" in sub else "λ₁")


def _k01_strip(ax, xs, sub, dirs) -> None:
    """K of the 0-1 test (0 regular, 1 chaotic) where it was computed."""
    for name, sel in dirs:
        k = np.asarray(sub["k01"].isel(sel).values, float)
        filled = DIRECTION_STYLES[name]["filled"]
        ax.plot(xs, k, ls="none", marker="o", ms=2.2, mfc=INK if filled else "none", mec=INK, mew=0.5)
    ax.set_ylim(-0.1, 1.1)
    ax.set_yticks([0, 0.5, 1])
    ax.set_ylabel("K (0-1)")


def _block(axes: dict, ds, var: str, x: str, line: Line, legend: dict, classes: set) -> None:
    """The panels of one line (``axes``: panel name -> Axes)."""
    xs, sub, dirs = ds[x].values, ds.isel(line.isel), figures.directions(ds)
    size = float(np.clip(300.0 / xs.size, 1.0, 3.0))   # thin markers for dense sweeps
    ax, clouds = axes["samples"], []
    for name, sel in dirs:
        y = sub[f"poincare_{var}"].isel(sel).transpose(x, "sample").values
        motion = sub["motion"].isel(sel).values.astype(str) if "motion" in sub else None
        classes.update(motion if motion is not None else ())
        _cloud(ax, xs, y, motion, name, size)
        clouds.append(y)
        if name:
            style = DIRECTION_STYLES[name]
            legend.setdefault(f"dir:{name}", Line2D([], [], ls="none", marker="o", ms=4, mec="#555555",
                                                    mfc="#555555" if style["filled"] else "none",
                                                    label=f"{name} sweep"))
        if _mark_diverged(ax, xs, sub["failed"].isel(sel).values):
            legend["failed"] = Line2D([], [], ls="none", marker="x", color=DIVERGED_COLOUR, label="failed")
    clouds += _envelope(ax, xs, sub, var, dirs, legend)
    if _robust_ylim(ax, xs, np.concatenate(clouds, axis=1)):
        legend["clipped"] = Line2D([], [], ls="none", marker="^", ms=4, color="#666666",
                                   label="samples beyond the range shown")
    for name in ("samples", "lle", "k01"):
        if name in axes:
            _shade(axes[name], line, legend)
    marked = _marks(ax, line.marks, xs, legend)
    ax.set_ylabel(f"{SYMBOLS.get(var, var)}(kT)")
    if line.label:
        ax.set_title(line.label, loc="left", fontweight="bold",
                     pad=6 + marked * (MARK_LABEL_SIZE + 2 + LEADER + MARK_SIZE))
    if "impact" in axes:
        for regime in sorted(_impact_strip(axes["impact"], xs, sub, dirs), key=list(IMPACT_PALETTE).index):
            legend.setdefault(f"impact:{regime}", Patch(facecolor=IMPACT_PALETTE[regime], edgecolor="#777777",
                                                        lw=0.5, label=f"impacts: {IMPACT_LEGEND[regime]}"))
    if "lle" in axes:
        _lle_strip(axes["lle"], xs, sub, dirs)
    if "k01" in axes:
        _k01_strip(axes["k01"], xs, sub, dirs)


def _legend_order(legend: dict, classes: set) -> list:
    """Motion groups first (palette order), then directions, impact regimes,
    shadings, point kinds, then the rest."""
    order = ("dir:", "envelope", "impact:", "band", "hysteresis", "kind:")
    rank = lambda key: next((i for i, p in enumerate(order) if key.startswith(p)), len(order))  # noqa: E731
    return figures.motion_handles(classes) + [legend[k] for k in sorted(legend, key=rank)]


@figures.styled
def bifurcation(ds, var: str, x: str, lines: list[Line], units=None) -> Figure:
    """The bifurcation diagram of ``var`` against ``x`` (module docs), one
    block of panels per line in ``lines``; under the last panel a second
    axis in pinion rpm when ``units`` (:class:`bevel_taichi.model.Units`)
    is given and ``x`` is omega."""
    names = ["samples"] + strips(ds)
    rows = [n for i in range(len(lines)) for n in (["gap"] if i else []) + names]
    heights = [HEIGHTS[n] for n in rows]
    fig = Figure(figsize=(figures.WIDTH, 0.9 + sum(heights) + 0.25 * len(lines)), layout="constrained")
    axes = fig.subplots(len(heights), 1, sharex=True, squeeze=False, gridspec_kw={"height_ratios": heights})[:, 0]
    axes[0].set_xlim(figures.span(ds[x].values))
    for ax in (ax for ax, n in zip(axes, rows) if n == "gap"):
        ax.set_axis_off()
    panels = [ax for ax, n in zip(axes, rows) if n != "gap"]
    legend, classes = {}, set()
    for i, line in enumerate(lines):
        block = dict(zip(names, panels[i * len(names):(i + 1) * len(names)]))
        _block(block, ds, var, x, line, legend, classes)
    axes[-1].set_xlabel(figures.label(x))
    figures.speed_axis(axes[-1], units if x == "omega" else None)
    handles = _legend_order(legend, classes)
    if handles:
        figures.fitted_legend(fig, handles, "outside upper center", min(len(handles), 7))
    return fig
