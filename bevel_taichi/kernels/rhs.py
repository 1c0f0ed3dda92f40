"""The model's right-hand side, written as expression builders.

These are plain Python functions over Taichi expressions (scalars or
``ti.types.vector(L)`` lanes, one trajectory per lane): a kernel calls them
while it is compiled, so the 14 state components stay separate variables in
registers and no loop over components survives into the machine code.

On the CPU the lanes are real SIMD vectors (``ti.init(real_matrix_scalarize=
False)``: LLVM ``<L x double>`` arithmetic).
Taichi 1.7 lowers only the binary arithmetic of such vectors; comparisons,
selects, min/max, abs, unary minus and math functions abort the compiler. So
the arithmetic here is written without unary minus, and everything else goes
through :func:`lanewise`, which applies the scalar operation lane by lane
(LLVM packs the lanes back together).

The forcing enters through the angle ``theta = omega t`` as the pair
``(C, S) = (cos theta, sin theta)``; every phase shift is an angle addition
with the per-trajectory constants from :func:`coefficients`. A fixed-step
kernel reads (C, S) from a table shared by all trajectories (omega t is the
same fraction of a period for every trajectory at the same step), an
adaptive one computes them.

Equations: see :mod:`bevel_taichi.model` and docs/model.md.
"""

from __future__ import annotations

import taichi as ti
from taichi.lang.expr import Expr
from taichi.lang.impl import expr_init, subscript

__all__ = ["bind", "coefficients", "derivative", "gap", "lane", "lanewise", "mesh", "n_lanes", "tangent"]


def bind(value):
    """Bind ``value`` to a kernel-local variable. A plain Python function's
    intermediate is an expression *tree*: used k times it is copied k times,
    and through the RK stages the copies multiply (compile time and memory
    blow up). A variable is referenced, not copied. (``expr_init`` is what
    Taichi's own ``name = value`` does inside a kernel.)"""
    return expr_init(value)


def n_lanes(x) -> int:
    """Number of lanes of ``x``: L for a lane vector, 0 for a scalar."""
    if isinstance(x, ti.Matrix):
        return x.n
    if isinstance(x, Expr) and x.is_tensor():
        return x.get_shape()[0]
    return 0


def lane(x, l: int):
    """Lane ``l`` of a lane vector (a scalar is the same in every lane)."""
    return subscript(None, x, l) if n_lanes(x) else x


def lanewise(f, *args):
    """f applied lane by lane to scalars and lane vectors (broadcasting
    scalars); a plain f(*args) when every argument is a scalar."""
    width = max(n_lanes(a) for a in args)
    if not width:
        return f(*args)
    args = [bind(a) if n_lanes(a) else a for a in args]   # subscript variables, not expression trees
    return bind(ti.types.vector(width, ti.f64)([f(*(lane(a, l) for a in args)) for l in range(width)]))


def _gap1(x, b):
    return x - ti.select(x < -b, -b, ti.select(x > b, b, x))


def gap(x, b):
    """f(x; b) = x - clamp(x, -b, b): zero inside the gap, x -/+ b outside.
    The clamp is written with selects: ti.min/ti.max add a NaN compare and a
    blend per call; a NaN x still gives NaN."""
    return bind(lanewise(_gap1, x, b))


def region_gap(x, b, side):
    """The gap function of one region: f(x; b) = side^2 x - side b for the
    side (-1: x < -b, 0: |x| <= b, +1: x > b) a step started in, written
    as arithmetic (SIMD on lanes). It equals :func:`gap` in that region and
    continues it as an affine function beyond the region's edges, so a
    step that keeps its regions sees a smooth (affine) field even where a
    stage point strays a little over an edge."""
    return bind(side * side * x - side * b)


def _gap_of(sides, k: int):
    """The gap function of switching coordinate k (0: x_n, 1..6: the
    bearing coordinates): the clamp form without ``sides``, else the
    affine one of the region ``sides[k]``."""
    if sides is None:
        return gap
    return lambda x, b: region_gap(x, b, sides[k])


def coefficients(p: dict):
    """Per-trajectory constants derived once per launch from the raw
    parameters ``p`` (name -> expression): products that the right-hand side
    would otherwise recompute at every stage."""
    c = {name: bind(value) for name, value in p.items()}
    for name in ("psi1", "phi", "phi_a"):
        c["cos_" + name] = lanewise(ti.cos, p[name])
        c["sin_" + name] = lanewise(ti.sin, p[name])
    for name in ("xi1x", "xi1y", "xi1z", "xi2x", "xi2y", "xi2z", "xi_p"):
        c["two_" + name] = 2.0 * p[name]
    c["e_m_omega"] = p["e_m"] * p["omega"]
    c["k_m_eps"] = p["k_m"] * p["eps"]
    c["mu1a1"], c["mu1a2"], c["mu1a3"] = p["mu1"] * p["a1"], p["mu1"] * p["a2"], p["mu1"] * p["a3"]
    c["mu2a1"], c["mu2a2"], c["mu2a3"] = p["mu2"] * p["a1"], p["mu2"] * p["a2"], p["mu2"] * p["a3"]
    return {name: bind(value) for name, value in c.items()}


def mesh_coordinates(s, c, C, S):
    """(x_n, v_n): the mesh deflection and its rate (dx_n/dt = v_n) at state
    ``s`` and forcing angle (C, S)."""
    cos_psi = C * c["cos_psi1"] - S * c["sin_psi1"]
    sin_psi = S * c["cos_psi1"] + C * c["sin_psi1"]
    x_n = bind(c["a1"] * (s[0] - s[3]) + c["a2"] * (s[1] - s[4]) - c["a3"] * (s[2] - s[5])
               + s[6] - c["e_m"] * cos_psi)
    v_n = bind(c["a1"] * (s[7] - s[10]) + c["a2"] * (s[8] - s[11]) - c["a3"] * (s[9] - s[12])
               + s[13] + c["e_m_omega"] * sin_psi)
    return x_n, v_n


def mesh(s, c, C, S, sides=None):
    """(x_n, v_n, F): mesh deflection, its rate and the dynamic mesh force at
    state ``s`` (14 expressions) and forcing angle (C, S) = (cos, sin)(omega t);
    with ``sides`` (the regions of the switching coordinates, see
    :func:`region_gap`) the force of the mesh region ``sides[0]``."""
    x_n, v_n = mesh_coordinates(s, c, C, S)
    cos_phi = C * c["cos_phi"] - S * c["sin_phi"]
    force = bind(c["two_xi_p"] * v_n + (c["k_m"] + c["k_m_eps"] * cos_phi) * _gap_of(sides, 0)(x_n, c["b"]))
    return x_n, v_n, force


def derivative(s, c, C, S, sides=None):
    """ds/dt for the 14-component state ``s`` (list of expressions); with
    ``sides``, the affine field of those regions (:func:`region_gap`)."""
    _, _, force = mesh(s, c, C, S, sides)
    bj = c["b_j"]
    g = [_gap_of(sides, 1 + j) for j in range(6)]
    cos_pa = C * c["cos_phi_a"] - S * c["sin_phi_a"]
    return [
        s[7], s[8], s[9], s[10], s[11], s[12], s[13],
        0.0 - c["two_xi1x"] * s[7] - c["k1x"] * g[0](s[0], bj) - c["mu1a1"] * force,
        0.0 - c["two_xi1y"] * s[8] - c["k1y"] * g[1](s[1], bj) - c["mu1a2"] * force,
        0.0 - c["two_xi1z"] * s[9] - c["k1z"] * g[2](s[2], bj) + c["mu1a3"] * force,
        0.0 - c["two_xi2x"] * s[10] - c["k2x"] * g[3](s[3], bj) + c["mu2a1"] * force,
        0.0 - c["two_xi2y"] * s[11] - c["k2y"] * g[4](s[4], bj) + c["mu2a2"] * force,
        0.0 - c["two_xi2z"] * s[12] - c["k2z"] * g[5](s[5], bj) - c["mu2a3"] * force,
        c["f_g"] - c["f_a"] * cos_pa - force,
    ]


def _contact1(x, b):
    return ti.select(ti.abs(x) > b, 1.0, 0.0)


def _contact(x, b):
    """d f(x; b)/dx: 1 outside the gap, 0 inside (the kink itself, a set of
    measure zero, counts as inside)."""
    return bind(lanewise(_contact1, x, b))


def _contact_of(sides, k: int):
    """d f/dx of switching coordinate k: from the state without ``sides``,
    else side^2 of its region (constant over a step that keeps it)."""
    if sides is None:
        return _contact
    return lambda x, b: sides[k] * sides[k]


def tangent(s, d, c, C, S, sides=None):
    """J(s, t) d: the variational equation's right-hand side.

    The field is piecewise linear in the state, so its Jacobian is exact and
    piecewise constant in s: every gap function f(X; B) contributes
    H(|X| - B) dX, the mesh force dF = 2 xi_p dv_n + k_m[1 + eps cos(omega t
    + phi)] H(|x_n| - b) dx_n, and the forcing drops out. Because the field is
    continuous (no jumps across the kinks), no saltation correction is needed
    where a trajectory crosses one. With ``sides`` the Jacobian of those
    regions' affine field (the one :func:`derivative` integrates then).
    """
    x_n, _ = mesh_coordinates(s, c, C, S)
    cos_phi = C * c["cos_phi"] - S * c["sin_phi"]
    dx_n = c["a1"] * (d[0] - d[3]) + c["a2"] * (d[1] - d[4]) - c["a3"] * (d[2] - d[5]) + d[6]
    dv_n = c["a1"] * (d[7] - d[10]) + c["a2"] * (d[8] - d[11]) - c["a3"] * (d[9] - d[12]) + d[13]
    stiffness = c["k_m"] + c["k_m_eps"] * cos_phi
    dforce = bind(c["two_xi_p"] * dv_n + stiffness * _contact_of(sides, 0)(x_n, c["b"]) * dx_n)
    bj = c["b_j"]
    h = [_contact_of(sides, 1 + j) for j in range(6)]
    return [
        d[7], d[8], d[9], d[10], d[11], d[12], d[13],
        0.0 - c["two_xi1x"] * d[7] - c["k1x"] * h[0](s[0], bj) * d[0] - c["mu1a1"] * dforce,
        0.0 - c["two_xi1y"] * d[8] - c["k1y"] * h[1](s[1], bj) * d[1] - c["mu1a2"] * dforce,
        0.0 - c["two_xi1z"] * d[9] - c["k1z"] * h[2](s[2], bj) * d[2] + c["mu1a3"] * dforce,
        0.0 - c["two_xi2x"] * d[10] - c["k2x"] * h[3](s[3], bj) * d[3] + c["mu2a1"] * dforce,
        0.0 - c["two_xi2y"] * d[11] - c["k2y"] * h[4](s[4], bj) * d[4] + c["mu2a2"] * dforce,
        0.0 - c["two_xi2z"] * d[12] - c["k2z"] * h[5](s[5], bj) * d[5] - c["mu2a3"] * dforce,
        0.0 - dforce,
    ]
