"""Codimension-2 points on fold and period-doubling curves
(:mod:`.two_parameter`, :class:`.curve.Curve`), each with its test functions and multipliers as
evidence (Kuznetsov, Elements of Applied Bifurcation Theory, 9.1 and 10.2).

* ``cusp`` (fold curves): two folds meet and the hysteresis loop closes.
  The fold curve in (x, omega, q) is smooth there, but its tangent lies
  along the null vector: both parameter components of the tangent vanish
  and change sign, so the curve's secant projected on the (omega, q) plane
  reverses (the cosine between consecutive projected secants drops below
  0). With the fixed-step gear map the located folds sit on kinks and the
  curve zigzags on a small scale, so a turn counts as a cusp only once the
  curve has retreated behind it, along the way it came from its start, by
  :data:`CUSP_RETREAT` of that way and at least ``cusp_retreat`` of the
  ranges' widths, without coming back within half the way of its start
  (a zigzag goes on past the turn first; a curve that turned on a kink and
  retraces itself comes back over its start, while past a true cusp it runs
  along the other fold of the pair).
  The cusp is located on the quadratics through the turn and its two
  neighbours (omega(s) and q(s), s the arclength): where the projected
  tangent ``(omega'(s), q'(s))``, scaled by the extent in each parameter, is
  shortest. The curve stops once the cusp is confirmed (status ``cusp``):
  past it, it is the other fold of the pair.
* ``fold_flip``: a fold curve meets a doubling curve, a multiplier through -1
  on a fold curve (``det(M + I)`` changes sign), or through +1 on a doubling
  curve (``det(M - I)``).
* ``resonance_1_1`` (fold curves) and ``resonance_1_2`` (doubling curves): a
  second multiplier through +1 (-1): ``prod (mu_j - target)`` over the
  multipliers other than the one nearest the target changes sign.
* ``grazing``: the orbit's event function (the gear's contact minimum
  ``min x_n - b``) changes sign: the curve leaves the smooth regime and
  stops there (status ``grazing``).

Between the two points of a sign change the point is located by linear
interpolation of the test function in the arclength (a first-order
estimate: its accuracy is the curve's step, given as ``bracket``). With the
gear's fixed-step map the multipliers carry kinks of about 1e-2 near the
contact crossings, so the multiplier test functions there are as uncertain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .shooting import multipliers
from .curve import TARGETS, Curve

__all__ = ["CUSP_RETREAT", "Codim2Point", "arclength", "cusp_location", "detect", "plane_scale", "stop_reason",
           "test_functions"]


@dataclass
class Codim2Point:
    """A codimension-2 point on a curve: kind, the curve, the index of the
    curve point before it, both parameter values and the evidence (test
    function values, the multipliers of the nearest curve point)."""

    kind: str
    curve: Curve
    index: int
    omega: float
    q: float
    evidence: dict


def _pairs(mu) -> list[list[float]]:
    return [[float(np.real(m)), float(np.imag(m))] for m in mu]


def arclength(curve: Curve, k0: int, k1: int) -> np.ndarray:
    """Cumulative chord length over the curve's points k0..k1 (0 at k0)."""
    u = np.array([curve.u(k) for k in range(k0, k1 + 1)])
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(u, axis=0), axis=1))])


def cusp_location(s, omega, q) -> tuple[float, float, float]:
    """(s*, omega(s*), q(s*)) on the quadratics through three points where
    the scaled projected tangent is shortest (module docs)."""
    a = np.polyfit(s, omega, 2)
    b = np.polyfit(s, q, 2)
    wo, wq = np.ptp(omega) or 1.0, np.ptp(q) or 1.0
    a_s, b_s = a / wo, b / wq
    # derivative (2 a0 s + a1): minimise (2 a0 s + a1)^2 + (2 b0 s + b1)^2
    denom = 2 * (a_s[0] ** 2 + b_s[0] ** 2)
    star = -(a_s[0] * a_s[1] + b_s[0] * b_s[1]) / denom if denom > 0 else s[1]
    star = float(np.clip(star, s[0], s[-1]))
    return star, float(np.polyval(a, star)), float(np.polyval(b, star))


#: A turn of a fold curve's projection counts as a cusp once the curve has
#: retreated behind it by this fraction of the way it came (module docs).
CUSP_RETREAT = 0.2


def plane_scale(settings) -> np.ndarray:
    """Units of the (omega, q) plane: the ranges' widths where finite, else 1."""
    widths = np.array([settings.p_max - settings.p_min, settings.q_max - settings.q_min])
    return np.where(np.isfinite(widths) & (widths > 0), widths, 1.0)


def _plane(curve: Curve, k: int, scale) -> np.ndarray:
    return np.array([curve.omega[k], curve.q[k]]) / scale


def _cusp(curve: Curve, settings) -> Codim2Point | None:
    """The cusp confirmed by the curve's last point, if any (module docs);
    keeps the candidate turn in ``curve.turn``. Plane distances are in
    units of the ranges' widths (where finite)."""
    k = len(curve) - 1
    if curve.kind != "fold" or k < 2:
        return None
    scale = plane_scale(settings)
    j = curve.turn
    if j is not None:
        way = _plane(curve, j, scale) - _plane(curve, 0, scale)
        length = float(np.linalg.norm(way))
        ahead = float(np.dot(_plane(curve, k, scale) - _plane(curve, j, scale), way)) / max(length, 1e-300)
        back = float(np.linalg.norm(_plane(curve, k, scale) - _plane(curve, 0, scale)))
        if ahead > 0 or back < 0.5 * length:
            curve.turn = j = None              # a zigzag past the turn, or back over its own start
        elif -ahead >= max(CUSP_RETREAT * length, settings.cusp_retreat):
            return _cusp_point(curve, j)
    if j is None:
        d0 = _plane(curve, k - 1, scale) - _plane(curve, k - 2, scale)
        d1 = _plane(curve, k, scale) - _plane(curve, k - 1, scale)
        if np.dot(d0, d1) < 0 and np.dot(d0, _plane(curve, k - 1, scale) - _plane(curve, 0, scale)) > 0:
            curve.turn = k - 1
    return None


def _cusp_point(curve: Curve, j: int) -> Codim2Point:
    """The cusp at the turn ``j``, located on the quadratics through j - 1, j, j + 1."""
    omega, q = np.array(curve.omega[j - 1:j + 2]), np.array(curve.q[j - 1:j + 2])
    d = np.stack([np.diff(omega), np.diff(q)], axis=1)
    cosine = float(np.dot(d[0], d[1]) / max(np.linalg.norm(d[0]) * np.linalg.norm(d[1]), 1e-300))
    s = arclength(curve, j - 1, j + 1)
    star, w, qq = cusp_location(s, omega, q)
    evidence = {"projected_secant_cosine": cosine,
                "projected_tangent_before": d[0].tolist(), "projected_tangent_after": d[1].tolist(),
                "retreat": [curve.omega[-1] - curve.omega[j], curve.q[-1] - curve.q[j]],
                "test_function": curve.sigma[j], "multipliers": _pairs(curve.multipliers[j]),
                "bracket": [[curve.omega[j - 1], curve.q[j - 1]], [curve.omega[j + 1], curve.q[j + 1]]]}
    return Codim2Point("cusp", curve, j if star < s[1] else j + 1, w, qq, evidence)


def _crossing(curve: Curve, kind: str, values: np.ndarray, k: int, extra: dict) -> Codim2Point:
    """The point where ``values`` (one per curve point) changes sign between k and k + 1."""
    f0, f1 = float(values[k]), float(values[k + 1])
    w = f0 / (f0 - f1)
    omega = (1 - w) * curve.omega[k] + w * curve.omega[k + 1]
    q = (1 - w) * curve.q[k] + w * curve.q[k + 1]
    near = k if w < 0.5 else k + 1
    evidence = {"test_function": [f0, f1], **extra, "multipliers": _pairs(curve.multipliers[near]),
                "bracket": [[curve.omega[k], curve.q[k]], [curve.omega[k + 1], curve.q[k + 1]]]}
    return Codim2Point(kind, curve, k, float(omega), float(q), evidence)


def stop_reason(curve: Curve, settings) -> str | None:
    """``cusp`` or ``grazing`` when the curve's last step crossed one (the
    point is appended to ``curve.codim2``), else None."""
    cusp = _cusp(curve, settings)
    if cusp is not None:
        curve.codim2.append(cusp)
        return "cusp"
    ev = np.array(curve.events[-2:])
    if len(curve) >= 2 and np.isfinite(ev).all() and ev[0] * ev[1] < 0:
        curve.codim2.append(_crossing(curve, "grazing", np.array(curve.events), len(curve) - 2,
                                      {"test_function_name": "min x_n - b"}))
        return "grazing"
    return None


def test_functions(curve: Curve) -> dict[str, np.ndarray]:
    """Per curve point: the other target's determinant (fold-flip) and the
    second-multiplier product at the curve's own target (resonance)."""
    mono = np.array(curve.monodromy)
    n = mono.shape[-1]
    target = TARGETS[curve.kind]
    other = "period_doubling" if curve.kind == "fold" else "fold"
    mu = multipliers(mono)
    critical = np.argmin(np.abs(mu - target), axis=1)
    keep = np.ones(mu.shape, bool)
    keep[np.arange(len(mu)), critical] = False
    second = np.where(keep, mu - target, 1.0).prod(axis=1).real
    resonance = "resonance_1_1" if curve.kind == "fold" else "resonance_1_2"
    return {"fold_flip": np.linalg.det(mono - TARGETS[other] * np.eye(n)), resonance: second}


def detect(curve: Curve) -> list[Codim2Point]:
    """The fold-flip and resonance points along a finished curve (module
    docs), appended to ``curve.codim2`` (after any cusp or grazing end)."""
    found = []
    for kind, values in test_functions(curve).items():
        change = np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)
        found += [_crossing(curve, kind, values, int(k), {"test_function_name": kind}) for k in change]
    found.sort(key=lambda p: p.index)
    curve.codim2 += found
    return found
