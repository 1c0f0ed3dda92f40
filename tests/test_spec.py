"""Tests of bevel_taichi.spec: loading, resolution, hashing and located errors."""

from __future__ import annotations

import json
import textwrap
from dataclasses import FrozenInstanceError, replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bevel_taichi import model
from bevel_taichi.errors import SpecError
from bevel_taichi.grid import Grid
from bevel_taichi.spec import Study, load_study

FULL = """\
name: seed_baseline
description: The article's sweep.
physical: {T_g: 300.0, K_b1: 5.0e8}
model: {xi_p: 0.08, b: 1.0}
sweep:
  omega: {start: 0.1, stop: 2.5, num: 800}
  eps: [0.5, 1.0, 1.2]
integration: {method: rk4, steps_per_period: 256, transient_periods: 400, record_periods: 64,
              mode: independent, initial_state: static}
record: [x_n]
arch: cpu
output: runs/seed_baseline
"""

MINIMAL = "name: t\nsweep:\n  omega: [1.0]\n"


def write(tmp_path, text, name="study.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def issues_of(source):
    with pytest.raises(SpecError) as info:
        load_study(source)
    return info.value.issues


def lines_of(source):
    """str(SpecError) split into its lines, for exact-prefix assertions."""
    with pytest.raises(SpecError) as info:
        load_study(source)
    return str(info.value).splitlines()


# --- valid specs --------------------------------------------------------------

def test_full_spec_resolves(tmp_path):
    path = write(tmp_path, FULL)
    study = load_study(path)
    assert isinstance(study, Study)
    assert study.name == "seed_baseline" and study.description == "The article's sweep."
    assert study.source == path.resolve()
    assert list(study.axes) == ["omega", "eps"]
    assert Grid.from_study(study).shape == (800, 3) and Grid.from_study(study).size == 2400
    assert all(a.dtype == np.float64 for a in study.axes.values())
    np.testing.assert_array_equal(study.axes["omega"], np.linspace(0.1, 2.5, 800))
    np.testing.assert_array_equal(study.axes["eps"], [0.5, 1.0, 1.2])
    assert set(study.base_parameters) == set(model.PARAM_NAMES)
    assert study.base_parameters == model.parameters(model.PhysicalData(), xi_p=0.08, b=1.0)
    assert study.record == ("x_n",) and study.arch == "cpu"
    assert study.integration.method == "rk4" and study.integration.initial_state == "static"
    assert study.integration.rtol == 1e-9 and study.integration.periods_per_launch is None
    assert study.output_dir == (tmp_path / "runs" / "seed_baseline").resolve()
    d = study.to_dict()
    json.dumps(d)
    assert d["sweep"]["omega"] == study.axes["omega"].tolist()
    assert d["integration"]["direction"] == "up" and d["physical"]["m1"] == 1.5
    assert load_study(d).hash == study.hash   # to_dict round-trips


def test_hash_tracks_results_not_output(tmp_path):
    first = load_study(write(tmp_path, FULL, "a.yaml")).hash
    assert load_study(write(tmp_path, FULL, "b.yaml")).hash == first
    assert len(first) == 64 and int(first, 16) >= 0
    other_model = FULL.replace("xi_p: 0.08", "xi_p: 0.09")
    assert load_study(write(tmp_path, other_model, "c.yaml")).hash != first
    other_output = FULL.replace("runs/seed_baseline", "elsewhere").replace("arch: cpu", "arch: auto")
    assert load_study(write(tmp_path, other_output, "d.yaml")).hash == first


def test_defaults_and_axes_are_read_only(tmp_path):
    study = load_study(write(tmp_path, MINIMAL))
    assert study.output_dir is None and study.record == ("x_n",)
    assert study.base_parameters == model.DEFAULTS
    integ = study.integration
    assert (integ.steps_per_period, integ.transient_periods, integ.record_periods) == (256, 400, 64)
    assert (integ.mode, integ.max_steps, integ.divergence_bound) == ("independent", 10_000_000, 1e6)
    with pytest.raises(ValueError):
        study.axes["omega"][0] = 2.0


def test_linspace_and_list_axes(tmp_path):
    study = load_study(write(tmp_path, """\
        name: t
        sweep:
          omega: {start: 0.5, stop: 1.5, num: 5}
          b: [0.0, 0.25, 2]
          eps: {start: 0.3, stop: 9, num: 1}
    """))
    np.testing.assert_array_equal(study.axes["omega"], [0.5, 0.75, 1.0, 1.25, 1.5])
    np.testing.assert_array_equal(study.axes["b"], [0.0, 0.25, 2.0])
    np.testing.assert_array_equal(study.axes["eps"], [0.3])
    assert Grid.from_study(study).shape == (5, 3, 1)


def test_physical_block_derives_base_parameters(tmp_path):
    base = load_study(write(tmp_path, MINIMAL, "a.yaml")).base_parameters
    doubled = load_study(write(tmp_path, "physical: {T_g: 600.0}\n" + MINIMAL, "b.yaml")).base_parameters
    assert doubled["f_g"] == pytest.approx(2 * base["f_g"])
    assert doubled["k1x"] == base["k1x"]


def test_model_override_beats_physical(tmp_path):
    study = load_study(write(tmp_path, "physical: {T_g: 600.0}\nmodel: {f_g: 0.5}\n" + MINIMAL))
    assert study.base_parameters["f_g"] == 0.5


def test_yaml_numeric_strings_accepted(tmp_path):
    study = load_study(write(tmp_path, MINIMAL + "integration: {rtol: 1e-9, atol: 1E-12}\nmodel: {eps: 5e-1}\n"))
    assert study.integration.rtol == 1e-9 and study.integration.atol == 1e-12
    assert study.base_parameters["eps"] == 0.5


def test_dict_source_and_name_hint(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    study = load_study({"sweep": {"omega": [1, 2]}, "output": "out"}, name_hint="hinted")
    assert study.name == "hinted" and study.source is None
    assert study.output_dir == (tmp_path / "out").resolve()
    assert load_study({"name": "x", "sweep": {"xi_p": [1]}}).axes["xi_p"].tolist() == [1.0]
    (issue,) = issues_of({"name": "x", "sweep": {"omega": [-1.0]}})
    assert str(issue) == "<dict>: sweep.omega.0: must be > 0 (got -1.0)"
    assert (issue.file, issue.line, issue.column) == ("<dict>", None, None)


# --- located errors -----------------------------------------------------------

def test_many_errors_reported_at_once_with_positions(tmp_path):
    path = write(tmp_path, """\
        name: bad name
        model: {xi_p: abc}
        sweep:
          omega: {start: 0.1, stop: 2.5, num: 0}
        integration:
          steps_per_period: 4
          method: rk5
        record: [x_n, x_m]
    """)
    assert lines_of(path) == [
        f"{path}:1:7: name: may only contain letters, digits, '_', '.' and '-' (got 'bad name')",
        f"{path}:2:15: model.xi_p: expected a number, got 'abc'",
        f"{path}:4:39: sweep.omega.num: must be >= 1 (got 0)",
        f"{path}:6:21: integration.steps_per_period: must be >= 8 (got 4)",
        f"{path}:7:11: integration.method: must be 'rk4' or 'rk45' (got 'rk5')",
        f"{path}:8:15: record.1: unknown quantity 'x_m'; did you mean 'x_n'?",
    ]


def test_unknown_key_did_you_mean(tmp_path):
    path = write(tmp_path, MINIMAL + "integraton: {}\nphysical: {T_gg: 1.0}\n")
    assert lines_of(path) == [
        f"{path}:4:1: integraton: unknown key 'integraton'; did you mean 'integration'?",
        f"{path}:5:12: physical.T_gg: unknown key 'T_gg'; did you mean 'T_g'?",
    ]


def test_unknown_parameter_in_model_and_sweep(tmp_path):
    path = write(tmp_path, "name: t\nmodel:\n  xi_pp: 1.0\nsweep:\n  omegaa: [1.0]\n")
    assert lines_of(path) == [
        f"{path}:3:3: model.xi_pp: unknown parameter 'xi_pp'; did you mean 'xi_p'?",
        f"{path}:5:3: sweep.omegaa: unknown parameter 'omegaa'; did you mean 'omega'?",
    ]


def test_negative_omega_at_its_list_element(tmp_path):
    path = write(tmp_path, "name: t\nsweep:\n  omega:\n    - 0.5\n    - -0.5\n  b: {start: 1, stop: -1, num: 3}\n")
    assert lines_of(path) == [
        f"{path}:5:7: sweep.omega.1: must be > 0 (got -0.5)",
        f"{path}:6:23: sweep.b.stop: must be >= 0 (got -1.0)",
    ]


def test_non_finite_values_rejected(tmp_path):
    path = write(tmp_path, "name: t\nmodel: {eps: .nan}\nsweep:\n  omega: [1.0, .inf]\n")
    assert lines_of(path) == [
        f"{path}:2:14: model.eps: must be a finite number (got nan)",
        f"{path}:4:16: sweep.omega.1: must be a finite number (got inf)",
    ]


def test_booleans_are_not_numbers(tmp_path):
    path = write(tmp_path, MINIMAL + "model: {b: yes}\nintegration: {record_periods: off}\n")
    assert [i.message for i in issues_of(path)] == ["expected a number, got true",
                                                     "expected a number, got false"]


def test_empty_sweep(tmp_path):
    (issue,) = issues_of(write(tmp_path, "name: t\nsweep: {}\n"))
    assert (issue.path, issue.line, issue.column) == ("sweep", 2, 8)
    assert "at least one axis" in issue.message
    (issue,) = issues_of(write(tmp_path, "name: t\n"))
    assert (issue.path, issue.message, issue.line) == ("sweep", "missing required key 'sweep'", 1)


def test_sweep_axis_wins_over_model_value(tmp_path):
    # the issue's own example gives xi_p both a model value and an axis: the axis is what runs
    path = write(tmp_path, "name: t\nmodel: {xi_p: 1.0}\nsweep:\n  omega: [1.0]\n  xi_p: [0.1, 0.2]\n")
    study = load_study(path)
    assert list(study.axes["xi_p"]) == [0.1, 0.2]


def test_continuation_needs_omega_axis(tmp_path):
    path = write(tmp_path, "name: t\nsweep: {b: [1.0]}\nintegration:\n  mode: continuation\n")
    assert lines_of(path) == [f"{path}:4:9: integration.mode: continuation mode needs 'omega' as a sweep axis"]
    study = load_study(write(tmp_path, MINIMAL + "integration: {mode: continuation, direction: both}\n", "ok.yaml"))
    assert study.integration.direction == "both"


def test_initial_state(tmp_path):
    path = write(tmp_path, MINIMAL + "integration:\n  initial_state: [0, 1, 2]\n")
    assert lines_of(path) == [f"{path}:5:18: integration.initial_state: must have exactly 14 values, "
                              "one per state variable (got 3)"]
    state = list(range(14))
    study = load_study(write(tmp_path, MINIMAL + f"integration: {{initial_state: {state}}}\n", "ok.yaml"))
    assert study.integration.initial_state == [float(x) for x in state]
    (issue,) = issues_of(write(tmp_path, MINIMAL + "integration: {initial_state: 3}\n", "bad.yaml"))
    assert issue.message == "expected 'zeros', 'static' or a list of 14 numbers, got 3"


def test_malformed_yaml(tmp_path):
    path = write(tmp_path, "name: t\nsweep:\n  omega: [1.0, 2.0\n")
    (issue,) = issues_of(path)
    assert issue.path == "" and issue.line == 4 and issue.message.startswith("invalid YAML: ")


def test_duplicate_keys(tmp_path):
    path = write(tmp_path, "name: t\nsweep:\n  omega: [1.0]\n  omega: [2.0]\nname: u\n")
    assert lines_of(path) == [
        f"{path}:4:3: sweep.omega: duplicate key 'omega' (first given on line 3)",
        f"{path}:5:1: name: duplicate key 'name' (first given on line 1)",
    ]


def test_missing_file_and_non_mapping_top_level(tmp_path):
    missing = tmp_path / "nope.yaml"
    (issue,) = issues_of(missing)
    assert (issue.path, issue.file, issue.line) == ("", str(missing), None)
    assert issue.message.startswith("cannot read the spec file")
    (issue,) = issues_of(write(tmp_path, "- 1\n- 2\n"))
    assert (issue.path, issue.line, issue.column) == ("", 1, 1) and "top level" in issue.message
    (issue,) = issues_of(write(tmp_path, "", "empty.yaml"))
    assert "empty" in issue.message


def test_study_is_frozen(tmp_path):
    study = load_study(write(tmp_path, MINIMAL))
    with pytest.raises(FrozenInstanceError):
        study.output_dir = None
    assert replace(study, output_dir=tmp_path).hash == study.hash


# --- property: only SpecError, always located ---------------------------------

_KEYS = st.sampled_from(["name", "sweep", "model", "physical", "integration", "record", "omega", "b",
                         "start", "stop", "num", "mode", "initial_state", "T_g", "xi_pp"]) | st.text(max_size=4)
_SCALARS = (st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=6)
            | st.sampled_from(["t", "continuation", "x_n", "rk45", "static"]))
_DATA = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_KEYS, inner, max_size=5),
                     max_leaves=25)
_YAML = st.text(max_size=80) | st.lists(st.sampled_from([
    "name: t\n", "sweep:\n", "  omega: [1, 2]\n", "  b: {start: 0, stop: -1, num: 2}\n", "model: {b: -1}\n",
    "integration: {mode: continuation}\n", "{", "[", "]", ": ", "- ", "&a x\n", "*a\n", "!!int x\n",
    "record: [x_n, x_n]\n", "  - .nan\n", "name: t\n", "\t", "'", "? ", "<<: *a\n", "physical: {m1: 1e-300}\n",
]), max_size=10).map("".join)


def _check(issues, need_line):
    assert issues
    for issue in issues:
        assert issue.message
        if need_line and issue.path:
            assert issue.line is not None and issue.column is not None


@settings(max_examples=100, deadline=None)
@given(st.dictionaries(_KEYS, _DATA, max_size=6) | _DATA.filter(lambda v: not isinstance(v, str)))
def test_any_data_raises_only_spec_error(data):
    try:
        load_study(data)
    except SpecError as exc:
        _check(exc.issues, need_line=False)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=_YAML)
def test_any_yaml_raises_only_spec_error(tmp_path, text):
    path = tmp_path / "fuzz.yaml"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        load_study(path)
    except SpecError as exc:
        _check(exc.issues, need_line=True)


def test_analysis_block_defaults_and_errors(tmp_path):
    study = load_study(write(tmp_path, MINIMAL))
    assert study.analysis.lyapunov and study.analysis.max_period == 32 and study.analysis.spectrum_at == []
    path = write(tmp_path, MINIMAL + "analysis:\n  refine_tol: -1\n  spectrum_at: [{omega: 1.3, xi_q: 0.1}]\n"
                 "  max_perod: 4\n")
    messages = [str(i) for i in issues_of(path)]
    assert any("analysis.refine_tol: must be > 0" in m for m in messages)
    assert any("analysis.spectrum_at.0" in m and "did you mean 'xi_p'" in m for m in messages)
    assert any("analysis.max_perod" in m and "did you mean 'max_period'" in m for m in messages)
