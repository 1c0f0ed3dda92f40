"""Located crossings: fixed Runge–Kutta steps split where the trajectory
crosses a switching surface.

The switching surfaces are where a gap function f(X; B) = X - clamp(X, -B, B)
has its kinks: x_n = +b and x_n = -b (front and back mesh flanks) and
q = +b_j, q = -b_j for each of the six bearing coordinates q (x1 .. z2).
The field is continuous across them; only its Jacobian jumps. A plain RK
step whose stage points straddle a surface sees that jump part-way through
the step: its map is then only piecewise smooth, with kinks of O(h) in its
derivative, and its error falls like h^2 to h^3 instead of h^4.

A located step (``integration.switching: located``):

1. The *sides* of the seven switching coordinates (X = x_n and the six q;
   side -1: X < -B, 0: inside, +1: X > B) are read at the step start and
   frozen: every stage evaluates the affine field of those regions
   (:func:`.rhs.region_gap`), so the step is RK on a smooth field whatever
   its stage points do near an edge.
2. A lane whose end state lies in the same regions keeps that step: the
   plain step, cos/sin read from the forcing table. For x_n the step is
   also examined for a double crossing inside it (its rate v_n changes
   sign and the extremum, estimated from a linear rate, lies past an edge),
   as near a grazing; the bearing coordinates are examined at the end only.
3. Otherwise the step is split at the first crossing (the lane group
   redoes the step as a trial, then splits it). Its time is first
   estimated from the cubic Hermite interpolant of the crossing coordinate
   (values and rates at both ends: the state carries the rates, dx_n/dt =
   v_n and dq/dt = q'), then refined by Newton's method on the sub-step
   length tau, G(tau) = X(RK_tau(s)) - B with dG/dtau = X'(RK_tau(s)) to
   truncation order, :data:`NEWTON_STEPS` corrections, each an RK sub-step
   (the residual ends at round-off). That sub-step is taken, the crossed
   coordinate changes side, and the rest of the step is a trial step again
   (split again at a further crossing), at most :data:`MAX_PASSES` sub-steps
   per step. A sub-step's stage angles are the step start's (C, S) rotated
   by omega t (:func:`.adaptive.cos_sin_small`, no trig call).

Between crossings RK then integrates a smooth field, so the map is
fourth-order accurate (RK4) and as smooth as the exact map, which is C^1
where the orbit crosses the surfaces transversally.

The tangent is the product of the sub-steps' Jacobians (frozen regions).
The split step is Phi_B(h - tau(x)) o Phi_A(tau(x)); its derivative has in
addition the term (f_A - f_B)(y(tau)) dtau/dx, and f_A = f_B on the surface
(the field is continuous there), so for the RK sub-steps that term is of
the order of their local truncation error: no saltation matrix is needed.

Lanes stay SIMD: a lane group enters the split path only when one of its
lanes crosses in the step, and there the lanes that do not cross are masked
(sub-steps of length 0). The split path is one run-time loop of passes, so
the kernel holds its RK sub-step and crossing analysis once; its masks are
arithmetic blends m a + (1 - m) b, one SIMD operation each, where a select
goes lane by lane (:func:`.rhs.lanewise`). The tangent kernels run the
crossing analysis in a run-time loop over the lanes (compiled once, not
once per lane: a faster compile, a slower step).
"""

# no "from __future__ import annotations": Taichi reads ti.func annotations as objects

import math

import taichi as ti
from taichi.lang.impl import subscript

from . import rhs
from .adaptive import cos_sin_small
from .lanes import at_least, lane_sum, pick
from .source import pin
from .stages import rk_stages, stage_state
from .tableaus import ButcherTableau

__all__ = [
    "EDGE_TOL", "HERMITE_STEPS", "MAX_PASSES", "NEWTON_STEPS", "N_SWITCHING", "START_TOL", "advance", "coordinates",
    "crossing", "plain_step", "sides_of", "split_state", "substep",
]
pin(__file__)   # Taichi reads this text when a kernel compiles (.source)

#: Newton corrections of a crossing's sub-step length after the Hermite estimate.
NEWTON_STEPS = 2
#: Newton corrections of the Hermite interpolant's root (no RK steps).
HERMITE_STEPS = 3
#: Most RK sub-steps (trials, refinements, crossings) of one step; the last
#: one takes the rest of the step without splitting it further.
MAX_PASSES = 16
#: A coordinate has left its region when it is beyond the edge by more than
#: this times (1 + |X|): an end state on the edge to round-off (a crossing
#: at the very end of the step) is no crossing.
EDGE_TOL = 1e-13
#: A sub-step starts on an edge (right after a crossing) when its coordinate
#: is within this times (1 + |X|) of it: the next crossing is then the other
#: root, not the start.
START_TOL = 1e-10
#: Switching coordinates: x_n and the six bearing coordinates.
N_SWITCHING = 7
#: The largest omega t of a sub-step inside one step: omega h = 2 pi / N with
#: N >= 8 steps per period (the schema's minimum).
_MAX_ANGLE = 2.0 * math.pi / 8


def coordinates(s, c, C, S):
    """(X, X', B) of the switching coordinates at state ``s`` and forcing
    angle (C, S): x_n (edge b) and the six bearing coordinates (edge b_j)."""
    x_n, v_n = rhs.mesh_coordinates(s, c, C, S)
    return [x_n] + list(s[:6]), [v_n] + list(s[7:13]), [c["b"]] + [c["b_j"]] * 6


def _side1(x, b):
    return ti.select(x > b, 1.0, ti.select(x < -b, -1.0, 0.0))


def sides_of(values, bounds):
    """The region of each coordinate: +1 above +B, -1 below -B, 0 inside."""
    return [rhs.bind(rhs.lanewise(_side1, x, b)) for x, b in zip(values, bounds)]


def _turn1(v0, v1):
    """Fraction of the step where a linear rate v0 -> v1 changes sign; 2.0 where it does not."""
    return ti.select(v0 * v1 < 0.0, v0 / ti.select(v0 != v1, v0 - v1, 1.0), 2.0)


def _leaves1(turn, turn_side, side, at_end, gp, probe_x):
    """1.0 where the coordinate ends in another region, or has an extremum
    inside the step that does, beyond the edge by more than round-off."""
    out = ti.select(at_end != 0.0, 1.0, ti.select(turn < 1.0, ti.select(turn_side != side, 1.0, 0.0), 0.0))
    return ti.select(ti.abs(gp) > EDGE_TOL * (1.0 + ti.abs(probe_x)), out, 0.0)


def _fraction1(at_end, turn, g0, gp, x0, leaves):
    """The linear estimate of the first crossing's fraction of the step: the
    zero of g between the start and the probe (the end, or the extremum);
    after a crossing at the start, the other root of the parabola (twice
    the extremum's fraction); 2.0 where the coordinate does not leave."""
    linear = ti.select(at_end != 0.0, 1.0, turn) * g0 / ti.select(g0 != gp, g0 - gp, 1.0)
    again = ti.select(turn < 1.0, ti.min(2.0 * turn, 1.0), 1.0)
    fraction = ti.select(ti.abs(g0) <= START_TOL * (1.0 + ti.abs(x0)), again, linear)
    return ti.select(leaves != 0.0, fraction, 2.0)


def _end_probes(x0, x1, side, b):
    """:func:`_probes` for a coordinate whose extremum inside a step is not
    examined (a bearing coordinate): it leaves where its end does."""
    lw, bind = rhs.lanewise, rhs.bind
    end_side = lw(_side1, x1, b)
    inside = bind(1.0 - side * side)
    edge = bind((side + inside * end_side) * b)
    g0, g1 = bind(x0 - edge), bind(x1 - edge)
    leaves = lw(_leaves1, 2.0, end_side, side, lw(_differs, end_side, side), g1, x1)
    return leaves, lw(_fraction1, 1.0, 2.0, g0, g1, x0, leaves), edge, bind(inside * end_side)


def _probes(x0, v0, x1, v1, side, b, hh):
    """Where one switching coordinate (value x, rate v at both ends of a
    step of length hh, region ``side`` of the edges +-b) leaves its region:
    lane vectors ``(leaves, fraction, edge, beyond)``. It leaves when its end
    lies in another region, or when its rate changes sign inside the step
    and the extremum, estimated from the linear rate (at fraction v0 / (v0 -
    v1), value x0 + v0 hh fraction / 2), does: a double crossing inside one
    step, as near a grazing. ``fraction``: :func:`_fraction1`; ``edge``: the
    surface it leaves by; ``beyond``: its side past it."""
    lw, bind = rhs.lanewise, rhs.bind
    turn = lw(_turn1, v0, v1)
    x_m = bind(x0 + 0.5 * v0 * hh * turn)
    end_side, turn_side = lw(_side1, x1, b), lw(_side1, x_m, b)
    at_end = lw(_differs, end_side, side)
    probe_side = lw(pick, at_end, end_side, turn_side)
    probe_x = lw(pick, at_end, x1, x_m)
    inside = bind(1.0 - side * side)
    edge = bind((side + inside * probe_side) * b)
    g0, gp = bind(x0 - edge), bind(probe_x - edge)
    leaves = lw(_leaves1, turn, turn_side, side, at_end, gp, probe_x)
    return leaves, lw(_fraction1, at_end, turn, g0, gp, x0, leaves), edge, bind(inside * probe_side)


def _leaves_or_dips1(x0, v0, x1, v1, side, b, hh):
    """1.0 where a coordinate leaves its region in the step (the end, or an
    extremum estimated as in :func:`_probes`), for one lane: the plain
    step's test, without the round-off tolerance (the split path applies it)."""
    turn = rhs.bind(_turn1(v0, v1))
    x_m = rhs.bind(x0 + 0.5 * v0 * hh * turn)
    dips = ti.select(turn < 1.0, ti.select(_side1(x_m, b) != side, 1.0, 0.0), 0.0)
    return ti.select(_side1(x1, b) != side, 1.0, dips)


def _differs(a, b):
    return ti.select(a != b, 1.0, 0.0)


def _equals(a, value):
    return ti.select(a == value, 1.0, 0.0)


def _below(a, b):
    return ti.select(a < b, 1.0, 0.0)


def _clamp(x, lo, hi):
    return ti.min(ti.max(x, lo), hi)


def _safe_quotient(num, den):
    """num / den, 0 where den is 0 (a lane with nothing to correct)."""
    return ti.select(den != 0.0, num / ti.select(den != 0.0, den, 1.0), 0.0)


def _hermite_root(theta, g0, m0, g1, m1):
    """Root in [0, 1] of the cubic Hermite interpolant with values g0, g1 and
    slopes m0, m1 (per unit theta) at 0 and 1: Newton from ``theta``."""
    lw = rhs.lanewise
    for _ in range(HERMITE_STEPS):
        t2 = theta * theta
        t3 = t2 * theta
        p = ((2.0 * t3 - 3.0 * t2 + 1.0) * g0 + (t3 - 2.0 * t2 + theta) * m0
             + (3.0 * t2 - 2.0 * t3) * g1 + (t3 - t2) * m1)
        dp = ((6.0 * t2 - 6.0 * theta) * g0 + (3.0 * t2 - 4.0 * theta + 1.0) * m0
              + (6.0 * theta - 6.0 * t2) * g1 + (3.0 * t2 - 2.0 * theta) * m1)
        theta = rhs.bind(lw(_clamp, theta - lw(_safe_quotient, p, dp), 0.0, 1.0))
    return theta


def _weighted(weights, values):
    """sum_k weights[k] values[k] (a one-hot pick of lane vectors)."""
    total = weights[0] * values[0]
    for w, v in zip(weights[1:], values[1:]):
        total = total + w * v
    return rhs.bind(total)


def crossing(start, end, sides, hh):
    """The first crossing in a (sub-)step of length ``hh`` from ``start`` to
    ``end`` ((X, X', B) of :func:`coordinates`; the end's B is not read),
    regions ``sides`` frozen: lane vectors, or one lane's scalars
    (:func:`_first_crossings`).

    Returns a dict: ``crossed`` (1.0 where a coordinate left its region),
    ``tau`` (the Hermite estimate of the first crossing's time from the
    sub-step start), ``pick`` (one-hot masks of the coordinate that crosses
    first), ``edge`` (its surface, +-B) and ``beyond`` (its side past the
    surface)."""
    lw = rhs.lanewise
    (x0, v0, bounds), (x1, v1, _) = start, end
    edges, fractions, beyond = [], [], []
    for k in range(N_SWITCHING):
        _, fraction, edge, past = (_probes(x0[k], v0[k], x1[k], v1[k], sides[k], bounds[k], hh) if k == 0
                                   else _end_probes(x0[k], x1[k], sides[k], bounds[k]))
        edges.append(edge)
        fractions.append(fraction)
        beyond.append(past)
    first, index = fractions[0], rhs.bind(0.0 * hh)
    for k in range(1, N_SWITCHING):
        earlier = rhs.bind(lw(_below, fractions[k], first))
        first = rhs.bind(lw(pick, earlier, fractions[k], first))
        index = rhs.bind(lw(pick, earlier, float(k), index))
    crossed = rhs.bind(lw(_below, first, 1.5))
    picks = [rhs.bind(crossed * lw(_equals, index, float(k))) for k in range(N_SWITCHING)]
    edge = _weighted(picks, edges)
    g0, g1 = _weighted(picks, x0) - edge, _weighted(picks, x1) - edge
    theta = rhs.bind(lw(pick, crossed, lw(_clamp, first, 0.0, 1.0), 1.0))
    theta = _hermite_root(theta, g0, hh * _weighted(picks, v0), g1, hh * _weighted(picks, v1))
    return {"crossed": crossed, "tau": rhs.bind(theta * hh), "pick": picks, "edge": edge,
            "beyond": _weighted(picks, beyond)}


def _first_crossing(trial, sides, hh, found):
    """:func:`crossing` in the sub-step ``trial`` (:func:`_trial`), written
    into the loop variables ``found``."""
    got = crossing((trial["x0"], trial["v0"], trial["bounds"]), (trial["x1"], trial["v1"], None), sides, hh)
    for key in ("crossed", "tau", "edge", "beyond"):
        found[key]._assign(got[key])
    _assign(found["pick"], got["pick"])


def _lane_values(values, l):
    """Lane ``l`` (a run-time index) of each of ``values`` (lane vectors or scalars)."""
    return [rhs.bind(rhs.lane(v, l)) for v in values]


def _crossing_of_lane(trial, sides, hh, found, l):
    """:func:`crossing` of lane ``l`` of a sub-step (``trial``: its
    switching coordinates at both ends, :func:`_trial`), written into lane
    l of ``found``'s vectors."""
    def at(values):
        return _lane_values(values, l)

    got = crossing((at(trial["x0"]), at(trial["v0"]), at(trial["bounds"])), (at(trial["x1"]), at(trial["v1"]), None),
                   at(sides), rhs.bind(rhs.lane(hh, l)))
    for key in ("crossed", "tau", "edge", "beyond"):
        subscript(None, found[key], l)._assign(got[key])
    for target, value in zip(found["pick"], got["pick"]):
        subscript(None, target, l)._assign(value)


@ti.func
def _first_crossings(trial: ti.template(), sides: ti.template(), hh: ti.template(), found: ti.template()):
    """:func:`crossing` of every lane of a sub-step, one lane after another
    in a run-time loop: its scalar code (about 1,500 expressions a lane) is
    compiled once, not once per lane, which halves the kernel's cold compile,
    but the loop slows the step loop by about 20 % even where no lane
    crosses (benchmarks/NOTES.md, "A smaller located kernel")."""
    for l in range(rhs.n_lanes(hh)):
        _crossing_of_lane(trial, sides, hh, found, l)


def substep(tableau: ButcherTableau, s, d, c, t, hh, C0, S0, sides, tangent: bool):
    """One RK step of length ``hh`` from time ``t`` after the step start
    (whose forcing angle is (C0, S0)), regions ``sides`` frozen. Returns the
    end state, end tangent, and the (C, S) at t and at t + hh."""
    omega, cache = c["omega"], {}

    def angle_at(node):
        if node not in cache:
            cos_d, sin_d = cos_sin_small(omega * (t + node * hh), _MAX_ANGLE)
            cache[node] = (rhs.bind(C0 * cos_d - S0 * sin_d), rhs.bind(S0 * cos_d + C0 * sin_d))
        return cache[node]

    _, ks, _, kds = rk_stages(tableau, s, c, hh, lambda st: angle_at(tableau.c[st]), d, tangent,
                              sides=sides)
    end = [rhs.bind(v) for v in stage_state(s, ks, tableau.b, hh)]
    end_d = [rhs.bind(v) for v in stage_state(d, kds, tableau.b, hh)] if tangent else d
    return end, end_d, angle_at(0.0), angle_at(1.0)


def _assign(targets, values):
    for target, value in zip(targets, values):
        target._assign(value)


def _blend(mask, a, b):
    """a where the 0/1 lane mask is 1, b where it is 0: arithmetic, so one
    SIMD operation for all lanes (a select goes lane by lane,
    :func:`.rhs.lanewise`), and exact for finite a and b (1 a + 0 b = a);
    a non-finite value in a lane stays in that lane."""
    return rhs.bind(mask * a + (1.0 - mask) * b)


def plain_step(tableau: ButcherTableau, s, d, c, h, table, n, n_steps, tangent: bool):
    """Step n (of ``n_steps`` per period) of a lane group with its regions
    frozen at the step start (forcing from the table), and whether its end
    leaves them (``crossed``: 1.0 in such lanes): the plan that
    :func:`advance` finishes. The state is not changed here."""
    C0, S0 = rhs.bind(subscript(None, table, n, 0, 0)), rhs.bind(subscript(None, table, n, 0, 1))
    n1 = rhs.bind((n + 1) % n_steps)
    C1, S1 = subscript(None, table, n1, 0, 0), subscript(None, table, n1, 0, 1)
    start = coordinates(s, c, C0, S0)
    sides = sides_of(start[0], start[2])

    def table_angle(st):
        return rhs.bind(subscript(None, table, n, st, 0)), rhs.bind(subscript(None, table, n, st, 1))

    _, ks, _, kds = rk_stages(tableau, s, c, h, table_angle, d, tangent, sides=sides)
    end = [rhs.bind(v) for v in stage_state(s, ks, tableau.b, h)]
    end_d = [rhs.bind(v) for v in stage_state(d, kds, tableau.b, h)] if tangent else []
    (x0, v0, bounds), (x1, v1, _) = start, coordinates(end, c, C1, S1)
    left = rhs.lanewise(_leaves_or_dips1, x0[0], v0[0], x1[0], v1[0], sides[0], bounds[0], h)
    for k in range(1, N_SWITCHING):
        left = left + rhs.lanewise(_differs, rhs.lanewise(_side1, x1[k], bounds[k]), sides[k])
    crossed = rhs.bind(rhs.lanewise(ti.min, left, 1.0))
    return {"C0": C0, "S0": S0, "sides": sides, "end": end, "end_d": end_d, "crossed": crossed}


def _is(mode, value: float):
    return rhs.bind(rhs.lanewise(_equals, mode, value))


def split_state(plan, h):
    """The loop variables of a split step, from its plan: the lanes that
    the plain step flagged start with a trial of the whole step (mode 1,
    the plain step again, its crossing then estimated), the others are done
    (mode 0); and the variables of each pass's crossing (:func:`crossing`)."""
    crossed, zero = plan["crossed"], 0.0 * h
    loop = {"t": rhs.bind(zero), "mode": rhs.bind(crossed * 1.0), "hh": rhs.bind(crossed * h),
            "it": rhs.bind(zero), "pick": [rhs.bind(zero) for _ in range(N_SWITCHING)],
            "edge": rhs.bind(zero), "beyond": rhs.bind(zero), "active": rhs.bind(crossed * 1.0),
            "passes": rhs.bind(0.0)}
    found = {"crossed": rhs.bind(zero), "tau": rhs.bind(zero), "edge": rhs.bind(zero), "beyond": rhs.bind(zero),
             "pick": [rhs.bind(zero) for _ in range(N_SWITCHING)]}
    return loop, found


def _trial(tableau: ButcherTableau, s, d, c, h, plan, loop, tangent: bool):
    """The sub-step of one pass of a split step (module docs): its length
    ``loop["hh"]`` is the rest of the step (mode 1, a trial), a Newton
    estimate of a crossing's time (mode 2) or 0 (mode 0, done); on the last
    pass every unfinished lane takes the rest of its step whole. Returns its
    end state and tangent, the switching coordinates at both ends, and the
    pass's ``force`` flag and time ``left``."""
    force = rhs.bind(ti.select(loop["passes"] >= MAX_PASSES - 1, 1.0, 0.0))
    left = rhs.bind(h - loop["t"])
    loop["mode"]._assign(force * loop["active"] + (1.0 - force) * loop["mode"])
    loop["hh"]._assign(force * loop["active"] * left + (1.0 - force) * loop["hh"])
    end, end_d, (Ct, St), (C1, S1) = substep(tableau, s, d, c, loop["t"], loop["hh"], plan["C0"], plan["S0"],
                                            plan["sides"], tangent)
    (x0, v0, bounds), (x1, v1, _) = coordinates(s, c, Ct, St), coordinates(end, c, C1, S1)
    return {"end": end, "end_d": end_d, "x0": x0, "v0": v0, "x1": x1, "v1": v1, "bounds": bounds,
            "force": force, "left": left}


def _take(s, d, h, plan, loop, trial, found, tangent: bool):
    """The end of a pass: a trial that crosses nothing is kept (the lane is
    done), one that crosses starts the refinement of its first crossing
    (``found``, from :func:`_first_crossing`); a refinement takes a Newton
    correction of its length, G(tau) = X(RK_tau(s)) - B with dG/dtau =
    X'(RK_tau(s)), and after NEWTON_STEPS corrections the sub-step is taken
    and the crossed coordinate changes side."""
    lw, sides, hh = rhs.lanewise, plan["sides"], loop["hh"]
    trial_mode, refine = _is(loop["mode"], 1.0), _is(loop["mode"], 2.0)
    starts = rhs.bind(trial_mode * found["crossed"] * (1.0 - trial["force"]))   # the forced pass takes the rest
    kept = rhs.bind(trial_mode - starts)
    located = rhs.bind(refine * lw(at_least, loop["it"], float(NEWTON_STEPS)))
    taken = rhs.bind(kept + located)
    residual = _weighted(loop["pick"], trial["x1"]) - loop["edge"]
    slope = _weighted(loop["pick"], trial["v1"])
    corrected = lw(_clamp, hh - lw(_safe_quotient, residual, slope), 0.0, trial["left"])
    _assign(s, [_blend(taken, e, x) for e, x in zip(trial["end"], s)])
    if tangent:
        _assign(d, [_blend(taken, e, x) for e, x in zip(trial["end_d"], d)])
    _assign(sides, [_blend(located * p, loop["beyond"], x) for p, x in zip(loop["pick"], sides)])
    t_new = rhs.bind(loop["t"] + taken * hh)
    refining = rhs.bind(refine - located)
    loop["t"]._assign(t_new)
    loop["mode"]._assign(located + 2.0 * (starts + refining))
    loop["hh"]._assign(located * (h - t_new) + starts * found["tau"] + refining * corrected)
    loop["it"]._assign(refining * (loop["it"] + 1.0))
    _assign(loop["pick"], [_blend(starts, q, p) for q, p in zip(found["pick"], loop["pick"])])
    loop["edge"]._assign(_blend(starts, found["edge"], loop["edge"]))
    loop["beyond"]._assign(_blend(starts, found["beyond"], loop["beyond"]))
    loop["active"]._assign(located + starts + refining)
    loop["passes"]._assign(loop["passes"] + 1.0)


@ti.func
def _split_loop(tableau: ti.template(), s: ti.template(), d: ti.template(), c: ti.template(),
                h: ti.template(), plan: ti.template(), tangent: ti.template()):
    """The passes of a split step until every lane has reached its end:
    each pass one RK sub-step (:func:`_trial`), the first crossing in it
    and the state machine's step (:func:`_take`), so the kernel holds each
    of them once. The tangent kernels find the crossing lane by lane
    (:func:`_first_crossings`): they serve the monodromy matrices (Floquet
    multipliers, shooting, continuation), launches of milliseconds after a
    compile of seconds; the sweep kernels on lane vectors
    (:func:`_first_crossing`), at full speed."""
    loop, found = split_state(plan, h)
    while lane_sum(loop["active"]) > 0.0:
        trial = _trial(tableau, s, d, c, h, plan, loop, tangent)
        if ti.static(tangent):      # the tangent kernels: compile time matters more than run time
            _first_crossings(trial, plan["sides"], loop["hh"], found)
        else:
            _first_crossing(trial, plan["sides"], loop["hh"], found)
        _take(s, d, h, plan, loop, trial, found, tangent)


@ti.func
def advance(tableau: ti.template(), s: ti.template(), d: ti.template(), c: ti.template(), h: ti.template(),
            table: ti.template(), n: ti.template(), n_steps: ti.template(), tangent: ti.template()):
    """s (and the tangent d) <- step n of the located scheme, in place: the
    plain step with frozen regions, split where a lane crosses a surface."""
    plan = plain_step(tableau, s, d, c, h, table, n, n_steps, tangent)
    if lane_sum(plan["crossed"]) > 0.0:
        _split_loop(tableau, s, d, c, h, plan, tangent)
    _finish(s, d, plan, tangent)


def _finish(s, d, plan, tangent: bool):
    """The lanes that did not cross take the plain step (the others have
    taken their split step in place)."""
    crossed = plan["crossed"]
    _assign(s, [_blend(crossed, x, e) for x, e in zip(s, plan["end"])])
    if tangent:
        _assign(d, [_blend(crossed, x, e) for x, e in zip(d, plan["end_d"])])
