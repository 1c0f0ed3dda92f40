"""Multi-start runs of the bevel-gear model (analysis.starts > 1): start 0
keeps every single-start result bit for bit, the per-start variables and
the summary's attractors and multistable intervals, the coexistence of a
periodic and a chaotic attractor at the baseline's omega = 0.1, that a
change between coexisting attractors is never listed as a bifurcation, and
that the count at the calibrated baseline's multistable points is the same
for two seeds."""

from __future__ import annotations


import numpy as np
import pytest
from earlier_model import ROOT, earlier_study

import bevel_taichi as bt
from bevel_taichi.attractors import multistart

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them



def baseline(omegas, starts=1, **analysis) -> dict:
    spec = earlier_study()
    spec["sweep"] = {"omega": list(omegas)}
    spec["analysis"].update(analysis)
    if starts > 1:
        spec["analysis"]["starts"] = starts
    return spec


@pytest.fixture(scope="module")
def flip_region():
    """Over the baseline's P2 -> P1 flip (1.667) and the band where a large
    double-sided P2 coexists with the P1 above it: one start and 8 starts
    (1280 extra periods: the budget that decides the flip's P1 side, whose
    flip transient decays slowly)."""
    omegas = [1.66, 1.7, 1.75, 1.8]
    one = bt.run_study(bt.load_study(baseline(omegas, max_extra_periods=1280)))
    many = bt.run_study(bt.load_study(baseline(omegas, 8, max_extra_periods=1280)))
    return one, many


def test_start_zero_keeps_every_single_start_result_bit_for_bit(flip_region):
    one, many = flip_region
    for name in one.data_vars:
        a, b = one[name].values, many[name].values
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
    assert np.array_equal(many.start_motion.isel(start=0).values, one.motion.values)
    assert np.array_equal(many.start_poincare_x_n.isel(start=0).values, one.poincare_x_n.values)
    s1, s8 = one.attrs["summary"], many.attrs["summary"]
    for key in ("bifurcations", "chaotic_bands", "attractor_switches", "motion_counts"):
        assert s1[key] == s8[key], key
    assert "start" not in one.dims and "attractors" not in s1 and "multistable" not in s1


def test_p1_and_p2_coexist_above_the_flip(flip_region):
    _, many = flip_region
    s = many.attrs["summary"]
    assert s["starts"] == 8
    n = many.n_attractors.sel(omega=[1.7, 1.75, 1.8]).values
    assert (n == 2).all()
    at = {round(p["omega"], 4): p["attractors"] for p in s["attractors"]}
    for w in (1.7, 1.75, 1.8):
        small, large = at[w]
        assert (small["motion"], large["motion"]) == ("P1", "P2")
        assert small["fraction"] > large["fraction"] and small["fraction"] + large["fraction"] == 1.0
        assert large["impact"] == "double_sided" and small["impact"] == "single_sided"
        assert large["x_n_max"] - large["x_n_min"] > 10 * (small["x_n_max"] - small["x_n_min"])
    (line,) = s["multistable"]
    assert any(lo <= 1.7 and hi >= 1.8 for lo, hi in line["intervals"])
    # attractor 0 (the larger basin) is start 0's P1 at each of these points
    assert (many.attractor.sel(omega=[1.7, 1.75, 1.8]).isel(start=0).values == 0).all()


def test_the_overlay_data_holds_every_start_with_its_attractor(flip_region):
    from bevel_taichi.report.attractors import overlay_points

    _, many = flip_region
    pts = overlay_points(many, "x_n")
    assert pts["value"].size == many.start_poincare_x_n.size
    assert set(pts["attractor"].tolist()) == set(many.attractor.values.ravel().tolist())
    above = pts["omega"] >= 1.7                       # P1 (attractor 0) beside the large P2 (1)
    p1, p2 = pts["value"][above & (pts["attractor"] == 0)], pts["value"][above & (pts["attractor"] == 1)]
    assert p1.size and p2.size and np.abs(p2[:, None] - p1[None, :]).min() > 0.1


def test_the_smooth_flip_stays_a_bifurcation_beside_the_coexisting_p2(flip_region):
    _, many = flip_region
    kinds = [r["kind"] for r in many.attrs["summary"]["bifurcations"]]
    assert "inverse_period_doubling" in kinds
    assert many.attrs["summary"]["attractor_switches"] == []


def test_a_periodic_and_a_chaotic_attractor_coexist_at_omega_0_1():
    ds = bt.run_study(bt.load_study(baseline([0.1], 16)))
    (point,) = ds.attrs["summary"]["attractors"]
    motions = [a["motion"] for a in point["attractors"]]
    assert "CH" in motions and any(m.startswith("P") for m in motions)
    chaos = [a for a in point["attractors"] if a["motion"] == "CH"]
    assert all(a["lle"] > 3e-3 for a in chaos)
    periodic = [a for a in point["attractors"] if a["motion"].startswith("P")]
    assert all(a["lle"] < 0 for a in periodic)
    assert ds.motion.values[0] == "P2"              # start 0 (the static state) is on the P2


def record(kind, lo, hi, **extra):
    return {"kind": kind, "omega": (lo + hi) / 2, "omega_lo": lo, "omega_hi": hi, "from": "P1", "to": "P1",
            "refined": True, **extra}


class _Line:
    def __init__(self, rows, values=None):
        self.rows, self.values = np.asarray(rows), values or {}


def test_a_jump_whose_left_orbit_is_found_right_of_it_is_a_switch():
    params = np.zeros((3, len(bt.PARAM_NAMES)))
    params[:, bt.PARAM_NAMES.index("omega")] = [1.0, 1.1, 1.2]
    # start 0: a small P1 at 1.0, a large P1 at 1.1 and 1.2; at 1.1 start 1 is on the small one
    starts = {"motion": np.array([["P1", "P1"]] * 3), "x_n_min": np.array([[1.0, 1.0], [0.0, 1.0], [0.0, 0.0]]),
              "x_n_max": np.array([[1.2, 1.2], [2.0, 1.21], [2.0, 2.0]])}
    attractor = np.array([[0, 0], [0, 1], [0, 0]])
    tables = [multistart.attractor_table(starts, p, attractor, 1.0) for p in range(3)]
    summary = {"bifurcations": [record("jump", 1.04, 1.05)], "attractor_switches": []}
    multistart.move_switches(summary, [_Line([0, 1, 2])], params, starts, attractor, tables, 0.1)
    assert summary["bifurcations"] == []
    (switch,) = summary["attractor_switches"]
    assert switch["coexisting_at"] == {"omega": 1.1, "attractor": 1, "motion": "P1"}
    # without the coexisting small orbit at 1.1 the jump is a bifurcation of start 0's branch
    attractor = np.zeros((3, 2), int)
    starts["x_n_max"][1, 1], starts["x_n_min"][1, 1] = 2.0, 0.0
    tables = [multistart.attractor_table(starts, p, attractor, 1.0) for p in range(3)]
    summary = {"bifurcations": [record("jump", 1.04, 1.05)], "attractor_switches": []}
    multistart.move_switches(summary, [_Line([0, 1, 2])], params, starts, attractor, tables, 0.1)
    assert [r["kind"] for r in summary["bifurcations"]] == ["jump"]


def test_grazing_is_never_moved():
    params = np.zeros((2, len(bt.PARAM_NAMES)))
    params[:, bt.PARAM_NAMES.index("omega")] = [1.0, 1.1]
    starts = {"motion": np.array([["P1", "P1"]] * 2), "x_n_min": np.ones((2, 2)), "x_n_max": 2 * np.ones((2, 2))}
    attractor = np.array([[0, 0], [0, 1]])
    tables = [multistart.attractor_table(starts, p, attractor, 1.0) for p in range(2)]
    summary = {"bifurcations": [record("grazing", 1.04, 1.05)], "attractor_switches": []}
    multistart.move_switches(summary, [_Line([0, 1])], params, starts, attractor, tables, 0.1)
    assert [r["kind"] for r in summary["bifurcations"]] == ["grazing"]


def test_multistable_intervals():
    w = np.array([0.3, 0.1, 0.2, 0.4, 0.5])
    several = np.array([True, False, True, False, True])
    assert multistart.multistable_intervals(w, several) == [[0.2, 0.3], [0.5, 0.5]]


def multistable_spec(omegas, seed: int) -> dict:
    import yaml

    spec = yaml.safe_load((ROOT / "studies" / "multistable.yaml").read_text())
    spec["sweep"] = {"omega": [float(w) for w in omegas]}
    spec["analysis"]["start_seed"] = seed
    return spec


def test_the_count_at_multistable_points_does_not_depend_on_the_seed():
    """studies/multistable.yaml's grid values at 0.575 (two P1 orbits) and
    1.325 and 1.4 (one chaotic set, which a single pass splits in two at
    seed 0): two seeds find the same attractors, none rare."""
    omegas = np.linspace(0.1, 2.5, 97)[[19, 49, 52]]
    counts, motions = [], []
    for seed in (0, 1):
        ds = bt.run_study(bt.load_study(multistable_spec(omegas, seed)))
        counts.append(ds.n_attractors.values.tolist())
        at = {round(p["omega"], 4): p["attractors"] for p in ds.attrs["summary"]["attractors"]}
        assert not any(a["rare"] for table in at.values() for a in table)
        motions.append([[a["motion"] for a in at.get(round(w, 4), [])] for w in omegas])
    assert counts[0] == counts[1] == [2, 1, 1]
    assert motions[0] == motions[1] and motions[0][0] == ["P1", "P1"]
