"""Lane helpers of the sweep kernels: ``lanes`` trajectories of one thread
as ``ti.types.vector(lanes)`` values (SIMD across trajectories on the CPU;
lanes never interact).

These are plain Python functions over Taichi expressions, called while a
kernel compiles (see :mod:`.rhs`): gathering a thread's rows of an array
into lane vectors and scattering them back, norms, lane masks (float
vectors: a vector compare does not compile, see :func:`.rhs.lanewise`) and
the window statistics.
"""

# no "from __future__ import annotations": Taichi reads kernel annotations as objects

import functools
import math
import warnings

import numpy as np
import taichi as ti
from taichi.lang.impl import subscript

from ..layout import BEARING_COORDS, STATS_FIELDS
from ..model import N_STATE, PARAM_NAMES
from . import rhs
from .tableaus import ButcherTableau

__all__ = ["BATCH_SCALARS", "TWO_PI", "above", "aligned_frame", "arr1", "arr2", "arr3", "at_least", "at_most", "below",
           "f64", "filled", "forcing_table", "gather", "gather1", "iarr1", "impacts", "kept", "l1_norm", "l2_norm",
           "lane_sum", "live_lanes", "load_group", "load_params", "observe", "observe_into", "pick", "quiet_compile",
           "scatter", "scatter1", "store_group", "zeros"]

f64 = ti.f64
arr1 = ti.types.ndarray(dtype=f64, ndim=1)
arr2 = ti.types.ndarray(dtype=f64, ndim=2)
arr3 = ti.types.ndarray(dtype=f64, ndim=3)
iarr1 = ti.types.ndarray(dtype=ti.i32, ndim=1)
TWO_PI = 2.0 * math.pi


def forcing_table(steps_per_period: int, tableau: ButcherTableau) -> np.ndarray:
    """(C, S) = (cos, sin)(2 pi (n + c_s)/N) for step n and stage s: the
    forcing angle omega t at every stage of every step of one period."""
    n = np.arange(steps_per_period)[:, None] + np.asarray(tableau.c)[None, :]
    theta = 2.0 * np.pi * n / steps_per_period
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def gather(array, base, lanes: int, columns: int):
    """Lane vectors of ``array[base:base + lanes, :columns]``, one per column
    (column k of the thread's trajectories as one vector)."""
    vec = ti.types.vector(lanes, f64)
    return [vec([subscript(None, array, base + l, k) for l in range(lanes)]) for k in range(columns)]


def gather1(array, base, lanes: int):
    """``array[base:base + lanes]`` of a 1-d array as one lane vector."""
    return ti.types.vector(lanes, f64)([subscript(None, array, base + l) for l in range(lanes)])


def filled(lanes: int, value: float):
    """A lane vector with ``value`` in every lane."""
    return ti.types.vector(lanes, f64)([value] * lanes)


def zeros(lanes: int, columns: int):
    """``columns`` separate zero lane vectors (the unused tangent)."""
    return [filled(lanes, 0.0) for _ in range(columns)]


def scatter(array, base, values):
    """Write lane vectors ``values`` (one per column) back to the rows
    ``base:base + lanes`` of ``array``."""
    for k, v in enumerate(values):
        for l in range(max(1, rhs.n_lanes(v))):
            subscript(None, array, base + l, k)._assign(rhs.lane(v, l))


def scatter1(array, base, value):
    """Write a lane vector to ``array[base:base + lanes]`` of a 1-d array."""
    for l in range(max(1, rhs.n_lanes(value))):
        subscript(None, array, base + l)._assign(rhs.lane(value, l))


def lane_sum(x):
    """Sum of the lanes of x (a scalar)."""
    total = rhs.lane(x, 0)
    for l in range(1, max(1, rhs.n_lanes(x))):
        total = total + rhs.lane(x, l)
    return total


def l1_norm(values):
    """sum |v| over the components (lane by lane); NaN if any is NaN."""
    acc = rhs.lanewise(ti.abs, values[0])
    for v in values[1:]:
        acc = acc + rhs.lanewise(ti.abs, v)
    return acc


def l2_norm(values):
    """sqrt(sum v^2) over the components (lane by lane)."""
    acc = values[0] * values[0]
    for v in values[1:]:
        acc = acc + v * v
    return rhs.lanewise(ti.sqrt, acc)


#: Parameters a kernel reads as one scalar per lane group when every row of
#: the batch has the same value (the Runner's ``shared`` names): those whose
#: coefficients enter the work a fixed-step lane group shares (the forcing's
#: phase shifts with the table's cos/sin, the mesh stiffness's variation,
#: the static and axial forces) or the gap functions. The other parameters
#: multiply state lane vectors and stay lane vectors read per trajectory
#: even when the rows agree: a run-time scalar there costs a broadcast at
#: every use, which made the whole step 12 % slower on SSE2 code
#: (benchmarks/NOTES.md, "Fixed parameters as run-time values").
BATCH_SCALARS = ("psi1", "phi", "phi_a", "e_m", "k_m", "eps", "f_g", "f_a", "b", "b_j")


def load_params(params, base, lanes: int, constants: tuple, shared: tuple = ()):
    """Parameters by name of the trajectories base..base + lanes - 1: lane
    vectors read from ``params``, except the ``constants`` ((name, value)
    pairs), which are compile-time numbers of this kernel, and the
    ``shared`` names (of :data:`BATCH_SCALARS`), whose value every row of
    the batch has: those are one scalar read from the batch's first row, so
    the coefficients derived from them are computed once per lane group (as
    compile-time numbers would be), while their values stay run-time data
    and a value edit needs no new kernel."""
    fixed = dict(constants)
    vec = ti.types.vector(lanes, f64)
    return {name: fixed[name] if name in fixed
            else subscript(None, params, 0, j) if name in shared
            else vec([subscript(None, params, base + l, j) for l in range(lanes)])
            for j, name in enumerate(PARAM_NAMES)}


def load_group(state, tangent_vec, stats, params, base, lanes: int, tangent: bool, constants: tuple,
               shared: tuple = ()):
    """(state, tangent, window statistics, parameters by name) of the
    trajectories base..base + lanes - 1 as lane vectors; a zero tangent
    unless the kernel carries one. ``constants`` and ``shared`` as for
    :func:`load_params`."""
    d = gather(tangent_vec, base, lanes, N_STATE) if tangent else zeros(lanes, N_STATE)
    return (gather(state, base, lanes, N_STATE), d, gather(stats, base, lanes, len(STATS_FIELDS)),
            load_params(params, base, lanes, constants, shared))


def live_lanes(status, base, lanes: int):
    """1.0 in the lanes whose trajectory has not failed (status 0), else 0.0."""
    return ti.types.vector(lanes, f64)(
        [ti.select(subscript(None, status, base + l) == 0, 1.0, 0.0) for l in range(lanes)])


def aligned_frame(x):
    """x, copied through a kernel variable that is written at an index the
    compiler cannot know (lane j, j from the low bits of x's first lane: a
    copy whatever j is). Such a variable stays in memory, and as an
    ``<L x double>`` it needs L * 8-byte alignment, so LLVM realigns the
    kernel's stack frame. Without one the frame keeps the 16-byte alignment
    it is entered with (LLVM cannot realign it once register allocation has
    begun) and every spilled 64-byte lane vector straddles two cache lines
    (tests/kernels/test_frame.py checks the machine code). One copy per lane
    group, outside the step loop."""
    if rhs.n_lanes(x) < 2:
        return x
    j = ti.cast(ti.bit_cast(rhs.lane(x, 0), ti.i64) & 0xFFFF, ti.i32) % rhs.n_lanes(x)
    y = rhs.bind(x)
    subscript(None, y, j)._assign(subscript(None, x, j))
    return y


def store_group(state, tangent_vec, stats, base, s, d, acc, tangent: bool):
    """Write a group's state, tangent (if carried) and statistics back (the
    state's first component through :func:`aligned_frame`)."""
    scatter(state, base, [aligned_frame(s[0])] + list(s[1:]))
    scatter(stats, base, acc)
    if tangent:
        scatter(tangent_vec, base, d)


def at_most(x, bound):
    """1.0 where x <= bound, else 0.0 (also for a NaN x)."""
    return ti.select(x <= bound, 1.0, 0.0)


def below(x, bound):
    """1.0 where x < bound, else 0.0."""
    return ti.select(x < bound, 1.0, 0.0)


def above(x, bound):
    """1.0 where x > bound or x is NaN (not x <= bound), else 0.0."""
    return ti.select(x <= bound, 0.0, 1.0)


def at_least(x, bound):
    """1.0 where x >= bound, else 0.0."""
    return ti.select(x >= bound, 1.0, 0.0)


def kept(x, ok):
    """x where the flag ok is set, else 0.0."""
    return ti.select(ok != 0.0, x, 0.0)


def pick(mask, a, b):
    """a where mask != 0, else b."""
    return ti.select(mask != 0.0, a, b)


def _front_entry(last, x, b):
    """1.0 where x_n rose through b between the observations ``last`` and
    ``x`` (front flanks come into contact), else 0.0, also while ``last`` is
    NaN (no observation yet)."""
    return ti.select(last <= b, ti.select(x > b, 1.0, 0.0), 0.0)


def _back_entry(last, x, b):
    """1.0 where x_n fell through -b between the observations (back flanks
    come into contact), else 0.0 (also for a NaN ``last``)."""
    return ti.select(last >= -b, ti.select(x < -b, 1.0, 0.0), 0.0)


def _hit_speed(last, x, v_last, v, b, front, hit):
    """|v_n| at the crossing of the contact edge (b after a front entry, -b
    after a back one), interpolated linearly between the two observations;
    0.0 where there was no crossing (``hit`` == 0). One division per lane."""
    edge = ti.select(front != 0.0, b, -b)
    dx = ti.select(hit != 0.0, x - last, 1.0)
    return ti.select(hit != 0.0, ti.abs(v_last + (edge - last) / dx * (v - v_last)), 0.0)


def impacts(acc, w, x_n, v_n, b, mask):
    """The impact columns (IMPACT_FIELDS order) of ``acc`` updated with one
    observation (x_n, v_n) of weight ``w``: a front impact where x_n rose
    through b since the last observation, a back impact where it fell through
    -b; lanes where ``mask`` is 0 keep their values."""
    lw = rhs.lanewise
    last, v_last = acc[5], acc[6]
    front = rhs.bind(lw(_front_entry, last, x_n, b) * mask)
    back = rhs.bind(lw(_back_entry, last, x_n, b) * mask)
    speed = lw(_hit_speed, last, x_n, v_last, v_n, b, front, front + back)
    if isinstance(mask, (int, float)):   # every lane observes (fixed step)
        x_next, v_next = x_n, v_n
    else:
        x_next, v_next = lw(pick, mask, x_n, last), lw(pick, mask, v_n, v_last)
    return [acc[0] + front, acc[1] + back, acc[2] + lw(_in_back_contact, x_n, b, w),
            lw(ti.max, acc[3], speed), acc[4] + speed, x_next, v_next]


def _in_back_contact(x, b, w):
    """``w`` where the back flanks are in contact (x_n < -b), else 0.0."""
    return ti.select(x < -b, w, 0.0)


def observe(acc, w, x_n, force, b, bj, bearings, mask=1.0, v_n=None):
    """Window statistics ``acc`` (list in STATS_FIELDS order, scalars or
    lane vectors) updated with one observation of weight ``w``; returns the
    new list. Lanes where ``mask`` is 0 are left as they are (``w`` must be 0
    there too). min/max/compare go lane by lane (see rhs.lanewise). Without
    ``v_n`` the impact columns are left as they are."""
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
    first = 8 + len(BEARING_COORDS)
    new += [lw(clearance, acc[8 + j], bearings[j], bj, mask) for j in range(len(BEARING_COORDS))]
    new += list(acc[first:]) if v_n is None else impacts(acc[first:], w, x_n, v_n, b, mask)
    return new


def observe_into(acc, w, x_n, force, c, s, mask=1.0, v_n=None):
    """:func:`observe` applied to the kernel variables ``acc`` in place (the
    bearing coordinates are the state's first six components)."""
    new = [rhs.bind(v) for v in observe(acc, w, x_n, force, c["b"], c["b_j"], s[:6], mask, v_n)]
    for old, value in zip(acc, new):
        old._assign(value)


def quiet_compile(kernel):
    """Taichi warns when a kernel calls a plain Python function; ours do on
    purpose (expression builders inlined at compile time)."""
    @functools.wraps(kernel)
    def call(*args):
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*non-taichi function.*")
            return kernel(*args)
    return call
