"""Tests of ``bevel-taichi calibrate`` (bevel_taichi.calibrate and commands/calibrate).

The score is tested on synthetic bifurcation lists; the search end to end on
the single-DOF gear pair of test_check.py: the grazing omega measured at
xi_p = 0.05 is the target, xi_p starts at 0.12 and the search must find it
again (a few generations of a tiny population: seconds).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import bevel_taichi as bt
from bevel_taichi.calibrate import ONSET_PENALTY, Population, score
from bevel_taichi.cli import main
from bevel_taichi.commands.calibrate import calibrate
from bevel_taichi.errors import InputError
from bevel_taichi.spec import CalibrationTarget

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

def test_population_reproduces_a_run(tmp_path):
    """Candidate evaluation locates the same points as run_study does."""
    study = bt.load_study(SDOF)
    bt.run_study(study, tmp_path)
    expected = json.loads((tmp_path / "summary.json").read_text())["bifurcations"]
    (records, points), (other, _) = Population(study, ["xi_p"]).evaluate(np.array([[0.05], [0.08]]))
    assert records == expected and len(points) == 16
    assert other != expected


def test_calibration_recovers_the_damping_of_a_known_grazing(tmp_path, capsys):
    bt.run_study(bt.load_study(SDOF), tmp_path / "truth")
    summary = json.loads((tmp_path / "truth" / "summary.json").read_text())
    graze = next(b["omega"] for b in summary["bifurcations"] if b["kind"] == "grazing")
    spec = {**SDOF, "model": {**SDOF["model"], "xi_p": 0.12},
            "calibrate": {"free": {"xi_p": [0.02, 0.2]}, "targets": [{"kind": "grazing", "omega": graze}],
                          "maxiter": 20, "popsize": 8}}
    path = tmp_path / "study.yaml"
    path.write_text(json.dumps(spec))
    assert main(["calibrate", str(path), "-o", str(tmp_path / "cal"), "--maxiter", "3", "--popsize", "4"]) == 0
    text = capsys.readouterr().out
    result = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    assert result["start"] == {"xi_p": 0.12} and result["start_score"] > 0.02
    assert result["targets"][0]["distance"] < 2e-3 and result["score"] == result["targets"][0]["distance"]
    assert abs(result["best"]["xi_p"] - 0.05) < 0.01
    assert result["evaluations"] == 20 and result["settings"]["maxiter"] == 3   # 5 per batch, 4 batches
    assert result["seconds"] > 0 and result["seconds_per_candidate"] == pytest.approx(result["seconds"] / 20)
    assert "grazing" in text and f"{graze:.5f}" in text
