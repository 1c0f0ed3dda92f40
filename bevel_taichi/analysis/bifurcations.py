"""Bifurcation points along omega lines: detection between neighbouring grid
points, then refinement by parallel bisection.

A *line* is the sequence of grid points along omega for fixed values of the
other axes (and one continuation direction), in the order it was swept.
Between neighbours a and b (a first) :func:`detect` reports:

* ``grazing``: the window minimum of x_n crosses the backlash b (contact loss
  begins or ends), between two non-chaotic points;
* ``double_sided_onset``: it crosses -b (back-side impacts begin or end);
* ``period_doubling`` Pn -> P2n, ``inverse_period_doubling`` P2n -> Pn;
* ``chaos_onset`` (-> CH, the exponent crosses the threshold with no period)
  and ``chaos_exit`` (CH ->);
* ``period_change``: any other change of motion class;
* ``jump``: the same periodic class on both sides, or a periodic side and
  an unresolved ("UN") one, with an amplitude (peak-to-peak x_n) difference
  above ``jump_threshold``: a discontinuity of the attractor, as at the ends
  of a hysteresis loop (where the attractor jumped onto may be one the
  classifier leaves unresolved; the step itself is evidence).

"UN" is no class, so a class change is never detected between a decided
point and an unresolved one; across a run of unresolved grid points the
bracket spans the run, from the last decided point before it to the first
after it (:func:`_across_unresolved`), so the change is located, to the
bracket between decided points when nothing nearer is decided, never lost.

:func:`refine` then shrinks every bracket [omega_a, omega_b] at once: each
round integrates ``points`` new omegas inside every active bracket (one
call of ``evaluate`` for all of them, i.e. one kernel launch family) and
keeps the sub-bracket where the point's state first differs from a's, until
the bracket is narrower than ``tol``; a bracket whose new points inside
are all unresolved ("UN") stops there, unrefined. Points that are points of one
continuation branch start from a's final state, so the refined point follows
the same branch. A jump bracket keeps the amplitude step: its new ends are
the last point on the left end's attractor and the first on the right
end's (an end's class, amplitude nearer that end's), the points between
(another class, or unresolved) kept in ``inside``; its evidence
(:func:`evidence`) is the amplitude step, from and to, and what lay
inside; it stops, unrefined, once a round finds no point on either
attractor, and only a grid bracket with nothing but unresolved points
inside is ``stalled``. A jump that turns out continuous (the amplitude step
falls below half the threshold) is dropped. Pure numpy: the caller's
``evaluate`` does the integrating.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from ..vocabulary import BRACKET_KINDS, CONTACT_KINDS, period_of

__all__ = ["KINDS", "LABEL_CHANGE", "Bracket", "Evaluate", "Point", "amplitude_step", "as_record", "detect", "evidence",
           "join_readings", "label_kind", "refine"]

#: The kinds a grid bracket of labels, contact margins or amplitudes is named by.
KINDS = BRACKET_KINDS


def label_kind(a: str, b: str) -> str | None:
    """The kind of a motion-class change a -> b (None: no change, or divergence)."""
    if a == b or "DIV" in (a, b) or "" in (a, b):
        return None
    pa, pb = period_of(a), period_of(b)
    if pa and pb:
        if pb == 2 * pa:
            return "period_doubling"
        if pa == 2 * pb:
            return "inverse_period_doubling"
        return "period_change"
    if b == "CH":
        return "chaos_onset"
    if a == "CH":
        return "chaos_exit"
    return "period_change"


@dataclass(frozen=True)
class Point:
    """What the detector needs to know of one integrated point."""

    omega: float
    motion: str
    x_n_min: float
    amplitude: float          # x_n_max - x_n_min over the window
    b: float
    impact: str = ""          # impact regime (analysis.impacts)
    state: object = None      # final state (continuation restarts), opaque here
    extra: dict = field(default_factory=dict)

    def side(self, criterion: str, ref: "Point", other: "Point") -> bool:
        """True when this point is on ``ref``'s side of the transition."""
        if criterion == "grazing":
            return (self.x_n_min > self.b) == (ref.x_n_min > ref.b)
        if criterion == "double_sided_onset":
            return (self.x_n_min >= -self.b) == (ref.x_n_min >= -ref.b)
        if criterion == "band":   # a chaotic band's edge: chaotic or not
            return (self.motion == "CH") == (ref.motion == "CH")
        return self.motion == ref.motion  # motion-class kinds


@dataclass(frozen=True)
class Bracket:
    """A transition between points a and b of one line (a first in sweep order)."""

    kind: str
    criterion: str            # grazing | double_sided_onset | jump | motion | band (a chaotic band's edge)
    line: object              # caller's line key (other axes, direction)
    a: Point
    b: Point
    refined: bool = False
    stalled: bool = False     # refinement stopped: only unresolved ("UN") points inside
    inside: tuple = ()        # jump: points between a and b on neither attractor (ascending omega)

    @property
    def width(self) -> float:
        return abs(self.b.omega - self.a.omega)


def _steady(p: Point) -> bool:
    return p.motion not in ("CH", "DIV", "")


def detect(line, points: list[Point], *, jump_threshold: float) -> list[Bracket]:
    """Brackets between neighbours of one line (points in sweep order)."""
    out = []
    for a, b in zip(points, points[1:]):
        if "DIV" in (a.motion, b.motion) or not (np.isfinite(a.x_n_min) and np.isfinite(b.x_n_min)):
            continue
        if _steady(a) and _steady(b):
            if (a.x_n_min > a.b) != (b.x_n_min > b.b):
                out.append(Bracket("grazing", "grazing", line, a, b))
            if (a.x_n_min >= -a.b) != (b.x_n_min >= -b.b):
                out.append(Bracket("double_sided_onset", "double_sided_onset", line, a, b))
        kind = label_kind(a.motion, b.motion)
        step = abs(b.amplitude - a.amplitude) > jump_threshold
        if kind is not None and "UN" not in (a.motion, b.motion):   # UN is no class: see _across_unresolved
            out.append(Bracket(kind, "motion", line, a, b))
        elif step and (period_of(a.motion) or _to_unresolved(a, b)):
            out.append(Bracket("jump", "jump", line, a, b))
    return out + _across_unresolved(line, points, out)


def _across_unresolved(line, points: list[Point], found: list[Bracket]) -> list[Bracket]:
    """Class changes across a run of unresolved ("UN") grid points: a
    bracket from the last decided point before the run to the first after
    it, when their classes differ. ``UN`` is no class, so no change is
    detected between neighbours there, yet the line changes class across
    the run; refinement then narrows the change, or finds only unresolved
    points and stops (``stalled``: located to the bracket between its
    decided ends), and the transition is reported either way. A run whose edge already carries a jump (an amplitude step
    onto or off the unresolved points) is that jump's evidence instead."""
    out, k = [], 0
    while k < len(points) - 1:
        if points[k + 1].motion != "UN" or points[k].motion in ("UN", "DIV", ""):
            k += 1
            continue
        end = next((j for j in range(k + 1, len(points)) if points[j].motion != "UN"), None)
        if end is None:
            break
        a, c = points[k], points[end]
        jumped = any(br.criterion == "jump" and (br.a is a or br.b is c) for br in found)   # onto / off the run
        kind = label_kind(a.motion, c.motion)
        if kind is not None and not jumped and np.isfinite(a.x_n_min) and np.isfinite(c.x_n_min):
            out.append(Bracket(kind, "motion", line, a, c))
        k = end
    return out


def _to_unresolved(a: Point, b: Point) -> bool:
    """One end periodic, the other unresolved: no class change to locate
    (``UN`` is no class), but an amplitude step is still a jump."""
    return "UN" in (a.motion, b.motion) and bool(period_of(a.motion) or period_of(b.motion))


def _on_left(p: Point, br: Bracket) -> bool:
    """Whether ``p`` is on a's attractor: a's class, amplitude not nearer b's."""
    return p.motion == br.a.motion and abs(p.amplitude - br.a.amplitude) <= abs(p.amplitude - br.b.amplitude)


def _on_right(p: Point, br: Bracket) -> bool:
    """Whether ``p`` is on b's attractor: b's class, amplitude nearer b's."""
    return p.motion == br.b.motion and abs(p.amplitude - br.b.amplitude) < abs(p.amplitude - br.a.amplitude)


def _narrow_jump(br: Bracket, inner: list[Point]) -> Bracket:
    """The sub-bracket of a jump between the last point on a's attractor and
    the first on b's after it; the points between, on neither (another
    class, or unresolved), join ``inside``."""
    seq = [br.a, *inner, br.b]
    right = next(k for k in range(1, len(seq)) if k == len(seq) - 1 or _on_right(seq[k], br))
    left = max(k for k in range(right) if k == 0 or _on_left(seq[k], br))
    a, b = seq[left], seq[right]
    lo, hi = sorted((a.omega, b.omega))
    between = {p.omega: p for p in (*br.inside, *seq[left + 1:right]) if lo < p.omega < hi}  # rounds may retry an omega
    return replace(br, a=a, b=b, inside=tuple(sorted(between.values(), key=lambda p: p.omega)))


Evaluate = Callable[[list[tuple[object, float, object]]], list[Point]]


def _narrow(br: Bracket, inner: list[Point], jump_threshold: float) -> Bracket | None:
    """The sub-bracket of ``br`` where the state first leaves a's side.
    For a change of motion class, unresolved ("UN") points inside are
    skipped: they are evidence of neither side. A jump: :func:`_narrow_jump`."""
    if br.criterion == "jump":
        return _narrow_jump(br, inner)
    if br.criterion == "motion":
        inner = [p for p in inner if p.motion != "UN"]
    seq = [br.a, *inner, br.b]
    for prev, cur in zip(seq, seq[1:]):  # noqa: B007 - prev is read after the loop
        if not cur.side(br.criterion, br.a, br.b):
            break
    if br.criterion == "motion":
        kind = label_kind(prev.motion, cur.motion)
        if kind is None:
            return None
        return replace(br, kind=kind, a=prev, b=cur)
    return replace(br, a=prev, b=cur)


def refine(brackets: list[Bracket], evaluate: Evaluate, *, tol: float, points: int,
           jump_threshold: float, max_rounds: int = 30) -> list[Bracket]:
    """Shrink every bracket below ``tol`` (see module docs); brackets are
    marked ``refined``. ``evaluate`` takes (line, omega, start_state) triples
    and returns one :class:`Point` each, in order."""
    active = [b for b in brackets]
    grid = {id(b) for b in brackets}
    done: list[Bracket] = []
    for _ in range(max_rounds):
        todo = [b for b in active if b.width >= tol]
        done += [replace(b, refined=True) for b in active if b.width < tol]
        if not todo:
            break
        requests = []
        for br in todo:
            fractions = np.arange(1, points + 1) / (points + 1)
            requests += [(br.line, br.a.omega + f * (br.b.omega - br.a.omega), br.a.state)
                         for f in fractions]
        results = evaluate(requests)
        active = []
        for i, br in enumerate(todo):
            new = _narrow(br, results[i * points:(i + 1) * points], jump_threshold)
            if new is not None and new.a is br.a and new.b is br.b:
                done.append(_stopped(new, id(br) in grid))
            elif new is not None:
                active.append(new)
    else:
        done += active  # out of rounds: reported unrefined
    return [b for b in done
            if not (b.criterion == "jump" and abs(b.b.amplitude - b.a.amplitude) < jump_threshold / 2)]


def _stopped(br: Bracket, at_grid: bool) -> Bracket:
    """A bracket a round could not narrow, unrefined. A class change (its
    new points all unresolved) is ``stalled``: located no nearer than its
    decided ends. A jump
    stays a located jump, as narrow as its points on either attractor make
    it, unless it is still its grid bracket with only unresolved points
    inside: then nothing is known beyond the grid step (``stalled``)."""
    if br.criterion != "jump":
        return replace(br, stalled=True)
    return replace(br, stalled=at_grid and all(p.motion == "UN" for p in br.inside))


def amplitude_step(br: Bracket) -> str:
    """The sentence of a jump's amplitude step: peak-to-peak x_n from the
    left end to the right one (sweep order) with their ratio, the bracket,
    and the classes on both sides, e.g. ``amplitude step: peak-to-peak x_n
    0.157 -> 0.902 (x5.7) across [0.647266, 0.647344], both sides P1``. A
    jump that stays in its class changes no label: the step is what it is."""
    lo, hi = sorted((br.a.omega, br.b.omega))
    a, b = br.a.amplitude, br.b.amplitude
    ratio = f" (x{b / a:.2g})" if a > 0 and np.isfinite(b / a) else ""
    sides = f"both sides {br.a.motion}" if br.a.motion == br.b.motion else f"{br.a.motion} -> {br.b.motion}"
    # decimals enough to tell the bracket's ends apart (one below its width)
    digits = int(np.clip(np.ceil(-np.log10(hi - lo)) + 1, 3, 12)) if hi > lo else 6
    return (f"amplitude step: peak-to-peak x_n {a:.3g} -> {b:.3g}{ratio} across "
            f"[{lo:.{digits}f}, {hi:.{digits}f}], {sides}")


def evidence(br: Bracket) -> dict | None:
    """The evidence of a jump (None for any other bracket): the amplitude
    step, its ends' peak-to-peak x_n (``amplitude_from``, ``amplitude_to``)
    and the bracket's ends (``bracket_lo``, ``bracket_hi``: the last point on
    the left attractor and the first on the right one, in omega order), and
    what the refinement found between them: the omegas of unresolved points
    (``unresolved_inside``) and the others, of another class (``inside``:
    [omega, class] pairs). ``reading`` says it in words
    (:func:`amplitude_step`, then what lay inside)."""
    if br.criterion != "jump":
        return None
    lo, hi = sorted((br.a.omega, br.b.omega))
    unresolved = [float(p.omega) for p in br.inside if p.motion == "UN"]
    other = [[float(p.omega), p.motion] for p in br.inside if p.motion != "UN"]
    words = [f"{len(other)} point(s) of another class ({', '.join(sorted({m for _, m in other}))})"] if other else []
    words += [f"{len(unresolved)} unresolved point(s)"] if unresolved else []
    reading = amplitude_step(br)
    if words:
        reading += (f"; between the last point on the left attractor and the first on the right one: "
                    f"{' and '.join(words)}")
    return {"reading": reading, "smooth": None, "bracket_lo": float(lo), "bracket_hi": float(hi),
            "amplitude_from": float(br.a.amplitude), "amplitude_to": float(br.b.amplitude),
            "unresolved_inside": unresolved, "inside": other}


#: The reading of a located point whose evidence is its change of class alone.
LABEL_CHANGE = "label change"


def join_readings(*readings: str | None) -> str:
    """Evidence readings joined into one, each sentence once: the parts
    (split at "; ") in order, repeats dropped, and :data:`LABEL_CHANGE`
    dropped beside any other sentence (it only says that nothing more is
    known). "" when there is nothing."""
    parts: list[str] = []
    for reading in readings:
        for part in (reading or "").split("; "):
            part = part.strip()
            if part and part not in parts:
                parts.append(part)
    if len(parts) > 1 and LABEL_CHANGE in parts:
        parts.remove(LABEL_CHANGE)
    return "; ".join(parts)


def as_record(br: Bracket, line_values: dict) -> dict:
    """The summary.json entry of a bracket: the point is the bracket's middle."""
    lo, hi = sorted((br.a.omega, br.b.omega))
    by_impact = br.kind in CONTACT_KINDS
    rec = {"kind": br.kind, "omega": 0.5 * (lo + hi), "omega_lo": lo, "omega_hi": hi,
           "uncertainty": 0.5 * (hi - lo),
           "from": br.a.impact if by_impact else br.a.motion,
           "to": br.b.impact if by_impact else br.b.motion, "refined": br.refined}
    rec.update(line_values)
    for key, value in br.a.extra.items():
        rec[f"{key}_from"] = value
    found = evidence(br)
    if found is not None:
        rec["evidence"] = found
    if br.stalled:
        rec["reason"] = ("only unresolved points inside the grid step: the amplitude step cannot be narrowed"
                         if br.criterion == "jump" else
                         "only unresolved points between the decided ends: located to the bracket")
        if found is None:
            rec["evidence"] = {"reading": f"{br.a.motion} at {lo:.6g} and {br.b.motion} at {hi:.6g} are the nearest "
                                          f"decided points; every point integrated between them is unresolved",
                               "smooth": None}
    return rec
