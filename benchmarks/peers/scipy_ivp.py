"""scipy ``solve_ivp``, one point at a time, period by period (so every
Poincaré time is an integration end point, as in tests/reference.py), on
the independent numpy right-hand side of tests/reference.py:

* ``RK45`` and ``DOP853`` at rtol 1e-9, atol 1e-12 (adaptive);
* ``RK45-fixed``: the fixed-step equivalent, RK45 (Dormand–Prince 5) forced
  to h = T/steps_per_period (first_step = max_step = h, tolerances so loose
  that no step is rejected or shrunk). Its reference is the project's
  fixed-step kernel with the same tableau (taichi_engine.fixed_dopri5).

Only the Poincaré samples are produced (no window statistics: the steps
are the solver's own). A grid is timed on a few of its points and scaled by
n / points; every call is single-threaded.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from bevel_taichi import model

from .common import Out, Problem

NAME = "scipy solve_ivp"
METHODS = ("RK45", "DOP853", "RK45-fixed")


def available() -> str:
    try:
        import scipy  # noqa: F401
    except ImportError as exc:
        return f"scipy not installed ({exc})"
    return ""


def _reference():
    root = Path(__file__).resolve().parents[2]
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    from tests import reference

    return reference


def point(params_row: np.ndarray, s0: np.ndarray, transient: int, record: int, method: str,
          steps_per_period: int, rtol: float = 1e-9, atol: float = 1e-12):
    """(x_n at the record window's period starts, RK steps, f evaluations)."""
    from scipy.integrate import solve_ivp

    ref = _reference()
    p = dict(zip(model.PARAM_NAMES, map(float, params_row)))
    T = 2 * np.pi / p["omega"]
    kw = dict(method="DOP853" if method == "DOP853" else "RK45", rtol=rtol, atol=atol)
    if method == "RK45-fixed":
        h = T / steps_per_period
        kw.update(first_step=h, max_step=h * (1 + 1e-9), rtol=1e3, atol=1e3)
    s = np.asarray(s0, float)
    xs, steps, nfev = [], 0, 0
    for k in range(transient + record):
        if k >= transient:
            xs.append(ref.x_n_of(k * T, s, p))
        sol = solve_ivp(ref.model_rhs, (k * T, (k + 1) * T), s, args=(p,), **kw)
        if not sol.success:
            raise RuntimeError(f"solve_ivp {method} failed at omega={p['omega']}: {sol.message}")
        s = sol.y[:, -1]
        steps += sol.t.size - 1
        nfev += sol.nfev
    return np.array(xs), steps, nfev


class Contender:
    def __init__(self, method: str):
        self.method = method
        self.name = f"{NAME} {method}"

    def compile(self, p: Problem) -> float:
        return 0.0

    def run(self, p: Problem) -> Out:
        """Every point of ``p`` (use a subset for a big grid)."""
        xs, steps, nfev = [], 0, 0
        t0 = time.perf_counter()
        for i in range(p.n):
            x, st, nf = point(p.params[i], p.states[i], p.transient, p.record, self.method,
                              p.steps_per_period)
            xs.append(x)
            steps += st
            nfev += nf
        return Out(np.array(xs), None, None, float(steps),
                   {"nfev": nfev, "seconds": time.perf_counter() - t0})
