"""The adaptive kernel: an embedded Runge–Kutta pair (a tableau with
``b_error``, FSAL: Dormand–Prince) with per-trajectory step-size control;
steps are clipped so each Poincaré time (a multiple of T) is hit exactly.

The forcing angle is carried by rotation (reset to exactly 0 at each period
start) and the stage angles come from :func:`cos_sin_small`, so no trig
call is made per step; steps are capped at
:attr:`~.tableaus.StepControl.max_step_fraction` of the period for that
series. The controller's e^(-1/order) is :func:`inverse_root` (Newton's
method in plain arithmetic: a libm pow would run lane by lane).
"""

# no "from __future__ import annotations": Taichi reads kernel annotations as objects

import functools
import math

import taichi as ti

from ..model import N_STATE
from . import rhs
from .lanes import (TWO_PI, above, arr1, arr2, arr3, at_least, at_most, below, f64, filled,
                    gather1, iarr1, lane_sum, live_lanes, load_group, observe_into, pick,
                    quiet_compile, scatter1, store_group)
from .source import pin
from .stages import end_of_period, recordables, record, rk_stages, stage_state
from .tableaus import STEP_CONTROL, ButcherTableau, StepControl

__all__ = ["ROOT_NEWTON_STEPS", "adaptive_kernel", "cos_sin_small", "error_norm", "error_weights", "inverse_root",
           "series_terms"]
pin(__file__)   # Taichi reads this text when a kernel compiles (.source)

#: Bit pattern of 1.0 as an integer (IEEE 754 binary64), for the first
#: guess of :func:`inverse_root`.
_ONE_BITS = float(0x3FF0000000000000)
#: Newton steps of :func:`inverse_root`: relative error 7e-16 for p = 5
#: over 1e-12..1e12 (1.8e-2 after one step, then squared each step).
ROOT_NEWTON_STEPS = 5
#: Largest omitted Taylor term allowed in :func:`cos_sin_small` (below a
#: tenth of an ulp of 1).
_SERIES_TAIL = 1e-17


def error_weights(x, rtol, atol):
    """w_k = 1 / (atol + rtol |x_k|): the error weights of state x (lane
    vectors), which the adaptive kernel carries with the state (see
    :func:`error_norm`). abs goes lane by lane (rhs.lanewise), which LLVM
    packs into a SIMD and."""
    return [rhs.bind(1.0 / (atol + rtol * rhs.lanewise(ti.abs, v))) for v in x]


def error_norm(err, weights):
    """RMS of err_k w_k with the :func:`error_weights` of the step's start
    state, the weighting of SUNDIALS (CVODE, ARKODE); Hairer's norm takes
    max(|s_k|, |s_new_k|) instead, which is never stricter (docs/model.md).
    The weights of a step are computed after the step before it, so their 14
    divisions overlap that step's stages instead of waiting at its end."""
    acc = 0.0
    for comp in range(N_STATE):
        ratio = err[comp] * weights[comp]
        acc = acc + ratio * ratio
    return ti.sqrt(acc * (1.0 / N_STATE))


def _root_guess(x, p: int):
    """x^(-1/p) to ~7 % for one lane (x > 0): the exponent bits of x scaled
    by -1/p, read off its bit pattern as an integer, i.e. a piecewise
    linear log2 (the "fast inverse square root" trick)."""
    bits = ti.cast(ti.bit_cast(x, ti.i64), f64)
    return ti.bit_cast(ti.cast(((p + 1) * _ONE_BITS - bits) * (1.0 / p), ti.i64), f64)


def inverse_root(x, p: int):
    """x^(-1/p) for x > 0 (lane vectors or scalars) without a libm pow: a
    bit-pattern first guess, then Newton's method on y^(-p) = x,
    y <- y (p + 1 - x y^p) / p, in plain arithmetic (SIMD on lanes).
    x = inf gives -inf (the caller's factor clamp takes it)."""
    y = rhs.lanewise(lambda v: _root_guess(v, p), x)
    for _ in range(ROOT_NEWTON_STEPS):
        y_p = y
        for _ in range(p - 1):
            y_p = y_p * y
        y = rhs.bind(y * (float(p + 1) - x * y_p) * (1.0 / p))
    return y


def series_terms(x_max: float) -> int:
    """Horner steps k for :func:`cos_sin_small` on |x| <= x_max: the first
    omitted cosine term x^(2k+2)/(2k+2)! (the larger of the two tails) is
    below :data:`_SERIES_TAIL`."""
    k = 1
    while x_max ** (2 * k + 2) / math.factorial(2 * k + 2) >= _SERIES_TAIL:
        k += 1
    return k


def cos_sin_small(x, x_max: float = math.pi / 8):
    """(cos x, sin x) for |x| <= x_max <= pi/8 by their Taylor series, cut
    where the tail is below a tenth of an ulp (7 terms at pi/8, 4 at pi/40):
    plain arithmetic, so lane vectors stay in SIMD registers where a libm
    call would run lane by lane."""
    x2 = x * x
    cos, sin = 1.0, 1.0
    for k in range(series_terms(x_max), 0, -1):
        cos = 1.0 - x2 * (1.0 / ((2 * k - 1) * (2 * k))) * cos
        sin = 1.0 - x2 * (1.0 / ((2 * k) * (2 * k + 1))) * sin
    return cos, x * sin


def _rotate(C, S, cos_d, sin_d):
    """(cos, sin)(theta + d) from (cos, sin) theta and (cos, sin) d."""
    return C * cos_d - S * sin_d, S * cos_d + C * sin_d


def _rotating_angle(tableau: ButcherTableau, C, S, step_angle, max_fraction: float):
    """Stage -> (C, S): the step-start pair rotated by c omega h (at most
    c 2 pi max_fraction, which sets the series length); a node met twice
    (DOPRI5 has c = 1 twice) is computed once."""
    angles = {0.0: (C, S)}
    wd = rhs.bind(step_angle)

    def angle(st):
        node = tableau.c[st]
        if node not in angles:
            cos_d, sin_d = cos_sin_small(wd * node, node * 2.0 * math.pi * max_fraction)
            angles[node] = tuple(rhs.bind(v) for v in _rotate(C, S, cos_d, sin_d))
        return angles[node]
    return angle


def _first_step(last, guess, h_max):
    """The step to start with: the last step taken where there is one (> 0),
    else ``guess``; at most h_max."""
    return rhs.lanewise(ti.min, rhs.lanewise(pick, rhs.lanewise(above, last, 0.0), last, guess), h_max)


def _next_step(control: StepControl, order: int, hh, e, accept, h_max):
    """Step size after a step hh with error norm e: hh * safety e^(-1/order)
    (the local error is O(h^order)), at most max_growth times hh after an
    accepted step, at least min_shrink times after a rejected one, capped at
    h_max; a NaN e (state not finite) gives 0 (step underflow)."""
    factor = control.safety * inverse_root(e + control.error_floor, order)

    def grow(h_, e_, f_, a_):
        return ti.select(a_ != 0.0, h_ * ti.min(control.max_growth, f_),
                         ti.select(e_ == e_, h_ * ti.max(control.min_shrink, f_), 0.0))
    return rhs.lanewise(ti.min, rhs.lanewise(grow, hh, e, factor, accept), h_max)


def _fail_code(control: StepControl, active, n_taken, h, period, max_steps):
    """Per lane: 2 when the step budget is spent, 3 on step underflow, else 0
    (only for active lanes)."""
    def code(a, n, h_, T):
        return ti.select(a != 0.0, ti.select(n > max_steps, 2.0,
                                             ti.select(h_ < control.underflow_fraction * T, 3.0, 0.0)),
                         0.0)
    return rhs.lanewise(code, active, n_taken, h, period)


def _accept(tableau: ButcherTableau, accept, s, d, k1, weights, ys, ks, kds, hh, rtol, atol,
            tangent: bool):
    """The accepted lanes take the step: state (FSAL: the last stage's input
    is the solution), tangent, first-stage derivative and error weights of
    the next step, in place."""
    last = tableau.stages - 1
    if tangent:
        d_new = [rhs.bind(v) for v in stage_state(d, kds, tableau.b, hh)]
        for k in range(N_STATE):
            d[k]._assign(rhs.lanewise(pick, accept, d_new[k], d[k]))
    weights_new = error_weights(ys[last], rtol, atol)
    for k in range(N_STATE):
        s[k]._assign(rhs.lanewise(pick, accept, ys[last][k], s[k]))
        k1[k]._assign(rhs.lanewise(pick, accept, ks[last][k], k1[k]))
        weights[k]._assign(rhs.lanewise(pick, accept, weights_new[k], weights[k]))


@ti.func
def _mark_failed(code, status: ti.template(), fail_time: ti.template(), base, t0, tau,
                 lanes: ti.template()):
    """Status ``code`` and fail time t0 + tau for the lanes whose code is set."""
    for l in ti.static(range(lanes)):
        if rhs.lane(code, l) != 0.0:
            status[base + l] = ti.cast(rhs.lane(code, l), ti.i32)
            fail_time[base + l] = rhs.lane(t0, l) + rhs.lane(tau, l)


@functools.cache
def adaptive_kernel(tableau: ButcherTableau, lanes: int = 1, tangent: bool = False,
                    constants: tuple = (), shared: tuple = (), control: StepControl = STEP_CONTROL):
    """Build the adaptive sweep kernel, ``lanes`` trajectories per thread
    with their own step sizes. ``tableau`` must have ``b_error`` and be FSAL
    (Dormand–Prince); ``constants`` and ``shared`` as for the fixed-step
    kernel.

    Arguments: as the fixed-step kernel without ``table``, then step (n,)
    in/out (last step size, <= 0 for "start at T/h0_div"), steps (n,) in/out
    (attempted steps, float), h0_div, rtol, atol, max_steps. The tangent
    vector, if any, rides along the accepted steps (not in the error norm).
    Every lane attempts a step until all lanes of the thread have reached
    the period's end; a lane that is done (or failed) is masked, so one slow
    lane costs its neighbours idle steps.
    """
    if tableau.b_error is None or not tableau.fsal:
        raise ValueError(f"{tableau.name}: adaptive kernel needs an FSAL embedded pair")
    L = lanes
    last = tableau.stages - 1
    lanewise = rhs.lanewise

    @ti.kernel
    def sweep(state: arr2, params: arr2, period0: ti.i32, n_periods: ti.i32, transient: ti.i32,
              rec_codes: iarr1, poincare: arr3, stats: arr2, status: iarr1, fail_time: arr1,
              bound: f64, tangent_vec: arr2, lyap: arr1, lyap_from: ti.i32, renormalize: ti.i32,
              lyap_ends: iarr1, lyap_marks: arr2, step: arr1, steps: arr1, h0_div: f64, rtol: f64, atol: f64,
              max_steps: f64):
        for g in range(state.shape[0] // L):
            base = g * L
            s, d, acc, p = load_group(state, tangent_vec, stats, params, base, L, tangent, constants,
                                     shared)
            live = live_lanes(status, base, L)
            c = rhs.coefficients(p)
            omega = p["omega"]
            period = TWO_PI / omega
            h_max = period * control.max_step_fraction
            h = _first_step(gather1(step, base, L), period / h0_div, h_max)
            n_taken = gather1(steps, base, L)
            k1 = rhs.derivative(s, c, 1.0, 0.0)   # omega t = 0 mod 2 pi at a period start
            weights = error_weights(s, rtol, atol)
            for q in range(period0, period0 + n_periods):
                recording = q >= transient
                if recording:
                    record(poincare, rec_codes, base, q - transient, recordables(s, c, 1.0, 0.0))
                tau, C, S = filled(L, 0.0), filled(L, 1.0), filled(L, 0.0)
                active = live * 1.0
                n_active = lane_sum(active)
                while n_active > 0.0:
                    left = period - tau
                    hh = lanewise(ti.min, h, left) * active
                    hits_end = lanewise(at_least, hh, left)
                    ys, ks, CS, kds = rk_stages(tableau, s, c, hh,
                                                _rotating_angle(tableau, C, S, omega * hh,
                                                                control.max_step_fraction),
                                                d, tangent, k1)
                    e = error_norm(stage_state([0.0] * N_STATE, ks, tableau.b_error, hh), weights)
                    n_taken += active
                    accept = active * lanewise(at_most, e, 1.0)
                    if recording:
                        x_n, v_n, force = rhs.mesh(s, c, C, S)
                        observe_into(acc, accept * hh / period, x_n, force, c, s, accept, v_n)
                    _accept(tableau, accept, s, d, k1, weights, ys, ks, kds, hh, rtol, atol, tangent)
                    C = lanewise(pick, accept, CS[last][0], C)
                    S = lanewise(pick, accept, CS[last][1], S)
                    tau = lanewise(pick, accept, lanewise(pick, hits_end, period, tau + hh), tau)
                    h = lanewise(pick, active, _next_step(control, tableau.order, hh, e, accept, h_max), h)
                    code = _fail_code(control, active, n_taken, h, period, max_steps)
                    _mark_failed(code, status, fail_time, base, q * period, tau, L)
                    live = lanewise(pick, code, 0.0, live)
                    active = lanewise(pick, code, 0.0, lanewise(below, tau, period) * active)
                    n_active = lane_sum(active)
                live = end_of_period(s, d, live, q, period, bound, base, status, fail_time, lyap,
                                     lyap_from, renormalize, lyap_ends, lyap_marks, L, tangent, False)
            store_group(state, tangent_vec, stats, base, s, d, acc, tangent)
            scatter1(step, base, h)
            scatter1(steps, base, n_taken)

    return quiet_compile(sweep)
