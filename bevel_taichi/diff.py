"""What changed between two runs of a study (``bevel-taichi diff OUT_A OUT_B``).

The question after every edit of a study: which spec values changed, which
located bifurcation points moved, appeared or disappeared, and where the
motion class of a grid point changed. :func:`diff_runs` reads two results
directories (it never simulates) and returns a :class:`RunDiff`.

Located points are paired across the runs by kind and line, one to one,
nearest omega first, within the capture distance ``capture`` (default
:data:`CAPTURE_DISTANCE`: an edit of a study moves its points by a few
hundredths, and a point that moved is one point, not one removed and one
added); a paired point is ``same`` within ``tolerance`` and ``moved`` beyond
it (shown as "moved +0.045"); unpaired points are ``removed`` (in A only) or
``added`` (in B only). Motion classes are compared point by point when both
runs have the same grid, else by their counts.

The text table cuts long spec values to :data:`TEXT_WIDTH` characters, so
that one long value does not set the width of every row; the HTML page
shows them whole.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import store
from .errors import InputError
from .regression import on_line
from .textable import aligned

__all__ = ["CAPTURE_DISTANCE", "MAX_LISTED", "TEXT_WIDTH", "TOLERANCE", "RunDiff", "cut", "diff_runs", "line_text",
           "motion_changes", "point_changes", "spec_changes", "status_text", "text"]

#: Located points within this distance in omega count as the same point.
TOLERANCE = 1e-3
#: Located points of one kind and line this far apart in omega, or nearer, may be one point that moved.
CAPTURE_DISTANCE = 0.1
#: Spec values longer than this are cut (with "…") in the text table.
TEXT_WIDTH = 40
#: Motion changes listed one by one (the rest are counted).
MAX_LISTED = 20


@dataclass
class RunDiff:
    """The differences between run A and run B (see module docs)."""

    a: Path
    b: Path
    spec: list[tuple[str, str, str]]                 # (key path, value in A, value in B)
    points: list[dict]                              # kind, line, omega_a, omega_b, status
    motion_changes: list[dict] = field(default_factory=list)   # grid values, motion_a, motion_b
    n_motion_changes: int | None = None             # None: grids differ, compared by counts
    motion_counts: dict = field(default_factory=dict)          # label -> (count A, count B)
    capture: float = CAPTURE_DISTANCE                           # the pairing's reach in omega

    @property
    def unchanged(self) -> bool:
        return (not self.spec and all(p["status"] == "same" for p in self.points)
                and not self.n_motion_changes
                and all(a == b for a, b in self.motion_counts.values()))


def _flat(value, prefix: str = "") -> dict[str, object]:
    """A nested spec mapping as {dotted key: leaf value}; lists of numbers stay leaves."""
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            out.update(_flat(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: value}


def _show(value) -> str:
    if isinstance(value, list) and len(value) > 6 and all(isinstance(v, (int, float)) for v in value):
        return f"{len(value)} values {value[0]:g} .. {value[-1]:g}"
    return json.dumps(value) if not isinstance(value, str) else value


def spec_changes(spec_a: Mapping, spec_b: Mapping) -> list[tuple[str, str, str]]:
    """(key, A, B) for every spec value that differs; '—' where a key is absent."""
    a, b = _flat(spec_a), _flat(spec_b)
    return [(k, _show(a[k]) if k in a else "—", _show(b[k]) if k in b else "—")
            for k in sorted(set(a) | set(b)) if a.get(k, object()) != b.get(k, object())
            and k != "output"]


def _line(record: Mapping, keys: list[str]) -> dict:
    return {k: record[k] for k in keys if k in record}


def point_changes(points_a: list[Mapping], points_b: list[Mapping], line_keys: list[str], *,
                  tolerance: float = TOLERANCE, capture: float = CAPTURE_DISTANCE) -> list[dict]:
    """Located points of A and B paired (see module docs), in A's order, then
    B's additions; a paired row has ``shift`` = omega B - omega A."""
    lines_a = [_line(p, line_keys) for p in points_a]
    candidates = sorted((abs(float(q["omega"]) - float(p["omega"])), i, j)
                        for i, p in enumerate(points_a) for j, q in enumerate(points_b)
                        if q["kind"] == p["kind"] and on_line(lines_a[i], q)
                        and abs(float(q["omega"]) - float(p["omega"])) <= capture)
    paired, used = {}, set()
    for _, i, j in candidates:
        if i not in paired and j not in used:
            paired[i] = j
            used.add(j)
    rows = []
    for i, p in enumerate(points_a):
        omega_a, j = float(p["omega"]), paired.get(i)
        omega_b = None if j is None else float(points_b[j]["omega"])
        shift = None if j is None else omega_b - omega_a
        status = "removed" if j is None else "same" if abs(shift) <= tolerance else "moved"
        rows.append({"kind": p["kind"], "line": lines_a[i], "omega_a": omega_a, "omega_b": omega_b,
                     "shift": shift, "status": status})
    rows += [{"kind": q["kind"], "line": _line(q, line_keys), "omega_a": None, "omega_b": float(q["omega"]),
              "shift": None, "status": "added"} for j, q in enumerate(points_b) if j not in used]
    return rows


def status_text(row: Mapping) -> str:
    """``moved +0.045`` for a moved point, else its status."""
    return f"moved {row['shift']:+.3g}" if row["status"] == "moved" else row["status"]


def cut(value: str, width: int = TEXT_WIDTH) -> str:
    """``value`` cut to ``width`` characters, the cut marked with "…"."""
    return value if len(value) <= width else value[: width - 1] + "…"


def _same_grid(ds_a, ds_b) -> bool:
    if ds_a["motion"].dims != ds_b["motion"].dims:
        return False
    return all(np.array_equal(ds_a[d].values, ds_b[d].values) for d in ds_a["motion"].dims)


def motion_changes(ds_a, ds_b) -> tuple[list[dict], int]:
    """(the first MAX_LISTED grid points whose motion differs, how many differ)."""
    a, b = ds_a["motion"].values, ds_b["motion"].values
    differ = np.argwhere(a != b)
    dims = ds_a["motion"].dims
    listed = [{**{d: (ds_a[d].values[i].item()) for d, i in zip(dims, idx)},
               "motion_a": str(a[tuple(idx)]), "motion_b": str(b[tuple(idx)])} for idx in differ[:MAX_LISTED]]
    return listed, int(len(differ))


def _read(out: Path):
    missing = [n for n in (store.RESULTS, store.SUMMARY) if not (out / n).exists()]
    if missing:
        raise InputError(f"{out}: no {' or '.join(missing)} here: not a results directory")
    return store.read(out)


def diff_runs(a, b, *, tolerance: float = TOLERANCE, capture: float = CAPTURE_DISTANCE) -> RunDiff:
    """Compare the results directories ``a`` and ``b`` (see module docs)."""
    a, b = Path(a), Path(b)
    (ds_a, sum_a), (ds_b, sum_b) = _read(a), _read(b)
    spec_a, spec_b = json.loads(ds_a.attrs["spec"]), json.loads(ds_b.attrs["spec"])
    keys = sorted({k for s in (spec_a, spec_b) for k in s["sweep"] if k != "omega"}) + ["direction"]
    points = point_changes(sum_a.get("bifurcations") or [], sum_b.get("bifurcations") or [], keys,
                           tolerance=tolerance, capture=capture)
    result = RunDiff(a, b, spec_changes(spec_a, spec_b), points, capture=capture)
    counts_a, counts_b = sum_a.get("motion_counts") or {}, sum_b.get("motion_counts") or {}
    result.motion_counts = {k: (counts_a.get(k, 0), counts_b.get(k, 0)) for k in sorted(set(counts_a) | set(counts_b))}
    if "motion" in ds_a and "motion" in ds_b and _same_grid(ds_a, ds_b):
        result.motion_changes, result.n_motion_changes = motion_changes(ds_a, ds_b)
    return result


def _num(x) -> str:
    return "-" if x is None else f"{x:.5f}"


def line_text(line: Mapping) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in line.items()) or "-"


def text(d: RunDiff) -> str:
    """The differences as plain text: spec, located points, motion."""
    out = [f"A: {d.a}", f"B: {d.b}", ""]
    out += (["spec: unchanged"] if not d.spec else
            ["spec changes:"] + ["  " + x for x in aligned(("key", "A", "B"),
                                                            [(k, cut(a), cut(b)) for k, a, b in d.spec])])
    rows = [(p["kind"], line_text(p["line"]), _num(p["omega_a"]), _num(p["omega_b"]),
             "-" if None in (p["omega_a"], p["omega_b"]) else f"{p['omega_b'] - p['omega_a']:+.2e}",
             status_text(p)) for p in d.points]
    tally = {s: sum(p["status"] == s for p in d.points) for s in ("same", "moved", "removed", "added")}
    out += ["", "located points: " + ", ".join(f"{n} {s}" for s, n in tally.items())]
    if rows:
        drop = () if any(p["line"] for p in d.points) else ("line",)
        out += ["  " + x for x in aligned(("kind", "line", "omega A", "omega B", "difference", "status"),
                                          rows, drop=drop)]
    counts = ", ".join(f"{k} {a} -> {b}" for k, (a, b) in d.motion_counts.items() if a != b)
    out += ["", f"motion counts: {counts or 'unchanged'}"]
    if d.n_motion_changes is None:
        out.append("motion per grid point: not compared (the grids differ)")
    else:
        out.append(f"motion per grid point: {d.n_motion_changes} changed")
        out += ["  " + ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                                 for k, v in c.items() if k not in ("motion_a", "motion_b"))
                + f": {c['motion_a']} -> {c['motion_b']}" for c in d.motion_changes]
        if d.n_motion_changes > len(d.motion_changes):
            out.append(f"  ... and {d.n_motion_changes - len(d.motion_changes)} more")
    return "\n".join(out)
