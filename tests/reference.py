"""Independent references for the kernels: the model written out again from
the equations (docs/model.md) with numpy and scipy, sharing
no code with bevel_taichi's kernels, plus the closed-form periodic response
of the linear time-invariant case; and for the analysis, a plain period
test of Poincaré samples with the motion label it implies."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def f_gap(x, b):
    if x > b:
        return x - b
    if x < -b:
        return x + b
    return 0.0


def bearing_accelerations(s, F, p):
    """x1'' .. z2'': the six translational equations, for a state whose first
    six and 8th-13th entries are the translations and their rates (both forms)."""
    bj = p["b_j"]
    x1, y1, z1, x2, y2, z2 = s[:6]
    vx1, vy1, vz1, vx2, vy2, vz2 = s[7:13]
    return np.array([
        -2 * p["xi1x"] * vx1 - p["k1x"] * f_gap(x1, bj) - p["mu1"] * p["a1"] * F,
        -2 * p["xi1y"] * vy1 - p["k1y"] * f_gap(y1, bj) - p["mu1"] * p["a2"] * F,
        -2 * p["xi1z"] * vz1 - p["k1z"] * f_gap(z1, bj) + p["mu1"] * p["a3"] * F,
        -2 * p["xi2x"] * vx2 - p["k2x"] * f_gap(x2, bj) + p["mu2"] * p["a1"] * F,
        -2 * p["xi2y"] * vy2 - p["k2y"] * f_gap(y2, bj) + p["mu2"] * p["a2"] * F,
        -2 * p["xi2z"] * vz2 - p["k2z"] * f_gap(z2, bj) - p["mu2"] * p["a3"] * F,
    ])


def model_rhs(t, s, p):
    """Right-hand side with th as the 7th coordinate (the engine's form)."""
    x1, y1, z1, x2, y2, z2, th, vx1, vy1, vz1, vx2, vy2, vz2, vth = s
    w = p["omega"]
    x_n = (p["a1"] * (x1 - x2) + p["a2"] * (y1 - y2) - p["a3"] * (z1 - z2) + th
           - p["e_m"] * np.cos(w * t + p["psi1"]))
    v_n = (p["a1"] * (vx1 - vx2) + p["a2"] * (vy1 - vy2) - p["a3"] * (vz1 - vz2) + vth
           + p["e_m"] * w * np.sin(w * t + p["psi1"]))
    F = 2 * p["xi_p"] * v_n + p["k_m"] * (1 + p["eps"] * np.cos(w * t + p["phi"])) * f_gap(x_n, p["b"])
    return np.concatenate([s[7:], bearing_accelerations(s, F, p),
                           [p["f_g"] - p["f_a"] * np.cos(w * t + p["phi_a"]) - F]])


def x_n_of(t, s, p):
    return (p["a1"] * (s[0] - s[3]) + p["a2"] * (s[1] - s[4]) - p["a3"] * (s[2] - s[5]) + s[6]
            - p["e_m"] * np.cos(p["omega"] * t + p["psi1"]))


def article_rhs(t, u, p):
    """The article's form: x_n is the 7th coordinate,
    x_n'' - a1(x1''-x2'') - a2(y1''-y2'') + a3(z1''-z2'') + F
        = f_g + e_m w^2 cos(w t + psi1) - f_a cos(w t + phi_a)."""
    xn, vn = u[6], u[13]
    w = p["omega"]
    F = 2 * p["xi_p"] * vn + p["k_m"] * (1 + p["eps"] * np.cos(w * t + p["phi"])) * f_gap(xn, p["b"])
    acc = bearing_accelerations(u, F, p)
    xn_dd = (p["f_g"] + p["e_m"] * w ** 2 * np.cos(w * t + p["psi1"]) - p["f_a"] * np.cos(w * t + p["phi_a"])
             - F + p["a1"] * (acc[0] - acc[3]) + p["a2"] * (acc[1] - acc[4]) - p["a3"] * (acc[2] - acc[5]))
    return np.concatenate([u[7:], acc, [xn_dd]])


def poincare(p, s0, periods, *, rhs=model_rhs, rtol=1e-12, atol=1e-13):
    """States at t = k T, k = 0..periods, integrated period by period with
    DOP853 so every Poincaré time is hit exactly."""
    T = 2 * np.pi / p["omega"]
    out = [np.asarray(s0, float)]
    for k in range(periods):
        sol = solve_ivp(rhs, (k * T, (k + 1) * T), out[-1], method="DOP853",
                        rtol=rtol, atol=atol, args=(p,))
        assert sol.success, sol.message
        out.append(sol.y[:, -1])
    return np.array(out)


def _linear_matrices(p):
    """(s_f, D, K) of the linear case written as q'' + D q' + K q + s_f F_TE = g:
    s_f the mesh force's weights in the 7 equations, c its projection."""
    c = np.array([p["a1"], p["a2"], -p["a3"], -p["a1"], -p["a2"], p["a3"], 1.0])
    s_f = np.array([p["mu1"] * p["a1"], p["mu1"] * p["a2"], -p["mu1"] * p["a3"],
                    -p["mu2"] * p["a1"], -p["mu2"] * p["a2"], p["mu2"] * p["a3"], 1.0])
    ks = [p[k] for k in ("k1x", "k1y", "k1z", "k2x", "k2y", "k2z")] + [0.0]
    xs = [p[k] for k in ("xi1x", "xi1y", "xi1z", "xi2x", "xi2y", "xi2z")] + [0.0]
    D = np.diag(2 * np.array(xs)) + 2 * p["xi_p"] * np.outer(s_f, c)
    K = np.diag(ks) + p["k_m"] * np.outer(s_f, c)
    return s_f, D, K


def linear_periodic_response(p):
    """Exact periodic solution of the linear case (b = b_j = 0, eps = 0, f_a = 0):
    q(t) = q_s + Re(X exp(i w t)). Returns a function t -> 14-state."""
    s_f, D, K = _linear_matrices(p)
    g = np.zeros(7)
    g[6] = p["f_g"]
    w = p["omega"]
    q_s = np.linalg.solve(K, g)
    # TE enters as u = -e_m cos(w t + psi1): -(2 xi_p u' + k_m u) = Re[(k_m + 2i w xi_p) e_m e^{i(wt+psi1)}]
    rhs = s_f * (p["k_m"] + 2j * w * p["xi_p"]) * p["e_m"] * np.exp(1j * p["psi1"])
    X = np.linalg.solve(-w ** 2 * np.eye(7) + 1j * w * D + K, rhs)

    def state(t):
        z = X * np.exp(1j * w * t)
        return np.concatenate([q_s + z.real, (1j * w * z).real])

    return state


def linear_system_matrix(p):
    """A with ds/dt = A s + g(t) for the linear case (b = b_j = 0, eps = 0)."""
    _, D, K = _linear_matrices(p)
    return np.block([[np.zeros((7, 7)), np.eye(7)], [-K, -D]])


def benettin_two_trajectories(p, s0, periods, *, skip=0, d0=1e-8):
    """Largest Lyapunov exponent by the two-trajectory method (Benettin et al.
    1976): a companion trajectory at distance d0, integrated separately with
    DOP853, pulled back to distance d0 along the separation every period."""
    T = 2 * np.pi / p["omega"]
    s = np.asarray(s0, float)
    u = s + d0 * np.ones_like(s) / np.sqrt(len(s))
    total = 0.0
    for k in range(skip + periods):
        span = (k * T, (k + 1) * T)
        s = solve_ivp(model_rhs, span, s, method="DOP853", rtol=1e-12, atol=1e-14, args=(p,)).y[:, -1]
        u = solve_ivp(model_rhs, span, u, method="DOP853", rtol=1e-12, atol=1e-14, args=(p,)).y[:, -1]
        d = np.linalg.norm(u - s)
        if k >= skip:
            total += np.log(d / d0)
        u = s + (u - s) * (d0 / d)
    return total / (periods * T)


def floquet_multipliers(p, s0, *, settle=50, h=1e-6):
    """Floquet multipliers of the period-1 orbit that the DOP853 flow from
    ``s0`` settles on: ``settle`` periods onto the orbit, then the
    monodromy matrix by central differences of one-period flows (step ``h``
    per coordinate). Returns (multipliers, residual |P(s) - s| of the orbit
    point used)."""
    T = 2 * np.pi / p["omega"]

    def flow(s):
        sol = solve_ivp(model_rhs, (0.0, T), s, method="DOP853", rtol=1e-12, atol=1e-14, args=(p,))
        assert sol.success, sol.message
        return sol.y[:, -1]

    s = poincare(p, s0, settle)[-1]
    n = len(s)
    M = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        M[:, j] = (flow(s + e) - flow(s - e)) / (2 * h)
    return np.linalg.eigvals(M), float(np.abs(flow(s) - s).max())


def detect_period(samples, *, max_period: int = 32, rtol: float = 1e-3, atol: float = 1e-9,
                  var_axis: int | None = None, scale_floor: float = 1.0) -> np.ndarray:
    """Smallest period p (1..max_period) of each point's samples (last axis;
    ``var_axis``: an axis of variables that must all repeat); 0 if none.
    p fits when max_k |x_{k+p} - x_k| <= atol + rtol max(ptp, |mean|,
    scale_floor) for every variable over the whole window; only p <= n // 2
    is tested, and a point with a non-finite sample gives 0."""
    x = np.asarray(samples, dtype=float)
    x = x[..., None, :] if var_axis is None else np.moveaxis(x, var_axis, -2)
    lead, n = x.shape[:-2], x.shape[-1]
    period = np.zeros(lead, dtype=np.int64)
    finite = np.isfinite(x).all(axis=(-2, -1))
    xs = np.where(finite[..., None, None], x, 0.0)
    tol = atol + rtol * np.maximum(np.maximum(np.ptp(xs, axis=-1), np.abs(xs.mean(axis=-1))), scale_floor)
    open_ = finite.copy()
    for p in range(1, min(max_period, n // 2) + 1):
        fits = open_ & (np.abs(xs[..., p:] - xs[..., :-p]).max(axis=-1) <= tol).all(axis=-1)
        period[fits] = p
        open_ &= ~fits
    return period


def classify(samples, lle, *, rtol: float = 1e-3, chaos_threshold: float = 1e-3) -> str:
    """The motion label of one point's samples: P<p> from
    :func:`detect_period`, else CH when ``lle`` > ``chaos_threshold``, else QP."""
    p = int(detect_period(samples, rtol=rtol))
    return f"P{p}" if p else ("CH" if lle > chaos_threshold else "QP")

