"""Grid independence of the located points, as a tested property: a part
of ci_check's sweep at the earlier calibration (tests/earlier_model.py, impacts from omega 0.11 to 0.54, a smooth
P2 -> P1 flip near 0.396, an attractor switch near 0.362, grazings at 0.543
and 0.641), run with 400 + 64 periods on a 0.01 grid and on the same grid
shifted by half a step, locates the same kinds at the same omegas within
3 refine_tol (3e-4): each refined bracket is narrower than refine_tol and
its middle is reported, so two grids may differ by a little over one tol;
three leaves room for a bracket end landing on either side of a slow
transient."""

from __future__ import annotations

import pytest
from conftest import run
from earlier_model import earlier_study


WITHIN = 3  # refine_tol


def shifted(spec: dict) -> dict:
    """The spec with sweep.omega's start and stop moved up by half a step."""
    axis = dict(spec["sweep"]["omega"])
    step = (axis["stop"] - axis["start"]) / (axis["num"] - 1)
    return {**spec, "sweep": {**spec["sweep"], "omega": {**axis, "start": axis["start"] + 0.5 * step,
                                                         "stop": axis["stop"] + 0.5 * step}}}


def spec() -> dict:
    s = earlier_study("ci_check")
    s["sweep"] = {"omega": {"start": 0.30, "stop": 0.70, "num": 41}}
    s["integration"].update(transient_periods=400, record_periods=64)
    # thirds: the points bisection-like refinement tries on the shifted grid
    # are then never those of the first grid (halves, quarters and eighths of
    # a step would coincide after a half-step shift), so the two locations
    # are independent measurements
    s["analysis"].update(floquet=True, refine_points=2)
    return s


def located(summary: dict, key: str) -> list[tuple[str, float]]:
    return [(r["kind"], r["omega"]) for r in summary[key]]


@pytest.mark.slow
def test_a_half_step_shift_locates_the_same_points():
    first, second = (run(s).attrs["summary"] for s in (spec(), shifted(spec())))
    tol = WITHIN * 1e-4          # the default refine_tol, which ci_check keeps
    for key in ("bifurcations", "attractor_switches"):
        a, b = located(first, key), located(second, key)
        assert [k for k, _ in a] == [k for k, _ in b], key
        assert all(abs(wa - wb) <= tol for (_, wa), (_, wb) in zip(a, b)), (key, a, b)
    kinds = [k for k, _ in located(first, "bifurcations")]
    assert kinds == ["inverse_period_doubling", "grazing", "grazing"]
    assert [k for k, _ in located(first, "attractor_switches")] == ["period_doubling"]
