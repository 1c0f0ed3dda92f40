"""Render ``OUT/report.html`` from ``OUT/results.zarr`` and ``OUT/summary.json``.

:func:`render_report` reads the stored results (it never simulates), builds
one context dict, renders ``report.html.j2`` with the one Jinja environment
(:func:`~.environment.environment`: autoescape on, every filter registered there)
and writes a self-contained page: figures embedded as base64 PNG, CSS inline,
equations as MathML, no external fetches; a summary box at the top and a
table of contents built from the sections present (:func:`with_contents`).
Each figure is also written to ``OUT/figures/`` for slides and papers, in
the one format it is drawn in (:class:`FigureSet`): ``<name>.svg`` for the
line plots, ``<name>.png`` for the others.

The report shows what the results contain. Optional inputs, used when present:

- results variables ``lle`` (largest Lyapunov exponent, dims as ``failed``)
  with ``lle_se`` (its standard error), ``motion`` (class labels "P1", "P2",
  ..., "QP", "CH", "UN", "DIV"), ``impact`` (no_impact, single_sided,
  double_sided) and ``k01`` (the 0-1 test's K, NaN where not computed);
- summary keys ``bifurcations`` (list of {kind, omega, omega_lo, omega_hi,
  from, to, direction, <other axis>: value}), ``chaotic_bands`` (list of
  {kind: chaotic_band, omega_start, omega_end, windows, <line keys>}),
  ``hysteresis`` (list of {<line keys>, omega_lo, omega_hi, jump_up,
  jump_down}), ``multistable`` (list of {<line keys>, intervals: [[lo, hi],
  ...]}), ``expect`` (list of {kind,
  omega_expected, omega_measured, difference, status, <line keys>}),
  ``spectra`` (list of {<parameter>: value, ..., exponents: [14 floats],
  kaplan_yorke, motion, lle}: the spectrum over spectrum_periods, the motion
  class and the largest exponent ``lle`` over the recorded window),
  ``created`` (ISO date of the run; else summary.json's modification time);
- ``OUT/check.json`` from ``bevel-taichi check`` ({study, spec_hash,
  reference, passed, rows: [{kind, line: {...}, expected, measured,
  difference, tolerance, status}]}): the "Regression check" section;
- stored trajectories: the entries of summary ``points`` (list of
  {"omega": w, "data": "points/....npz", <other parameter>: value, ...}) and
  every ``OUT/point_*.json`` that ``bevel-taichi point`` writes
  ({"parameters": {...}, "data": "point_....npz", "motion", "lle",
  "kaplan_yorke", ...}); ``data`` is relative to OUT. The npz holds

  ==========================  ===================================================
  ``t``                       (n,) dimensionless time over whole periods (required)
  ``x_n``, ``v_n``            (n,) mesh deflection and its rate dx_n/dt (required)
  ``F``                       (n,) dynamic mesh force (optional, time history)
  ``poincare_x_n``,           (m,) stroboscopic samples at t = kT (optional; else
  ``poincare_v_n``            x_n, v_n interpolated at ``poincare_t``, else at the
                              multiples of T = 2π/ω inside ``t``)
  ``poincare_t``              (m,) sample times (optional, see above)
  ``freq``, ``amplitude``     single-sided amplitude spectrum of x_n, frequency
                              in multiples of the mesh frequency ω/2π, Hann
                              window (optional; else computed here the same
                              way, by bevel_taichi.analysis.spectra.amplitude_spectrum)
  ==========================  ===================================================
"""

from __future__ import annotations

import contextlib
import functools
import gc
import itertools
import json
import os
import re
from pathlib import Path

import numpy as np

from .. import outdir, store
from ..errors import InputError, RunError
from ..files import write_atomic
from ..model import PARAM_NAMES, SYMBOLS, PhysicalData, units as physical_units
from ..analysis.spectra import amplitude_spectrum
from ..spec import load_study
from . import attractors, branches, diagram, drawing, figures, hazards, impacts, key, spectrum, tables
from . import points as point_tables
from .environment import MAP_THRESHOLD, TEMPLATE, environment, num

__all__ = ["CONTENTS_SLOT", "FIGURES", "MAX_MAPS", "MAX_STACKED", "MAX_STACKED_WITH_MAPS", "REPORT", "FigureSet",
           "context", "draw_share", "figure_paths", "frozen_heap", "numbered", "point_data", "render_report",
           "with_contents", "write_figures", "write_page"]

REPORT = "report.html"
FIGURES = "figures"
#: At most this many lines are stacked in one diagram; more are thinned
#: evenly, to MAX_STACKED_WITH_MAPS when two-parameter maps give the overview.
MAX_STACKED = 6
MAX_STACKED_WITH_MAPS = 3
#: Two-parameter maps (drawn when the densest other axis has more than
#: MAP_THRESHOLD values): at most this many.
MAX_MAPS = 4
#: Scalars of a stored trajectory named in its figure caption.
_POINT_FACTS = (("motion", "motion {}"), ("lle", "λ₁ = {}"), ("kaplan_yorke", "D_KY = {}"))


# --- context ------------------------------------------------------------------

def _on_line(entry: dict, values: dict) -> bool:
    """Whether a summary entry names the line of ``values`` (other-axis values)."""
    return all(np.isclose(entry[a], v) for a, v in values.items() if a in entry)


def _lines(ds, x: str, axes: list[str], summary: dict) -> list[figures.Line]:
    """Every combination of the axes other than ``x``, each with its located
    points (numbered as in the table), chaotic bands and hysteresis intervals
    when ``x`` is omega (what the summary locates along)."""
    others = [a for a in axes if a != x]
    along = x == "omega"
    marks = numbered(summary) if along else []
    bands = tables.chaotic_band_entries(summary) if along else []
    loops = [h for h in summary.get("hysteresis") or [] if along and isinstance(h, dict)]
    out = []
    for index in itertools.product(*(range(ds.sizes[a]) for a in others)):
        values = {a: float(ds[a].values[i]) for a, i in zip(others, index)}
        out.append(figures.Line(tables.values_label(values), dict(zip(others, index)), values,
                                tuple(m for m in marks if m.get("omega") is not None and _on_line(m, values)),
                                tuple(b for b in bands if _on_line(b, values)),
                                tuple(h for h in loops if _on_line(h, values))))
    return out


def numbered(summary: dict) -> list[dict]:
    """Summary ``bifurcations``, each with its number ``n`` (1, 2, ...) as
    the table and the diagrams show it."""
    return [{**m, "n": i + 1} for i, m in enumerate(summary.get("bifurcations") or [])]


def _thin(items: list, k: int) -> list:
    if len(items) <= k:
        return items
    return [items[i] for i in np.unique(np.linspace(0, len(items) - 1, k).round().astype(int))]


def point_data(arrays, omega: float) -> dict:
    """Arrays of one stored trajectory (npz keys in the module docstring),
    completed with its Poincaré samples and, when it has none, the amplitude
    spectrum of x_n by :func:`bevel_taichi.analysis.spectra.amplitude_spectrum` (Hann
    window, frequency in multiples of the mesh frequency ω/2π), the
    convention ``bevel-taichi point`` stores."""
    t = np.asarray(arrays["t"], float)
    out = {k: np.asarray(arrays[k], float) for k in ("t", "x_n", "v_n", "F") if k in arrays}
    if "poincare_x_n" in arrays and "poincare_v_n" in arrays:
        out["poincare_x_n"] = np.asarray(arrays["poincare_x_n"])
        out["poincare_v_n"] = np.asarray(arrays["poincare_v_n"])
    else:
        period = 2 * np.pi / omega
        pt = (np.asarray(arrays["poincare_t"], float) if "poincare_t" in arrays
              else period * np.arange(np.ceil(t[0] / period - 1e-9), np.floor(t[-1] / period + 1e-9) + 1))
        out["poincare_x_n"], out["poincare_v_n"] = np.interp(pt, t, out["x_n"]), np.interp(pt, t, out["v_n"])
    if "freq" in arrays and "amplitude" in arrays:
        out["order"], out["amplitude"] = np.asarray(arrays["freq"], float), np.asarray(arrays["amplitude"], float)
        return out
    uniform = np.linspace(t[0], t[-1], t.size)
    x = np.interp(uniform, t, out["x_n"])
    out["order"], out["amplitude"] = amplitude_spectrum(x, uniform[1] - uniform[0], omega)
    return out


def _point_entries(out: Path, summary: dict) -> list[dict]:
    """Stored trajectories: summary ``points``, then OUT/point_*.json not listed there."""
    entries = list(summary.get("points") or [])
    listed = {e.get("data") for e in entries}
    for path in sorted(out.glob("point_*.json")):
        try:
            body = json.loads(path.read_text())
        except (OSError, ValueError):
            continue                      # not a point summary: not ours to show
        if isinstance(body, dict) and body.get("data") and body["data"] not in listed:
            entries.append({**body.get("parameters", {}), **body})
    return entries


class FigureSet:
    """Figures of one render: the bytes of every file by file name, and the
    context entry of each figure.

    Each figure is drawn once, in one format, which the page embeds and
    ``OUT/figures/`` holds: SVG (``vector=True``) for a figure of lines and
    text, which stays small and sharp at any zoom and can be edited for a
    paper; PNG for one whose bulk is point clouds, colour maps or curves of
    thousands of vertices (inside an SVG those are rasters or heavy paths).

    A figure comes as a Figure or as a function that makes one, called only
    where the figure is drawn. ``handed`` (figure number -> bool, counting
    the figures that may be handed over, in the order they are added)
    splits a render between this process and a helper that renders the same
    results (:mod:`.drawing`): here, the figures it names wait as their
    functions until :meth:`finish` fills them from the helper's drawings (or
    draws them here); in the helper (``helper=True``) only those are drawn,
    into :attr:`drawn` (for the helper's answer). A figure added with ``here=True`` (one whose entry
    the caller edits after the draw) is always drawn here."""

    def __init__(self, handed=None, helper: bool = False):
        self.files: dict[str, bytes | None] = {}
        self.drawn: dict[str, tuple[bytes, list[dict]]] = {}
        self._handed, self._helper = handed, helper
        self._count = 0
        self._waiting: list[tuple[dict, str, object, bool]] = []

    def add(self, name: str, fig, caption: str, alt: str, vector: bool = False, here: bool = False) -> dict:
        file = f"{name}.svg" if vector else f"{name}.png"
        entry = {"name": name, "file": f"{FIGURES}/{file}", "src": None, "caption": caption, "alt": alt,
                 "links": []}
        self.files[file] = None                  # the files keep the order of the adds
        handed = not here and self._handed is not None and bool(self._handed(self._count))
        self._count += not here
        if self._helper:
            if handed:
                self._draw(entry, file, fig, vector)
        elif handed:
            self._waiting.append((entry, file, fig, vector))
        else:
            self._draw(entry, file, fig, vector)
        return entry

    def finish(self, drawn: dict[str, tuple[bytes, list[dict]]] | None) -> None:
        """Fill the waiting figures from a helper's :attr:`drawn` (by file
        name); draw here those it does not hold."""
        for entry, file, fig, vector in self._waiting:
            got = (drawn or {}).get(file)
            if got is None:
                self._draw(entry, file, fig, vector)
            else:
                self.files[file] = got[0]
                entry.update(src=got[0], links=got[1])
        self._waiting.clear()

    def _draw(self, entry: dict, file: str, fig, vector: bool) -> None:
        fig = fig() if callable(fig) else fig
        data = figures.svg(fig) if vector else figures.png(fig)
        links = figures.mark_links(fig)
        self.files[file] = data
        if self._helper:
            self.drawn[file] = (data, links)
        entry.update(src=data, links=links)


def _maps(ds, x: str, others: list[str], figs: FigureSet) -> list[dict]:
    """Two-parameter maps over x and the densest other axis, one per
    combination of the remaining axes (at most MAX_MAPS, evenly chosen)."""
    y = max(others, key=lambda a: ds.sizes[a])
    rest = [a for a in others if a != y]
    maps = []
    for index in _thin(list(itertools.product(*(range(ds.sizes[a]) for a in rest))), MAX_MAPS):
        fixed = dict(zip(rest, index))
        title = tables.values_label({a: float(ds[a].values[i]) for a, i in fixed.items()})
        name = "map_" + "_".join([y] + [f"{a}{i}" for a, i in fixed.items()])
        maps.append(figs.add(name, functools.partial(figures.parameter_maps, ds, x, y, fixed, title),
                             f"Two-parameter map over ({SYMBOLS.get(x, x)}, {SYMBOLS.get(y, y)})"
                             f"{' at ' + title if title else ''}", f"map over {x} and {y}"))
    return maps


def _points(out: Path, summary: dict, figs: FigureSet, b: float) -> list[dict]:
    """One 2x2 figure per stored trajectory (backlash lines at the point's b,
    else the study's ``b``); a note for a missing data file. The figures
    are drawn one after the other on kept figures of one shape
    (:class:`.figures.PointFigure`: one with a force axis, one without)."""
    points, kept = [], {}
    for i, p in enumerate(_point_entries(out, summary)):
        values = {k: p[k] for k in sorted((k for k in PARAM_NAMES if k in p), key=lambda k: k != "omega")}
        title, path = tables.values_label(values), out / p["data"]
        if not path.is_file():
            points.append({"title": title, "figure": None, "missing": p["data"]})
            continue
        with np.load(path) as arrays:
            data = point_data(arrays, float(p["omega"] if "omega" in p else arrays["omega"]))
        facts = "; ".join(fmt.format(p[k] if isinstance(p[k], str) else num(p[k]))
                          for k, fmt in _POINT_FACTS if p.get(k) is not None)
        fig = figs.add(f"point_{i + 1}", functools.partial(_show_point, kept, data, title, float(p.get("b", b))),
                       f"Trajectory at {title}{' (' + facts + ')' if facts else ''}: time history, phase "
                       f"portrait, Poincaré map, amplitude spectrum", f"trajectory at {title}")
        points.append({"title": title, "figure": fig, "missing": None})
    return points


def _show_point(kept: dict, data: dict, title: str, b: float):
    """The trajectory figure of ``data``, drawn on the kept figure of its
    shape (with a force axis or without), made on first use."""
    force = "F" in data
    if force not in kept:
        kept[force] = figures.PointFigure(force)
    return kept[force].show(data, title, b=b)


def _peak_dlf(ds, axes: list[str], f_g) -> dict | None:
    dlf = (ds["F_max"] / f_g).where(~ds["failed"])
    if not np.isfinite(dlf.values).any():
        return None
    at = dlf.where(dlf == dlf.max(), drop=True)
    return {"value": float(dlf.max()), "where": tables.values_label({d: float(at[d].values[0]) for d in axes})}


def _diagram_figures(ds, study, x: str, shown, thinned: str, figs: FigureSet, scale=None) -> list[dict]:
    """One bifurcation diagram per recorded variable, its number links titled."""
    xsym, out = SYMBOLS.get(x, x), []
    below = [what for var, what in (("impact", "the impact regime"), ("lle", "λ₁ ± 2 standard errors"),
                                    ("k01", "the 0-1 test's K")) if var in diagram.strips(ds)]
    caption = ("; under each: " + ", ".join(below)) if below else ""
    marks = {m["n"]: m for line in shown for m in line.marks}
    for v in (v for v in study.record if f"poincare_{v}" in ds):
        f = figs.add(f"bifurcation_{v}", functools.partial(diagram.bifurcation, ds, v, x, shown, scale),
                     f"Bifurcation diagram: Poincaré samples of {SYMBOLS.get(v, v)} against {xsym}{thinned}, "
                     f"coloured by motion class{caption}.", f"bifurcation diagram of {v} against {x}", here=True)
        for link in f["links"]:
            m = marks.get(link["n"], {})
            link["title"] = f"{link['n']}: {(m.get('kind') or 'located point').replace('_', ' ')} at " \
                            f"{SYMBOLS['omega']} = {num(m.get('omega'), 6)}"
        out.append(f)
    return out


def context(out: Path, ds, summary: dict, figs: FigureSet | None = None) -> tuple[dict, dict[str, bytes]]:
    """The template's context and the bytes of every figure file (PNG or
    SVG), by file name, drawn into ``figs`` (default: a new
    :class:`FigureSet` that draws them all here)."""
    try:
        study = load_study(json.loads(ds.attrs["spec"]))
    except (KeyError, ValueError) as exc:
        raise InputError(f"{out}: results carry no readable spec ({exc})") from exc
    axes = list(study.axes)
    x = "omega" if "omega" in axes else axes[0]
    xsym = SYMBOLS.get(x, x)
    marks = numbered(summary)
    lines = _lines(ds, x, axes, summary)
    others = [a for a in axes if a != x]
    line_keys = others + (["direction"] if "direction" in ds.dims else [])
    dense = bool(others) and max(ds.sizes[a] for a in others) > MAP_THRESHOLD
    shown = _thin(lines, MAX_STACKED_WITH_MAPS if dense else MAX_STACKED)
    thinned = "" if len(shown) == len(lines) else f" ({len(shown)} of {len(lines)} lines, evenly spaced)"
    base_fg, base_b = study.base_parameters["f_g"], study.base_parameters["b"]
    f_g = ds["f_g"] if "f_g" in ds.dims else base_fg

    scale = physical_units(PhysicalData(**study.spec.physical.model_dump()))
    if study.spec.report.units == "physical":
        scale = figures.physical_first(scale)
    for m in marks:
        m["rpm"] = float(scale.rpm(m["omega"])) if m.get("omega") is not None else None
    figs = figs if figs is not None else FigureSet()
    diagrams = _diagram_figures(ds, study, x, shown, thinned, figs, scale)
    maps = _maps(ds, x, others, figs) if dense else []
    loads = [line.values.get("f_g", base_fg) for line in shown]
    amplitude = figs.add("amplitude", functools.partial(figures.amplitudes, ds, x, shown, loads, scale),
                         f"RMS and peak of {SYMBOLS['x_n']} and {SYMBOLS['F']} against {xsym}, and the dynamic load "
                         f"factor max {SYMBOLS['F']}/{SYMBOLS['f_g']}{thinned}; {SYMBOLS['x_n']} also in µm and "
                         f"{SYMBOLS['F']} in N on the right", "amplitudes against omega", vector=True)
    peak_dlf = _peak_dlf(ds, axes, f_g)
    sweep = study.integration.direction if study.integration.mode == "continuation" else "up"
    hazard = hazards.table(ds, summary, base_fg, scale if x == "omega" else None,
                           study.spec.report.load_factor_limit, marks, sweep if sweep != "both" else "up")
    ctx = {
        "study": {"name": study.name, "description": study.description},
        "header": tables.header(out, ds, summary, study),
        "overview": tables.overview(ds, summary, line_keys, peak_dlf),
        "hazards": hazard,
        "physical_first": isinstance(scale, figures.PhysicalFirst),
        "has_envelope": "x_n" in study.record and "x_n_max" in ds and "x_n_min" in ds,
        "scale": {"omega_n": scale.omega_n, "teeth": scale.pinion_teeth, "hz_per_rpm": scale.pinion_teeth / 60.0,
                  "um": scale.b_c * 1e6, "newtons": scale.force_scale},
        "spec": json.loads(ds.attrs["spec"]),
        "parameters": tables.parameters(study),
        "x": x,
        "diagrams": diagrams, "maps": maps, "amplitude": amplitude, "points": _points(out, summary, figs, base_b),
        "effects": tables.axis_effects(ds, x, others, f_g),
        "peak_dlf": peak_dlf, "f_g": None if "f_g" in ds.dims else base_fg,
        "bifurcations": tables.fold(tables.by_line(marks, others)), "n_bifurcations": len(marks),
        "kind_glyphs": figures.KIND_GLYPHS,
        "by_direction": "direction" in ds.dims,
        "show_line": bool(line_keys),
        "bands": tables.bands(summary, others), "set_aside": tables.set_aside(summary, others),
        "expect": tables.expect(summary, line_keys),
        "check": tables.check(out, ds.attrs.get("spec_hash")),
        "continuation": branches.section(out, figs.add, ds, scale),
        "attractors": attractors.section(out, figs.add, ds, summary, scale if x == "omega" else None),
        "spectra": tables.spectra(summary, study),
        "diverged": tables.diverged(ds),
        "has_lle": "lle" in ds, "has_motion": "motion" in ds, "strips": diagram.strips(ds),
        "point_table": point_tables.section(summary, study),
        "spectrum_map": spectrum.section(ds, summary, figs.add, scale),
        "impact_stats": impacts.section(ds, figs.add, scale),
    }
    return ctx, figs.files


def figure_paths(files) -> list[str]:
    """The paths, relative to OUT, of the figure files named in ``files``."""
    return [f"{FIGURES}/{name}" for name in files]


def write_figures(out: Path, files: dict[str, bytes]) -> None:
    """Write ``out/figures/<file>`` for ``files`` ({"name.png": bytes,
    "other.svg": bytes, ...}) and remove the figures an earlier report wrote
    that this one does not: only files the marker lists are replaced or
    removed, so figures a user put there stay."""
    folder = out / FIGURES
    folder.mkdir(exist_ok=True)
    new = dict(zip(figure_paths(files), files.values()))
    stale = sorted(rel for rel in outdir.owned(out, by="report") if rel.startswith(f"{FIGURES}/") and rel not in new)
    outdir.claim(out, *new, by="report")
    for rel, data in new.items():
        write_atomic(out / rel, data)
    for rel in stale:
        (out / rel).unlink(missing_ok=True)
    outdir.disown(out, *stale)


#: Where the table of contents goes in the rendered page, and what it lists:
#: every ``<section id=...>`` with its first ``<h2>``, and under it every
#: ``<h3 id=...>`` (a partial's section joins the contents by this shape alone).
CONTENTS_SLOT = "<!-- contents -->"
_HEADING = re.compile(r'<section id="([\w-]+)"[^>]*>\s*<h2[^>]*>(.*?)</h2>|<h3 id="([\w-]+)"[^>]*>(.*?)</h3>', re.S)


def with_contents(html: str) -> str:
    """``html`` with its table of contents at CONTENTS_SLOT: one link per
    section, sub-sections nested; the headings' text is already escaped."""
    items: list[list] = []
    for m in _HEADING.finditer(html):
        ident, title = (m.group(1), m.group(2)) if m.group(1) else (m.group(3), m.group(4))
        text = " ".join(re.sub(r"<[^>]+>", "", title).split())
        if m.group(1):
            items.append([ident, text, []])
        elif items:
            items[-1][2].append((ident, text))
    def link(ident: str, text: str) -> str:
        return f'<a href="#{ident}">{text}</a>'
    entries = "".join(f"<li>{link(i, t)}" + (f"<ol>{''.join(f'<li>{link(j, u)}</li>' for j, u in subs)}</ol>"
                                              if subs else "") + "</li>" for i, t, subs in items)
    return html.replace(CONTENTS_SLOT, f'<nav id="contents" aria-label="contents"><h2>Contents</h2>'
                                       f'<ol>{entries}</ol></nav>', 1)


def render_report(out_dir: str | os.PathLike, helper=None) -> Path:
    """Write ``out_dir/report.html`` (and its figures in ``out_dir/figures/``) from the
    stored results; return the report's path. InputError when ``out_dir``
    holds no results, or when a report or figure to be written is there
    already and the directory's marker does not list it (a user's file is
    never replaced). ``out_dir`` is locked while the report is written
    (:func:`bevel_taichi.outdir.writing`). ``helper`` (a
    :class:`.drawing.Helper`) draws a share of the figures meanwhile."""
    out = Path(out_dir)
    missing = [name for name in (store.RESULTS, store.SUMMARY) if not (out / name).exists()]
    alone = bool(missing) and branches.read(out) is not None    # a continuation without a sweep
    basins_alone = bool(missing) and not alone and (out / attractors.BASINS).is_dir()
    if missing and not alone and not basins_alone:
        raise InputError(f"{out}: no {' or '.join(missing)} here; run `bevel-taichi run STUDY.yaml -o {out}` first")
    with outdir.writing(out), store.without_dask_probe(), frozen_heap():
        if basins_alone:
            return attractors.render_alone(out)
        return branches.render_alone(out) if alone else _render_locked(out, helper)


@contextlib.contextmanager
def frozen_heap():
    """Run a block with the objects that exist before it out of the cyclic
    garbage collector's reach (``gc.freeze``), so that its collections walk
    only what the block allocates.

    A figure allocates many short-lived reference cycles, which set the
    collector off every few hundred objects, and each full collection walks
    every module, class and function the process has loaded (Taichi, xarray,
    matplotlib: about 300 000 objects, 0.3-0.5 s of a report's render).
    Afterwards the objects are handed back (``gc.unfreeze``), so nothing
    that dies later stays uncollected, unless the process had frozen
    objects itself before the block: then it keeps them frozen, as it chose."""
    frozen_before = gc.get_freeze_count()
    gc.freeze()
    try:
        yield
    finally:
        if not frozen_before:
            gc.unfreeze()


def _render_locked(out: Path, helper=None) -> Path:
    """:func:`render_report` once ``out`` holds results and is locked."""
    ds, summary = store.read(out)
    asked = helper is not None and helper.ask(out)      # a no-op when the run asked it already
    figs = FigureSet(drawing.handed if asked else None)
    ctx, files = context(out, ds, summary, figs)
    figs.finish(helper.answer() if helper is not None else None)
    env = environment()
    html = with_contents(key.with_key(env.get_template(TEMPLATE).render(ctx), env))
    return write_page(out, html, files)


def draw_share(out: Path) -> dict[str, tuple[bytes, list[dict]]]:
    """The figures a helper draws of the report on the results in ``out``
    (:func:`.drawing.handed`), by file name: (bytes, number links); read
    and drawn as :func:`render_report` does (no Dask probe, the heap
    frozen)."""
    with store.without_dask_probe(), frozen_heap():
        ds, summary = store.read(out)
        figs = FigureSet(drawing.handed, helper=True)
        context(out, ds, summary, figs)
    return figs.drawn


def write_page(out: Path, html: str, files: dict[str, bytes]) -> Path:
    """Write ``html`` as ``out/report.html`` with its figure ``files``,
    refusing (InputError) when one of those paths holds a file the tool did
    not write; every page of the tool (the report, the branches alone, the
    basins alone) is written here."""
    theirs = outdir.not_ours(out, [REPORT] + figure_paths(files))
    if theirs:
        raise InputError(f"{out}: {', '.join(theirs[:5])} not written by bevel-taichi; refusing to "
                         f"replace: move them away and render again")
    try:
        write_figures(out, files)
        outdir.claim(out, REPORT, by="report")
        write_atomic(out / REPORT, html.encode("utf-8"))
    except OSError as exc:
        raise RunError(f"writing the report to {out} failed: {exc.strerror or exc}") from exc
    return out / REPORT
