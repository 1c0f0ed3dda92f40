"""Tests of ``bevel-taichi calibrate`` (bevel_taichi.calibrate and commands/calibrate).

The score is tested on synthetic bifurcation lists (sequences in order and
in kind, interval claims); the search end to end on the single-DOF gear
pair of test_check.py: the grazing omega measured at xi_p = 0.05 is the
target, xi_p starts at 0.12 and the search must find it again (a few
generations of a tiny population: seconds), and an interrupted search
resumes to the same result. Physical free fields are derived together;
continuation studies are calibrated as their runs measure them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import bevel_taichi as bt
from bevel_taichi import model
from bevel_taichi.calibration import CLAIM_PENALTY, ONSET_PENALTY, Population, check_spec, score
from bevel_taichi.calibration import screening, search
from bevel_taichi.calibration.population import governed
from bevel_taichi.cli import main
from bevel_taichi.workflows.calibrations import calibrate
from bevel_taichi.errors import InputError
from bevel_taichi.spec import CalibrationTarget

STUDIES_DIR = Path(__file__).resolve().parents[1] / "studies"

SDOF = {
    "name": "sdof",
    "model": {"a1": 0.0, "a2": 0.0, "a3": 0.0, "eps": 0.0, "xi_p": 0.05, "f_g": 0.1, "e_m": 0.2},
    "sweep": {"omega": {"start": 0.4, "stop": 0.7, "num": 16}},
    "integration": {"steps_per_period": 128, "transient_periods": 200, "record_periods": 32},
    "analysis": {"refine_tol": 1.0e-4, "floquet": False},
}


def _target(**kw):
    return CalibrationTarget(**kw)


def _rec(kind, omega, **line):
    return {"kind": kind, "omega": omega, "direction": "up", **line}


# --- the score (pure) -----------------------------------------------------------

def test_point_targets_score_the_nearest_point_on_their_line():
    records = [_rec("grazing", 0.50, xi_p=0.08), _rec("grazing", 0.70, xi_p=0.08),
               _rec("grazing", 0.51, xi_p=1.0), _rec("jump", 0.60, xi_p=0.08)]
    targets = [_target(kind="grazing", omega=0.52, xi_p=0.08),
               _target(kind="jump", omega=0.5673, weight=2.0, xi_p=0.08),
               _target(kind="period_doubling", omega=0.87, weight=0.5)]
    total, details = score(targets, records, [], missing_penalty=2.4)
    assert [d["distance"] for d in details] == pytest.approx([0.02, 0.0327, 2.4])
    assert [d["measured"]["omega"] for d in details] == [0.50, 0.60, None]
    assert total == pytest.approx(0.02 + 2 * 0.0327 + 0.5 * 2.4)
    assert details[0]["line"] == {"xi_p": 0.08}


def test_no_chaos_scores_the_chaotic_fraction_and_onsets():
    points = [{"omega": w, "motion": m, "xi_p": 1.0, "direction": "up"}
              for w, m in [(1.3, "CH"), (1.4, "CH"), (1.5, "P1"), (1.6, "P2"), (1.7, "CH")]]
    points += [{"omega": w, "motion": "CH", "xi_p": 0.08, "direction": "up"} for w in (1.4, 1.5)]
    records = [_rec("chaos_onset", 1.38, xi_p=1.0), _rec("chaos_onset", 1.45, xi_p=1.0),
               _rec("chaos_onset", 1.65, xi_p=1.0), _rec("chaos_onset", 1.45, xi_p=0.08)]
    target = _target(kind="no_chaos", omega_lo=1.35, omega_hi=1.6, xi_p=1.0)
    total, (detail,) = score([target], records, points, missing_penalty=2.4)
    assert detail["measured"] == {"chaos_fraction": pytest.approx(1 / 3), "chaos_onsets": 2}
    assert total == pytest.approx(1 / 3 + 2 * ONSET_PENALTY)
    clean = [dict(p, motion="P1") for p in points]
    assert score([target], [], clean, missing_penalty=2.4)[0] == 0.0


# --- validation -------------------------------------------------------------------

@pytest.mark.parametrize("block, message", [
    ({"free": {"omega": [0.1, 1.0]}, "targets": [{"kind": "grazing", "omega": 0.5}]}, "is a sweep axis"),
    ({"free": {"xi_p": [0.2, 0.1]}, "targets": [{"kind": "grazing", "omega": 0.5}]}, "low < high"),
    ({"free": {"xi_p": [0.02, 0.2]}, "targets": [{"kind": "grazing"}]}, "needs omega"),
    ({"free": {"xi_p": [0.02, 0.2]}, "targets": [{"kind": "no_chaos", "omega_lo": 0.6}]}, "omega_lo < omega_hi"),
    ({"free": {"xi_p": [0.02, 0.2]}, "targets": [{"kind": "no_chaos", "omega_lo": 1.0, "omega_hi": 2.0}]},
     "no grid omega lies in"),
    ({"free": {"xi_p": [0.02, 0.2]}, "targets": [{"kind": "grazing", "omega": 0.5, "b": 1.0}]},
     "'b' is not another sweep axis"),
])
def test_calibrate_blocks_that_do_not_fit_the_study_are_invalid(tmp_path, capsys, block, message):
    path = tmp_path / "study.yaml"
    path.write_text(json.dumps({**SDOF, "calibrate": block}))   # JSON is YAML
    assert main(["calibrate", str(path), "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_bad_overrides_and_missing_block_are_invalid_input(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(json.dumps(SDOF))
    with pytest.raises(InputError, match="no calibrate: block"):
        calibrate(path)
    path.write_text(json.dumps({**SDOF, "calibrate": {"free": {"xi_p": [0.02, 0.2]},
                                                      "targets": [{"kind": "grazing", "omega": 0.5}]}}))
    with pytest.raises(InputError, match="popsize"):
        calibrate(path, popsize=1)


# --- evaluation and search ----------------------------------------------------------

@pytest.mark.slow
def test_population_reproduces_a_run(tmp_path):
    """Candidate evaluation locates the same points as run_study does."""
    study = bt.load_study(SDOF)
    bt.run_study(study, tmp_path)
    expected = json.loads((tmp_path / "summary.json").read_text())["bifurcations"]
    (records, points), (other, _) = Population(study, ["xi_p"]).evaluate(np.array([[0.05], [0.08]]))
    assert records == expected and len(points) == 16
    assert other != expected


@pytest.mark.slow
def test_calibration_recovers_the_damping_of_a_known_grazing(tmp_path, capsys):
    bt.run_study(bt.load_study(SDOF), tmp_path / "truth")
    summary = json.loads((tmp_path / "truth" / "summary.json").read_text())
    graze = next(b["omega"] for b in summary["bifurcations"] if b["kind"] == "grazing")
    spec = {**SDOF, "model": {**SDOF["model"], "xi_p": 0.12},
            "calibrate": {"free": {"xi_p": [0.02, 0.2]}, "targets": [{"kind": "grazing", "omega": graze}],
                          "maxiter": 20, "popsize": 8}}
    path = tmp_path / "study.yaml"
    path.write_text(json.dumps(spec))
    assert main(["calibrate", str(path), "-o", str(tmp_path / "cal"), "--maxiter", "6", "--popsize", "5"]) == 0
    text = capsys.readouterr().out
    result = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    assert result["start"] == {"xi_p": 0.12} and result["start_score"] > 0.02
    assert result["targets"][0]["distance"] < 2e-3 and result["score"] == result["targets"][0]["distance"]
    assert abs(result["best"]["xi_p"] - 0.05) < 0.01
    assert result["evaluations"] == 35 and result["settings"]["maxiter"] == 6   # 5 per batch, 7 batches
    assert result["seconds"] > 0 and result["seconds_per_candidate"] == pytest.approx(result["seconds"] / 35)
    assert "grazing" in text and f"{graze:.5f}" in text


# --- sequences and interval claims (pure) --------------------------------------------

ARTICLE = [{"kind": "grazing", "omega": 0.5089, "from": "no_impact", "to": "single_sided"},
           {"kind": ["jump", "fold"], "omega": 0.5673},
           {"kind": "period_doubling", "omega": 0.8736, "from": "P1", "to": "P2"},
           {"kind": "chaos_onset", "omega": 1.3},
           {"kind": "inverse_period_doubling", "omega": 1.7195, "to": "P1", "last": True}]


def _sense(kind, omega, a, b):
    return {**_rec(kind, omega), "from": a, "to": b}


def test_a_sequence_matches_each_event_after_the_previous_one_in_kind_and_sense():
    records = [_sense("grazing", 0.30, "single_sided", "no_impact"),     # wrong sense: not the grazing
               _sense("period_doubling", 0.40, "P1", "P2"),              # before the grazing: does not count
               _sense("grazing", 0.51, "no_impact", "single_sided"),
               _sense("fold", 0.57, "P1", "P1"),
               _sense("period_doubling", 0.88, "P1", "P2"),
               _sense("chaos_onset", 1.31, "P4", "CH"),
               _sense("inverse_period_doubling", 1.60, "P2", "P1"),
               _sense("inverse_period_doubling", 1.72, "P2", "P1")]     # the last one counts
    total, (detail,) = score([_target(sequence=ARTICLE)], records, [], missing_penalty=2.4)
    got = [e["measured"]["omega"] for e in detail["measured"]["events"]]
    assert got == [0.51, 0.57, 0.88, 1.31, 1.72]
    assert total == pytest.approx(0.0011 + 0.0027 + 0.0064 + 0.01 + 0.0005)
    # the nearest doubling (0.40) would be closer to nothing here, but a doubling
    # before the grazing never stands for the one after it: drop the later one
    missing = [r for r in records if r["omega"] != 0.88]
    _, (detail,) = score([_target(sequence=ARTICLE)], missing, [], missing_penalty=2.4)
    events = detail["measured"]["events"]
    assert events[2]["measured"]["omega"] is None and events[2]["distance"] == 2.4
    assert events[3]["measured"]["omega"] == 1.31      # the next events still follow the jump


def test_events_out_of_order_are_missing_not_matched():
    records = [_sense("period_doubling", 0.87, "P1", "P2"), _sense("grazing", 0.90, "no_impact", "single_sided")]
    seq = _target(sequence=ARTICLE[:1] + ARTICLE[2:3])
    _, (detail,) = score([seq], records, [], missing_penalty=2.4)
    assert [e["measured"]["omega"] for e in detail["measured"]["events"]] == [0.90, None]


def _points(spec, **line):
    return [{"omega": w, "motion": m, "impact": i, "direction": "up", **line} for w, m, i in spec]


def test_motion_and_impact_claims_count_points_off_and_changes_inside():
    points = _points([(0.1, "P1", "no_impact"), (0.2, "P1", "no_impact"), (0.3, "P2", "single_sided"),
                      (0.4, "P1", "no_impact")])
    records = [_sense("period_doubling", 0.25, "P1", "P2"), _sense("grazing", 0.27, "no_impact", "single_sided"),
               _sense("grazing", 0.6, "single_sided", "no_impact")]
    motion = _target(kind="motion", motion="P1", omega_lo=0.1, omega_hi=0.4)
    impact = _target(kind="impact", impact="no_impact", omega_lo=0.1, omega_hi=0.4, weight=2.0)
    total, (m, i) = score([motion, impact], records, points, missing_penalty=2.4)
    assert m["measured"] == {"fraction_off": 0.25, "breaks": 1}          # the grazing is no motion change
    assert i["measured"] == {"fraction_off": 0.25, "breaks": 1}          # the 0.6 grazing lies outside
    assert total == pytest.approx(3 * (0.25 + CLAIM_PENALTY))
    clean = _points([(w, "P1", "no_impact") for w in (0.1, 0.2, 0.3, 0.4)])
    assert score([motion, impact], records[2:], clean, missing_penalty=2.4)[0] == 0.0


def test_present_claims_a_located_point_of_a_kind_inside_the_interval():
    target = _target(kind="present", event=["jump", "fold"], omega_lo=0.5, omega_hi=0.7, xi_p=1.0)
    recs = [_rec("fold", 0.62, xi_p=1.0), _rec("jump", 0.8, xi_p=1.0), _rec("jump", 0.6, xi_p=0.08)]
    assert score([target], recs, [], missing_penalty=2.4)[1][0]["measured"] == {"found": [0.62]}
    assert score([target], recs[1:], [], missing_penalty=2.4)[0] == 1.0


def test_shift_claims_compare_a_point_with_the_same_point_on_the_reference_line():
    unaffected = _target(kind="shift", event=["jump", "fold"], omega_lo=0.3, omega_hi=0.9, shift=[-0.01, 0.01],
                         xi_p=0.1, reference={"xi_p": 0.08})
    earlier = _target(kind="shift", event="inverse_period_doubling", to="P1", last=True, omega_lo=1.0,
                      omega_hi=2.5, shift=[-2.4, 0.0], xi_p=0.1, reference={"xi_p": 0.08})
    recs = [_rec("jump", 0.647, xi_p=0.08), _rec("fold", 0.655, xi_p=0.1),
            _rec("inverse_period_doubling", 1.70, to="P1", xi_p=0.08),
            _rec("inverse_period_doubling", 1.72, to="P1", xi_p=0.08),
            _rec("inverse_period_doubling", 1.69, to="P1", xi_p=0.1),
            _rec("inverse_period_doubling", 1.75, to="P2", xi_p=0.1)]
    total, details = score([unaffected, earlier], recs, [], missing_penalty=2.4)
    assert details[0]["measured"]["shift"] == pytest.approx(0.008) and details[0]["distance"] == 0.0
    assert details[1]["measured"] == pytest.approx({"omega": 1.69, "reference_omega": 1.72, "shift": -0.03})
    assert total == 0.0
    moved = [_rec("jump", 0.647, xi_p=0.08), _rec("jump", 0.67, xi_p=0.1)]
    assert score([unaffected], moved, [], missing_penalty=2.4)[0] == pytest.approx(0.013)
    assert score([unaffected], moved[:1], [], missing_penalty=2.4)[0] == 1.0        # none on the line
    later = [_rec("inverse_period_doubling", 1.70, to="P1", xi_p=0.08),
             _rec("inverse_period_doubling", 1.73, to="P1", xi_p=0.1)]
    assert score([earlier], later, [], missing_penalty=2.4)[0] == pytest.approx(0.03)


def test_amplitude_claims_score_the_largest_drop_against_the_reference_line():
    target = _target(kind="amplitude", omega_lo=0.1, omega_hi=1.0, reduction=0.3, xi_p=0.12,
                     reference={"xi_p": 0.1})
    amplitudes = {0.1: [(0.2, 1.0), (0.5, 2.0), (0.9, 1.0), (1.5, 9.0)],
                  0.12: [(0.2, 0.9), (0.5, 1.2), (0.9, 1.1), (1.5, 0.1)]}
    points = [{"omega": w, "motion": "P1", "impact": "no_impact", "amplitude": a, "xi_p": x}
              for x, rows in amplitudes.items() for w, a in rows]
    total, (detail,) = score([target], [], points, missing_penalty=2.4)
    m = detail["measured"]
    assert m["largest"] == pytest.approx(0.4) and m["at"] == 0.5          # 1.5 lies outside the interval
    assert m["peak"] == 1.2 and m["reference_peak"] == 2.0 and m["peak_drop"] == pytest.approx(0.4)
    assert total == pytest.approx(0.1)
    assert score([target], [], points[:4], missing_penalty=2.4)[0] == 1.0   # no line to compare


def test_a_finished_run_scores_its_switches_only_when_asked():
    import xarray as xr
    omega = np.array([0.5, 0.6, 0.7])
    ds = xr.Dataset({"motion": ("omega", np.array(["P1"] * 3)), "impact": ("omega", np.array(["no_impact"] * 3)),
                     "x_n_min": ("omega", np.zeros(3)), "x_n_max": ("omega", np.ones(3))}, coords={"omega": omega})
    summary = {"bifurcations": [], "attractor_switches": [{"kind": "jump", "omega": 0.58, "from": "P1", "to": "P1"}]}
    target = _target(kind="present", event=["jump", "fold"], omega_lo=0.5, omega_hi=0.7)
    assert bt.calibration.score_run([target], summary, ds)[0] == 1.0
    total, (detail,) = bt.calibration.score_run([target], summary, ds, switches=True)
    assert total == 0.0 and detail["measured"] == {"found": [0.58]}
    assert bt.calibration.run_points(ds)[1] == {"omega": 0.6, "motion": "P1", "impact": "no_impact",
                                                "amplitude": 1.0}


def test_switches_count_among_a_candidates_points_when_the_block_asks():
    """Started independently from the static state, the calibrated baseline
    lands on the large P1 orbit near 0.58: an attractor switch, which a
    calibration with ``switches: true`` scores as the jump."""
    import yaml
    spec = yaml.safe_load((STUDIES_DIR / "seed_baseline.yaml").read_text())
    spec.pop("calibrate")
    spec["sweep"] = {"omega": {"start": 0.56, "stop": 0.60, "num": 5}}
    spec["integration"].update(mode="independent", transient_periods=200, record_periods=32, steps_per_period=64)
    spec["integration"].pop("direction")
    study = bt.load_study(spec)
    plain, counted = (Population(study, ["eps"], switches=flag).evaluate([[0.283774]])[0][0] for flag in (0, 1))
    switches = [r for r in counted if r.get("switch")]
    assert [r["kind"] for r in switches] == ["jump"] and 0.57 < switches[0]["omega"] < 0.6
    assert not any(r.get("switch") for r in plain) and len(counted) == len(plain) + 1


@pytest.mark.parametrize("target, key, message", [
    ({"kind": "shift", "event": "jump", "omega_lo": 0.4, "omega_hi": 0.6, "shift": [0.01, -0.01],
      "reference": {"omega": 0.5}}, "calibrate.targets.0.shift", "low <= high"),
    ({"kind": "amplitude", "omega_lo": 0.4, "omega_hi": 0.6, "reference": {"xi_p": 0.1}},
     "calibrate.targets.0", "needs 'reduction'"),
    ({"kind": "present", "event": "jump", "omega_lo": 0.4, "omega_hi": 0.6, "reduction": 0.3},
     "calibrate.targets.0.reduction", "belongs to"),
    ({"sequence": [{"kind": "grazing", "omega": 0.6}, {"kind": "jump", "omega": 0.5}]},
     "calibrate.targets.0.sequence.1.omega", "increasing omega"),
    ({"kind": "motion", "omega_lo": 0.4, "omega_hi": 0.6}, "calibrate.targets.0", "needs 'motion'"),
    ({"kind": "grazing", "omega": 0.5, "impact": "no_impact"}, "calibrate.targets.0.impact", "belongs to"),
    ({"sequence": [{"kind": "grazing", "omega": 0.5}], "kind": "jump"}, "calibrate.targets.0.kind", "takes no kind"),
])
def test_bad_targets_name_file_line_and_key(tmp_path, capsys, target, key, message):
    import yaml
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({**SDOF, "calibrate": {"free": {"xi_p": [0.02, 0.2]}, "targets": [target]}},
                                   sort_keys=False))
    assert main(["calibrate", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if "targets" in text)
    assert f"{path}:" in err and f": {key}: " in err and message in err and "Traceback" not in err
    assert int(err.split(f"{path}:")[1].split(":")[0]) > line          # located inside the targets
    assert not (tmp_path / "out").exists()


def test_unknown_event_keys_and_free_names_are_refused(tmp_path, capsys):
    path = tmp_path / "study.yaml"
    path.write_text(json.dumps({**SDOF, "calibrate": {"free": {"m_1": [1, 2]},
                                                      "targets": [{"sequence": [{"kind": "graze", "omega": 1}]}]}}))
    assert main(["calibrate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "did you mean 'm1'" in err and "calibrate.targets.0.sequence.0.kind" in err


# --- physical free fields ---------------------------------------------------------

BEVEL = {"name": "bevel", "model": {"xi_p": 0.08}, "sweep": {"omega": [0.5, 0.6]},
         "integration": {"steps_per_period": 64, "transient_periods": 20, "record_periods": 8},
         "analysis": {"floquet": False, "lyapunov": False}}


def test_physical_fields_derive_the_model_parameters_together():
    study = bt.load_study(BEVEL)
    assert governed(study, ["m1"], {"m1": [1.0, 3.0]}) == ["k1x", "k1y", "k1z", "xi1x", "xi1y", "xi1z", "mu1"]
    assert "f_g" in governed(study, ["r1"], {"r1": [0.02, 0.05]})
    pop = Population(study, ["m1", "K_b1", "eps"])
    got = pop.model_values([3.0, 2.0e8, 0.3])
    expect = model.PhysicalData(m1=3.0, K_b1=2.0e8).dimensionless()
    for key in ("mu1", "k1x", "k1z", "xi1y"):
        assert got[key] == pytest.approx(expect[key], rel=1e-14)
    assert got["xi1x"] == pytest.approx(0.05 * np.sqrt(got["k1x"]), rel=1e-14) and got["eps"] == 0.3
    assert "mu2" not in got                                   # m2 is not free: the study's value stays
    rows = pop.rows(np.array([[3.0, 2.0e8, 0.3]]))
    assert rows[:, model.PARAM_INDEX["mu1"]] == pytest.approx([expect["mu1"]] * 2)


def test_a_model_override_of_a_derived_parameter_is_refused(tmp_path, capsys):
    path = tmp_path / "study.yaml"
    path.write_text(json.dumps({**BEVEL, "model": {"xi_p": 0.08, "k1x": 0.1},
                                "calibrate": {"free": {"K_b1": [1e8, 1e9]},
                                              "targets": [{"kind": "grazing", "omega": 0.55}]}}))
    assert main(["calibrate", str(path)]) == 2
    assert "model.k1x: 'k1x' is derived from the free physical field(s) K_b1" in capsys.readouterr().err


# --- continuation studies -----------------------------------------------------------

@pytest.mark.slow
def test_population_reproduces_a_continuation_run(tmp_path):
    spec = {**SDOF, "integration": {**SDOF["integration"], "mode": "continuation", "direction": "both"}}
    study = bt.load_study(spec)
    bt.run_study(study, tmp_path)
    expected = json.loads((tmp_path / "summary.json").read_text())["bifurcations"]
    (records, points), = Population(study, ["xi_p"]).evaluate(np.array([[0.05]]))
    assert records == expected and len(points) == 32
    assert {p["direction"] for p in points} == {"up", "down"}


# --- screening and a resumable search -----------------------------------------------

def test_screening_grid_is_geometric_over_wide_bounds():
    assert screening.axis(1e8, 1e9, 3) == pytest.approx([1e8, 10 ** 8.5, 1e9])
    assert screening.axis(0.1, 0.5, 3) == pytest.approx([0.1, 0.3, 0.5])


def _grazing_study(tmp_path, **block):
    bt.run_study(bt.load_study(SDOF), tmp_path / "truth")
    summary = json.loads((tmp_path / "truth" / "summary.json").read_text())
    graze = next(b["omega"] for b in summary["bifurcations"] if b["kind"] == "grazing")
    path = tmp_path / "study.yaml"
    path.write_text(json.dumps({**SDOF, "model": {**SDOF["model"], "xi_p": 0.12},
                                "calibrate": {"free": {"xi_p": [0.02, 0.2]},
                                              "targets": [{"kind": "grazing", "omega": graze}], **block}}))
    return path, graze


@pytest.mark.slow
def test_an_interrupted_search_resumes_to_the_same_result(tmp_path):
    path, _ = _grazing_study(tmp_path, maxiter=3, popsize=4, seed=3)
    main(["calibrate", str(path), "-o", str(tmp_path / "whole")])
    whole = json.loads((tmp_path / "whole" / "calibration.json").read_text())
    main(["calibrate", str(path), "-o", str(tmp_path / "cut"), "--maxiter", "1"])   # stopped after one
    state = json.loads((tmp_path / "cut" / search.STATE).read_text())
    assert state["generation"] == 1 and "maxiter" not in state["identity"]["calibrate"]
    main(["calibrate", str(path), "-o", str(tmp_path / "cut")])                      # goes on to 3
    resumed = json.loads((tmp_path / "cut" / "calibration.json").read_text())
    assert resumed["best"] == whole["best"] and resumed["score"] == whole["score"]
    assert resumed["evaluations"] == whole["evaluations"] == 16
    assert [h["best_score"] for h in resumed["history"]] == [h["best_score"] for h in whole["history"]]


@pytest.mark.slow
def test_screening_seeds_the_search(tmp_path, capsys):
    path, graze = _grazing_study(tmp_path, maxiter=1, popsize=3,
                                 screen={"levels": 5, "omega_num": 16, "transient_periods": 200,
                                         "record_periods": 32, "steps_per_period": 128, "keep": 2})
    assert main(["calibrate", str(path), "-o", str(tmp_path / "cal"), "--screen"]) == 0
    data = json.loads((tmp_path / "cal" / screening.SCREENING).read_text())
    assert len(data["candidates"]) == 5 and data["candidates"][0]["values"] == [pytest.approx(0.02 * 10 ** 0.5)]
    assert [c["score"] for c in data["candidates"]] == sorted(c["score"] for c in data["candidates"])
    assert "screened 5 of 5 candidates" in capsys.readouterr().out
    main(["calibrate", str(path), "-o", str(tmp_path / "cal")])
    state = json.loads((tmp_path / "cal" / search.STATE).read_text())
    assert state["population"][1] == data["candidates"][0]["values"]   # member 0 is the start, then seeds


# --- the shipped studies ---------------------------------------------------------------

STUDIES = sorted(STUDIES_DIR.glob("*.yaml"))


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_shipped_studies_load_and_their_calibrations_fit_them(path):
    study = bt.load_study(path)
    if study.calibrate is not None:
        check_spec(study, study.calibrate)
        assert any(t.form == "sequence" for t in study.calibrate.targets)


@pytest.mark.slow
def test_state_files_are_claimed_and_a_foreign_one_is_never_replaced(tmp_path, capsys):
    from bevel_taichi import outdir
    path, _ = _grazing_study(tmp_path, maxiter=1, popsize=2)
    assert main(["calibrate", str(path), "-o", str(tmp_path / "cal")]) == 0
    assert {search.STATE, "calibration.json"} <= outdir.owned(tmp_path / "cal")
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / search.STATE).write_text("my notes\n")
    assert main(["calibrate", str(path), "-o", str(mine)]) == 2
    assert "bevel-taichi did not write it" in capsys.readouterr().err
    assert (mine / search.STATE).read_text() == "my notes\n"
