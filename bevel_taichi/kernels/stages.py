"""The pieces every sweep kernel shares: the Runge–Kutta stage loop read off
a Butcher tableau (state and tangent vector together), the end-of-period
block (divergence check, tangent renormalisation and Lyapunov sum), and the
recording of Poincaré samples.

:func:`rk_stages` and :func:`stage_state` are compile-time expression
builders (plain Python over Taichi expressions, see :mod:`.rhs`);
:func:`record` and :func:`end_of_period` branch on run-time values and are
``ti.func``. Every loop over stages or components here is unrolled at
compile time (the kernels keep the 14 components in registers).
"""

# no "from __future__ import annotations": Taichi reads kernel annotations as objects

import taichi as ti

from ..model import N_STATE
from . import rhs
from .lanes import above, l1_norm, l2_norm, pick
from .source import pin
from .tableaus import ButcherTableau

__all__ = ["end_of_period", "record", "recordables", "rk_stages", "stage_state"]
pin(__file__)   # Taichi reads this text when a kernel compiles (.source)


def stage_state(s, ks, weights, h):
    """s + h * sum_j weights[j] k_j, skipping zero weights (a stage's input,
    a step's solution or its error estimate)."""
    out = []
    for comp in range(N_STATE):
        acc = s[comp]
        for j, w in enumerate(weights):
            if w != 0.0:
                acc = acc + (h * w) * ks[j][comp]
        out.append(acc)
    return out


def _bound(values):
    return [rhs.bind(v) for v in values]


def rk_stages(tableau: ButcherTableau, s, c, h, angle, d, tangent: bool, k1=None, sides=None):
    """The stages of one step of ``tableau`` from state s with step h.

    ``angle(st)`` gives the forcing pair (C, S) at stage st; ``k1``, when
    given, is the first stage's derivative carried over from the step before
    (FSAL). With ``tangent`` set, every stage also applies the exact
    Jacobian at that stage's input to the tangent vector ``d``. ``sides``,
    when given, freezes the regions of the switching coordinates over the
    step (:func:`.rhs.region_gap`: the located steps of :mod:`.located`). Returns the stage inputs, derivatives,
    forcing pairs and tangent derivatives (empty without ``tangent``), each bound
    to kernel variables (referenced, not copied, by the stages after)."""
    ys, ks, angles, kds = [], [], [], []
    for st in range(tableau.stages):
        C, S = angle(st)
        if st == 0 and k1 is not None:
            y, k = s, k1
        else:
            y = _bound(stage_state(s, ks, tableau.a[st], h))
            k = _bound(rhs.derivative(y, c, C, S, sides))
        ys.append(y)
        ks.append(k)
        angles.append((C, S))
        if tangent:
            yd = _bound(stage_state(d, kds, tableau.a[st], h))
            kds.append(_bound(rhs.tangent(y, yd, c, C, S, sides)))
    return ys, ks, angles, kds


def recordables(s, c, C, S):
    """Every quantity a study may record, in RECORDABLE order."""
    x_n, v_n, force = rhs.mesh(s, c, C, S)
    return [x_n, v_n, force] + list(s)


@ti.func
def record(poincare: ti.template(), rec_codes: ti.template(), base, slot, values: ti.template()):
    """Poincaré sample ``slot`` of every recorded quantity: ``values`` are all
    recordables (RECORDABLE order, lane vectors), ``rec_codes`` picks them."""
    for r in range(rec_codes.shape[0]):
        code = rec_codes[r]
        for m in ti.static(range(len(values))):
            if code == m:
                for l in ti.static(range(max(1, rhs.n_lanes(values[m])))):
                    poincare[base + l, r, slot] = rhs.lane(values[m], l)


@ti.func
def end_of_period(s: ti.template(), d: ti.template(), live, q, period, bound, base,
                  status: ti.template(), fail_time: ti.template(), lyap: ti.template(),
                  lyap_from, renormalize, lyap_ends: ti.template(), lyap_marks: ti.template(),
                  lanes: ti.template(), tangent: ti.template(), reset_failed: ti.template()):
    """End of period q for the lanes ``live`` (1.0: not failed): a lane whose
    |s|_1 leaves ``bound`` or turns non-finite is marked diverged (status 1,
    fail_time at the period's end). The tangent vector, if carried and
    ``renormalize`` is set, is rescaled to unit length and, from period
    ``lyap_from`` on, the log of its growth added to ``lyap`` for the live
    lanes; where period q ends block j of the window (q + 1 ==
    ``lyap_ends[j]``), every lane's running sum is copied to
    ``lyap_marks[row, j]``, so one launch gives each block's sum without a
    launch per block. With ``reset_failed`` the failed lanes' state (and tangent) is set
    to zero, so a lane that keeps stepping stays harmless. Returns the lanes
    still live."""
    bad = rhs.lanewise(above, l1_norm(s), bound)
    diverged = live * bad
    for l in ti.static(range(lanes)):
        if rhs.lane(diverged, l) != 0.0:
            status[base + l] = 1
            fail_time[base + l] = (q + 1) * rhs.lane(period, l)
    still = live - diverged
    if ti.static(tangent):
        if renormalize:
            norm = l2_norm(d)
            if q >= lyap_from:
                for l in ti.static(range(lanes)):
                    if rhs.lane(still, l) != 0.0:
                        lyap[base + l] += ti.log(rhs.lane(norm, l))
            for j in range(lyap_ends.shape[0]):
                if q + 1 == lyap_ends[j]:
                    for l in ti.static(range(lanes)):
                        lyap_marks[base + l, j] = lyap[base + l]
            for k in ti.static(range(N_STATE)):
                d[k] = d[k] / norm
    if ti.static(reset_failed):
        for k in ti.static(range(N_STATE)):
            s[k] = rhs.lanewise(pick, bad, 0.0, s[k])
            if ti.static(tangent):
                d[k] = rhs.lanewise(pick, bad, 0.0, d[k])
    return still
