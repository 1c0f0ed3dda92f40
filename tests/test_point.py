"""Single-point analysis (bevel-taichi point)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from bevel_taichi.cli import main

SPEC = {
    "name": "pt",
    "sweep": {"omega": [0.3, 0.9]},
    "integration": {"steps_per_period": 128, "transient_periods": 150, "record_periods": 32},
    "analysis": {"spectrum_periods": 60},
}


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "pt.yaml"
    path.write_text(yaml.safe_dump(SPEC))
    return path


def test_point_at_a_period_one_orbit(spec, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["point", str(spec), "--omega", "0.3", "-o", str(out)]) == 0
    s = json.loads((out / "point_omega0.3.json").read_text())
    assert s["motion"] == "P1" and s["period"] == 1
    assert len(s["exponents"]) == 14 and max(s["exponents"]) < 0 and s["kaplan_yorke"] == 0.0
    assert s["exponents"] == sorted(s["exponents"], reverse=True)
    assert s["lle"] == pytest.approx(s["exponents"][0], abs=5e-3)
    data = np.load(out / s["data"])
    assert {"t", "x_n", "v_n", "F", "states", "poincare_t", "poincare_x_n", "freq", "amplitude"} <= set(data)
    assert len(data["t"]) == 32 * 128 and data["states"].shape == (32 * 128, 14)
    np.testing.assert_allclose(np.diff(data["poincare_t"]), 2 * np.pi / 0.3)
    # a period-1 orbit: Poincaré samples coincide, spectrum only at integer harmonics of omega
    assert np.ptp(data["poincare_x_n"]) < 1e-6
    off = data["amplitude"][np.abs(data["freq"] - np.round(data["freq"])) > 1e-9]
    assert off.max() < 1e-4 * data["amplitude"].max()
    assert s["x_n_min"] <= s["x_n_rms"] <= s["x_n_max"]
    assert "P1" in capsys.readouterr().out


def test_point_set_overrides_a_parameter(spec, tmp_path):
    out = tmp_path / "out"
    assert main(["point", str(spec), "--omega", "0.3", "--set", "xi_p=0.5", "-o", str(out)]) == 0
    s = json.loads((out / "point_omega0.3_xi_p0.5.json").read_text())
    assert s["parameters"] == {"omega": 0.3, "xi_p": 0.5}


@pytest.mark.parametrize("args", [["--set", "xi_p"], ["--set", "xx=1"], ["--omega", "-1"]])
def test_point_bad_input_is_exit_2(spec, tmp_path, capsys, args):
    argv = ["point", str(spec), "-o", str(tmp_path / "o")] + (["--omega", "0.3"] if "--omega" not in args else []) + args
    assert main(argv) == 2
    assert "Traceback" not in capsys.readouterr().err
