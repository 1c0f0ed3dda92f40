"""The pieces of two-parameter continuation on problems with known answers:
the minimally augmented sigma and the fold turning test on matrices, the
root search on a smooth and on a jumping function, the cusp location on a
semicubical parabola, and a fold curve of the linear-in-x map whose fold
set is known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from bevel_taichi.continuation import codim2, two_parameter as tp
from bevel_taichi.continuation.problem import Problem


def test_sigma_vanishes_exactly_where_the_critical_matrix_is_singular():
    for a in (0.7, 1.0, 1.3):
        mono = np.array([[[a, 0.0], [0.0, 0.2]]])
        b, c = tp.null_vectors(np.array([[[1.0, 0.0], [0.0, 0.2]]]), "fold")
        # [[a - 1, 0, b0], [0, -0.8, b1], [c0, c1, 0]]: sigma = -(a - 1) / (b0 c0) up to the sign of b0 c0
        expected = -(a - 1) / (b[0, 0] * c[0, 0])
        assert tp.sigma(mono, "fold", b, c)[0] == pytest.approx(expected, abs=1e-14)
    mono = np.array([[[-1.0, 0.0], [0.0, 0.5]]])
    b, c = tp.null_vectors(mono, "period_doubling")
    assert abs(tp.sigma(mono, "period_doubling", b, c)[0]) < 1e-14


def test_turning_is_the_omega_part_of_the_branch_tangent():
    """One state: G = (m - 1) x + g omega; the branch's tangent is (-g, m - 1)/norm."""
    for m, g in ((0.5, 1.0), (1.5, 2.0), (1.0, 0.3)):
        mono, dpar = np.array([[[m]]]), np.array([[[g, 0.0]]])
        t = np.array([-g, m - 1]) / np.hypot(g, m - 1)
        t *= np.sign(t[0])                                  # oriented by c . t_x > 0 with c = 1
        assert tp.turning(mono, dpar, np.array([[1.0]]))[0] == pytest.approx(t[1], abs=1e-14)


def run_search(f, probe=0.01, reach=1.0, tol=1e-12):
    search = tp.RootSearch(probe, reach, tol)
    for _ in range(200):
        if search.status != "active":
            break
        z = search.next()
        if not np.isfinite(z):
            break
        search.add(z, f(z))
    return search


def test_root_search_converges_on_a_smooth_zero_by_secant_steps():
    s = run_search(lambda z: np.tanh(3 * (z - 0.013)))
    assert s.status == "converged" and abs(s.points[-1][0] - 0.013) < 1e-10
    assert len(s.points) < 12


def test_root_search_finds_a_jump_over_zero_by_scanning_and_bisection():
    """Nearly flat with a jump over zero at -0.0731 (a kinked sigma): the
    secant aims far away, the scan brackets the jump, the bracket closes."""
    s = run_search(lambda z: (0.05 if z > -0.0731 else -0.02) + 1e-3 * z)
    assert s.status == "converged"
    lo, _, hi, _ = s.bracket
    assert lo <= -0.0731 <= hi and hi - lo <= 1e-12


def test_root_search_without_a_sign_change_in_reach_says_so():
    assert run_search(lambda z: 1.0 + z ** 2, reach=0.1).status == "no_zero"


def test_cusp_location_on_a_semicubical_parabola():
    """omega = 1 - a s^2, q = 0.5 + c s^3 (fold curve near a cusp at s = 0.01)."""
    s = np.array([-0.03, 0.01, 0.05])
    omega, q = 1.0 - 2.0 * (s - 0.01) ** 2, 0.5 + 0.0 * s
    star, w, qq = codim2.cusp_location(s - s[0], omega, q)
    assert star == pytest.approx(0.04, abs=1e-12) and w == pytest.approx(1.0) and qq == pytest.approx(0.5)


class CubicMap(Problem):
    """x -> x + (omega - x^3 + q x) (a map with the cusp normal form): its
    fixed points solve omega = x^3 - q x; folds where 3 x^2 = q, i.e. on
    omega = -+ 2 (q / 3)^(3/2), meeting at the cusp omega = q = 0. Rows
    (omega, q); one state."""

    n, parameter_index, omega_index, fd_step = 1, 0, 0, 1e-7

    def flow_states(self, states, params, periods):
        x = states[:, 0]
        return (x + params[:, 0] - x ** 3 + params[:, 1] * x)[:, None]

    def flow(self, states, params, periods):
        x = states[:, 0]
        return self.flow_states(states, params, periods), (1 - 3 * x ** 2 + params[:, 1])[:, None, None]


class Start:
    """A located fold as the one-parameter continuation hands it over."""

    def __init__(self, x, omega, q):
        self.kind, self.converged, self.state, self.p = "fold", True, np.array([x]), omega
        self.branch = type("B", (), {"params": np.array([omega, q]), "period": 1})()


def test_fold_curve_of_the_cusp_normal_form_and_its_cusp():
    q0 = 0.3
    x0 = np.sqrt(q0 / 3)
    problem = CubicMap()
    settings = tp.CurveSettings(ds=0.02, ds_max=0.05, q_min=-0.5, q_max=1.0, p_min=-1, p_max=1, max_points=80)
    (curve,) = tp.start(problem, [Start(x0, x0 ** 3 - q0 * x0, q0)], 1, settings, directions=(-1.0,))
    tp.advance(problem, [curve], settings)
    assert curve.status == "cusp"
    q, omega = np.array(curve.q), np.array(curve.omega)
    assert np.allclose(np.abs(omega), 2 * (np.clip(q, 0, None) / 3) ** 1.5, atol=1e-8)   # on the fold set
    assert (omega[:3] < 0).all() and omega[-1] > 0              # from one fold, through the cusp, onto the other
    (cusp,) = curve.codim2
    assert cusp.kind == "cusp" and abs(cusp.q) < 5e-3 and abs(cusp.omega) < 1e-4


class GrazingCubicMap(CubicMap):
    """The cusp normal form with an event function ``x - 0.3``: on the fold
    branch x = sqrt(q / 3) it vanishes at q = 0.27."""

    def event(self, states, params, periods):
        return states[:, 0] - 0.3


def test_a_fold_curve_stops_where_its_event_changes_sign():
    q0 = 0.3
    x0 = np.sqrt(q0 / 3)
    problem = GrazingCubicMap()
    settings = tp.CurveSettings(ds=0.005, ds_max=0.01, q_min=-0.5, q_max=1.0, p_min=-1, p_max=1, max_points=80)
    (curve,) = tp.start(problem, [Start(x0, x0 ** 3 - q0 * x0, q0)], 1, settings, directions=(-1.0,))
    tp.advance(problem, [curve], settings)
    assert curve.status == "grazing"
    (graze,) = curve.codim2
    assert graze.kind == "grazing" and graze.q == pytest.approx(0.27, abs=2e-4)
    assert curve.events[-2] > 0 > curve.events[-1]
