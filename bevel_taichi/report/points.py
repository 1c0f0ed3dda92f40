"""The side table of the representative points (summary ``points`` entries
written by :mod:`bevel_taichi.representative`): per point its regime and
how it was chosen, the motion class, λ₁ ± its standard error, the full
Lyapunov spectrum with its Kaplan–Yorke dimension, the Floquet multipliers
of a periodic point and the impacts per mesh period. The figures of the
same points are the report's "Trajectories" (render._points)."""

from __future__ import annotations

import numpy as np

from ..model import PARAM_NAMES
from .environment import num
from .tables import values_label

__all__ = ["row", "section"]

#: Keys of an entry that make it a representative point (bevel-taichi
#: point's own pages carry no regime).
_MARK = "regime"


def _complex(m: complex) -> str:
    """``−0.71 + 0.58i`` (the report's number format)."""
    if m.imag == 0:
        return num(m.real)
    return f"{num(m.real)} {'+' if m.imag > 0 else '−'} {num(abs(m.imag))}i"


def _multipliers(pairs) -> dict | None:
    """|μ| max, whether the orbit is stable (every |μ| < 1) and the
    multipliers as text, largest modulus first; None without multipliers."""
    if not pairs:
        return None
    mu = [complex(re, im) for re, im in pairs]
    top = max(abs(m) for m in mu)
    return {"abs_max": top, "stable": top < 1.0, "text": [_complex(m) for m in mu]}


def row(entry: dict) -> dict:
    """One table row of a summary ``points`` entry."""
    values = {k: entry[k] for k in sorted((k for k in PARAM_NAMES if k in entry), key=lambda k: k != "omega")}
    title = values_label(values) + (f", {entry['direction']}" if entry.get("direction") else "")
    exps = entry.get("exponents") or []
    return {"title": title, "regime": entry.get("regime") or "—", "chosen": entry.get("chosen", ""),
            "run": entry.get("run"), "motion": entry.get("motion") or "—",
            "lle": entry.get("lle"), "lle_se": entry.get("lle_se"), "exponents": exps,
            "exponents_sum": float(np.sum(exps)) if exps else None,
            "kaplan_yorke": entry.get("kaplan_yorke"), "floquet": _multipliers(entry.get("floquet")),
            "front": entry.get("impacts_front"), "back": entry.get("impacts_back"),
            "back_contact": entry.get("back_contact_fraction"),
            "v_max": entry.get("impact_velocity_max"), "v_mean": entry.get("impact_velocity_mean")}


def section(summary: dict, study) -> dict | None:
    """The table's context (None without representative points): its rows
    and the windows the figures and spectra come from."""
    entries = [p for p in summary.get("points") or [] if _MARK in p]
    if not entries:
        return None
    return {"rows": [row(p) for p in entries], "spectrum_periods": study.analysis.spectrum_periods,
            "auto": study.report.auto_points, "requested": len(study.report.points)}
