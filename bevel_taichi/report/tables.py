"""The report's tables and facts, built from the stored results: the run's
header, the parameter table, the effect of each other axis, the located
points grouped by line (folded when long), failed points, spectra, expected
against measured points and the regression check."""

from __future__ import annotations

import datetime as dt
import json
import math
from pathlib import Path

import numpy as np

from .. import store
from .._version import __version__
from ..analysis.bifurcations import LABEL_CHANGE, join_readings
from ..model import DEFAULTS, DESCRIPTIONS, PARAM_NAMES, SYMBOLS
from ..textable import telling_digits
from . import figures
from .environment import axis_text, num, pct, rate, seconds

__all__ = ["CHECK", "MAX_LISTED_DIVERGED", "MAX_LOCATED_SHOWN", "axis_effects", "bands", "by_line",
           "chaotic_band_entries", "check", "diverged", "evidence_text", "expect", "fold", "header", "overview",
           "parameters", "set_aside", "spectra", "values_label"]

#: At most this many failed points are listed one by one.
MAX_LISTED_DIVERGED = 50
#: Rows of the located-points table shown before the rest fold away.
MAX_LOCATED_SHOWN = 20
#: What ``bevel-taichi check`` writes next to the results it checked.
CHECK = "check.json"
_SPECTRUM_KEYS = ("exponents", "kaplan_yorke", "motion", "lle")
#: Keys the tables read from summary entries (absent ones show as '—').
_MARK_KEYS = ("kind", "omega", "omega_lo", "omega_hi", "from", "to", "direction", "evidence")
_EXPECT_KEYS = ("kind", "omega_expected", "omega_measured", "difference", "status")


def values_label(values: dict) -> str:
    """``ξₚ = 0.08, b = 1`` for a mapping of parameter values."""
    return ", ".join(f"{SYMBOLS.get(a, a)} = {num(v)}" for a, v in values.items())


def header(out: Path, ds, summary: dict, study) -> list[tuple[str, str]]:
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


def parameters(study) -> list[dict]:
    return [{"name": n, "symbol": SYMBOLS.get(n, n), "value": study.base_parameters[n], "default": DEFAULTS[n],
             "changed": not np.isclose(study.base_parameters[n], DEFAULTS[n], rtol=1e-12, atol=0),
             "description": DESCRIPTIONS.get(n, ""),
             "swept": axis_text(study.axes[n]) if n in study.axes else None} for n in PARAM_NAMES]


def axis_effects(ds, x: str, others: list[str], f_g) -> list[dict]:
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


def evidence_text(evidence: dict | None) -> str:
    """The evidence column of a located point: its reading with each
    sentence once (:func:`~bevel_taichi.analysis.bifurcations.join_readings`,
    so results that repeated one read right too), then whether the
    multipliers show it smooth, non-smooth (with a grazing witness) or leave
    it unresolved (``typing``; results without it: smooth or non-smooth by
    ``smooth``); "label change" without evidence."""
    if not isinstance(evidence, dict):
        return LABEL_CHANGE
    text = join_readings(evidence.get("reading")) or LABEL_CHANGE
    smooth = evidence.get("smooth")
    if smooth is None:
        return text
    return f"{text} ({evidence.get('typing') or ('smooth' if smooth else 'non-smooth')})"


def by_line(marks: list[dict], others: list[str]) -> list[dict]:
    """Located bifurcations grouped by line (other-axis values), in summary
    order, each row with its ``evidence_text``."""
    groups: dict[str, list[dict]] = {}
    for m in marks:
        row = {**dict.fromkeys(_MARK_KEYS), **m}
        row["evidence_text"] = evidence_text(row["evidence"])
        groups.setdefault(values_label({a: m[a] for a in others if a in m}), []).append(row)
    return [{"line": line, "rows": rows} for line, rows in groups.items()]


def chaotic_band_entries(summary: dict) -> list[dict]:
    """The summary's chaotic bands: ``chaotic_bands``, else the entries of
    kind chaotic_band in ``bands``."""
    found = summary.get("chaotic_bands") or [b for b in summary.get("bands") or []
                                             if isinstance(b, dict) and b.get("kind") == "chaotic_band"]
    return [b for b in found if isinstance(b, dict)]


def bands(summary: dict, others: list[str]) -> list[dict]:
    """Chaotic bands (:func:`chaotic_band_entries`): each with its line
    label, its edges and its periodic windows."""
    return [{"line": values_label({a: b[a] for a in others if a in b}), "start": b.get("omega_start"),
             "end": b.get("omega_end"), "windows": b.get("windows") or []}
            for b in chaotic_band_entries(summary)]


def _counts(values) -> dict[str, int]:
    labels, counts = np.unique(np.asarray(values).astype(str).ravel(), return_counts=True)
    return dict(zip(labels.tolist(), counts.tolist()))


def _regimes(ds) -> dict:
    """Motion classes by palette group and impact regimes, with their point counts."""
    motion = []
    if "motion" in ds:
        counts = _counts(ds["motion"].values)
        motion = [{"group": g, "colour": colour, "count": sum(counts[c] for c in members),
                   "classes": [(c, counts[c]) for c in members]}
                  for g, (colour, members) in figures.motion_groups(list(counts)).items()]
    impact = []
    if "impact" in ds:
        counts = _counts(ds["impact"].values)
        impact = [{"regime": figures.IMPACT_LABELS[r], "colour": colour, "count": counts[r]}
                  for r, colour in figures.IMPACT_PALETTE.items() if r in counts]
    return {"motion": motion, "n_classes": sum(len(g["classes"]) for g in motion), "impact": impact}


def overview(ds, summary: dict, line_keys: list[str], peak_dlf: dict | None) -> dict:
    """The summary box: regimes (motion classes and impact regimes, with
    counts), chaotic bands, located points by kind, hysteresis and
    multistability intervals per line (summary ``hysteresis`` and
    ``multistable`` when present), and the largest dynamic load factor."""
    def line(entry: dict) -> str:
        return _line_label({k: entry[k] for k in line_keys if k in entry}) if line_keys else ""
    kinds: dict[str, int] = {}
    for m in summary.get("bifurcations") or []:
        kinds[m.get("kind") or "—"] = kinds.get(m.get("kind") or "—", 0) + 1
    return {
        **_regimes(ds),
        "bands": [{"line": line(b), "start": b.get("omega_start"), "end": b.get("omega_end"),
                   "windows": len(b.get("windows") or [])} for b in chaotic_band_entries(summary)],
        "kinds": [{"kind": k, "glyph": figures.KIND_GLYPHS.get(k, "✚"), "count": n} for k, n in kinds.items()],
        "n_located": sum(kinds.values()),
        "hysteresis": [{"line": line(h), "lo": h.get("omega_lo"), "hi": h.get("omega_hi")}
                       for h in summary.get("hysteresis") or [] if isinstance(h, dict)],
        "multistable": [{"line": line(m), "intervals": [iv for iv in m.get("intervals") or [] if len(iv) == 2]}
                        for m in summary.get("multistable") or [] if isinstance(m, dict)],
        "dlf": peak_dlf,
    }


def set_aside(summary: dict, others: list[str]) -> list[dict]:
    """Label changes that are not bifurcations of one branch: switches between
    coexisting attractors."""
    why = {"attractor_switches": "the left attractor persists: a switch between coexisting attractors"}
    return [{**dict.fromkeys(_MARK_KEYS), **r, "line": values_label({a: r[a] for a in others if a in r}),
             "why": text} for key, text in why.items() for r in summary.get(key) or []]


def fold(groups: list[dict], shown: int = MAX_LOCATED_SHOWN) -> dict:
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


def diverged(ds) -> dict:
    codes = json.loads(ds.attrs.get("status_codes", "{}"))
    flat = ds["failed"].values.ravel()
    idx = np.flatnonzero(flat)
    dims = list(ds["failed"].dims)
    rows = []
    for i in idx[:MAX_LISTED_DIVERGED]:
        where = dict(zip(dims, np.unravel_index(i, ds["failed"].shape)))
        point = ds.isel(where)
        shown = {d: num(point[d].item()) if d != "direction" else point[d].item() for d in dims}
        rows.append({"where": ", ".join(f"{SYMBOLS.get(d, d)} = {shown[d]}" for d in dims),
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


def spectra(summary: dict, study) -> dict | None:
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


def expect(summary: dict, line_keys: list[str]) -> list[dict]:
    """Rows of the expected-against-measured table, each with its line label."""
    return [{**dict.fromkeys(_EXPECT_KEYS), **e, "line": _line_label({k: e[k] for k in line_keys if k in e})}
            for e in summary.get("expect") or []]


def check(out: Path, spec_hash: str | None) -> dict | None:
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
                      **_check_numbers(r.get("difference"), r.get("tolerance")),
                      "status": r.get("status") or "—"} for r in rows]}


def _check_numbers(difference, tolerance) -> dict:
    """A check row's difference and tolerance as text, with the digits that
    tell them apart (:func:`bevel_taichi.textable.telling_digits`)."""
    def real(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)

    d = telling_digits(difference if real(difference) else None, tolerance if real(tolerance) else None)
    return {"difference_text": f"{difference:+.{d}e}" if real(difference) else "—",
            "tolerance_text": f"{tolerance:.{d if d > 2 else 1}e}" if real(tolerance) else "—"}
