"""The report's one Jinja2 environment (autoescape on, strict undefined)
and every filter the templates use: numbers, percentages, seconds, rates,
axes, YAML, data URIs and parameter symbols."""

from __future__ import annotations

import base64
import functools
import math
from importlib import resources
from pathlib import Path

import jinja2
import numpy as np
import yaml

from ..errors import RunError
from ..model import SYMBOLS

__all__ = ["MAP_THRESHOLD", "TEMPLATE", "axis_text", "data_uri", "environment", "num", "pct", "rate", "rpm", "seconds",
           "template_dir", "to_yaml"]

TEMPLATE = "report.html.j2"
#: An axis with at most this many values is written out in full; the report
#: draws two-parameter maps when the densest other axis has more.
MAP_THRESHOLD = 6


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


def num(value, digits: int = 4) -> str:
    """A number with ``digits`` significant digits; '—' for None and NaN."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return f"{value:,}".replace(",", "\u2009")
    return f"{float(value):.{digits}g}".replace("-", "−")


def rpm(value) -> str:
    """A speed in rpm, to the nearest rpm (thin-space thousands); '—' for None and NaN."""
    if value is None or not math.isfinite(value):
        return "—"
    return f"{round(value):,}".replace(",", "\u2009")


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
    """A data URI of image bytes: PNG by its signature, else SVG."""
    kind = "png" if data.startswith(b"\x89PNG") else "svg+xml"
    return f"data:image/{kind};base64," + base64.b64encode(data).decode("ascii")


@functools.cache
def environment() -> jinja2.Environment:
    """The report's Jinja environment; every custom filter is registered here."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(template_dir()), autoescape=True,
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters.update(num=num, rpm=rpm, pct=pct, seconds=seconds, rate=rate, axis_text=axis_text,
                       yaml=to_yaml, data_uri=data_uri, sym=lambda name: SYMBOLS.get(name, name))
    return env
