"""Kinds of located points typed by their Floquet multipliers.

For every refined bracket between two periodic ends (a change of period
or a jump), the multipliers are computed on both sides from the attractor
at each end (the end's omega integrated through the study's window, from
the end's branch state in continuation) and at a point ten bracket widths
farther on each side, so the critical multiplier's approach is seen. Then
:func:`bevel_taichi.analysis.type_bifurcation` types it:

* a doubling (either direction): the side of the lower period is the one
  whose flip multiplier must approach -1, the doubled side is "after"
  (its multiplier is born near +1). Along the sweep a P2n -> Pn keeps the
  name ``inverse_period_doubling``; ``smooth`` says whether the flip is a
  smooth one or a non-smooth (grazing-induced) period change;
* a jump: typed ``fold`` when a real multiplier approaches +1 on the side
  before it (the orbit ends in a saddle-node), else it stays ``jump``;
* any other change of period: the multipliers of the side before it say
  what crossed (``period_doubling``, ``fold``, ``neimark_sacker``), else
  the label kind stays (``fallback``).

Each typed record gets ``evidence``: the multipliers before and after (as
[re, im] pairs), ``smooth``, the distance of the critical multiplier to its
crossing point, the orbits' distance to a switching surface at the
bracket's two ends (``switching_distance``, the smaller: the grazing
witness), ``typing`` (smooth; non-smooth only with that witness below
``GRAZING_TOL``; else unresolved: :func:`bevel_taichi.analysis.kinds.typing`)
and the reading in words. Band edges and impact kinds are
not typed (no periodic orbit on one side, or not a stability change).

Every refined doubling (either direction, with or without ``floquet``)
also gets ``evidence["splitting"]`` (:func:`doubling_growth`): the P2n
orbit's splitting at the points the refinement integrated on the doubled
side (those resolved by the samples), and its fit to
split = c |omega - omega_c|^(1/2), the growth of a smooth supercritical flip.
"""

from __future__ import annotations

import numpy as np

from .. import engine, model
from ..analysis import bifurcations as bif
from ..analysis import floquet
from ..analysis.kinds import splitting_growth, switching_distance, type_bifurcation

__all__ = ["FAR", "RESOLVED", "doubling_growth", "multipliers_at", "switching_distances", "type_kinds", "typeable"]

_OMEGA = model.PARAM_INDEX["omega"]
_B = model.PARAM_INDEX["b"]
#: Where the second point of each side lies, in bracket widths beyond its end.
FAR = 10.0


def typeable(br: bif.Bracket) -> bool:
    """A refined bracket with a periodic orbit at both ends."""
    return (br.refined and br.criterion in ("motion", "jump")
            and bool(bif.period_of(br.a.motion)) and bool(bif.period_of(br.b.motion)))


def _side_requests(br: bif.Bracket) -> list[tuple[float, object, int]]:
    """(omega, start state, period) of a's far point, a, b, b's far point."""
    step = br.b.omega - br.a.omega
    pa, pb = bif.period_of(br.a.motion), bif.period_of(br.b.motion)
    return [(br.a.omega - FAR * step, br.a.state, pa), (br.a.omega, br.a.state, pa),
            (br.b.omega, br.b.state, pb), (br.b.omega + FAR * step, br.b.state, pb)]


def settle(study, rows: np.ndarray, starts: list) -> tuple[np.ndarray, np.ndarray]:
    """(states, finished) of ``rows`` integrated through the study's
    transient and window, each from its entry of ``starts`` (the initial
    state where None), in one batch."""
    states = engine.initial_states(study, rows)
    for k, s in enumerate(starts):
        if s is not None:
            states[k] = s
    run = engine.integrate_rows(study, rows, states)
    return run["final_state"], run["status"] == 0


def multipliers_at(study, rows: np.ndarray, starts: list, periods: np.ndarray, settled=None) -> np.ndarray:
    """(n, 14) multipliers of the attractor of each row (its period given),
    the rows brought onto it first by ``settled(rows, starts)`` (default
    :func:`settle`; a :meth:`~bevel_taichi.measure.Measurement.settled` hands
    back the states it integrated already); NaN where failed."""
    states, ok = settled(rows, starts) if settled is not None else settle(study, rows, starts)
    out = np.full((len(rows), model.N_STATE), np.nan + 0j)
    for p in np.unique(periods):
        idx = np.nonzero((periods == p) & ok)[0]
        if idx.size:
            out[idx] = floquet.multipliers(engine.monodromy(study, rows[idx], states[idx], int(p)))
    return out


def switching_distances(study, rows: np.ndarray, states: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """(n,) distance to a switching surface of the orbit through each
    settled state (:func:`~bevel_taichi.analysis.kinds.switching_distance`
    over one window of the study from it); NaN where not ``ok`` or failed."""
    out = np.full(len(rows), np.nan)
    idx = np.nonzero(ok)[0]
    if idx.size:
        run = engine.extend_rows(study, rows[idx], states[idx])
        out[idx] = np.where(run["status"] == 0, switching_distance(run["stats"], rows[idx, _B]), np.nan)
    return out


def _typed(br: bif.Bracket, mu: np.ndarray, witness: float) -> dict:
    """type_bifurcation of one bracket from its four sides' multipliers and
    its ends' distance to a switching surface."""
    far_a, at_a, at_b, far_b = mu
    pa, pb = bif.period_of(br.a.motion), bif.period_of(br.b.motion)
    if pa == 2 * pb:     # the lower period is the one that flips
        return type_bifurcation([far_b, at_b], at_a, period_before=pb, period_after=pa,
                                fallback=br.kind, witness=witness)
    after = at_b if pb == 2 * pa else None
    return type_bifurcation([far_a, at_a], after, period_before=pa, period_after=pb,
                            fallback=br.kind, witness=witness)


def type_kinds(study, brackets: list[bif.Bracket], base_row, records: list[dict], settled=None) -> None:
    """Type every :func:`typeable` bracket's record in place (module docs):
    its ``kind`` and ``evidence``; ``settled`` as in :func:`multipliers_at`."""
    idx = [k for k, br in enumerate(brackets) if typeable(br)]
    if not idx:
        return
    requests = [(k, *req) for k in idx for req in _side_requests(brackets[k])]
    rows = np.array([base_row(brackets[k].line) for k, *_ in requests])
    rows[:, _OMEGA] = [omega for _, omega, _, _ in requests]
    starts = [s for _, _, s, _ in requests]
    states, ok = settled(rows, starts) if settled is not None else settle(study, rows, starts)
    mu = multipliers_at(study, rows, starts, np.array([p for *_, p in requests]), lambda *_: (states, ok))
    ends = np.array([4 * pos + j for pos in range(len(idx)) for j in (1, 2)])   # a and b of each bracket
    near = switching_distances(study, rows[ends], states[ends], ok[ends]).reshape(-1, 2)
    witness = np.fmin(near[:, 0], near[:, 1])
    for pos, k in enumerate(idx):
        br, sides = brackets[k], mu[4 * pos: 4 * pos + 4]
        if not np.isfinite(sides[1:3]).all():
            continue
        typed = _typed(br, sides, float(witness[pos]))
        kind = typed["kind"] or br.kind
        if kind == "period_doubling" and br.kind == "inverse_period_doubling":
            kind = br.kind
        records[k]["kind"] = kind
        records[k]["evidence"] = {"multipliers_before": typed["multipliers_before"],
                                  "multipliers_after": typed["multipliers_after"],
                                  "smooth": typed["smooth"], "distance": typed["distance"],
                                  "typing": typed["typing"],
                                  "switching_distance": typed["switching_distance"],
                                  "reading": typed["evidence"]}


def _doubled_side(br: bif.Bracket) -> bif.Point | None:
    """The end of a doubling bracket on the P2n side (None: not a doubling)."""
    pa, pb = bif.period_of(br.a.motion), bif.period_of(br.b.motion)
    if pa and pb == 2 * pa:
        return br.b
    if pb and pa == 2 * pb:
        return br.a
    return None


def _extent(br: bif.Bracket, detected: list[bif.Bracket]) -> tuple[float, float]:
    """The grid bracket a refined bracket came from (itself when none holds it)."""
    lo, hi = sorted((br.a.omega, br.b.omega))
    for d in detected:
        dlo, dhi = sorted((d.a.omega, d.b.omega))
        if d.line == br.line and d.criterion == br.criterion and dlo <= lo and hi <= dhi:
            return dlo, dhi
    return lo, hi


#: Sample accuracies a splitting must exceed to be a resolved doubled orbit
#: (the period test's margin): below it the samples are a P1 with a flip
#: transient not yet decayed.
RESOLVED = 10.0


def doubling_growth(brackets: list[bif.Bracket], records: list[dict], detected: list[bif.Bracket],
                    refined_points: list[tuple], atol: float = 0.0, rtol: float = 0.0) -> None:
    """Add the splitting growth to every doubling record's ``evidence``
    (in place): the splittings of the P2n points the refinement integrated
    inside the grid bracket on the doubled side, and their fit
    (:func:`bevel_taichi.analysis.kinds.splitting_growth`), under
    ``evidence["splitting"]``; ``unresolved`` counts the points left out, whose
    splitting is within :data:`RESOLVED` accuracies of the samples
    (``atol + rtol * split``, the period test's). ``detected``: the
    brackets before refinement, ``refined_points``: (line, omega, motion,
    splitting) of the refinement's points."""
    for br, rec in zip(brackets, records):
        doubled = _doubled_side(br)
        if rec["kind"] not in ("period_doubling", "inverse_period_doubling") or doubled is None \
                or not br.refined:
            continue
        lo, hi = sorted((br.a.omega, br.b.omega))
        elo, ehi = _extent(br, detected)
        mid, above = 0.5 * (lo + hi), doubled.omega > 0.5 * (lo + hi)
        found = {w: x for line, w, motion, x in refined_points
                 if line == br.line and motion == doubled.motion and elo <= w <= ehi
                 and (w > mid) == above}
        resolved = {w: x for w, x in found.items() if x > RESOLVED * (atol + rtol * x)}
        omegas = np.array(sorted(resolved))
        growth = splitting_growth(omegas, np.array([resolved[w] for w in omegas]), mid, (lo, hi))
        growth["unresolved"] = len(found) - len(resolved)
        said = (f"splitting ~ |omega - omega_c|^{growth['exponent']:.3f}" if "exponent" in growth
                else "splitting: not enough points")
        evidence = rec.setdefault("evidence", {"reading": "label change", "smooth": None})
        evidence["splitting"] = growth
        evidence["reading"] = f"{evidence['reading']}; {said}"
