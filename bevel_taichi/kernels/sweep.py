"""Taichi sweep kernels: many trajectories of the model integrated at once.

Two kernel families share one right-hand side (:mod:`.rhs`) and read their
method from a Butcher tableau (:mod:`.tableaus`). In both, ``lanes``
trajectories run in one thread as ``ti.types.vector(lanes)`` values (SIMD
across trajectories on the CPU; lanes never interact):

* :func:`fixed_step_kernel` -- h = T/steps_per_period, T = 2 pi/omega. Every
  trajectory is at the same fraction of its period at the same step, so the
  forcing's cos/sin at each stage come from one table shared by all threads
  (no trig calls in the loop).
* :func:`adaptive_kernel` -- an embedded pair with per-trajectory step-size
  control; steps are clipped so each Poincaré time (a multiple of T) is hit
  exactly.

Both integrate ``n_periods`` periods starting at global period ``period0``
and leave the state in ``state``, so a sweep runs in chunks of periods
between launches (progress, Ctrl-C). Observers, only inside the recording
window (periods >= ``transient``):

* ``poincare[i, r, k]``: variable ``rec_codes[r]`` at t = (transient + k) T;
* ``stats[i]``: accumulators over the window, columns :data:`STATS_FIELDS`.

Built with ``tangent=True`` a kernel also carries one tangent vector per
trajectory (``tangent`` array) through the same stages, using the exact
piecewise Jacobian (:func:`.rhs.tangent`). With ``renormalize`` set it is
rescaled to unit length at every period end and, from period ``lyap_from``
on, ``log`` of its growth is added to ``lyap[i]`` (Benettin's method); with
``renormalize`` off it is left to grow (monodromy columns).

``status[i]`` is a code from :data:`STATUS` (errors are data, not
exceptions): a trajectory whose |state|_1 leaves ``bound`` or turns
non-finite is marked, its time stored in ``fail_time[i]``, its state reset to
zero so its lane stays harmless, and its outputs are masked by the caller.
"""

# no "from __future__ import annotations": Taichi reads kernel annotations as objects

import functools
import math
import warnings

import numpy as np
import taichi as ti
from taichi.lang.impl import subscript

from ..model import N_STATE, PARAM_NAMES, RECORDABLE
from . import rhs
from .tableaus import ButcherTableau

#: Status codes written by the kernels.
STATUS = {0: "ok", 1: "diverged", 2: "step_budget", 3: "step_underflow"}
#: Bearing coordinates whose clearance is watched (state indices 0..5).
BEARING_COORDS = ("x1", "y1", "z1", "x2", "y2", "z2")
#: Columns of the ``stats`` array: x_n and F extremes and weighted sums of
#: squares, the total weight (1 per recorded period), the weight of time the
#: teeth are separated (|x_n| <= b), and per bearing coordinate the minimum of
#: |q| - b_j (<= 0: that bearing lost contact inside its clearance).
STATS_FIELDS = ("x_n_min", "x_n_max", "x_n_sumsq", "F_min", "F_max", "F_sumsq", "weight",
                "separated") + tuple(f"{q}_gap_min" for q in BEARING_COORDS)
#: Initial value of each window statistic (identity of its min/max/sum).
STATS_START = (np.inf, -np.inf, 0.0, np.inf, -np.inf, 0.0, 0.0, 0.0) + (np.inf,) * len(BEARING_COORDS)
#: Index of each recordable quantity in ``rec_codes``.
RECORD_CODES = {name: i for i, name in enumerate(RECORDABLE)}

f64 = ti.f64
arr1 = ti.types.ndarray(dtype=f64, ndim=1)
arr2 = ti.types.ndarray(dtype=f64, ndim=2)
arr3 = ti.types.ndarray(dtype=f64, ndim=3)
iarr1 = ti.types.ndarray(dtype=ti.i32, ndim=1)


def forcing_table(steps_per_period: int, tableau: ButcherTableau) -> np.ndarray:
    """(C, S) = (cos, sin)(2 pi (n + c_s)/N) for step n and stage s: the
    forcing angle omega t at every stage of every step of one period."""
    n = np.arange(steps_per_period)[:, None] + np.asarray(tableau.c)[None, :]
    theta = 2.0 * np.pi * n / steps_per_period
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def init_outputs(n: int, n_record: int, record_periods: int):
    """Fresh (poincare, stats, status, fail_time) arrays for n trajectories."""
    stats = np.tile(np.array(STATS_START), (n, 1))
    return (np.full((n, n_record, record_periods), np.nan), stats,
            np.zeros(n, np.int32), np.full(n, np.nan))


def _gather(array, base, lanes: int, columns: int):
    """Lane vectors of ``array[base:base + lanes, :columns]``, one per column
    (column k of the thread's trajectories as one vector)."""
    vec = ti.types.vector(lanes, f64)
    return [vec([subscript(None, array, base + l, k) for l in range(lanes)]) for k in range(columns)]


def _l1_norm(values):
    """sum |v| over the components (lane by lane); NaN if any is NaN."""
    acc = rhs.lanewise(ti.abs, values[0])
    for v in values[1:]:
        acc = acc + rhs.lanewise(ti.abs, v)
    return acc


def _l2_norm(values):
    """sqrt(sum v^2) over the components (lane by lane)."""
    acc = values[0] * values[0]
    for v in values[1:]:
        acc = acc + v * v
    return rhs.lanewise(ti.sqrt, acc)


def _zeros(lanes: int, columns: int):
    """``columns`` separate zero lane vectors (the unused tangent)."""
    vec = ti.types.vector(lanes, f64)
    return [vec([0.0] * lanes) for _ in range(columns)]


def _scatter(array, base, values):
    """Write lane vectors ``values`` (one per column) back to the rows
    ``base:base + lanes`` of ``array``."""
    for k, v in enumerate(values):
        for l in range(max(1, rhs.n_lanes(v))):
            subscript(None, array, base + l, k)._assign(rhs.lane(v, l))


@ti.func
def _record(poincare: ti.template(), rec_codes: ti.template(), base, slot, values: ti.template()):
    """Poincaré sample ``slot`` of every recorded quantity: ``values`` are all
    recordables (RECORDABLE order, lane vectors), ``rec_codes`` picks them."""
    for r in range(rec_codes.shape[0]):
        code = rec_codes[r]
        for m in ti.static(range(len(values))):
            if code == m:
                for l in ti.static(range(max(1, rhs.n_lanes(values[m])))):
                    poincare[base + l, r, slot] = rhs.lane(values[m], l)


def _load_params(params, base, lanes: int, constants: tuple):
    """Parameters by name of the trajectories base..base + lanes - 1: lane
    vectors read from ``params``, except the ``constants`` ((name, value)
    pairs), which are compile-time numbers of this kernel."""
    fixed = dict(constants)
    vec = ti.types.vector(lanes, f64)
    return {name: fixed[name] if name in fixed
            else vec([subscript(None, params, base + l, j) for l in range(lanes)])
            for j, name in enumerate(PARAM_NAMES)}


def _load_group(state, tangent_vec, stats, params, base, lanes: int, tangent: bool, constants: tuple):
    """(state, tangent, window statistics, parameters by name) of the
    trajectories base..base + lanes - 1 as lane vectors; a zero tangent
    unless the kernel carries one."""
    d = _gather(tangent_vec, base, lanes, N_STATE) if tangent else _zeros(lanes, N_STATE)
    return (_gather(state, base, lanes, N_STATE), d, _gather(stats, base, lanes, len(STATS_FIELDS)),
            _load_params(params, base, lanes, constants))


def _aligned_frame(x):
    """x, copied through a kernel variable that is written at an index the
    compiler cannot know (lane j, j from the low bits of x's first lane: a
    copy whatever j is). Such a variable stays in memory, and as an
    ``<L x double>`` it needs L * 8-byte alignment, so LLVM realigns the
    kernel's stack frame. Without one the frame keeps the 16-byte alignment
    it is entered with (LLVM cannot realign it once register allocation has
    begun) and every spilled 64-byte lane vector straddles two cache lines:
    with this copy rk45 runs 24 % faster, rk4 3 % (benchmarks/NOTES.md
    section 15; tests/kernels/test_frame.py checks the machine code). One
    copy per lane group, outside the step loop."""
    if rhs.n_lanes(x) < 2:
        return x
    j = ti.cast(ti.bit_cast(rhs.lane(x, 0), ti.i64) & 0xFFFF, ti.i32) % rhs.n_lanes(x)
    y = rhs.bind(x)
    subscript(None, y, j)._assign(subscript(None, x, j))
    return y


def _store_group(state, tangent_vec, stats, base, s, d, acc, tangent: bool):
    """Write a group's state, tangent (if carried) and statistics back (the
    state's first component through :func:`_aligned_frame`)."""
    _scatter(state, base, [_aligned_frame(s[0])] + list(s[1:]))
    _scatter(stats, base, acc)
    if tangent:
        _scatter(tangent_vec, base, d)


def _recordables(s, c, C, S):
    """Every quantity a study may record, in RECORDABLE order."""
    x_n, v_n, force = rhs.mesh(s, c, C, S)
    return [x_n, v_n, force] + list(s)


def _stage_state(s, ks, weights, h):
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


def _at_most(x, bound):
    """1.0 where x <= bound, else 0.0 (also for a NaN x)."""
    return ti.select(x <= bound, 1.0, 0.0)


def _kept(x, ok):
    """x where the flag ok is set, else 0.0."""
    return ti.select(ok != 0.0, x, 0.0)


def _observe(acc, w, x_n, force, b, bj, bearings, mask=1.0):
    """Window statistics ``acc`` (list in STATS_FIELDS order, scalars or
    lane vectors) updated with one observation of weight ``w``; returns the
    new list. Lanes where ``mask`` is 0 are left as they are (``w`` must be 0
    there too). min/max/compare go lane by lane (see rhs.lanewise)."""
    lw = rhs.lanewise

    def lower(a, x, m):
        return ti.select(m != 0.0, ti.min(a, x), a)

    def upper(a, x, m):
        return ti.select(m != 0.0, ti.max(a, x), a)

    def clearance(a, q, bb, m):
        return ti.select(m != 0.0, ti.min(a, ti.abs(q) - bb), a)

    def separated(x, bb, ww):
        return ti.select(ti.abs(x) <= bb, ww, 0.0)

    new = [lw(lower, acc[0], x_n, mask), lw(upper, acc[1], x_n, mask), acc[2] + w * x_n * x_n,
           lw(lower, acc[3], force, mask), lw(upper, acc[4], force, mask), acc[5] + w * force * force,
           acc[6] + w, acc[7] + lw(separated, x_n, b, w)]
    new += [lw(clearance, acc[8 + j], bearings[j], bj, mask) for j in range(len(BEARING_COORDS))]
    return new


def _quiet_compile(kernel):
    """Taichi warns when a kernel calls a plain Python function; ours do on
    purpose (expression builders inlined at compile time)."""
    @functools.wraps(kernel)
    def call(*args):
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*non-taichi function.*")
            return kernel(*args)
    return call


@functools.cache
def fixed_step_kernel(tableau: ButcherTableau, lanes: int, tangent: bool = False,
                      constants: tuple = ()):
    """Build (once per process and arch) the fixed-step sweep kernel;
    ``constants``: (name, value) pairs of parameters built into it as
    numbers (the columns of ``params`` for them are not read).

    Arguments: state (n, 14), params (n, len(PARAM_NAMES)), table (N, stages, 2),
    period0, n_periods, transient, rec_codes (r,), poincare (n, r, K),
    stats (n, len(STATS_FIELDS)), status (n,), fail_time (n,), bound, then
    tangent (n, 14), lyap (n,), lyap_from, renormalize (ignored unless built
    with ``tangent``). n is a multiple of ``lanes``.
    """
    L = lanes
    n_stats = len(STATS_FIELDS)
    two_pi = 2.0 * math.pi
    lane, lanewise = rhs.lane, rhs.lanewise

    @ti.kernel
    def sweep(state: arr2, params: arr2, table: arr3, period0: ti.i32, n_periods: ti.i32,
              transient: ti.i32, rec_codes: iarr1, poincare: arr3, stats: arr2,
              status: iarr1, fail_time: arr1, bound: f64,
              tangent_vec: arr2, lyap: arr1, lyap_from: ti.i32, renormalize: ti.i32):
        n_steps = table.shape[0]
        for g in range(state.shape[0] // L):
            base = g * L
            s, d, acc, p = _load_group(state, tangent_vec, stats, params, base, L, tangent, constants)
            c = rhs.coefficients(p)
            period = two_pi / p["omega"]
            h = period / n_steps
            weight = 1.0 / n_steps
            for q in range(period0, period0 + n_periods):
                recording = q >= transient
                for n in range(n_steps):
                    if recording:
                        C0, S0 = table[n, 0, 0], table[n, 0, 1]
                        x_n, _, force = rhs.mesh(s, c, C0, S0)
                        acc_new = _observe(acc, weight, x_n, force, c["b"], c["b_j"], s[:6])
                        for j in ti.static(range(n_stats)):
                            acc[j] = acc_new[j]
                        if n == 0:
                            _record(poincare, rec_codes, base, q - transient, _recordables(s, c, C0, S0))
                    ks, kds = [], []
                    for st in ti.static(range(tableau.stages)):
                        y = _stage_state(s, ks, tableau.a[st], h)
                        C, S = table[n, st, 0], table[n, st, 1]
                        k_st = rhs.derivative(y, c, C, S)   # assigned: kernel variables, not trees
                        ks.append(k_st)
                        if ti.static(tangent):
                            yd = _stage_state(d, kds, tableau.a[st], h)
                            kd_st = rhs.tangent(y, yd, c, C, S)
                            kds.append(kd_st)
                    s_new = _stage_state(s, ks, tableau.b, h)
                    for k in ti.static(range(N_STATE)):
                        s[k] = s_new[k]
                    if ti.static(tangent):
                        d_new = _stage_state(d, kds, tableau.b, h)
                        for k in ti.static(range(N_STATE)):
                            d[k] = d_new[k]
                if ti.static(tangent):
                    if renormalize:
                        norm = _l2_norm(d)
                        if q >= lyap_from:
                            for l in ti.static(range(L)):
                                lyap[base + l] += ti.log(lane(norm, l))
                        for k in ti.static(range(N_STATE)):
                            d[k] = d[k] / norm
                # divergence check once per period: |s|_1 <= bound, NaN-safe
                norm1 = _l1_norm(s)
                ok = lanewise(_at_most, norm1, bound)
                for l in ti.static(range(L)):
                    if lane(ok, l) == 0.0 and status[base + l] == 0:
                        status[base + l] = 1
                        fail_time[base + l] = (q + 1) * lane(period, l)
                for k in ti.static(range(N_STATE)):
                    s[k] = lanewise(_kept, s[k], ok)
                    d[k] = lanewise(_kept, d[k], ok)
            _store_group(state, tangent_vec, stats, base, s, d, acc, tangent)

    return _quiet_compile(sweep)


def _error_weights(x, rtol, atol):
    """w_k = 1 / (atol + rtol |x_k|): the error weights of state x (lane
    vectors), which the adaptive kernel carries with the state (see
    :func:`_error_norm`). abs goes lane by lane (rhs.lanewise), which LLVM
    packs into a SIMD and."""
    return [rhs.bind(1.0 / (atol + rtol * rhs.lanewise(ti.abs, v))) for v in x]


def _error_norm(err, weights):
    """RMS of err_k w_k with the :func:`_error_weights` of the step's start
    state, the weighting of SUNDIALS (CVODE, ARKODE); Hairer's norm takes
    max(|s_k|, |s_new_k|) instead, which is never stricter (docs/model.md).
    The weights of a step are computed after the step before it, so its 14
    divisions overlap the next step's stages: at the end of the step, as
    Hairer's norm needs them, nothing was left to overlap them, and moving
    them made the step 11-16 % faster (benchmarks/NOTES.md section 17)."""
    acc = 0.0
    for comp in range(N_STATE):
        ratio = err[comp] * weights[comp]
        acc = acc + ratio * ratio
    return ti.sqrt(acc * (1.0 / N_STATE))


def _embedded_step(tableau: ButcherTableau, s, k1, c, C, S, h, wd):
    """The stages of one embedded-pair step from state s with first stage
    derivative k1 (FSAL), forcing angle (C, S) and step h (wd = omega h):
    the stage inputs ys, derivatives ks, forcing angles CS and the error
    estimate h sum_j b_error_j k_j."""
    ks = [k1]
    angles = {0.0: (C, S)}
    CS = [(C, S)]
    ys = [s]
    for st in range(1, tableau.stages):
        y = [rhs.bind(v) for v in _stage_state(s, ks, tableau.a[st], h)]
        ys.append(y)
        Cs, Ss = _stage_angle(angles, tableau.c[st], wd)
        CS.append((Cs, Ss))
        ks.append(rhs.derivative(y, c, Cs, Ss))
    err = _stage_state([0.0] * N_STATE, ks, tableau.b_error, h)
    return ys, ks, CS, err


#: Largest adaptive step, as a fraction of the period: keeps omega h <= pi/8,
#: where the series in :func:`_cos_sin_small` is exact to rounding.
MAX_STEP_FRACTION = 1.0 / 16.0


#: Bit pattern of 1.0 as an integer (IEEE 754 binary64), for the first
#: guess of :func:`_inverse_root`.
_ONE_BITS = float(0x3FF0000000000000)
#: Newton steps of :func:`_inverse_root`: relative error 7e-16 for p = 5
#: over 1e-12..1e12 (1.8e-2 after one step, then squared each step).
_ROOT_NEWTON_STEPS = 5


def _root_guess(x, p: int):
    """x^(-1/p) to ~7 % for one lane (x > 0): the exponent bits of x scaled
    by -1/p, read off its bit pattern as an integer, i.e. a piecewise
    linear log2 (the "fast inverse square root" trick)."""
    bits = ti.cast(ti.bit_cast(x, ti.i64), f64)
    return ti.bit_cast(ti.cast(((p + 1) * _ONE_BITS - bits) * (1.0 / p), ti.i64), f64)


def _inverse_root(x, p: int):
    """x^(-1/p) for x > 0 (lane vectors or scalars) without a libm pow: a
    bit-pattern first guess, then Newton's method on y^(-p) = x,
    y <- y (p + 1 - x y^p) / p, in plain arithmetic (SIMD on lanes). A pow
    per lane and step cost ~9 % of an attempted step (NOTES section 11).
    x = inf gives -inf (the caller's factor clamp takes it)."""
    y = rhs.lanewise(lambda v: _root_guess(v, p), x)
    for _ in range(_ROOT_NEWTON_STEPS):
        y_p = y
        for _ in range(p - 1):
            y_p = y_p * y
        y = rhs.bind(y * (float(p + 1) - x * y_p) * (1.0 / p))
    return y


#: Largest omitted Taylor term allowed in :func:`_cos_sin_small` (below a
#: tenth of an ulp of 1).
_SERIES_TAIL = 1e-17


def _series_terms(x_max: float) -> int:
    """Horner steps k for :func:`_cos_sin_small` on |x| <= x_max: the first
    omitted cosine term x^(2k+2)/(2k+2)! (the larger of the two tails) is
    below :data:`_SERIES_TAIL`."""
    k = 1
    while x_max ** (2 * k + 2) / math.factorial(2 * k + 2) >= _SERIES_TAIL:
        k += 1
    return k


def _cos_sin_small(x, x_max: float = math.pi / 8):
    """(cos x, sin x) for |x| <= x_max <= pi/8 by their Taylor series, cut
    where the tail is below a tenth of an ulp (7 terms at pi/8, 4 at pi/40):
    plain arithmetic, so lane vectors stay in SIMD registers where a libm
    call would run lane by lane."""
    x2 = x * x
    cos, sin = 1.0, 1.0
    for k in range(_series_terms(x_max), 0, -1):
        cos = 1.0 - x2 * (1.0 / ((2 * k - 1) * (2 * k))) * cos
        sin = 1.0 - x2 * (1.0 / ((2 * k) * (2 * k + 1))) * sin
    return cos, x * sin


def _rotate(C, S, cos_d, sin_d):
    """(cos, sin)(theta + d) from (cos, sin) theta and (cos, sin) d."""
    return C * cos_d - S * sin_d, S * cos_d + C * sin_d


def _stage_angle(angles: dict, node: float, step_angle):
    """(cos, sin) of the forcing angle at node c of a step: the step-start pair
    ``angles[0.0]`` rotated by c omega h (at most c 2 pi MAX_STEP_FRACTION,
    which sets the series length); nodes already in ``angles`` (DOPRI5 has
    c = 1 twice) are reused."""
    if node not in angles:
        C, S = angles[0.0]
        cos_d, sin_d = _cos_sin_small(step_angle * node, node * 2.0 * math.pi * MAX_STEP_FRACTION)
        angles[node] = tuple(rhs.bind(v) for v in _rotate(C, S, cos_d, sin_d))
    return angles[node]


def _below(x, bound):
    """1.0 where x < bound, else 0.0."""
    return ti.select(x < bound, 1.0, 0.0)


def _above(x, bound):
    """1.0 where x > bound or x is NaN (not x <= bound), else 0.0."""
    return ti.select(x <= bound, 0.0, 1.0)


def _at_least(x, bound):
    """1.0 where x >= bound, else 0.0 (lane masks are float vectors: see
    rhs.lanewise; a vector compare would not compile)."""
    return ti.select(x >= bound, 1.0, 0.0)


def _pick(mask, a, b):
    """a where mask != 0, else b."""
    return ti.select(mask != 0.0, a, b)


@functools.cache
def adaptive_kernel(tableau: ButcherTableau, lanes: int = 1, tangent: bool = False,
                    constants: tuple = ()):
    """Build the adaptive (embedded pair) sweep kernel, ``lanes`` trajectories
    per thread with their own step sizes. ``tableau`` must have ``b_error``
    and be FSAL (Dormand–Prince); ``constants`` as for the fixed-step kernel.

    Arguments: as the fixed-step kernel without ``table``, then step (n,)
    in/out (last step size, <= 0 for "start at T/h0_div"), steps (n,) in/out
    (attempted steps, float), h0_div, rtol, atol, max_steps. The tangent
    vector, if any, rides along the accepted steps (not in the error norm).

    Every lane attempts a step until all lanes of the thread have reached
    the period's end; a lane that is done (or failed) is masked, so one slow
    lane costs its neighbours idle steps. The forcing angle is carried by
    rotation (reset to exactly 0 at each period start) and the stage angles
    come from :func:`_cos_sin_small`, so no trig call is made per step; steps
    are capped at :data:`MAX_STEP_FRACTION` of the period for that series.
    """
    if tableau.b_error is None or not tableau.fsal:
        raise ValueError(f"{tableau.name}: adaptive kernel needs an FSAL embedded pair")
    L = lanes
    vec = ti.types.vector(L, f64)
    n_stats = len(STATS_FIELDS)
    two_pi = 2.0 * math.pi
    last = tableau.stages - 1
    lane, lanewise = rhs.lane, rhs.lanewise

    def next_step(hh, e, factor, accepted):
        """Step size after a step with error norm e: hh * factor, factor = 0.9
        e^(-1/p) (p the order: the local error is O(h^p)), at most 5x after an accepted step,
        at least 0.2x after a rejected one; a NaN e (state not finite) gives
        0 (underflow)."""
        return ti.select(accepted != 0.0, hh * ti.min(5.0, factor),
                         ti.select(e == e, hh * ti.max(0.2, factor), 0.0))

    def fail_code(active, n_taken, h, period, max_steps):   # 2: step budget spent, 3: step underflow
        return ti.select(active != 0.0,
                         ti.select(n_taken > max_steps, 2.0, ti.select(h < 1e-13 * period, 3.0, 0.0)), 0.0)

    @ti.kernel
    def sweep(state: arr2, params: arr2, period0: ti.i32, n_periods: ti.i32, transient: ti.i32,
              rec_codes: iarr1, poincare: arr3, stats: arr2, status: iarr1, fail_time: arr1,
              bound: f64, tangent_vec: arr2, lyap: arr1, lyap_from: ti.i32, renormalize: ti.i32,
              step: arr1, steps: arr1, h0_div: f64, rtol: f64, atol: f64, max_steps: f64):
        for g in range(state.shape[0] // L):
            base = g * L
            s, d, acc, p = _load_group(state, tangent_vec, stats, params, base, L, tangent, constants)
            live = vec([ti.select(status[base + l] == 0, 1.0, 0.0) for l in ti.static(range(L))])
            c = rhs.coefficients(p)
            omega = p["omega"]
            period = two_pi / omega
            h_max = period * MAX_STEP_FRACTION
            h = vec([step[base + l] for l in ti.static(range(L))])
            h = lanewise(ti.min, lanewise(_pick, lanewise(_above, h, 0.0), h, period / h0_div), h_max)
            n_taken = vec([steps[base + l] for l in ti.static(range(L))])
            k1 = rhs.derivative(s, c, 1.0, 0.0)   # omega t = 0 mod 2 pi at a period start
            weights = _error_weights(s, rtol, atol)
            for q in range(period0, period0 + n_periods):
                recording = q >= transient
                if recording:
                    _record(poincare, rec_codes, base, q - transient, _recordables(s, c, 1.0, 0.0))
                tau = vec([0.0 for _ in ti.static(range(L))])
                C = vec([1.0 for _ in ti.static(range(L))])
                S = vec([0.0 for _ in ti.static(range(L))])
                active = live * 1.0
                n_active = lane(active, 0)
                for l in ti.static(range(1, L)):
                    n_active += lane(active, l)
                while n_active > 0.0:
                    left = period - tau
                    hh = lanewise(ti.min, h, left) * active
                    hits_end = lanewise(_at_least, hh, left)
                    wd = omega * hh
                    ys, ks, CS, err = _embedded_step(tableau, s, k1, c, C, S, hh, wd)
                    s_new = ys[last]   # FSAL: the last stage's input is the solution (b = a[last])
                    e = _error_norm(err, weights)
                    n_taken += active
                    accept = active * lanewise(_at_most, e, 1.0)
                    if recording:
                        x_n, _, force = rhs.mesh(s, c, C, S)
                        acc_new = _observe(acc, accept * hh / period, x_n, force, c["b"], c["b_j"],
                                           s[:6], accept)
                        for j in ti.static(range(n_stats)):
                            acc[j] = acc_new[j]
                    if ti.static(tangent):
                        kds = []
                        for st in ti.static(range(tableau.stages)):
                            y = ys[st]
                            yd = _stage_state(d, kds, tableau.a[st], hh)
                            kd_st = rhs.tangent(y, yd, c, CS[st][0], CS[st][1])
                            kds.append(kd_st)
                        d_new = _stage_state(d, kds, tableau.b, hh)
                        for k in ti.static(range(N_STATE)):
                            d[k] = lanewise(_pick, accept, d_new[k], d[k])
                    weights_new = _error_weights(s_new, rtol, atol)   # for the next step
                    for k in ti.static(range(N_STATE)):
                        s[k] = lanewise(_pick, accept, s_new[k], s[k])
                        k1[k] = lanewise(_pick, accept, ks[last][k], k1[k])
                        weights[k] = lanewise(_pick, accept, weights_new[k], weights[k])
                    C_new, S_new = CS[last]
                    C = lanewise(_pick, accept, C_new, C)
                    S = lanewise(_pick, accept, S_new, S)
                    tau = lanewise(_pick, accept, lanewise(_pick, hits_end, period, tau + hh), tau)
                    factor = 0.9 * _inverse_root(e + 1e-10, tableau.order)
                    h_next = lanewise(next_step, hh, e, factor, accept)
                    h = lanewise(_pick, active, lanewise(ti.min, h_next, h_max), h)
                    code = lanewise(fail_code, active, n_taken, h, period, max_steps)
                    for l in ti.static(range(L)):
                        if lane(code, l) != 0.0:
                            status[base + l] = ti.cast(lane(code, l), ti.i32)
                            fail_time[base + l] = q * lane(period, l) + lane(tau, l)
                    live = lanewise(_pick, code, 0.0, live)
                    active = lanewise(_pick, code, 0.0, lanewise(_below, tau, period) * active)
                    n_active = lane(active, 0)
                    for l in ti.static(range(1, L)):
                        n_active += lane(active, l)
                # end of the period, for the lanes still alive
                norm1 = _l1_norm(s)
                diverged = live * lanewise(_above, norm1, bound)
                for l in ti.static(range(L)):
                    if lane(diverged, l) != 0.0:
                        status[base + l] = 1
                        fail_time[base + l] = (q + 1) * lane(period, l)
                live = live - diverged
                if ti.static(tangent):
                    if renormalize:
                        norm = _l2_norm(d)
                        if q >= lyap_from:
                            for l in ti.static(range(L)):
                                if lane(live, l) != 0.0:
                                    lyap[base + l] += ti.log(lane(norm, l))
                        for k in ti.static(range(N_STATE)):
                            d[k] = d[k] / norm
            _store_group(state, tangent_vec, stats, base, s, d, acc, tangent)
            for l in ti.static(range(L)):
                step[base + l] = lane(h, l)
                steps[base + l] = lane(n_taken, l)

    return _quiet_compile(sweep)


@functools.cache
def trace_kernel(tableau: ButcherTableau):
    """Build the fixed-step *trace* kernel: like :func:`fixed_step_kernel`
    (one trajectory per thread) but it stores every recordable quantity
    (x_n, v_n, F and the 14 states, RECORDABLE order) at every step start of
    ``n_periods`` periods into ``trace`` (n, n_periods * N, 17): the dense
    time history behind a single-point study. No observers, no divergence
    handling (the caller checks finiteness)."""
    n_codes = len(RECORDABLE)
    two_pi = 2.0 * math.pi

    @ti.kernel
    def trace_run(state: arr2, params: arr2, table: arr3, n_periods: ti.i32, trace: arr3):
        n_steps = table.shape[0]
        for i in range(state.shape[0]):
            s = [state[i, k] for k in ti.static(range(N_STATE))]
            p = {name: params[i, j] for j, name in ti.static(enumerate(PARAM_NAMES))}
            c = rhs.coefficients(p)
            h = two_pi / p["omega"] / n_steps
            for q in range(n_periods):
                for n in range(n_steps):
                    values = _recordables(s, c, table[n, 0, 0], table[n, 0, 1])
                    for m in ti.static(range(n_codes)):
                        trace[i, q * n_steps + n, m] = values[m]
                    ks = []
                    for st in ti.static(range(tableau.stages)):
                        y = _stage_state(s, ks, tableau.a[st], h)
                        k_st = rhs.derivative(y, c, table[n, st, 0], table[n, st, 1])
                        ks.append(k_st)
                    s_new = _stage_state(s, ks, tableau.b, h)
                    for k in ti.static(range(N_STATE)):
                        s[k] = s_new[k]
            for k in ti.static(range(N_STATE)):
                state[i, k] = s[k]

    return _quiet_compile(trace_run)
