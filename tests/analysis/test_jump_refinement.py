"""Refinement keeps a jump: on hand-built lines whose amplitude steps at
JUMP, the refined bracket ends at the last point on the left attractor and
the first on the right one, whatever lies between (unresolved points, or a
zone of another class), and says what lay there in its evidence; a jump onto
an unresolved attractor is a jump too; only a grid step with nothing but
unresolved points inside goes to the unresolved transitions, with a reason."""

from __future__ import annotations

import re

import pytest

from bevel_taichi.analysis import bifurcations as bif

JUMP = 1.23456
SMALL, LARGE = 0.1, 0.4      # the two attractors' amplitudes (peak-to-peak x_n)


def line(inside: str, width: float, *, right: str = "P1"):
    """Points of a line: P1 of amplitude SMALL below JUMP, ``inside`` (a
    class) on (JUMP, JUMP + width) with an amplitude between the two, then
    ``right`` of amplitude LARGE."""
    def point(w: float) -> bif.Point:
        if w <= JUMP:
            motion, amp = "P1", SMALL
        elif w < JUMP + width:
            motion, amp = inside, 0.5 * (SMALL + LARGE) + 0.01
        else:
            motion, amp = right, LARGE
        return bif.Point(w, motion, 2.0, amp, 1.0, "no_impact")
    return point


def refined(point, lo=1.20, hi=1.30, tol=1e-5, points=3) -> list[bif.Bracket]:
    found = bif.detect("l", [point(lo), point(hi)], jump_threshold=0.1)
    return bif.refine(found, lambda reqs: [point(w) for _, w, _ in reqs], tol=tol, points=points,
                      jump_threshold=0.1)


def test_a_jump_with_unresolved_points_inside_is_narrowed_as_far_as_resolved_points_allow():
    (br,) = refined(line("UN", 3e-4))
    assert br.kind == "jump" and not br.stalled and not br.refined
    assert br.a.motion == br.b.motion == "P1" and (br.a.amplitude, br.b.amplitude) == (SMALL, LARGE)
    assert JUMP - 3e-4 < br.a.omega <= JUMP and JUMP + 3e-4 <= br.b.omega < JUMP + 6e-4
    rec = bif.as_record(br, {})
    ev = rec["evidence"]
    assert rec["kind"] == "jump" and (ev["bracket_lo"], ev["bracket_hi"]) == (br.a.omega, br.b.omega)
    assert ev["unresolved_inside"] and all(JUMP < w < JUMP + 3e-4 for w in ev["unresolved_inside"])
    assert ev["unresolved_inside"] == sorted(set(ev["unresolved_inside"])) and ev["inside"] == []
    assert "unresolved" in ev["reading"] and "reason" not in rec


def test_a_jump_through_a_zone_of_another_class_stays_a_jump_with_that_zone_as_evidence():
    (br,) = refined(line("P2", 3e-4))
    assert br.kind == "jump" and br.criterion == "jump" and not br.stalled
    assert br.a.omega <= JUMP and br.b.omega >= JUMP + 3e-4 and br.width < 6e-4
    ev = bif.evidence(br)
    assert ev["inside"] and {m for _, m in ev["inside"]} == {"P2"} and ev["unresolved_inside"] == []
    assert all(br.a.omega < w < br.b.omega for w, _ in ev["inside"])


def test_a_class_zone_narrower_than_the_tolerance_is_refined_through():
    (br,) = refined(line("P2", 2e-6))
    assert br.refined and br.kind == "jump" and br.width < 1e-5
    assert br.a.omega <= JUMP < JUMP + 2e-6 <= br.b.omega


def test_a_jump_onto_an_unresolved_attractor_is_located_to_tolerance():
    """P1 -> UN with an amplitude step (the attractor jumped onto is one the
    classifier leaves unresolved): a jump, not a class change with an
    unresolved end (which locates nothing)."""
    point = line("UN", 0.0, right="UN")
    (found,) = bif.detect("l", [point(1.2), point(1.3)], jump_threshold=0.1)
    assert found.kind == "jump"
    (br,) = refined(point)
    assert br.refined and (br.a.motion, br.b.motion) == ("P1", "UN")
    assert br.a.omega <= JUMP < br.b.omega and br.width < 1e-5
    ev = bif.evidence(br)   # the step onto the unresolved attractor, named as such
    assert ev["reading"].startswith("amplitude step: peak-to-peak x_n 0.1 -> 0.4 (x4) across [")
    assert ev["reading"].endswith("], P1 -> UN") and (ev["amplitude_from"], ev["amplitude_to"]) == (SMALL, LARGE)
    # without an amplitude step a P1 -> UN neighbour pair is no bracket: UN is no class
    flat = [bif.Point(1.2, "P1", 2.0, SMALL, 1.0), bif.Point(1.3, "UN", 2.0, SMALL + 0.05, 1.0)]
    assert bif.detect("l", flat, jump_threshold=0.1) == []


@pytest.mark.parametrize("points", [1, 3, 7])
def test_a_grid_step_with_only_unresolved_points_inside_is_set_aside_with_its_reason(points):
    def point(w: float) -> bif.Point:     # the whole inside of the grid step unresolved
        motion, amp = ("UN", 0.26) if 1.20 < w < 1.30 else ("P1", SMALL if w <= JUMP else LARGE)
        return bif.Point(w, motion, 2.0, amp, 1.0, "no_impact")
    (br,) = refined(point, points=points)
    assert br.stalled and not br.refined and (br.a.omega, br.b.omega) == (1.20, 1.30)
    rec = bif.as_record(br, {})
    assert rec["kind"] == "jump" and "unresolved" in rec["reason"]
    assert len(rec["evidence"]["unresolved_inside"]) == points


def test_a_plain_jump_reads_as_its_amplitude_step_and_locates_as_before():
    """A jump with nothing inside its bracket, both sides P1: no label
    changes, so its evidence is the step itself, from and to with the ratio,
    across a bracket printed finely enough to tell its ends apart."""
    (br,) = refined(line("P1", 0.0))
    assert br.refined and br.inside == ()
    assert br.a.omega <= JUMP < br.b.omega and br.width < 1e-5
    ev = bif.as_record(br, {})["evidence"]
    lo, hi = re.search(r"across \[([\d.]+), ([\d.]+)\]", ev["reading"]).groups()
    assert float(lo) <= JUMP < float(hi) and lo != hi
    assert abs(float(lo) - br.a.omega) < br.width and abs(float(hi) - br.b.omega) < br.width
    assert ev["reading"] == f"amplitude step: peak-to-peak x_n 0.1 -> 0.4 (x4) across [{lo}, {hi}], both sides P1"
    assert (ev["amplitude_from"], ev["amplitude_to"]) == (SMALL, LARGE) and ev["smooth"] is None
    assert (ev["bracket_lo"], ev["bracket_hi"]) == (br.a.omega, br.b.omega)
    assert ev["inside"] == [] and ev["unresolved_inside"] == []
