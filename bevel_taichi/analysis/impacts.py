"""Impact regimes of the gear mesh (Kahraman & Singh classes).

With the backlash gap function f(x_n; b) (docs/model.md) the drive-side
teeth are in contact while x_n > b, separated while -b <= x_n <= b, and the
back sides are in contact while x_n < -b. Kahraman & Singh (1990,
"Non-linear dynamics of a spur gear pair", J. Sound Vib. 142(1), 49-75)
classify a steady-state response by how far it travels into the backlash:

``"no_impact"``     x_n_min > b: the teeth never separate (linear mesh,
                    apart from the time-varying stiffness);
``"single_sided"``  -b <= x_n_min <= b: the teeth separate and re-engage on
                    the drive side (drive-side impacts), no back contact;
``"double_sided"``  x_n_min < -b: back-side contact (impacts on both
                    flanks).

Only the minimum of x_n over the recorded window is needed (the
``x_n_min`` result variable). The kernels take it at step starts, so it can
overestimate the true minimum by about h^2 |x_n''| / 8 (h the step): a
contact shallower than that, i.e. grazing within that distance, can be
missed. NaN (a diverged point) gives the label ``""``.

The margins are signed distances to the two class boundaries; a sweep
brackets grazing (onset of separation) where ``grazing_margin`` changes sign
and the onset of back-side impacts where ``double_sided_margin`` does.
Pure numpy (no taichi).
"""

from __future__ import annotations

import numpy as np

__all__ = ["DOUBLE_SIDED", "IMPACT_REGIMES", "NO_IMPACT", "SINGLE_SIDED", "double_sided_margin", "grazing_margin",
           "impact_regime"]

NO_IMPACT = "no_impact"
SINGLE_SIDED = "single_sided"
DOUBLE_SIDED = "double_sided"
IMPACT_REGIMES = (NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED)  # in order of severity


def _broadcast(x_n_min, b) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x_n_min, dtype=float)
    half = np.asarray(b, dtype=float)
    if np.any(half < 0):
        raise ValueError("the half backlash b must be >= 0")
    return np.broadcast_arrays(x, half)


def impact_regime(x_n_min, b) -> np.ndarray:
    """Kahraman-Singh impact class per point: str array of the broadcast shape.

    ``x_n_min``: minimum mesh deflection over the window (any shape);
    ``b``: half backlash, scalar or broadcastable (>= 0, else ValueError).
    Boundaries belong to the middle class: x_n_min == b and x_n_min == -b are
    "single_sided". Non-finite x_n_min or b gives "". Decided by the signs of
    ``grazing_margin`` and ``double_sided_margin``.
    """
    x, half = _broadcast(x_n_min, b)
    # from the margins, so labels and margins agree to the last bit (Taichi's
    # CPU runtime turns on flush-to-zero: x - b can be 0 while x > b)
    graze, back = x - half, x + half
    out = np.full(x.shape, "", dtype=f"<U{max(map(len, IMPACT_REGIMES))}")
    ok = np.isfinite(x) & np.isfinite(half)
    out[ok & (graze > 0)] = NO_IMPACT
    out[ok & (graze <= 0) & (back >= 0)] = SINGLE_SIDED
    out[ok & (back < 0)] = DOUBLE_SIDED
    return out


def grazing_margin(x_n_min, b) -> np.ndarray:
    """x_n_min - b: > 0 no impact, <= 0 teeth separate; 0 at grazing. NaN stays NaN."""
    x, half = _broadcast(x_n_min, b)
    return x - half


def double_sided_margin(x_n_min, b) -> np.ndarray:
    """x_n_min + b: < 0 back-side contact, >= 0 none; 0 at double-sided onset."""
    x, half = _broadcast(x_n_min, b)
    return x + half
