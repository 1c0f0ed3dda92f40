"""Test oscillators for continuation, written for batches of rows.

Parameter rows are ``(zeta, gamma, F, omega)`` for the forced Duffing
oscillator ``x'' + 2 zeta x' + x + gamma x^3 = F cos(omega t)`` (gamma = 0:
the linear oscillator), and ``(delta, alpha, F, omega)`` for the twin-well
oscillator ``x'' + delta x' - alpha x + x^3 = F cos(omega t)``.
"""

from __future__ import annotations

import numpy as np

from bevel_taichi.continuation.problem import ODEProblem

ZETA, GAMMA, F, OMEGA = range(4)


def duffing_rhs(t, x, p):
    zeta, gamma, f, omega = p.T
    return np.stack([x[:, 1], f * np.cos(omega * t) - 2 * zeta * x[:, 1] - x[:, 0] - gamma * x[:, 0] ** 3], 1)


def duffing_jac(t, x, p):
    zeta, gamma = p[:, 0], p[:, 1]
    j = np.zeros((len(x), 2, 2))
    j[:, 0, 1] = 1.0
    j[:, 1, 0] = -1.0 - 3 * gamma * x[:, 0] ** 2
    j[:, 1, 1] = -2 * zeta
    return j


def twin_well_rhs(t, x, p):
    delta, alpha, f, omega = p.T
    return np.stack([x[:, 1], f * np.cos(omega * t) - delta * x[:, 1] + alpha * x[:, 0] - x[:, 0] ** 3], 1)


def twin_well_jac(t, x, p):
    j = np.zeros((len(x), 2, 2))
    j[:, 0, 1] = 1.0
    j[:, 1, 0] = p[:, 1] - 3 * x[:, 0] ** 2
    j[:, 1, 1] = -p[:, 0]
    return j


def duffing(parameter: int = OMEGA, **kw) -> ODEProblem:
    return ODEProblem(duffing_rhs, duffing_jac, 2, parameter, OMEGA, **kw)


def twin_well(parameter: int = F, **kw) -> ODEProblem:
    return ODEProblem(twin_well_rhs, twin_well_jac, 2, parameter, OMEGA, **kw)


def van_der_pol_rhs(t, x, p):
    """Forced van der Pol x'' - mu (1 - x^2) x' + x = F cos(omega t); rows (mu, F, omega)."""
    mu, f, omega = p.T
    return np.stack([x[:, 1], mu * (1 - x[:, 0] ** 2) * x[:, 1] - x[:, 0] + f * np.cos(omega * t)], 1)


def van_der_pol_jac(t, x, p):
    mu = p[:, 0]
    j = np.zeros((len(x), 2, 2))
    j[:, 0, 1] = 1.0
    j[:, 1, 0] = -1.0 - 2 * mu * x[:, 0] * x[:, 1]
    j[:, 1, 1] = mu * (1 - x[:, 0] ** 2)
    return j


def van_der_pol(parameter: int = 1, **kw) -> ODEProblem:
    return ODEProblem(van_der_pol_rhs, van_der_pol_jac, 2, parameter, 2, **kw)
