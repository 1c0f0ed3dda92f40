"""The page of one point, ``OUT/point_<tag>.html`` (``bevel-taichi point``).

:func:`render_point` turns a :class:`~bevel_taichi.point.PointResult` into a
self-contained HTML page and the PNG of its figure; it writes nothing (the
caller does). The page uses the report's Jinja environment
(:func:`bevel_taichi.report.environment.environment`) and its stylesheet, and
shows where the integration started (the study's initial state, or the
sweep's state before the point), the attractors of a multi-start study,
the four panels of :func:`bevel_taichi.report.figures.point`, the
motion and impact class, the largest exponent over the recorded window, the
14-exponent spectrum over ``spectrum_periods`` periods with its sum and
Kaplan–Yorke dimension, and the parameter values.
"""

from __future__ import annotations

import datetime as dt

import numpy as np

from .._version import __version__
from ..model import DEFAULTS, PARAM_NAMES, SYMBOLS
from . import figures
from .environment import environment
from .render import point_data

__all__ = ["TEMPLATE", "render_point", "title_of"]

TEMPLATE = "point.html.j2"


def _parameter_rows(values: dict, study) -> list[dict]:
    """Every model parameter the point used; ``values`` (omega, axes, --set) first."""
    base = dict(study.base_parameters) if study is not None else {}
    used = {**base, **values}
    names = list(values) + [n for n in PARAM_NAMES if n in base and n not in values]
    return [{"name": n, "symbol": SYMBOLS.get(n, n), "value": used[n], "default": DEFAULTS.get(n),
             "point": n in values,
             "changed": not np.isclose(used[n], DEFAULTS.get(n, used[n]), rtol=1e-12, atol=0)}
            for n in names]


def _exponents(summary: dict) -> dict | None:
    exps = summary.get("exponents")
    if not exps:
        return None
    return {"rows": [{"i": i + 1, "value": v} for i, v in enumerate(exps)], "sum": float(np.sum(exps)),
            "kaplan_yorke": summary.get("kaplan_yorke")}


def title_of(values: dict) -> str:
    """``ω = 1.3, ξₚ = 0.08``: the point's values, omega first."""
    from .environment import num

    order = sorted(values, key=lambda k: k != "omega")
    return ", ".join(f"{SYMBOLS.get(k, k)} = {num(values[k])}" for k in order)


def render_point(result, study, png_file: str) -> tuple[str, bytes | None]:
    """(HTML, PNG bytes or None for a diverged point) of one point; the
    page names its figure ``png_file`` (relative to OUT)."""
    summary, values = result.summary, result.values
    title = title_of(values)
    png = figure = None
    if result.arrays:
        data = point_data(result.arrays, values["omega"])
        b = (study.base_parameters["b"] if study is not None else None) if "b" not in values else values["b"]
        png = figures.png(figures.point(data, title, b=b))
        figure = {"name": "point", "src": png, "file": png_file, "alt": f"trajectory at {title}",
                  "caption": f"Trajectory at {title}: time history, phase portrait ({SYMBOLS['x_n']}, "
                             f"{SYMBOLS['v_n']}) with the backlash ±{SYMBOLS['b']}, Poincaré map and "
                             f"amplitude spectrum (Hann window, frequency in multiples of the mesh frequency)"}
    start = summary.get("start") or {}
    starts = summary.get("starts")
    attractors = summary.get("attractors")
    ctx = {
        "title": title, "name": study.name if study is not None else "",
        "start_text": start.get("text") or "not recorded",
        "attractors": None if attractors is None else
        [{**a, "count": round(a["fraction"] * starts)} for a in attractors],
        "summary": summary, "fig": figure, "exponents": _exponents(summary),
        "parameters": _parameter_rows(values, study),
        "first_values": [{"symbol": SYMBOLS.get(k, k), "value": v} for k, v in result.first_values.items()],
        "rendered": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"), "version": __version__,
    }
    return environment().get_template(TEMPLATE).render(ctx), png
