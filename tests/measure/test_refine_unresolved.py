"""Refinement skips unresolved points: a P1 -> P2 bracket with UN points
next to the change is still located between decided points, and one whose
unresolved zone is wider than the tolerance stops with only UN points
inside, marked stalled (no point to locate)."""

from __future__ import annotations

from bevel_taichi.analysis import bifurcations as bif

FLIP = 1.23456


def point(omega: float, un_zone=(FLIP - 2e-4, FLIP + 2e-4)) -> bif.Point:
    motion = "UN" if un_zone[0] < omega < un_zone[1] else ("P1" if omega < FLIP else "P2")
    return bif.Point(omega, motion, 2.0, 0.5, 1.0, "no_impact")


def refine(zone):
    br = bif.Bracket("period_doubling", "motion", 0, point(1.2, zone), point(1.3, zone))
    return bif.refine([br], lambda reqs: [point(w, zone) for _, w, _ in reqs], tol=1e-5, points=3,
                      jump_threshold=0.1)


def test_unresolved_points_next_to_a_change_are_skipped():
    (br,) = refine((FLIP - 4e-6, FLIP))          # UN on the P1 side, narrower than tol
    assert br.refined and not br.stalled and br.kind == "period_doubling"
    assert (br.a.motion, br.b.motion) == ("P1", "P2") and br.a.omega <= FLIP - 4e-6 and br.b.omega >= FLIP
    assert br.width < 1e-5


def test_bracket_with_only_unresolved_points_inside_stalls():
    (br,) = refine((FLIP - 2e-4, FLIP + 2e-4))
    assert br.stalled and not br.refined
    assert br.a.motion == "P1" and br.b.motion == "P2" and br.width > 4e-4
