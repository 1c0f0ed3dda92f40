"""Switching between coexisting attractors is not a bifurcation.

In independent mode every grid point starts from the same initial state,
so two neighbours may settle on different attractors that coexist at both
omegas (a hysteresis loop, a periodic orbit beside a chaotic one); the
label changes between them, and bisection refines the change to a basin
boundary, not to a bifurcation of either branch. For every refined motion
or jump bracket of an independent run, :func:`split_switches` continues the
left end's attractor: the left end is integrated through the study's
window, and from its final state at the right end's omega through the
window again (all brackets in one batch each). If the left end's attractor
persists there (the same motion class, and for a jump an amplitude nearer
the left end's than the right's) and, when periodic, is stable there (every
Floquet multiplier inside the unit circle: started on an orbit that has
just lost stability, the trajectory would stay near it for thousands of
periods), the bracket is an attractor switch: it leaves the bifurcations
and is listed under ``attractor_switches``.

A period doubling (either way) whose lower-period end has a multiplier
within :data:`FLIP_MARGIN` of -1 is a flip at the bracket, never a switch:
there the doubled orbit is born from (or dies into) the lower-period one,
and its splitting, of the order of the square root of the distance to the
flip, decays too slowly one bracket width past it for the continued point
to read anything but the left end's class (:func:`flips`).

Limit: only the left end's branch is continued, over one bracket width;
a switch whose left branch ends inside the bracket reads as a bifurcation
of that branch, which it then is.
"""

from __future__ import annotations

import numpy as np

from .. import model
from . import kinds
from ..analysis import bifurcations as bif

__all__ = ["FLIP_MARGIN", "candidates", "flips", "persists", "split_switches"]

_OMEGA = model.PARAM_INDEX["omega"]
#: Distance of a multiplier from -1 that marks a flip at a doubling bracket.
#: The multipliers are the located map's (``engine.monodromy``), free of the
#: stepped map's kinks, which had moved them by several hundredths (-1.052
#: to -0.974 over 1e-4 of omega near the earlier calibration's flip at
#: 0.3957). Measured at refined bracket ends (1e-4 wide) of the earlier
#: calibration: that flip's P1 end 0.0022 from -1, the discontinuous period
#: change near 1.667 0.024, the P1 end of the attractor switch near 0.362
#: (a P1 orbit still stable beside the P2 the static start settles on)
#: 0.055.
FLIP_MARGIN = 0.04


def candidates(study, brackets: list[bif.Bracket]) -> list[int]:
    """Indices of the brackets whose ends may lie on different coexisting
    attractors: refined motion and jump brackets of an independent run."""
    if study.integration.mode != "independent":
        return []
    return [k for k, br in enumerate(brackets) if br.refined and br.criterion in ("motion", "jump")]


def persists(left: bif.Point, right: bif.Point, continued: bif.Point, criterion: str) -> bool:
    """Whether ``continued`` (the left attractor carried to the right end's
    omega) is still the left end's attractor rather than the right end's."""
    if continued.motion != left.motion or continued.motion == "DIV":
        return False
    if criterion == "jump":
        return abs(continued.amplitude - left.amplitude) < abs(continued.amplitude - right.amplitude)
    return True


def flips(study, brackets: list[bif.Bracket], idx: list[int], base_row, settled=None) -> set[int]:
    """The doubling brackets among ``idx`` whose lower-period end has a
    multiplier within :data:`FLIP_MARGIN` of -1 (module docs); ``settled``
    as in :func:`.kinds.multipliers_at`."""
    dbl = [k for k in idx if brackets[k].kind in ("period_doubling", "inverse_period_doubling")]
    if not dbl:
        return set()
    ends = [br.a if bif.period_of(br.a.motion) < bif.period_of(br.b.motion) else br.b
            for br in (brackets[k] for k in dbl)]
    rows = np.array([base_row(brackets[k].line) for k in dbl])
    rows[:, _OMEGA] = [p.omega for p in ends]
    mu = kinds.multipliers_at(study, rows, [None] * len(dbl), np.array([bif.period_of(p.motion) for p in ends]),
                              settled)
    with np.errstate(invalid="ignore"):
        near = (np.abs(mu + 1.0) < FLIP_MARGIN).any(axis=1)
    return {k for k, hit in zip(dbl, near) if hit}


def split_switches(study, measurement, brackets: list[bif.Bracket],
                   base_row) -> tuple[list[bif.Bracket], list[bif.Bracket]]:
    """(bifurcations, attractor switches) among ``brackets`` (module docs);
    ``measurement`` integrates and judges the continued points."""
    idx = candidates(study, brackets)
    if idx:
        flip = flips(study, brackets, idx, base_row, measurement.settled)
        idx = [k for k in idx if k not in flip]
    if not idx:
        return brackets, []
    rows = np.array([base_row(brackets[k].line) for k in idx])
    rows[:, _OMEGA] = [brackets[k].a.omega for k in idx]
    settled = measurement.settled(rows, [None] * len(idx))[0]
    rows[:, _OMEGA] = [brackets[k].b.omega for k in idx]
    continued = measurement.integrate(rows, list(settled))
    alive = [pos for pos, (k, c) in enumerate(zip(idx, continued))
             if persists(brackets[k].a, brackets[k].b, c, brackets[k].criterion)]
    periods = np.array([bif.period_of(continued[pos].motion) for pos in alive], dtype=int)
    stable = np.ones(len(alive), dtype=bool)
    on_orbit = np.nonzero(periods > 0)[0]
    if on_orbit.size:   # a periodic branch must be stable there, not just not yet departed
        sel = [alive[i] for i in on_orbit]
        mu = kinds.multipliers_at(study, rows[sel], [settled[i] for i in sel], periods[on_orbit])
        with np.errstate(invalid="ignore"):
            stable[on_orbit] = np.abs(mu).max(axis=1) < 1.0
    switched = {idx[pos] for pos, ok in zip(alive, stable) if ok}
    return ([br for k, br in enumerate(brackets) if k not in switched],
            [br for k, br in enumerate(brackets) if k in switched])
