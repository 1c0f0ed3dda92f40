"""Bifurcation kinds typed by Floquet multipliers, with their evidence.

A periodic orbit loses stability where a multiplier leaves the unit circle
(e.g. Kuznetsov, "Elements of Applied Bifurcation Theory", ch. 4; Nayfeh &
Balachandran, "Applied Nonlinear Dynamics", ch. 5):

``period_doubling``  a real multiplier through -1 (flip); the orbit of
                     twice the period is born with its multiplier at +1
                     (its multipliers are the squares);
``fold``             a real multiplier through +1 (saddle-node: the orbit
                     meets a saddle and both vanish, the jump at the end of
                     a hysteresis loop);
``neimark_sacker``   a complex pair through the circle (a torus is born:
                     quasi-periodic motion).

:func:`type_bifurcation` takes the multipliers on each side of a bracket
and says which multiplier crossed, whether the crossing is *smooth* (the
critical multiplier's distance to its crossing point shrinks towards the
bracket and ends within ``tol``: a local bifurcation resolved by the
samples) and why. A kind that label changes alone suggest but the
multipliers do not support (a doubling whose flip multiplier jumps without
approaching -1, as at a grazing contact of an impacting orbit, where the
multipliers are discontinuous) is reported with ``smooth: False``.

The multipliers are those of the stroboscopic (period) map of a forced
system, as ``floquet.multipliers`` gives them: there is no trivial
multiplier +1 (an autonomous flow's would have to be removed first).

For a flip, :func:`splitting_exponent` fits the growth of the doubled
orbit's splitting, ``split ~ |mu - mu_c|^beta``: beta = 1/2 for a
supercritical (soft) flip. Pure numpy; the dicts JSON-serialise.

A crossing the multipliers do not show smooth is read ``non-smooth`` only
with a grazing witness (:func:`typing`): the orbit's distance to a
switching surface (:func:`switching_distance`) below :data:`GRAZING_TOL`.
The vector field is continuous and only its Jacobian jumps on the
surfaces, so where the orbit crosses them transversally the exact
stroboscopic map is C^1, and at a grazing its correction is of order
delta^(3/2) in the distance delta (di Bernardo, Budd & Champneys,
"Piecewise-smooth Dynamical Systems", 2008): the multipliers can only jump
where that distance tends to zero. A large miss without a witness is
``unresolved`` (docs/analysis.md, "Which folds are smooth").
"""

from __future__ import annotations

import numpy as np

from ..layout import stat
from ..vocabulary import MULTIPLIER_KINDS
from .floquet import REAL_TOL

__all__ = ["GRAZING_TOL", "KINDS", "grazes", "MIN_GROWTH_POINTS", "TOL", "as_pairs", "splitting", "splitting_exponent",
           "splitting_growth", "switching_distance", "type_bifurcation", "typing"]

#: The kinds the multipliers tell apart.
KINDS = MULTIPLIER_KINDS
#: Distance of the critical multiplier to its crossing point that counts as "at" it.
TOL = 0.1
#: An orbit whose distance to a switching surface (:func:`switching_distance`)
#: is below this grazes it: the witness a ``non-smooth`` reading needs. The
#: extremes are sampled at the RK step starts, accurate to about
#: (omega h)^2 / 8 of the amplitude (3e-4 at 128 steps per period); a
#: refined bracket (1e-4 wide) ends that close to a grazing orbit.
GRAZING_TOL = 1e-3


def switching_distance(stats: np.ndarray, b) -> np.ndarray:
    """(n,) distance of each orbit to the nearest switching surface over
    its window, from the window statistics ``stats`` (n, STATS_FIELDS) and
    the backlash ``b`` (n,): of its x_n extremes to x_n = +-b and of each
    bearing coordinate's min |q| - b_j to 0. Zero where the orbit grazes a
    surface (an extremum on it); an orbit that crosses the surfaces
    transversally keeps its extremes away from them. NaN rows stay NaN."""
    b = np.asarray(b, dtype=float).reshape(-1, 1)
    x_n = np.stack([stat(stats, "x_n_min"), stat(stats, "x_n_max")], axis=1)
    mesh = np.abs(np.concatenate([x_n - b, x_n + b], axis=1)).min(axis=1)
    bearings = np.abs(stat(stats, "bearing_gap_min")).min(axis=1)
    return np.minimum(mesh, bearings)


def grazes(distance: float | None) -> bool:
    """Whether an orbit ``distance`` from a switching surface grazes it
    (below :data:`GRAZING_TOL`); False without a finite distance."""
    return distance is not None and bool(np.isfinite(distance)) and distance < GRAZING_TOL


def typing(smooth: bool, distance: float | None) -> str:
    """``smooth`` where the multipliers show a smooth crossing; otherwise
    ``non-smooth`` with a grazing witness (``distance`` to a switching
    surface below :data:`GRAZING_TOL`), ``unresolved`` without one (or
    without a distance)."""
    if smooth:
        return "smooth"
    return "non-smooth" if grazes(distance) else "unresolved"


def _real(mu: np.ndarray) -> np.ndarray:
    return np.abs(mu.imag) <= REAL_TOL * np.maximum(1.0, np.abs(mu))


def _leading(mu: np.ndarray) -> tuple[str, complex]:
    """The largest-modulus multiplier and its type: flip, fold or ns."""
    m = mu[np.argmax(np.abs(mu))]
    if not _real(np.array([m]))[0]:
        return "neimark_sacker", complex(m)
    return ("period_doubling" if m.real < 0 else "fold"), complex(m)


def _distance(mu: np.ndarray, kind: str) -> float:
    """Distance of the kind's critical multiplier to its crossing point:
    |mu + 1| (nearest real negative), |mu - 1| (nearest real positive) or
    ||mu| - 1| (complex pair of largest modulus); inf where there is none."""
    real = _real(mu)
    if kind == "neimark_sacker":
        cand = mu[~real]
        return float(np.abs(np.abs(cand) - 1).min()) if cand.size else np.inf
    target = -1.0 if kind == "period_doubling" else 1.0
    cand = mu.real[real & (np.sign(mu.real) == target)]
    return float(np.abs(cand - target).min()) if cand.size else np.inf


def _outside(mu: np.ndarray, kind: str) -> bool:
    """The kind's multiplier is beyond the unit circle (it has crossed)."""
    real = _real(mu)
    if kind == "neimark_sacker":
        return bool((np.abs(mu[~real]) > 1).any())
    sel = mu.real[real]
    return bool((sel < -1).any()) if kind == "period_doubling" else bool((sel > 1).any())


def _as_sequence(side) -> list[np.ndarray]:
    """None, one (m,) array or a sequence of them -> list of complex arrays."""
    if side is None:
        return []
    if isinstance(side, np.ndarray) and side.ndim == 1:
        return [side.astype(complex)]
    seq = list(side)
    if seq and np.ndim(seq[0]) == 0:
        return [np.asarray(seq, dtype=complex)]
    return [np.asarray(m, dtype=complex) for m in seq if m is not None]


def as_pairs(mu) -> list[list[float]]:
    """Multipliers as JSON-ready [re, im] pairs."""
    return [[float(m.real), float(m.imag)] for m in np.asarray(mu, dtype=complex).ravel()]


def splitting_exponent(params, split, critical: float | None = None) -> dict:
    """Least-squares beta of ln(split) = a + beta ln|param - critical|.

    Without ``critical`` it is estimated first as the root of the linear
    fit of split^2 against param (exact for a supercritical flip, split^2
    linear in the distance), so beta then tests consistency with 1/2 only.
    Needs >= 3 points with split > 0 on one side of critical. Returns
    {"exponent", "critical", "supercritical"} (|beta - 1/2| < 0.15).
    """
    p = np.asarray(params, dtype=float)
    s = np.asarray(split, dtype=float)
    if p.shape != s.shape or p.size < 3 or not (s > 0).all():
        raise ValueError("splitting needs >= 3 (param, split > 0) pairs")
    if critical is None:
        slope, icept = np.polyfit(p, s * s, 1)
        critical = -icept / slope
    dist = np.abs(p - critical)
    if not (dist > 0).all():
        raise ValueError("splitting parameters must differ from the critical value")
    beta = float(np.polyfit(np.log(dist), np.log(s), 1)[0])
    return {"exponent": beta, "critical": float(critical),
            "supercritical": bool(abs(beta - 0.5) < 0.15)}


def splitting(samples, period: int) -> float:
    """The splitting of a P2n orbit from its Poincaré samples (1-D, one
    recorded variable): the largest |x_{k+n} - x_k| over its last 2n-cycle,
    i.e. the distance between the alternate samples of a P2 (n = 1). NaN
    when ``period`` is not even or the window is shorter than 3n samples."""
    x = np.asarray(samples, dtype=float)
    half = period // 2
    if period < 2 or period % 2 or x.size < 3 * half:
        return float("nan")
    tail = x[-(period + half):]
    return float(np.abs(tail[half:] - tail[:-half]).max())


#: Fewest splittings a growth law is fitted to.
MIN_GROWTH_POINTS = 3


def splitting_growth(omegas, split, located: float, bracket: tuple[float, float]) -> dict:
    """The growth of a doubled orbit's splitting away from its doubling.

    ``omegas``, ``split``: the points on the doubled side; ``located``: the
    located doubling (the middle of its final ``bracket``). A smooth
    supercritical flip grows like split = c |omega - omega_c|^(1/2), so
    split^2 is linear in omega: its root is taken as omega_c when it lies
    within one bracket width of the bracket (``critical_from`` "fit"), else
    ``located`` ("bracket"). ``exponent`` is the log-log slope about omega_c
    (:func:`splitting_exponent`), ``c`` the least-squares prefactor of the
    square-root law, ``supercritical`` |exponent - 1/2| < 0.15. With fewer
    than :data:`MIN_GROWTH_POINTS` usable points the fit says "not enough
    points". ``points``: the [omega, split] pairs used, nearest first.
    """
    w, s = np.asarray(omegas, dtype=float), np.asarray(split, dtype=float)
    keep = np.isfinite(w) & np.isfinite(s) & (s > 0)
    w, s = w[keep], s[keep]
    order = np.argsort(np.abs(w - located))
    w, s = w[order], s[order]
    out = {"points": [[float(a), float(b)] for a, b in zip(w, s)]}
    if np.unique(w).size < MIN_GROWTH_POINTS:
        return {**out, "fit": "not enough points"}
    lo, hi = sorted(bracket)
    slope, icept = np.polyfit(w, s * s, 1)
    root = -icept / slope if slope != 0 else np.nan
    width = hi - lo
    fitted = bool(np.isfinite(root) and lo - width <= root <= hi + width
                  and ((w - root) * (w[0] - root) > 0).all())
    critical = float(root) if fitted else float(located)
    dist = np.abs(w - critical)
    if (dist <= 0).sum() or ((w - critical) * (w[0] - critical) <= 0).any():
        return {**out, "fit": "not enough points"}
    beta = splitting_exponent(w, s, critical=critical)
    c = float(np.sum(s * np.sqrt(dist)) / np.sum(dist))
    return {**out, "omega_c": critical, "critical_from": "fit" if fitted else "bracket",
            "exponent": beta["exponent"], "c": c, "supercritical": beta["supercritical"]}


def type_bifurcation(before, after=None, *, period_before: int | None = None,
                     period_after: int | None = None, splitting=None, critical=None,
                     tol: float = TOL, fallback: str | None = None, witness: float | None = None) -> dict:
    """The kind of the bifurcation between two sides of a bracket.

    ``before``: the stable orbit's multipliers, one (m,) array or a
    sequence of them at parameters approaching the bracket (last nearest);
    ``after``: the same orbit's multipliers beyond it (first nearest), None
    or empty where it does not exist there (a fold), or the doubled orbit's
    when ``period_after == 2 * period_before``. ``splitting``: optional
    (params, split) of the doubled orbit near the point, ``critical`` the
    located parameter (see :func:`splitting_exponent`). ``fallback``: the
    kind to report when no multiplier reaches the circle (e.g. the caller's
    label kind; None otherwise).

    ``smooth`` is True when the critical multiplier approaches its
    crossing point (distance shrinking, last within ``tol``) and the after
    side, where given, agrees: the same orbit's multiplier outside the
    circle, or the doubled orbit's near +1. Without an after side the
    approach alone decides. ``witness``: the orbits' distance to a
    switching surface at the bracket (:func:`switching_distance`), which
    decides ``typing`` (:func:`typing`) where the crossing is not smooth.

    Returns {"kind", "smooth", "typing", "switching_distance",
    "multipliers_before", "multipliers_after", "evidence", "distance"}
    (+ "splitting_exponent", "supercritical").
    """
    seq_b, seq_a = _as_sequence(before), _as_sequence(after)
    if not seq_b:
        raise ValueError("type_bifurcation needs the multipliers before the bracket")
    doubled = bool(period_before and period_after and period_after == 2 * period_before)
    kind, lead = _leading(seq_b[-1])
    if doubled:
        kind = "period_doubling"
    dist = [_distance(m, kind) for m in seq_b]
    approach = dist[-1] <= tol and all(b <= a for a, b in zip(dist, dist[1:]))
    if seq_a and not doubled:
        crossed = _outside(seq_a[0], kind)
        beyond = f"; after: {'outside' if crossed else 'inside'} the circle"
    elif seq_a:  # the doubled orbit's multiplier is born at +1
        crossed = _distance(seq_a[0], "fold") <= 2 * tol + 2 * dist[-1]
        beyond = f"; the doubled orbit's multiplier {'near' if crossed else 'far from'} +1"
    elif kind == "fold":
        crossed, beyond = True, "; no orbit beyond"
    else:  # nothing known beyond: the approach alone decides
        crossed, beyond = None, "; no multipliers beyond"
    smooth = bool(approach and crossed is not False)
    if not smooth and not doubled and not approach and not crossed:
        kind = fallback
    target = {"period_doubling": "-1", "fold": "+1", "neimark_sacker": "|mu| = 1"}
    evidence = (f"leading multiplier {lead.real:.6g}{lead.imag:+.6g}j; distance to "
                f"{target.get(kind, 'the circle')} {dist[-1]:.3g} "
                f"({'shrinking' if approach else 'not approaching'} over {len(dist)} "
                f"point{'s' * (len(dist) > 1)}){beyond}")
    label = typing(smooth, witness)
    finite = witness is not None and bool(np.isfinite(witness))
    if not smooth:
        evidence += (f"; distance to a switching surface {witness:.3g}" if finite
                     else "; no distance to a switching surface")
        evidence += " (grazing)" if label == "non-smooth" else ""
    out = {"kind": kind, "smooth": smooth, "typing": label,
           "switching_distance": float(witness) if finite else None,
           "multipliers_before": as_pairs(seq_b[-1]),
           "multipliers_after": as_pairs(seq_a[0]) if seq_a else [], "evidence": evidence,
           "distance": float(dist[-1]) if np.isfinite(dist[-1]) else None}
    if splitting is not None and kind == "period_doubling":
        fit = splitting_exponent(*splitting, critical=critical)
        out["splitting_exponent"] = fit["exponent"]
        out["supercritical"] = fit["supercritical"]
        out["evidence"] += f"; splitting ~ distance^{fit['exponent']:.3f}"
    return out
