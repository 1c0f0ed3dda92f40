"""Tests of the plain-text helpers shared by check and calibrate
(bevel_taichi.textable) and of calibrate's table built on them."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from bevel_taichi.calibration import table as calibration_table
from bevel_taichi.spec import CalibrateSpec
from bevel_taichi.textable import aligned, validation_problems


def test_aligned_pads_columns_rules_the_head_and_drops_columns():
    lines = aligned(("a", "long", "c"), [("xyz", "1", "2"), ("q", "22", "3")])
    assert lines == ["a    long  c", "---  ----  -", "xyz  1     2", "q    22    3"]
    assert aligned(("a", "long", "c"), [("xyz", "1", "2")], drop=("long",)) == ["a    c", "---  -", "xyz  2"]


def test_validation_problems_name_every_key_on_one_line():
    with pytest.raises(ValidationError) as info:
        CalibrateSpec.model_validate({"free": {"k1x": [0.1, 0.5]}, "targets": [], "maxiter": "many"})
    text = validation_problems(info.value)
    assert "\n" not in text and "maxiter:" in text


def _result(line: dict) -> dict:
    return {"score": 0.01, "start_score": 0.2, "best": {"k1x": 0.25}, "start": {"k1x": 0.3},
            "free": {"k1x": [0.05, 0.5]}, "evaluations": 40, "seconds": 8.0, "seconds_per_candidate": 0.2,
            "generations": 4,
            "targets": [{"kind": "grazing", "line": line, "omega": 0.5089, "measured": {"omega": 0.5101},
                         "distance": 0.0012, "weight": 1.0}]}


def test_calibration_table_has_a_line_column_only_when_a_target_names_a_line():
    one = calibration_table(_result({})).splitlines()
    assert one[2].split() == ["target", "wanted", "measured", "distance", "weight"]
    assert one[4].split() == ["grazing", "0.50890", "0.51010", "0.0012", "1"]
    two = calibration_table(_result({"xi_p": 0.08})).splitlines()
    assert two[2].split() == ["target", "line", "wanted", "measured", "distance", "weight"]
    assert two[4].split()[:2] == ["grazing", "xi_p=0.08"] and set(two[3]) == {"-", " "}
    assert two[-1] == "40 candidates in 8.0 s (0.20 s each), 4 generations"
