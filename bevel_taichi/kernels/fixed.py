"""Fixed-step kernels: h = T/steps_per_period, T = 2 pi/omega, for any
tableau without an error estimate (RK4, ...).

Every trajectory is at the same fraction of its period at the same step, so
the forcing's cos/sin at each stage come from one table shared by all
threads (:func:`.lanes.forcing_table`; no trig calls in the loop).
:func:`fixed_step_kernel` runs ``lanes`` trajectories per thread with the
observers of :mod:`.sweep`; :func:`trace_kernel` stores the dense history of
one trajectory per thread.
"""

# no "from __future__ import annotations": Taichi reads kernel annotations as objects

import functools

import taichi as ti
from taichi.lang.impl import subscript

from ..model import N_STATE, PARAM_NAMES, RECORDABLE
from . import located as located_steps
from . import rhs
from .lanes import (TWO_PI, arr1, arr2, arr3, f64, gather, iarr1, live_lanes, load_group, load_params,
                    observe_into, quiet_compile, scatter, store_group)
from .source import pin
from .stages import end_of_period, recordables, record, rk_stages, stage_state
from .tableaus import ButcherTableau

__all__ = ["WINDOW_COLUMNS", "fixed_step_kernel", "trace_kernel", "window_kernel"]
pin(__file__)   # Taichi reads this text when a kernel compiles (.source)


def _table_pair(table, n, st):
    """(C, S) of stage st of step n, read from the forcing table."""
    return rhs.bind(subscript(None, table, n, st, 0)), rhs.bind(subscript(None, table, n, st, 1))


def _table_angle(table, n):
    """Stage -> (C, S) of step n."""
    return lambda st: _table_pair(table, n, st)


def _advance(tableau: ButcherTableau, s, d, c, h, table, n, tangent: bool):
    """s (and the tangent d) <- one step n of the tableau, in place."""
    ys, ks, _, kds = rk_stages(tableau, s, c, h, _table_angle(table, n), d, tangent)
    s_new = [rhs.bind(v) for v in stage_state(s, ks, tableau.b, h)]
    for k in range(N_STATE):
        s[k]._assign(s_new[k])
    if tangent:
        d_new = [rhs.bind(v) for v in stage_state(d, kds, tableau.b, h)]
        for k in range(N_STATE):
            d[k]._assign(d_new[k])


@functools.cache
def fixed_step_kernel(tableau: ButcherTableau, lanes: int, tangent: bool = False,
                      constants: tuple = (), shared: tuple = (), impacts: bool = True, located: bool = False):
    """Build (once per process and arch) the fixed-step sweep kernel;
    ``constants``: (name, value) pairs of parameters built into it as
    numbers (the columns of ``params`` for them are not read); ``shared``:
    names of parameters that every row of a batch has at one value, read
    once from its first row (:func:`.lanes.load_params`). The kernel depends
    on which parameters are shared, never on their values. ``impacts`` off
    leaves the impact columns of ``stats`` untouched (the peer comparison
    times the window statistics the peers compute, with and without them).
    ``located`` splits every step at the crossings of the switching
    surfaces (:mod:`.located`; ``integration.switching: located``).

    Arguments: state (n, 14), params (n, len(PARAM_NAMES)), table (N, stages, 2),
    period0, n_periods, transient, rec_codes (r,), poincare (n, r, K),
    stats (n, len(STATS_FIELDS)), status (n,), fail_time (n,), bound, then
    tangent (n, 14), lyap (n,), lyap_from, renormalize, lyap_ends (blocks,)
    and lyap_marks (n, blocks) (ignored unless built with ``tangent``; see
    :func:`.stages.end_of_period`). n is a multiple of ``lanes``. A trajectory that
    diverges has its state reset to zero, so its lane keeps stepping harmlessly.
    """
    L = lanes

    def impact_speed(v_n):
        """v_n for the impact observers, or None to leave them out."""
        return v_n if impacts else None

    @ti.kernel
    def sweep(state: arr2, params: arr2, table: arr3, period0: ti.i32, n_periods: ti.i32,
              transient: ti.i32, rec_codes: iarr1, poincare: arr3, stats: arr2,
              status: iarr1, fail_time: arr1, bound: f64,
              tangent_vec: arr2, lyap: arr1, lyap_from: ti.i32, renormalize: ti.i32,
              lyap_ends: iarr1, lyap_marks: arr2):
        n_steps = table.shape[0]
        for g in range(state.shape[0] // L):
            base = g * L
            s, d, acc, p = load_group(state, tangent_vec, stats, params, base, L, tangent, constants,
                                     shared)
            live = live_lanes(status, base, L)
            c = rhs.coefficients(p)
            period = TWO_PI / p["omega"]
            h = period / n_steps
            weight = 1.0 / n_steps
            for q in range(period0, period0 + n_periods):
                recording = q >= transient
                for n in range(n_steps):
                    if recording:
                        C0, S0 = _table_pair(table, n, 0)
                        x_n, v_n, force = rhs.mesh(s, c, C0, S0)
                        observe_into(acc, weight, x_n, force, c, s, v_n=impact_speed(v_n))
                        if n == 0:
                            record(poincare, rec_codes, base, q - transient, recordables(s, c, C0, S0))
                    if ti.static(located):
                        located_steps.advance(tableau, s, d, c, h, table, n, n_steps, tangent)
                    else:
                        _advance(tableau, s, d, c, h, table, n, tangent)
                live = end_of_period(s, d, live, q, period, bound, base, status, fail_time, lyap,
                                     lyap_from, renormalize, lyap_ends, lyap_marks, L, tangent, True)
            store_group(state, tangent_vec, stats, base, s, d, acc, tangent)

    return quiet_compile(sweep)


@functools.cache
def trace_kernel(tableau: ButcherTableau):
    """Build the fixed-step *trace* kernel: like :func:`fixed_step_kernel`
    (one trajectory per thread) but it stores every recordable quantity
    (x_n, v_n, F and the 14 states, RECORDABLE order) at every step start of
    ``n_periods`` periods into ``trace`` (n, n_periods * N, 17): the dense
    time history behind a single-point study. No observers, no divergence
    handling (the caller checks finiteness)."""
    n_codes = len(RECORDABLE)

    @ti.kernel
    def trace_run(state: arr2, params: arr2, table: arr3, n_periods: ti.i32, trace: arr3):
        n_steps = table.shape[0]
        for i in range(state.shape[0]):
            s = [state[i, k] for k in ti.static(range(N_STATE))]
            p = {name: params[i, j] for j, name in ti.static(enumerate(PARAM_NAMES))}
            c = rhs.coefficients(p)
            h = TWO_PI / p["omega"] / n_steps
            for q in range(n_periods):
                for n in range(n_steps):
                    values = recordables(s, c, table[n, 0, 0], table[n, 0, 1])
                    for m in ti.static(range(n_codes)):
                        trace[i, q * n_steps + n, m] = values[m]
                    _advance(tableau, s, s, c, h, table, n, False)
            for k in ti.static(range(N_STATE)):
                state[i, k] = s[k]

    return quiet_compile(trace_run)



#: Columns of a :func:`window_kernel`'s dense record: x_n, v_n, F.
WINDOW_COLUMNS = 3


@ti.func
def _store_lanes(out: ti.template(), base, slot, values: ti.template()):
    """out[base + l, slot, m] = lane l of values[m], every lane and column."""
    for m in ti.static(range(len(values))):
        for l in ti.static(range(max(1, rhs.n_lanes(values[m])))):
            out[base + l, slot, m] = rhs.lane(values[m], l)


@functools.cache
def window_kernel(tableau: ButcherTableau, lanes: int):
    """Build the fixed-step *window* kernel: ``lanes`` trajectories per
    thread integrated on for ``n_periods`` periods from period ``period0``
    (all parameters per trajectory, no observers, no divergence handling: a
    diverging lane turns non-finite and the caller masks it). It stores
    (x_n, v_n, F) every ``stride`` steps of the periods before
    ``dense_periods`` into ``dense`` (n, dense_periods * N / stride, 3) and
    (x_n, v_n) at every period start before ``poincare.shape[1]`` into
    ``poincare`` (n, m, 2): the stored windows behind the spectrum map and
    the representative points, sampled more densely than the sweep's
    Poincaré samples."""
    L = lanes

    @ti.kernel
    def window(state: arr2, params: arr2, table: arr3, period0: ti.i32, n_periods: ti.i32,
               dense_periods: ti.i32, stride: ti.i32, dense: arr3, poincare: arr3):
        n_steps = table.shape[0]
        per_period = n_steps // stride
        for g in range(state.shape[0] // L):
            base = g * L
            s = gather(state, base, L, N_STATE)
            c = rhs.coefficients(load_params(params, base, L, ()))
            h = TWO_PI / c["omega"] / n_steps
            for q in range(period0, period0 + n_periods):
                for n in range(n_steps):
                    sampled = q < dense_periods and n % stride == 0
                    section = n == 0 and q < poincare.shape[1]
                    if sampled or section:
                        C0, S0 = _table_pair(table, n, 0)
                        x_n, v_n, force = rhs.mesh(s, c, C0, S0)
                        if sampled:
                            _store_lanes(dense, base, q * per_period + n // stride, [x_n, v_n, force])
                        if section:
                            _store_lanes(poincare, base, q, [x_n, v_n])
                    _advance(tableau, s, s, c, h, table, n, False)
            scatter(state, base, s)

    return quiet_compile(window)
