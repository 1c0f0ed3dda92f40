"""Bifurcation detection and refinement on cases with known answers: the
logistic map's period-doubling route (Feigenbaum: r1 = 3, r2 = 1 + sqrt(6),
r3 = 3.5440903596, accumulation r_inf = 3.5699456718), a synthetic grazing
and jump, and the model itself under a half-step grid shift."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import study_dict
from reference import classify

import bevel_taichi as bt
from bevel_taichi.analysis import bifurcations as bif

R2 = 1 + np.sqrt(6)
R3 = 3.5440903596


def logistic_point(r: float) -> bif.Point:
    """Classify the logistic map at r from 64 samples after a long transient
    (convergence near a period doubling is slow: the multiplier is ~ -1)."""
    x = 0.3
    for _ in range(60000):
        x = r * x * (1 - x)
    samples = np.empty(64)
    for k in range(64):
        samples[k] = x
        x = r * x * (1 - x)
    lle = np.mean(np.log(np.abs(r * (1 - 2 * samples)) + 1e-300))
    motion = classify(samples, lle, rtol=1e-4)
    return bif.Point(r, str(motion), float(samples.min()), float(np.ptp(samples)), 10.0)


def evaluate(requests):
    return [logistic_point(w) for _, w, _ in requests]


def test_label_kinds():
    assert bif.label_kind("P1", "P2") == "period_doubling"
    assert bif.label_kind("P4", "P2") == "inverse_period_doubling"
    assert bif.label_kind("P2", "CH") == "chaos_onset"
    assert bif.label_kind("CH", "P3") == "chaos_exit"
    assert bif.label_kind("P1", "P3") == "period_change"
    assert bif.label_kind("QP", "P1") == "period_change"
    assert bif.label_kind("P1", "P1") is None and bif.label_kind("P1", "DIV") is None


@pytest.mark.parametrize("offset", [0.0, 0.5])
def test_logistic_period_doubling_route_is_located(offset):
    step = 0.05
    rs = 2.8 + (np.arange(15) + offset) * step          # 2.8 .. 3.5(25)
    pts = [logistic_point(r) for r in rs]
    brackets = bif.detect("line", pts, jump_threshold=1e9)
    kinds = [b.kind for b in brackets]
    assert kinds == ["period_doubling", "period_doubling"], kinds
    refined = bif.refine(brackets, evaluate, tol=1e-5, points=7, jump_threshold=1e9)
    located = sorted(0.5 * (b.a.omega + b.b.omega) for b in refined)
    assert all(b.refined for b in refined)
    # the period test resolves a split of 1e-4 (relative), and the split of a
    # period doubling grows as sqrt(r - r_c): located within ~1e-4 of the truth
    assert located[0] == pytest.approx(3.0, abs=2e-4)
    assert located[1] == pytest.approx(R2, abs=2e-4)
    assert [(b.a.motion, b.b.motion) for b in refined] == [("P1", "P2"), ("P2", "P4")]


def test_refinement_finds_the_first_change_inside_a_wide_bracket():
    """A bracket spanning P2 -> P4 -> P8 refines to the first transition."""
    a, b = logistic_point(3.5), logistic_point(3.56)
    assert (a.motion, b.motion) == ("P4", "P8")
    wide = bif.Bracket("period_doubling", "motion", "line", logistic_point(3.46), b)
    (out,) = bif.refine([wide], evaluate, tol=1e-5, points=5, jump_threshold=1e9)
    assert (out.a.motion, out.b.motion) == ("P4", "P8")
    assert 0.5 * (out.a.omega + out.b.omega) == pytest.approx(R3, abs=2e-4)


def synthetic(w: float, *, graze=0.7321, jump=1.2345) -> bif.Point:
    """A P1 family whose window minimum crosses b = 1 at ``graze`` and whose
    amplitude steps by 0.5 at ``jump``."""
    amp = 0.2 + 0.3 * w + (0.5 if w > jump else 0.0)
    return bif.Point(w, "P1", 1.0 + (graze - w), amp, 1.0)


def test_grazing_and_jump_refine_to_tolerance_and_a_smooth_slope_is_no_jump():
    ws = np.linspace(0.5, 1.5, 11)
    pts = [synthetic(w) for w in ws]
    brackets = bif.detect("l", pts, jump_threshold=0.1)
    assert sorted(b.kind for b in brackets) == ["grazing", "jump"]
    ev = lambda reqs: [synthetic(w) for _, w, _ in reqs]  # noqa: E731
    out = {b.kind: b for b in bif.refine(brackets, ev, tol=1e-6, points=3, jump_threshold=0.1)}
    assert 0.5 * (out["grazing"].a.omega + out["grazing"].b.omega) == pytest.approx(0.7321, abs=1e-6)
    assert 0.5 * (out["jump"].a.omega + out["jump"].b.omega) == pytest.approx(1.2345, abs=1e-6)
    rec = bif.as_record(out["grazing"], {"xi_p": 0.08})
    assert rec["omega_lo"] <= 0.7321 <= rec["omega_hi"] and rec["xi_p"] == 0.08
    # steep but continuous: detected between coarse neighbours, dropped once refined
    steep = lambda w: bif.Point(w, "P1", 2.0, 0.2 + 5 * np.tanh(50 * (w - 1.0)) / 50, 1.0)  # noqa: E731
    coarse = [steep(w) for w in np.linspace(0.9, 1.1, 3)]
    brackets = bif.detect("l", coarse, jump_threshold=0.05)
    assert [b.kind for b in brackets] == ["jump", "jump"]
    kept = bif.refine(brackets, lambda reqs: [steep(w) for _, w, _ in reqs], tol=1e-5, points=5,
                      jump_threshold=0.05)
    assert kept == []


def _flip_line(w: float, *, at: float, unresolved=()) -> bif.Point:
    """P2 below ``at``, P1 above, "UN" inside any (lo, hi) of ``unresolved``;
    the amplitude is continuous (no jump)."""
    motion = "UN" if any(lo < w < hi for lo, hi in unresolved) else "P2" if w < at else "P1"
    return bif.Point(w, motion, 2.0, 0.3, 1.0)


def test_a_class_change_across_unresolved_grid_points_is_still_located():
    """P2, UN, UN, P1 on the grid: no two decided neighbours differ, yet the
    line changes class; the bracket spans the unresolved run and refines to
    the change where the new points decide."""
    grid = [_flip_line(w, at=1.7215, unresolved=[(1.705, 1.73)]) for w in np.linspace(1.70, 1.74, 5)]
    assert [p.motion for p in grid] == ["P2", "UN", "UN", "P1", "P1"]
    (br,) = bif.detect("l", grid, jump_threshold=0.1)
    assert (br.kind, br.a.omega, br.b.omega) == ("inverse_period_doubling", 1.70, 1.73)
    (out,) = bif.refine([br], lambda reqs: [_flip_line(w, at=1.7215) for _, w, _ in reqs], tol=1e-5,
                        points=3, jump_threshold=0.1)
    assert out.refined and not out.stalled and out.a.omega <= 1.7215 < out.b.omega
    assert out.b.omega - out.a.omega < 1e-5


def test_a_class_change_whose_refinement_finds_only_unresolved_points_is_set_aside():
    grid = [_flip_line(w, at=1.7215, unresolved=[(1.705, 1.73)]) for w in np.linspace(1.70, 1.74, 5)]
    (br,) = bif.detect("l", grid, jump_threshold=0.1)
    still = lambda reqs: [_flip_line(w, at=1.7215, unresolved=[(1.705, 1.73)]) for _, w, _ in reqs]  # noqa: E731
    (out,) = bif.refine([br], still, tol=1e-5, points=3, jump_threshold=0.1)
    assert out.stalled and (out.a.motion, out.b.motion) == ("P2", "P1")


def test_unresolved_points_between_two_points_of_one_class_make_no_bracket():
    grid = [_flip_line(w, at=9.0, unresolved=[(1.705, 1.73)]) for w in np.linspace(1.70, 1.74, 5)]
    assert bif.detect("l", grid, jump_threshold=0.1) == []


def test_diverged_neighbours_do_not_make_brackets():
    pts = [bif.Point(1.0, "P1", 2.0, 0.1, 1.0), bif.Point(1.1, "DIV", np.nan, np.nan, 1.0),
           bif.Point(1.2, "P2", 0.5, 0.9, 1.0)]
    assert bif.detect("l", pts, jump_threshold=0.1) == []


@pytest.mark.slow
def test_model_bifurcations_survive_a_half_step_grid_shift():
    """The same points are located, to refine_tol, when the omega grid is
    offset by half a step. Single-DOF gear pair (a1 = a2 = a3 = 0, eps = 0),
    whose up-sweep near omega ~ 0.6 leaves the non-impacting branch."""
    tol = 1e-4
    model = {"a1": 0.0, "a2": 0.0, "a3": 0.0, "eps": 0.0, "xi_p": 0.05, "f_g": 0.1, "e_m": 0.2}
    found = []
    for offset in (0.0, 0.5):
        step = 0.02
        omegas = (0.4 + (np.arange(16) + offset) * step).tolist()
        spec = study_dict(model=model, sweep={"omega": omegas},
                          integration=dict(steps_per_period=128, transient_periods=200,
                                           record_periods=32),
                          analysis=dict(refine_tol=tol, floquet=False))
        ds_summary = _run_summary(spec)
        found.append(sorted((b["kind"], b["omega"]) for b in ds_summary["bifurcations"]))
    assert found[0], "no bifurcation in the window"
    assert [k for k, _ in found[0]] == [k for k, _ in found[1]]
    for (_, w0), (_, w1) in zip(*found):
        assert abs(w0 - w1) <= 2 * tol


def _run_summary(spec):
    import json
    import tempfile

    with tempfile.TemporaryDirectory() as out:
        bt.run_study(bt.load_study(spec), out)
        return json.loads(open(f"{out}/summary.json").read())
