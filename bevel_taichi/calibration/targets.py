"""Scoring one candidate's measurement against the calibration targets (pure).

``records`` are bifurcation entries as in summary.json; ``points`` the grid
points as mappings with omega, motion, impact and the line keys. Every
target costs ``weight`` times its distance (docs/calibration.md):

* a point target: ``|omega_m - omega|``, omega_m the nearest located point
  of that kind on the line, or ``missing_penalty`` when there is none;
* a ``sequence``: per event, the first located point of its kind (and sense,
  when ``from``/``to`` are given) after the previous event's point, or the
  last one with ``last: true``; it costs the event's weight times
  ``|omega_m - omega|``, or the penalty when no such point follows. The
  nearest point of a kind does not count: a point before the previous event
  cannot stand for a later one;
* ``no_chaos``: the fraction of the interval's grid points classified CH,
  plus ``CLAIM_PENALTY`` per chaos_onset located inside;
* ``motion`` / ``impact``: the fraction of the interval's grid points not in
  the claimed class, plus ``CLAIM_PENALTY`` per located point inside that
  leaves or enters it (a change the grid steps over);
* ``present``: 0 when a located point of kind ``event`` lies inside, else 1;
* ``shift``: the first located point of kind ``event`` inside (the last
  with ``last``; ``to`` narrows its sense) on the line and on the
  ``reference`` line; 0 when the line's lies ``shift`` = [low, high] from
  the reference's, else how far it falls outside; 1 when either is missing.
  It scores claims of the form "unaffected" (within +-0.01) or "earlier";
* ``amplitude``: the largest point-by-point drop of peak-to-peak x_n from the
  ``reference`` line to the line, 1 - a/a_ref over the interval's grid
  omegas, against ``reduction``: |largest - reduction|. It scores "a higher
  damping reduces the amplitudes by up to 30 %".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..regression import nearest, on_line
from ..vocabulary import CONTACT_KINDS

__all__ = ["CLAIM_PENALTY", "ONSET_PENALTY", "amplitude_distance", "claim_distance", "describe", "distance",
           "reference_line", "score", "sequence_distance", "shift_distance", "target_line", "target_problems"]

#: Cost per located point that breaks an interval claim (a chaos_onset inside
#: a no_chaos interval, a change of motion or impact class inside a claim).
CLAIM_PENALTY = 0.25
ONSET_PENALTY = CLAIM_PENALTY

_IMPACT_KINDS = CONTACT_KINDS


def target_line(target) -> dict:
    """The line keys of a target (its extra keys: other axes' values)."""
    return dict(target.model_extra or {})


def _matches(event, record: Mapping) -> bool:
    return (record["kind"] in event.kinds
            and (event.from_ is None or record.get("from") == event.from_)
            and (event.to is None or record.get("to") == event.to))


def sequence_distance(events, records: Sequence[Mapping], *, missing_penalty: float) -> tuple[float, list[dict]]:
    """(sum of weight * distance, one entry per event) of an ordered sequence
    on one line's records (sorted by omega here)."""
    ordered = sorted(records, key=lambda r: r["omega"])
    after, total, out = -np.inf, 0.0, []
    for e in events:
        later = [r for r in ordered if r["omega"] > after and _matches(e, r)]
        got = (later[-1] if e.last else later[0]) if later else None
        if got is None:
            d, measured = missing_penalty, {"omega": None}
        else:
            after = float(got["omega"])
            d, measured = abs(after - e.omega), {"omega": after, "kind": got["kind"],
                                                 "from": got.get("from"), "to": got.get("to")}
        total += e.weight * d
        out.append({"kind": list(e.kinds), "omega": e.omega, "from": e.from_, "to": e.to, "last": e.last,
                    "weight": e.weight, "distance": d, "measured": measured})
    return total, out


def _inside(items, line, lo, hi):
    return [x for x in items if on_line(line, x) and lo <= x["omega"] <= hi]


def reference_line(target) -> dict:
    """The line a relative claim compares with: the target's line keys with
    those of ``reference`` in their place."""
    return {**target_line(target), **(target.reference or {})}


def _event_kinds(target) -> tuple[str, ...]:
    return (target.event,) if isinstance(target.event, str) else tuple(target.event)


def _picked(target, records, line) -> float | None:
    """omega of the first (``last``: the last) located point of the target's
    event kind and sense inside its interval on ``line``, or None."""
    found = sorted(float(r["omega"]) for r in _inside(records, line, target.omega_lo, target.omega_hi)
                   if r["kind"] in _event_kinds(target) and (target.to is None or r.get("to") == target.to))
    return (found[-1] if target.last else found[0]) if found else None


def shift_distance(target, records) -> tuple[float, dict]:
    """(distance, measured) of a ``shift`` claim: how far the line's point
    falls outside [low, high] from the reference line's."""
    here, there = _picked(target, records, target_line(target)), _picked(target, records, reference_line(target))
    if here is None or there is None:
        return 1.0, {"omega": here, "reference_omega": there, "shift": None}
    d = here - there
    low, high = target.shift
    return max(0.0, low - d, d - high), {"omega": here, "reference_omega": there, "shift": d}


def amplitude_distance(target, points) -> tuple[float, dict]:
    """(distance, measured) of an ``amplitude`` claim: the largest
    point-by-point drop of peak-to-peak x_n from the reference line to the
    line, on the grid omegas both hold, against ``reduction``; also each
    line's peak and the drop of the peak."""
    lo, hi = target.omega_lo, target.omega_hi
    ref = {round(p["omega"], 12): p["amplitude"] for p in _inside(points, reference_line(target), lo, hi)}
    pairs = [(p["omega"], p["amplitude"], ref[round(p["omega"], 12)])
             for p in _inside(points, target_line(target), lo, hi) if round(p["omega"], 12) in ref]
    pairs = [(w, a, r) for w, a, r in pairs if np.isfinite(a) and np.isfinite(r) and r > 0]
    if not pairs:
        return 1.0, {"largest": None, "at": None, "peak": None, "reference_peak": None, "peak_drop": None}
    drops = [1.0 - a / r for _, a, r in pairs]
    k = int(np.argmax(drops))
    peak, ref_peak = max(a for _, a, _ in pairs), max(r for _, _, r in pairs)
    return abs(drops[k] - target.reduction), {"largest": drops[k], "at": pairs[k][0], "peak": peak,
                                              "reference_peak": ref_peak, "peak_drop": 1.0 - peak / ref_peak}


def claim_distance(target, records, points) -> tuple[float, dict]:
    """(distance, what was measured) of an interval claim."""
    line, lo, hi, form = target_line(target), target.omega_lo, target.omega_hi, target.form
    if form == "shift":
        return shift_distance(target, records)
    if form == "amplitude":
        return amplitude_distance(target, points)
    grid = _inside(points, line, lo, hi)
    inside = _inside(records, line, lo, hi)
    if form == "present":
        kinds = (target.event,) if isinstance(target.event, str) else tuple(target.event)
        found = [float(r["omega"]) for r in inside if r["kind"] in kinds]
        return (0.0 if found else 1.0), {"found": found}
    if form == "no_chaos":
        bad = [p["motion"] == "CH" for p in grid]
        breaks = sum(r["kind"] == "chaos_onset" for r in inside)
        return ((float(np.mean(bad)) if grid else 1.0) + CLAIM_PENALTY * breaks,
                {"chaos_fraction": float(np.mean(bad)) if grid else 1.0, "chaos_onsets": int(breaks)})
    field, wanted = ("motion", target.motion) if form == "motion" else ("impact", target.impact)
    bad = [p[field] != wanted for p in grid]
    relevant = [r for r in inside if (r["kind"] in _IMPACT_KINDS) == (form == "impact")]
    breaks = sum(wanted in (r.get("from"), r.get("to")) and r.get("from") != r.get("to") for r in relevant)
    fraction = float(np.mean(bad)) if grid else 1.0
    return fraction + CLAIM_PENALTY * breaks, {"fraction_off": fraction, "breaks": int(breaks)}


def distance(target, records: Sequence[Mapping], points: Sequence[Mapping], *,
             missing_penalty: float) -> tuple[float, dict]:
    """(weighted distance of the target's own events, unweighted for claims
    and points; what was measured)."""
    line = target_line(target)
    form = target.form
    if form == "sequence":
        mine = [r for r in records if on_line(line, r)]
        total, events = sequence_distance(target.sequence, mine, missing_penalty=missing_penalty)
        return total, {"events": events}
    if form != "point":
        return claim_distance(target, records, points)
    i = nearest(target.kind, line, target.omega, records)
    if i is None:
        return missing_penalty, {"omega": None}
    omega = float(records[i]["omega"])
    return abs(omega - target.omega), {"omega": omega, "from": records[i].get("from"), "to": records[i].get("to")}


def describe(target) -> dict:
    """What a target asks, for the per-target details."""
    form = target.form
    where = ({"omega": target.omega} if form == "point" else {} if form == "sequence"
             else {"omega_lo": target.omega_lo, "omega_hi": target.omega_hi})
    extra = {"motion": target.motion} if form == "motion" else {"impact": target.impact} if form == "impact" \
        else {"event": target.event} if form == "present" else {}
    if form == "shift":
        extra = {"event": target.event, "to": target.to, "last": target.last, "reference": target.reference,
                 "shift": list(target.shift)}
    if form == "amplitude":
        extra = {"reference": target.reference, "reduction": target.reduction}
    return {"kind": "sequence" if form == "sequence" else target.kind, **where, **extra}


def score(targets, records: Sequence[Mapping], points: Sequence[Mapping], *,
          missing_penalty: float) -> tuple[float, list[dict]]:
    """(sum of weight * distance, one detail mapping per target)."""
    total, details = 0.0, []
    for t in targets:
        d, measured = distance(t, records, points, missing_penalty=missing_penalty)
        total += t.weight * d
        details.append({**describe(t), "line": target_line(t), "weight": t.weight, "distance": d,
                        "measured": measured})
    return total, details


def target_problems(target, at: str, omega: np.ndarray | None) -> list[tuple[str, str]]:
    """(key path, message) per way one target is malformed for an omega axis."""
    form, out = target.form, []
    if target.sequence is not None and target.kind is not None:
        return [(f"{at}.kind", "a sequence target takes no kind (each event has its own)")]
    if target.sequence is None and target.kind is None:
        return [(at, "a target needs a kind, or a sequence of events")]
    if form in ("sequence", "point"):
        if target.omega_lo is not None or target.omega_hi is not None:
            out.append((at, f"a {form} target takes no omega_lo/omega_hi"))
        if form == "point" and target.omega is None:
            out.append((at, f"a {target.kind} target needs omega (and no omega_lo/omega_hi)"))
        if form == "sequence" and target.omega is not None:
            out.append((f"{at}.omega", "a sequence target takes no omega (each event has its own)"))
        if form == "sequence":
            ws = [e.omega for e in target.sequence]
            out += [(f"{at}.sequence.{i}.omega", f"events must be in increasing omega ({ws[i]:g} after "
                     f"{ws[i - 1]:g})") for i in range(1, len(ws)) if ws[i] <= ws[i - 1]]
    else:
        if target.omega is not None or target.omega_lo is None or target.omega_hi is None \
                or not target.omega_lo < target.omega_hi:
            out.append((at, f"{form} needs omega_lo < omega_hi (and no omega)"))
        elif omega is not None and not np.any((omega >= target.omega_lo) & (omega <= target.omega_hi)):
            out.append((at, f"no grid omega lies in [{target.omega_lo}, {target.omega_hi}]"))
        needs = {"motion": ("motion",), "impact": ("impact",), "present": ("event",),
                 "shift": ("event", "reference", "shift"), "amplitude": ("reference", "reduction")}.get(form, ())
        out += [(at, f"a {form} claim needs '{n}'") for n in needs if getattr(target, n) is None]
        if form == "shift" and target.shift is not None and not target.shift[0] <= target.shift[1]:
            out.append((f"{at}.shift", f"shift must be [low, high] with low <= high (got {target.shift})"))
    owners = {"motion": ("motion",), "impact": ("impact",), "event": ("present", "shift"), "to": ("shift",),
              "reference": ("shift", "amplitude"), "shift": ("shift",), "reduction": ("amplitude",)}
    for name, forms in owners.items():
        if getattr(target, name) is not None and form not in forms:
            out.append((f"{at}.{name}", f"'{name}' belongs to a {' or '.join(forms)} claim"))
    if target.last and form != "shift":
        out.append((f"{at}.last", "'last' belongs to a shift claim (in a sequence, to an event)"))
    return out
