"""Render ``OUT/report.html`` from ``OUT/results.zarr`` and ``OUT/summary.json``.

:func:`render_report` reads the stored results (it never simulates), builds
one context dict, renders ``report.html.j2`` with the one Jinja environment
(:func:`environment`: autoescape on, every custom filter registered there)
and writes a self-contained page: figures embedded as base64 PNG, CSS inline,
equations as MathML, no external fetches. Each figure is also written as
``OUT/figures/<name>.png`` for slides.

The report shows what the results contain. Optional inputs, used when present:

- results variables ``lle`` (largest Lyapunov exponent, dims as ``failed``)
  and ``motion`` (class labels "P1", "P2", ..., "QP", "CH", "DIV");
- summary keys ``bifurcations`` (list of {kind, omega, omega_lo, omega_hi,
  from, to, direction, <other axis>: value}), ``expect`` (list of {kind,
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
                              way, by bevel_taichi.point.amplitude_spectrum)
  ==========================  ===================================================
"""

from __future__ import annotations

import base64
import datetime as dt
import functools
import itertools
import json
import math
import os
from importlib import resources
from pathlib import Path

import jinja2
import numpy as np
import yaml

from .. import store
from .._version import __version__
from ..files import write_atomic
from ..errors import InputError, RunError
from ..model import DEFAULTS, DESCRIPTIONS, PARAM_NAMES, SYMBOLS
from ..point import amplitude_spectrum
from ..spec import load_study
from . import branches, figures

TEMPLATE = "report.html.j2"
REPORT = "report.html"
FIGURES = "figures"
#: At most this many lines are stacked in one diagram; more are thinned
#: evenly, to MAX_STACKED_WITH_MAPS when two-parameter maps give the overview.
MAX_STACKED = 6
MAX_STACKED_WITH_MAPS = 3
#: Two-parameter maps are drawn when the densest other axis has more values than this.
MAP_THRESHOLD = 6
MAX_MAPS = 4
MAX_LISTED_DIVERGED = 50
#: Rows of the located-points table shown before the rest fold into a disclosure.
MAX_LOCATED_SHOWN = 20
#: Written by ``bevel-taichi check``; the report shows it when present.
CHECK = "check.json"
_SPECTRUM_KEYS = ("exponents", "kaplan_yorke", "motion", "lle")
#: Keys the tables read from summary entries (absent ones show as '—').
_MARK_KEYS = ("kind", "omega", "omega_lo", "omega_hi", "from", "to", "direction")
_EXPECT_KEYS = ("kind", "omega_expected", "omega_measured", "difference", "status")
#: Scalars of a stored trajectory named in its figure caption.
_POINT_FACTS = (("motion", "motion {}"), ("lle", "λ₁ = {}"), ("kaplan_yorke", "D_KY = {}"))


def template_dir() -> Path:
    """The folder holding the report templates: ``bevel_taichi/templates`` in
    an installed package (the wheel ships them there), else ``templates/`` at
    the root of a source checkout (also what an editable install sees)."""
    candidates = [Path(str(resources.files("bevel_taichi") / "templates")),
                  Path(__file__).resolve().parents[2] / "templates"]
    for folder in candidates:
        if (folder / TEMPLATE).is_file():
            return folder
    raise RunError(f"report template {TEMPLATE} not found in {' or '.join(map(str, candidates))}")


# --- filters ------------------------------------------------------------------

def num(value, digits: int = 4) -> str:
    """A number with ``digits`` significant digits; '—' for None and NaN."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return f"{value:,}".replace(",", "\u2009")
    return f"{float(value):.{digits}g}".replace("-", "−")


def pct(value) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value:+.1f} %".replace("-", "−")


def seconds(value) -> str:
    return "—" if value is None else f"{value:.2f} s"


def rate(value) -> str:
    return "—" if not value else f"{value / 1e6:.1f} M RK steps/s"


def axis_text(values) -> str:
    """An axis as a short text: its values when few, else its range and size."""
    values = list(values)
    if len(values) <= MAP_THRESHOLD:
        return ", ".join(num(v) for v in values)
    return f"{num(values[0])} … {num(values[-1])} ({len(values)} values)"


def to_yaml(value) -> str:
    return yaml.safe_dump(value, sort_keys=False, width=100, default_flow_style=None, allow_unicode=True)


def data_uri(data: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


@functools.cache
def environment() -> jinja2.Environment:
    """The report's Jinja environment; every custom filter is registered here."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(template_dir()), autoescape=True,
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters.update(num=num, pct=pct, seconds=seconds, rate=rate, axis_text=axis_text,
                       yaml=to_yaml, data_uri=data_uri, sym=lambda name: SYMBOLS.get(name, name))
    return env


# --- context ------------------------------------------------------------------

def _values_label(values: dict) -> str:
    return ", ".join(f"{SYMBOLS.get(a, a)} = {num(v)}" for a, v in values.items())


def _lines(ds, x: str, axes: list[str], marks: list[dict]) -> list[figures.Line]:
    """Every combination of the axes other than ``x``, each with its marks."""
    others = [a for a in axes if a != x]
    out = []
    for index in itertools.product(*(range(ds.sizes[a]) for a in others)):
        values = {a: float(ds[a].values[i]) for a, i in zip(others, index)}
        own = tuple(m for m in marks if m.get("omega") is not None
                    and all(np.isclose(m[a], v) for a, v in values.items() if a in m))
        out.append(figures.Line(_values_label(values), dict(zip(others, index)), values, own))
    return out


def _thin(items: list, k: int) -> list:
    return items if len(items) <= k else [items[i] for i in np.unique(np.linspace(0, len(items) - 1, k).round().astype(int))]


def _header(out: Path, ds, summary: dict, study) -> list[tuple[str, str]]:
    created = summary.get("created") or dt.datetime.fromtimestamp(
        (out / store.SUMMARY).stat().st_mtime, dt.timezone.utc).isoformat(timespec="seconds")
    dims = list(ds["failed"].dims)
    shape = " × ".join(str(ds.sizes[d]) for d in dims)
    integ = study.integration
    return [
        ("results written", created),
        ("report rendered", dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")),
        ("versions", f"bevel-taichi {ds.attrs.get('bevel_taichi_version', '?')} (report {__version__}), "
                     f"Taichi {ds.attrs.get('taichi_version', '?')}"),
        ("arch", str(ds.attrs.get("arch", summary.get("arch", "?")))),
        ("grid", f"{shape} ({', '.join(dims)}) = {num(int(ds['failed'].size))} trajectories"),
        ("integration", f"{integ.method}, {integ.mode}"
                        f"{' (' + integ.direction + ')' if integ.mode == 'continuation' else ''}, "
                        f"{integ.steps_per_period} steps/period, {integ.transient_periods} transient + "
                        f"{integ.record_periods} recorded periods"),
        ("run time", f"{seconds(summary.get('kernel_seconds'))} kernel, {seconds(summary.get('wall_seconds'))} wall, "
                     f"{seconds(summary.get('compile_seconds'))} compile"
                     + (f", {seconds(summary['analysis_seconds'])} analysis" if "analysis_seconds" in summary else "")),
        ("throughput", rate(summary.get("steps_per_s"))),
        ("spec hash", str(ds.attrs.get("spec_hash", summary.get("spec_hash", "?")))),
    ]


def _parameters(study) -> list[dict]:
    return [{"name": n, "symbol": SYMBOLS.get(n, n), "value": study.base_parameters[n], "default": DEFAULTS[n],
             "changed": not np.isclose(study.base_parameters[n], DEFAULTS[n], rtol=1e-12, atol=0),
             "description": DESCRIPTIONS.get(n, ""),
             "swept": axis_text(study.axes[n]) if n in study.axes else None} for n in PARAM_NAMES]


def _axis_effects(ds, x: str, others: list[str], f_g) -> list[dict]:
    """Per other axis with several values: mean x_n RMS, x_n peak-to-peak and
    F RMS per value (over the points where no value of that axis diverged),
    their change against the first value, the peak dynamic load factor, and
    a sentence with the overall change of mean F RMS and its trend (the
    per-value numbers are in the table only)."""
    ok = ~ds["failed"]
    quantities = {"x_n_rms": ds["x_n_rms"], "x_n_pp": ds["x_n_max"] - ds["x_n_min"], "F_rms": ds["F_rms"]}
    dlf = ds["F_max"] / f_g
    effects = []
    for axis in (a for a in others if ds.sizes[a] > 1):
        rest = [d for d in ds["failed"].dims if d != axis]
        mask = ok & ok.all(dim=axis)
        means = {k: q.where(mask).mean(dim=rest).values for k, q in quantities.items()}
        change = {k: 100.0 * (m / m[0] - 1.0) for k, m in means.items()}
        peak = dlf.where(ok).max(dim=rest).values
        values = ds[axis].values.astype(float)
        rows = [{"value": values[i], "dlf": peak[i],
                 **{k: means[k][i] for k in means}, **{f"{k}_change": change[k][i] if i else None for k in means}}
                for i in range(values.size)]
        sym, f = SYMBOLS.get(axis, axis), means["F_rms"]
        steps = np.diff(f)
        trend = ("falls monotonically" if (steps < 0).all() else "rises monotonically" if (steps > 0).all()
                 else "does not change monotonically")
        sentence = (f"Mean {SYMBOLS['F']} RMS over {SYMBOLS.get(x, x)} changes by {pct(change['F_rms'][-1])} from "
                    f"{sym} = {num(values[0])} ({num(f[0])}) to {sym} = {num(values[-1])} ({num(f[-1])}); "
                    f"it {trend} with {sym}" + (" (each value in the table)." if values.size > 2 else "."))
        if axis == "xi_p":
            pp = change["x_n_pp"][-1]
            sentence += (f" Higher mesh damping {'lowers' if pp < 0 else 'does not lower'} the vibration amplitude "
                         f"here: mean {SYMBOLS['x_n']} peak-to-peak {pct(pp)}, mean {SYMBOLS['x_n']} RMS "
                         f"{pct(change['x_n_rms'][-1])}.")
        effects.append({"axis": axis, "symbol": sym, "rows": rows, "sentence": sentence})
    return effects


def _by_line(marks: list[dict], others: list[str]) -> list[dict]:
    """Located bifurcations grouped by line (other-axis values), in summary order."""
    groups: dict[str, list[dict]] = {}
    for m in marks:
        row = {**dict.fromkeys(_MARK_KEYS), **m}
        groups.setdefault(_values_label({a: m[a] for a in others if a in m}), []).append(row)
    return [{"line": line, "rows": rows} for line, rows in groups.items()]


def _fold(groups: list[dict], shown: int = MAX_LOCATED_SHOWN) -> dict:
    """Split the grouped rows after the first ``shown`` rows: {"head": groups,
    "rest": groups, "n_rest": rows folded, "n_lines"}; a group cut in two
    repeats its line in the rest."""
    head, rest, n = [], [], 0
    for g in groups:
        take = max(0, min(len(g["rows"]), shown - n))
        if take:
            head.append({"line": g["line"], "rows": g["rows"][:take]})
        if take < len(g["rows"]):
            rest.append({"line": g["line"], "rows": g["rows"][take:]})
        n += take
    return {"head": head, "rest": rest, "n_rest": sum(len(g["rows"]) for g in rest), "n_lines": len(groups)}


def _diverged(ds) -> dict:
    codes = json.loads(ds.attrs.get("status_codes", "{}"))
    flat = ds["failed"].values.ravel()
    idx = np.flatnonzero(flat)
    dims = list(ds["failed"].dims)
    rows = []
    for i in idx[:MAX_LISTED_DIVERGED]:
        where = dict(zip(dims, np.unravel_index(i, ds["failed"].shape)))
        point = ds.isel(where)
        rows.append({"where": ", ".join(f"{SYMBOLS.get(d, d)} = {num(point[d].item()) if d != 'direction' else point[d].item()}"
                                        for d in dims),
                     "status": codes.get(str(int(point["status"])), str(int(point["status"]))),
                     "fail_time": float(point["fail_time"])})
    return {"count": int(idx.size), "total": int(flat.size), "rows": rows}


def _disagrees(motion, lam1, threshold: float) -> bool:
    """True when the spectrum's first exponent and the motion class tell
    different stories: CH with λ₁ <= threshold, or a periodic or
    quasi-periodic class with λ₁ > threshold (the classification's rule)."""
    if lam1 is None or not motion or motion == "DIV":
        return False
    return (lam1 > threshold) != (motion == "CH")


def _spectra(summary: dict, study) -> dict | None:
    """The spectra table: each row's parameters, the motion class with the
    largest exponent it was classified by (over the recorded window, when
    the summary holds it), the spectrum (over spectrum_periods), and a flag
    where the spectrum's λ₁ and the class disagree."""
    spectra = summary.get("spectra")
    if not spectra:
        return None
    params = [k for k in spectra[0] if k not in _SPECTRUM_KEYS]
    threshold = study.analysis.chaos_threshold
    rows = []
    for s in spectra:
        exps = list(s.get("exponents") or [])
        rows.append({"params": [s.get(k) for k in params], "exponents": exps, "lle": s.get("lle"),
                     "sum": float(np.sum(exps or [np.nan])), "kaplan_yorke": s.get("kaplan_yorke"),
                     "motion": s.get("motion"),
                     "flag": _disagrees(s.get("motion"), exps[0] if exps else None, threshold)})
    return {"params": [SYMBOLS.get(k, k) for k in params], "rows": rows,
            "record_periods": study.integration.record_periods,
            "spectrum_periods": study.analysis.spectrum_periods, "threshold": threshold,
            "has_lle": any(r["lle"] is not None for r in rows), "flagged": any(r["flag"] for r in rows)}


def _line_label(line: dict) -> str:
    """``ξₚ = 1, down``: a line's other-axis values, and its direction."""
    return ", ".join(str(v) if k == "direction" else f"{SYMBOLS.get(k, k)} = {num(v)}"
                     for k, v in line.items()) or "—"


def _expect(summary: dict, line_keys: list[str]) -> list[dict]:
    """Rows of the expected-against-measured table, each with its line label."""
    return [{**dict.fromkeys(_EXPECT_KEYS), **e, "line": _line_label({k: e[k] for k in line_keys if k in e})}
            for e in summary.get("expect") or []]


def _check(out: Path, spec_hash: str | None) -> dict | None:
    """OUT/check.json as the report shows it (None when absent): verdict,
    reference, rows with their line labels; ``error`` when it cannot be read,
    ``stale`` when it checked another spec than the results'."""
    path = out / CHECK
    if not path.is_file():
        return None
    try:
        body = json.loads(path.read_text(encoding="utf-8"))
        rows = body.get("rows") if isinstance(body, dict) else None
        if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
            raise ValueError("expected an object with a list of row objects under 'rows'")
    except (OSError, ValueError) as exc:
        return {"error": f"{CHECK} could not be read ({exc}); run bevel-taichi check again to rewrite it"}
    passed = bool(body.get("passed", all(r.get("status") == "ok" for r in rows)))
    return {"error": None, "passed": passed, "reference": body.get("reference"), "spec_hash": body.get("spec_hash"),
            "stale": bool(body.get("spec_hash")) and spec_hash is not None and body.get("spec_hash") != spec_hash,
            "rows": [{"kind": r.get("kind"),
                      "line": _line_label(r["line"] if isinstance(r.get("line"), dict) else {}),
                      **{k: r.get(k) for k in ("expected", "measured", "difference", "tolerance")},
                      "status": r.get("status") or "—"} for r in rows]}


def point_data(arrays, omega: float) -> dict:
    """Arrays of one stored trajectory (npz keys in the module docstring),
    completed with its Poincaré samples and, when it has none, the amplitude
    spectrum of x_n by :func:`bevel_taichi.point.amplitude_spectrum` (Hann
    window, frequency in multiples of the mesh frequency ω/2π), the
    convention ``bevel-taichi point`` stores."""
    t = np.asarray(arrays["t"], float)
    out = {k: np.asarray(arrays[k], float) for k in ("t", "x_n", "v_n", "F") if k in arrays}
    if "poincare_x_n" in arrays and "poincare_v_n" in arrays:
        out["poincare_x_n"], out["poincare_v_n"] = np.asarray(arrays["poincare_x_n"]), np.asarray(arrays["poincare_v_n"])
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


class _Figures:
    """Figures of one render: PNG bytes by name, and the context entry of each."""

    def __init__(self):
        self.png: dict[str, bytes] = {}

    def add(self, name: str, fig, caption: str, alt: str) -> dict:
        self.png[name] = figures.png(fig)
        return {"name": name, "file": f"{FIGURES}/{name}.png", "src": self.png[name], "caption": caption, "alt": alt}


def _maps(ds, x: str, others: list[str], figs: _Figures) -> list[dict]:
    """Two-parameter maps over x and the densest other axis, one per
    combination of the remaining axes (at most MAX_MAPS, evenly chosen)."""
    y = max(others, key=lambda a: ds.sizes[a])
    rest = [a for a in others if a != y]
    maps = []
    for index in _thin(list(itertools.product(*(range(ds.sizes[a]) for a in rest))), MAX_MAPS):
        fixed = dict(zip(rest, index))
        title = _values_label({a: float(ds[a].values[i]) for a, i in fixed.items()})
        name = "map_" + "_".join([y] + [f"{a}{i}" for a, i in fixed.items()])
        maps.append(figs.add(name, figures.parameter_maps(ds, x, y, fixed, title),
                             f"Two-parameter map over ({SYMBOLS.get(x, x)}, {SYMBOLS.get(y, y)})"
                             f"{' at ' + title if title else ''}", f"map over {x} and {y}"))
    return maps


def _points(out: Path, summary: dict, figs: _Figures, b: float) -> list[dict]:
    """One 2x2 figure per stored trajectory (backlash lines at the point's b,
    else the study's ``b``); a note for a missing data file."""
    points = []
    for i, p in enumerate(_point_entries(out, summary)):
        values = {k: p[k] for k in sorted((k for k in PARAM_NAMES if k in p), key=lambda k: k != "omega")}
        title, path = _values_label(values), out / p["data"]
        if not path.is_file():
            points.append({"title": title, "figure": None, "missing": p["data"]})
            continue
        with np.load(path) as arrays:
            data = point_data(arrays, float(p["omega"] if "omega" in p else arrays["omega"]))
        facts = "; ".join(fmt.format(p[k] if isinstance(p[k], str) else num(p[k]))
                          for k, fmt in _POINT_FACTS if p.get(k) is not None)
        fig = figs.add(f"point_{i + 1}", figures.point(data, title, b=float(p.get("b", b))),
                       f"Trajectory at {title}{' (' + facts + ')' if facts else ''}: time history, phase "
                       f"portrait, Poincaré map, amplitude spectrum", f"trajectory at {title}")
        points.append({"title": title, "figure": fig, "missing": None})
    return points


def _peak_dlf(ds, axes: list[str], f_g) -> dict | None:
    dlf = (ds["F_max"] / f_g).where(~ds["failed"])
    if not np.isfinite(dlf.values).any():
        return None
    at = dlf.where(dlf == dlf.max(), drop=True)
    return {"value": float(dlf.max()), "where": _values_label({d: float(at[d].values[0]) for d in axes})}


def context(out: Path, ds, summary: dict) -> tuple[dict, dict[str, bytes]]:
    """The template's context and the PNG of every figure, by name."""
    try:
        study = load_study(json.loads(ds.attrs["spec"]))
    except (KeyError, ValueError) as exc:
        raise InputError(f"{out}: results carry no readable spec ({exc})") from exc
    axes = list(study.axes)
    x = "omega" if "omega" in axes else axes[0]
    xsym = SYMBOLS.get(x, x)
    marks = [{**m, "n": i + 1} for i, m in enumerate(summary.get("bifurcations") or [])]
    lines = _lines(ds, x, axes, marks if x == "omega" else [])
    others = [a for a in axes if a != x]
    line_keys = others + (["direction"] if "direction" in ds.dims else [])
    dense = bool(others) and max(ds.sizes[a] for a in others) > MAP_THRESHOLD
    shown = _thin(lines, MAX_STACKED_WITH_MAPS if dense else MAX_STACKED)
    thinned = "" if len(shown) == len(lines) else f" ({len(shown)} of {len(lines)} lines, evenly spaced)"
    base_fg, base_b = study.base_parameters["f_g"], study.base_parameters["b"]
    f_g = ds["f_g"] if "f_g" in ds.dims else base_fg

    figs = _Figures()
    diagrams = [figs.add(f"bifurcation_{v}", figures.bifurcation(ds, v, x, shown),
                         f"Bifurcation diagram: Poincaré samples of {SYMBOLS.get(v, v)} against {xsym}{thinned}"
                         + ("; λ₁ (largest Lyapunov exponent) below each diagram" if "lle" in ds else ""),
                         f"bifurcation diagram of {v} against {x}")
                for v in study.record if f"poincare_{v}" in ds]
    maps = _maps(ds, x, others, figs) if dense else []
    amplitude = figs.add("amplitude", figures.amplitudes(ds, x, shown, [l.values.get("f_g", base_fg) for l in shown]),
                         f"RMS and peak of {SYMBOLS['x_n']} and {SYMBOLS['F']} against {xsym}, and the dynamic load "
                         f"factor max {SYMBOLS['F']}/{SYMBOLS['f_g']}{thinned}", "amplitudes against omega")
    ctx = {
        "study": {"name": study.name, "description": study.description},
        "header": _header(out, ds, summary, study),
        "spec": json.loads(ds.attrs["spec"]),
        "parameters": _parameters(study),
        "x": x,
        "diagrams": diagrams, "maps": maps, "amplitude": amplitude, "points": _points(out, summary, figs, base_b),
        "effects": _axis_effects(ds, x, others, f_g),
        "peak_dlf": _peak_dlf(ds, axes, f_g), "f_g": None if "f_g" in ds.dims else base_fg,
        "bifurcations": _fold(_by_line(marks, others)), "n_bifurcations": len(marks),
        "by_direction": "direction" in ds.dims,
        "show_line": bool(line_keys),
        "expect": _expect(summary, line_keys),
        "check": _check(out, ds.attrs.get("spec_hash")),
        "continuation": branches.section(out, figs.add, ds),
        "spectra": _spectra(summary, study),
        "diverged": _diverged(ds),
        "has_lle": "lle" in ds, "has_motion": "motion" in ds,
    }
    return ctx, figs.png


def _not_ours(out: Path, rels) -> list[str]:
    """Those of ``rels`` that exist in ``out`` but its marker does not list."""
    mine = store.owned(out)
    return [rel for rel in rels if (out / rel).exists() and rel not in mine]


def _write_figures(out: Path, files: dict[str, bytes]) -> None:
    """Write ``out/figures/<name>.png`` for ``files`` and remove the figures
    an earlier report wrote that this one does not: only files the marker
    lists are replaced or removed, so figures a user put there stay."""
    folder = out / FIGURES
    folder.mkdir(exist_ok=True)
    new = {f"{FIGURES}/{name}.png": data for name, data in files.items()}
    stale = sorted(rel for rel in store.owned(out, by="report") if rel.startswith(f"{FIGURES}/") and rel not in new)
    store.claim(out, *new, by="report")
    for rel, data in new.items():
        write_atomic(out / rel, data)
    for rel in stale:
        (out / rel).unlink(missing_ok=True)
    store.disown(out, *stale)


def render_report(out_dir: str | os.PathLike) -> Path:
    """Write ``out_dir/report.html`` (and ``out_dir/figures/*.png``) from the
    stored results; return the report's path. InputError when ``out_dir``
    holds no results, or when a report or figure to be written is there
    already and the directory's marker does not list it (a user's file is
    never replaced)."""
    out = Path(out_dir)
    missing = [name for name in (store.RESULTS, store.SUMMARY) if not (out / name).exists()]
    if missing and branches.read(out) is not None:
        return branches.render_alone(out)   # a continuation without a sweep
    if missing:
        raise InputError(f"{out}: no {' or '.join(missing)} here; run `bevel-taichi run STUDY.yaml -o {out}` first")
    ds, summary = store.read(out)
    ctx, pngs = context(out, ds, summary)
    html = environment().get_template(TEMPLATE).render(ctx)
    theirs = _not_ours(out, [REPORT] + [f"{FIGURES}/{name}.png" for name in pngs])
    if theirs:
        raise InputError(f"{out}: {', '.join(theirs[:5])} not written by bevel-taichi; refusing to "
                         f"replace: move them away and render again")
    try:
        _write_figures(out, pngs)
        store.claim(out, REPORT, by="report")
        write_atomic(out / REPORT, html.encode("utf-8"))
    except OSError as exc:
        raise RunError(f"writing the report to {out} failed: {exc.strerror or exc}") from exc
    return out / REPORT
