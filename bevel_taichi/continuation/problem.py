"""The problem type of continuation: the stroboscopic map of a T-periodic
forced system, evaluated for many orbits at once.

A problem maps a batch of states ``(m, n)`` and parameter rows ``(m, k)`` to
the states one, two, ... ``periods`` forcing periods later, with the
monodromy matrices (the derivative of that map with respect to the state).
Row ``i``'s period is ``2 pi / params[i, omega_index]``, so rows at different
frequencies share one call. The derivative with respect to the continuation
parameter (column ``parameter_index``) is a central finite difference of the
flow, taken in the same batched call for every row (:meth:`Problem.dflow_dp`).

:class:`ODEProblem` integrates a vectorised right-hand side and its Jacobian
with scipy's DOP853 together with the variational equations: the reference
implementation for test oscillators. The gear model goes through the engine
in :mod:`.gear`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["ODEProblem", "Problem"]


class Problem:
    """Batched stroboscopic map; subclasses implement :meth:`flow`.

    Attributes: ``n`` (state dimension), ``parameter_index`` (the column of
    the parameter rows that continuation varies), ``omega_index`` (the
    forcing frequency's column), ``fd_step`` (relative step of the parameter
    finite difference) and ``event`` (``None``, or a callable
    ``event(states, params, periods) -> (m,)`` whose zero marks a grazing).
    """

    n: int
    parameter_index: int
    omega_index: int
    fd_step: float = 1e-6
    event: Callable | None = None

    def flow(self, states: np.ndarray, params: np.ndarray, periods: int):
        """``(final_states (m, n), monodromy (m, n, n))`` after ``periods`` periods."""
        raise NotImplementedError

    def flow_states(self, states: np.ndarray, params: np.ndarray, periods: int) -> np.ndarray:
        """Final states only (a problem may skip the variational equations)."""
        return self.flow(states, params, periods)[0]

    def dflow_dp(self, states: np.ndarray, params: np.ndarray, periods: int) -> np.ndarray:
        """(m, n) derivative of the final state with respect to the
        continuation parameter: central difference with step
        ``fd_step * max(1, |p|)``, both sides of every row in one call."""
        j = self.parameter_index
        h = self.fd_step * np.maximum(1.0, np.abs(params[:, j]))
        up, down = params.copy(), params.copy()
        up[:, j] += h
        down[:, j] -= h
        ends = self.flow_states(np.concatenate([states, states]), np.concatenate([up, down]), periods)
        m = len(states)
        return (ends[:m] - ends[m:]) / (2 * h)[:, None]


@dataclass
class ODEProblem(Problem):
    """A forced ODE ``x' = rhs(t, x, p)`` written for batches: ``rhs(t (m,),
    x (m, n), p (m, k)) -> (m, n)`` and ``jac(t, x, p) -> (m, n, n)``.

    All rows integrate as one system in the phase ``tau = omega t`` (so every
    row covers ``[0, 2 pi periods]`` whatever its frequency), with DOP853 at
    ``rtol`` and ``atol`` on states and variational matrices alike."""

    rhs: Callable
    jac: Callable
    n: int
    parameter_index: int
    omega_index: int
    rtol: float = 1e-11
    atol: float = 1e-12
    fd_step: float = 1e-6
    event: Callable | None = None

    def _integrate(self, states, params, periods, variational: bool):
        from scipy.integrate import solve_ivp   # scipy.integrate loads most of scipy: only where used

        m, n = states.shape
        omega = params[:, self.omega_index]

        def f(tau, y):
            x = y[: m * n].reshape(m, n)
            t = np.full(m, tau) / omega
            dx = self.rhs(t, x, params) / omega[:, None]
            if not variational:
                return dx.ravel()
            phi = y[m * n:].reshape(m, n, n)
            dphi = self.jac(t, x, params) @ phi / omega[:, None, None]
            return np.concatenate([dx.ravel(), dphi.ravel()])

        y0 = states.ravel()
        if variational:
            y0 = np.concatenate([y0, np.tile(np.eye(n), (m, 1, 1)).ravel()])
        sol = solve_ivp(f, (0.0, 2 * np.pi * periods), y0, method="DOP853",
                        rtol=self.rtol, atol=self.atol)
        if not sol.success:
            bad = np.full(m * n + (m * n * n if variational else 0), np.nan)
            return bad, m, n
        return sol.y[:, -1], m, n

    def flow(self, states, params, periods):
        y, m, n = self._integrate(np.asarray(states, float), np.asarray(params, float), periods, True)
        return y[: m * n].reshape(m, n), y[m * n:].reshape(m, n, n)

    def flow_states(self, states, params, periods):
        y, m, n = self._integrate(np.asarray(states, float), np.asarray(params, float), periods, False)
        return y.reshape(m, n)
