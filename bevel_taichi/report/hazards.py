"""The hazards table of the report's "At a glance": the speed ranges to avoid.

An engineer's first question of a sweep is at what speeds the gear pair is
dangerous, and how much worse the load gets there. This module answers it
from the stored results alone, one row per range and line (other-axis
values, and the direction of a continuation run both ways):

- ``impacts``: grid points whose impact regime (results ``impact``) is
  single- or double-sided, i.e. the teeth separate and strike again;
- ``double_sided``: points with back-flank impacts (double-sided);
- ``chaos``: the summary's chaotic bands (else contiguous CH points);
- ``load_factor``: points where the dynamic load factor max F / f_g
  exceeds ``report.load_factor_limit``;
- ``jump``: each located fold or jump, with its size in the quantities that
  matter: peak-to-peak x_n and the max load factor on the grid points either
  side of its bracket (before and after, in the sweep's direction);
- ``hysteresis``: each hysteresis loop of the summary, its two ends, and
  which orbit an up-sweep and a down-sweep see inside it.

Ranges are given by the grid points they hold (a range ends between its last
point and the next one). Speeds are in pinion rpm from
:func:`bevel_taichi.model.units`, beside the dimensionless omega.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..model import SYMBOLS, Units
from .environment import num

__all__ = ["JUMP_KINDS", "LABELS", "runs", "table"]

#: Located kinds whose crossing is a jump of the response.
JUMP_KINDS = ("fold", "jump")
#: Row kinds in table order, each with its label on the page.
LABELS = {"impacts": "impacts", "double_sided": "double-sided impacts", "chaos": "chaos",
          "load_factor": "load factor above the limit", "jump": "jump", "hysteresis": "hysteresis loop"}


def runs(mask) -> list[tuple[int, int]]:
    """(first, last) indices of each run of True in the 1-d ``mask``."""
    m = np.asarray(mask, bool)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], m.astype(np.int8), [0]))))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def _on_line(entry: dict, values: dict) -> bool:
    return all(np.isclose(entry[a], v) if not isinstance(v, str) else entry[a] == v
               for a, v in values.items() if a in entry)


def _lines(ds) -> list[tuple[dict, dict]]:
    """(isel, values) for every line along omega: each combination of the
    other dimensions of ``failed`` (direction included)."""
    dims = [d for d in ds["failed"].dims if d != "omega"]
    out = []
    for index in itertools.product(*(range(ds.sizes[d]) for d in dims)):
        values = {d: (ds[d].values[i].item() if d == "direction" else float(ds[d].values[i]))
                  for d, i in zip(dims, index)}
        out.append((dict(zip(dims, index)), values))
    return out


def _label(values: dict) -> str:
    return ", ".join(str(v) if k == "direction" else f"{SYMBOLS.get(k, k)} = {num(v)}" for k, v in values.items())


def _state(sub, i: int, f_g: float) -> dict:
    """Peak-to-peak x_n (and in µm by the caller) and max F / f_g at grid index ``i``."""
    pp = float(sub["x_n_max"].values[i] - sub["x_n_min"].values[i])
    dlf = float(sub["F_max"].values[i] / f_g) if "F_max" in sub else None
    motion = str(sub["motion"].values[i]) if "motion" in sub else None
    return {"omega": float(sub["omega"].values[i]), "pp": pp, "dlf": dlf, "motion": motion}


def _row(kind: str, line: str, lo: float, hi: float, units: Units | None, detail: str, **extra) -> dict:
    return {"kind": kind, "label": LABELS[kind], "line": line, "omega_lo": lo, "omega_hi": hi,
            "rpm_lo": None if units is None else float(units.rpm(lo)),
            "rpm_hi": None if units is None else float(units.rpm(hi)), "detail": detail, **extra}


def _pp_text(pp: float, units: Units | None) -> str:
    return num(pp, 3) + ("" if units is None else f" ({num(float(units.micrometres(pp)), 3)} µm)")


def _jump(m: dict, sub, f_g: float, units: Units | None, direction: str, line: str) -> dict | None:
    """The row of a located fold or jump: the states on the grid points
    just outside its bracket, before and after in the sweep's direction."""
    xs = sub["omega"].values
    below = np.flatnonzero(xs <= m.get("omega_lo", m["omega"]) + 1e-12)
    above = np.flatnonzero(xs >= m.get("omega_hi", m["omega"]) - 1e-12)
    if not below.size or not above.size:
        return None
    first, second = _state(sub, int(below[-1]), f_g), _state(sub, int(above[0]), f_g)
    before, after = (second, first) if direction == "down" else (first, second)
    parts = [f"{SYMBOLS['x_n']} peak-to-peak {_pp_text(before['pp'], units)} → {_pp_text(after['pp'], units)}"]
    if before["dlf"] is not None:
        parts.append(f"max {SYMBOLS['F']}/{SYMBOLS['f_g']} {num(before['dlf'], 3)} → {num(after['dlf'], 3)}")
    if before["motion"] and after["motion"]:
        parts.append(f"{before['motion']} → {after['motion']}")
    grows = after["pp"] > before["pp"]
    sense = "onto a larger orbit" if grows else "onto a smaller orbit"
    row = _row("jump", line, m["omega"], m["omega"], units, f"{sense}: " + "; ".join(parts),
               n=m.get("n"), before=before, after=after)
    row["label"] = "jump" if m["kind"] == "jump" else f"jump ({m['kind'].replace('_', ' ')})"
    return row


def _loop(h: dict, ds, sel: dict, f_g: float, units: Units | None, line: str) -> dict:
    """The row of a hysteresis loop: its ends and the orbit each sweep
    direction sees inside it (larger or smaller peak-to-peak x_n)."""
    lo, hi = float(h["omega_lo"]), float(h["omega_hi"])
    up, down = h.get("jump_up"), h.get("jump_down")
    text = []
    if "direction" in ds.dims and {"up", "down"} <= set(ds["direction"].values.tolist()):
        inside = {}
        for d in ("up", "down"):
            sub = ds.isel(sel).sel(direction=d)
            xs = sub["omega"].values
            keep = (xs >= lo) & (xs <= hi)
            pp = (sub["x_n_max"] - sub["x_n_min"]).values[keep]
            inside[d] = float(np.nanmean(pp)) if keep.any() and np.isfinite(pp).any() else None
        if None not in inside.values():
            size = {d: "larger" if inside[d] >= max(inside.values()) else "smaller" for d in inside}
            text.append(f"an up-sweep stays on the {size['up']} orbit (mean {SYMBOLS['x_n']} peak-to-peak "
                        f"{_pp_text(inside['up'], units)})" + (f" to {SYMBOLS['omega']} {num(up, 4)}" if up else ""))
            text.append(f"a down-sweep stays on the {size['down']} orbit ({_pp_text(inside['down'], units)})"
                        + (f" down to {SYMBOLS['omega']} {num(down, 4)}" if down else ""))
    if not text:
        text.append(f"the up-sweep jumps at {num(up, 4)}, the down-sweep at {num(down, 4)}")
    return _row("hysteresis", line, lo, hi, units, "; ".join(text), jump_up=up, jump_down=down)


def table(ds, summary: dict, base_fg: float, units: Units | None, limit: float, marks: list[dict],
          sweep: str = "up") -> dict:
    """The hazards: ``rows`` (in the kinds' order, then line and omega),
    ``limit``, and ``one_way`` (a one-way continuation with a jump: a sweep
    the other way may stay on the other orbit past it). ``sweep`` is the
    direction of a run without a direction dimension."""
    if "omega" not in ds["failed"].dims:        # ranges are along the speed: none without an omega axis
        return {"rows": [], "limit": limit, "units": False, "one_way": False, "along": False}
    rows, xs = [], ds["omega"].values
    bands = [b for b in summary.get("chaotic_bands") or [] if isinstance(b, dict)]
    loops = [h for h in summary.get("hysteresis") or [] if isinstance(h, dict)]
    for sel, values in _lines(ds):
        sub, line = ds.isel(sel), _label(values)
        f_g = values.get("f_g", base_fg)
        ok = ~sub["failed"].values
        if "impact" in sub:
            regime = sub["impact"].values.astype(str)
            for kind, mask in (("impacts", np.isin(regime, ["single_sided", "double_sided"])),
                               ("double_sided", regime == "double_sided")):
                for a, b in runs(mask & ok):
                    rows.append(_row(kind, line, xs[a], xs[b], units, f"{b - a + 1} grid point{'s' * (b > a)}"))
        on = [b for b in bands if _on_line(b, values)]
        if on:
            for band in on:
                w = len(band.get("windows") or [])
                rows.append(_row("chaos", line, band["omega_start"], band["omega_end"], units,
                                 f"{w} periodic window{'s' * (w != 1)} inside" if w else "no periodic window"))
        elif "motion" in sub:
            for a, b in runs(sub["motion"].values.astype(str) == "CH"):
                rows.append(_row("chaos", line, xs[a], xs[b], units, f"{b - a + 1} chaotic grid point{'s' * (b > a)}"))
        if "F_max" in sub:
            dlf = np.where(ok, sub["F_max"].values / f_g, np.nan)
            for a, b in runs(dlf > limit):
                i = a + int(np.nanargmax(dlf[a:b + 1]))
                rows.append(_row("load_factor", line, xs[a], xs[b], units,
                                 f"max {SYMBOLS['F']}/{SYMBOLS['f_g']} = {num(float(dlf[i]), 3)} at "
                                 f"{SYMBOLS['omega']} {num(float(xs[i]), 4)}", peak=float(dlf[i])))
        direction = str(values.get("direction", sweep))
        for m in marks:
            if m.get("kind") in JUMP_KINDS and m.get("omega") is not None and _on_line(m, values) \
                    and (m.get("direction") in (None, direction)):
                row = _jump(m, sub, f_g, units, direction, line)
                if row:
                    rows.append(row)
        if "direction" not in values:
            for h in (h for h in loops if _on_line(h, values)):
                rows.append(_loop(h, ds, sel, f_g, units, line))
    if "direction" in ds.dims:      # a loop belongs to both directions: once per other-axis line
        seen = set()
        for sel, values in _lines(ds):
            rest = {k: v for k, v in values.items() if k != "direction"}
            key = tuple(rest.items())
            if key in seen:
                continue
            seen.add(key)
            sel = {k: v for k, v in sel.items() if k != "direction"}
            for h in (h for h in loops if _on_line(h, rest)):
                rows.append(_loop(h, ds, sel, rest.get("f_g", base_fg), units, _label(rest)))
    order = list(LABELS)
    rows.sort(key=lambda r: (order.index(r["kind"]), r["line"], r["omega_lo"]))
    directions = set(ds["direction"].values.tolist()) if "direction" in ds.dims else {None}
    one_way = len(directions) == 1
    return {"rows": rows, "limit": limit, "units": units is not None, "along": True,
            "one_way": one_way and any(r["kind"] == "jump" for r in rows)}
