"""Tests of ``bevel-taichi check`` (bevel_taichi.regression and commands/check).

The matching logic (:func:`compare`) is tested on synthetic lists; the
command end to end on a single-DOF gear pair (bending decoupled: a1 = a2 =
a3 = 0, constant stiffness) whose sweep over omega 0.4-0.7 has a grazing and
a jump near omega 0.532 and runs in a second or two.
"""

from __future__ import annotations

import json
import re
import shutil
import xml.etree.ElementTree as ET

import pytest

from bevel_taichi import outdir
from bevel_taichi.cli import main
from bevel_taichi.regression import CAPTURE, Expected, compare, exit_code, table
from bevel_taichi.spec import load_study

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

SDOF = """\
name: sdof
model: {{a1: 0.0, a2: 0.0, a3: 0.0, eps: 0.0, xi_p: {xi_p}, f_g: 0.1, e_m: 0.2}}
sweep: {{omega: {{start: 0.4, stop: 0.7, num: 16}}}}
integration: {{steps_per_period: 128, transient_periods: 200, record_periods: 32}}
analysis: {{refine_tol: 1.0e-4, floquet: false}}
report: {{auto_points: false}}
"""


def _study(folder, xi_p=0.05, expect: str = "", name="sdof.yaml"):
    path = folder / name
    path.write_text(SDOF.format(xi_p=xi_p) + expect)
    return path


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """The study at xi_p = 0.05, run once; its reference made by --update."""
    folder = tmp_path_factory.mktemp("check")
    study, ref, out = _study(folder), folder / "ref.json", folder / "out"
    assert main(["check", str(study), "--update", "--reference", str(ref), "-o", str(out)]) == 0
    return {"folder": folder, "study": study, "ref": ref, "out": out,
            "points": json.loads(ref.read_text())["points"]}


def _row(text: str, kind: str) -> str:
    """The table line of the first row of ``kind``."""
    return next(line for line in text.splitlines() if line.startswith(kind + " "))


# --- compare (pure) -----------------------------------------------------------

def _rec(kind, omega, **line):
    return {"kind": kind, "omega": omega, "omega_lo": omega, "omega_hi": omega, "direction": "up", **line}


def test_compare_takes_the_nearest_point_of_the_kind_on_the_line():
    measured = [_rec("grazing", 0.50, xi_p=0.08), _rec("grazing", 0.60, xi_p=0.08),
                _rec("grazing", 0.5005, xi_p=1.0), _rec("jump", 0.5008, xi_p=0.08)]
    rows = compare([Expected("grazing", 0.5009, 1e-3, {"xi_p": 0.08 + 1e-12})], measured)
    assert [(r.status, r.measured) for r in rows] == [("ok", 0.50), ("unexpected", 0.60), ("unexpected", 0.5005)]
    assert rows[0].difference == pytest.approx(-9e-4)


def test_compare_statuses_and_tolerances():
    measured = [_rec("grazing", 0.50), _rec("jump", 0.57), _rec("jump", 0.571), _rec("chaos_onset", 1.3)]
    expected = [Expected("grazing", 0.5004, 1e-3, {}), Expected("jump", 0.5673, 1e-3, {}),
                Expected("jump", 0.5673, 5e-3, {}), Expected("period_doubling", 0.87, 1e-3, {}),
                Expected("grazing", 0.5, 1e-3, {"direction": "down"})]
    rows = compare(expected, measured, kinds=["grazing", "jump", "chaos_onset"])
    assert [r.status for r in rows] == ["ok", "moved", "ok", "missing", "missing", "unexpected"]
    assert rows[-1].kind == "chaos_onset" and exit_code(rows) == 1
    assert exit_code(rows[:1]) == 0


def test_compare_pairs_only_within_the_capture_distance():
    """A doubling expected at 0.362 is not "moved" to one measured at 1.007:
    beyond CAPTURE tolerances it is missing and the measured one unexpected."""
    measured = [_rec("period_doubling", 1.007), _rec("period_doubling", 0.3625 + 9e-3)]
    rows = compare([Expected("period_doubling", 0.3625, 1e-3, {})], measured[:1])
    assert [(r.status, r.expected, r.measured) for r in rows] == [
        ("missing", 0.3625, None), ("unexpected", None, 1.007)]
    assert CAPTURE == 10.0
    rows = compare([Expected("period_doubling", 0.3625, 1e-3, {})], measured)
    assert [(r.status, r.measured) for r in rows] == [("moved", 0.3625 + 9e-3), ("unexpected", 1.007)]


def test_compare_pairs_one_to_one_nearest_first():
    """Two expected points near one measured point: the nearer takes it, the
    other is missing (not matched a second time); a second measured point
    within reach goes to the other expected point."""
    expected = [Expected("grazing", 0.500, 1e-3, {}), Expected("grazing", 0.502, 1e-3, {})]
    rows = compare(expected, [_rec("grazing", 0.5015)])
    assert [(r.status, r.measured) for r in rows] == [("missing", None), ("ok", 0.5015)]
    rows = compare(expected, [_rec("grazing", 0.5015), _rec("grazing", 0.5004)])
    assert [(r.status, r.measured) for r in rows] == [("ok", 0.5004), ("ok", 0.5015)]
    # the nearest pair first, even when the other expected point comes first in order
    rows = compare(expected, [_rec("grazing", 0.5019), _rec("grazing", 0.507)])
    assert [(r.status, r.measured) for r in rows] == [("moved", 0.507), ("ok", 0.5019)]


def test_compare_checks_only_the_expected_kinds_by_default():
    rows = compare([Expected("grazing", 0.5, 1e-3, {})], [_rec("grazing", 0.5), _rec("jump", 0.6)])
    assert [r.status for r in rows] == ["ok"]


def test_table_is_readable():
    rows = compare([Expected("jump", 0.5673, 1e-3, {"xi_p": 1.0})], [_rec("jump", 0.575, xi_p=1.0)])
    text = table(rows)
    assert text.splitlines()[0].split() == ["kind", "line", "expected", "measured", "difference",
                                            "tolerance", "status"]
    assert _row(text, "jump").split() == ["jump", "xi_p=1", "0.56730", "0.57500", "+7.70e-03", "1.0e-03", "MOVED"]
    assert text.splitlines()[-1].startswith("FAIL: 1 expected (0 ok, 1 moved, 0 missing), 0 unexpected")


def test_table_of_a_one_line_study_has_no_line_column():
    rows = compare([Expected("jump", 0.5673, 1e-3, {})], [_rec("jump", 0.5675)])
    text = table(rows)
    assert text.splitlines()[0].split() == ["kind", "expected", "measured", "difference", "tolerance", "status"]
    assert _row(text, "jump").split() == ["jump", "0.56730", "0.56750", "+2.00e-04", "1.0e-03", "ok"]
    assert "line" in table(rows, show_line=True).splitlines()[0]


# --- the command ----------------------------------------------------------------

def test_update_writes_the_measured_points(base):
    data = json.loads(base["ref"].read_text())
    assert data["study"] == "sdof" and data["tolerance"] == 1e-3 and len(data["spec_hash"]) == 64
    assert sorted(p["kind"] for p in base["points"]) == ["grazing", "jump"]
    assert all(p["omega"] == pytest.approx(0.532, abs=2e-3) for p in base["points"])


def test_check_passes_on_its_own_reference(base, capsys):
    out = base["folder"] / "again"
    assert main(["check", str(base["study"]), "--reference", str(base["ref"]), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "PASS: 2 expected (2 ok" in text and "MOVED" not in text
    record = json.loads((out / "check.json").read_text())
    assert record["passed"] is True and record["study"] == "sdof" and record["reference"] == str(base["ref"])
    assert record["spec_hash"] == json.loads((out / "summary.json").read_text())["spec_hash"]
    assert [(r["kind"], r["status"], r["line"]) for r in record["rows"]] == [
        (p["kind"], "ok", {}) for p in base["points"]]
    assert set(record["rows"][0]) == {"kind", "line", "expected", "measured", "difference", "tolerance", "status"}


def test_a_far_moved_point_is_missing_and_unexpected(base, capsys):
    """A larger mesh damping moves the grazing by ~0.03, beyond its capture
    distance (10 x 1e-3): the expected grazing is missing and the measured one
    unexpected, each on its own row."""
    study = _study(base["folder"], xi_p=0.08, name="damped.yaml")
    out = base["folder"] / "damped"
    assert main(["check", str(study), "--reference", str(base["ref"]), "-o", str(out)]) == 1
    text = capsys.readouterr().out
    expected = next(p["omega"] for p in base["points"] if p["kind"] == "grazing")
    rows = [line.split() for line in text.splitlines() if line.startswith("grazing ")]
    assert [r[-1] for r in rows] == ["MISSING", "UNEXPECTED"]
    assert rows[0][1:3] == [f"{expected:.5f}", "-"]
    assert abs(float(rows[1][2]) - expected) > 10 * 1e-3
    assert "was measured with another spec" in text
    record = json.loads((out / "check.json").read_text())
    assert record["passed"] is False
    statuses = [(r["kind"], r["status"]) for r in record["rows"]]
    assert ("grazing", "missing") in statuses and ("grazing", "unexpected") in statuses
    missing = next(r for r in record["rows"] if r["status"] == "missing")
    assert missing["expected"] == expected and missing["measured"] is None and missing["difference"] is None


def test_check_measures_an_edited_spec_into_the_same_out(base, tmp_path, capsys):
    """The run directory is the check's cache: after the study's model is
    edited, checking into the same OUT measures the new spec (no refusal, no
    advice to pass an option check does not have)."""
    out = tmp_path / "out"
    shutil.copytree(base["out"], out)
    study = tmp_path / "sdof.yaml"
    study.write_text(base["study"].read_text())
    assert json.loads((out / "summary.json").read_text())["spec_hash"] == load_study(study).hash
    study.write_text(base["study"].read_text().replace("xi_p: 0.05", "xi_p: 0.08"))
    new_hash = load_study(study).hash
    assert main(["check", str(study), "--reference", str(base["ref"]), "-o", str(out)]) == 1
    captured = capsys.readouterr()
    assert "--force" not in captured.out + captured.err and "Traceback" not in captured.err
    assert json.loads((out / "summary.json").read_text())["spec_hash"] == new_hash
    assert json.loads((out / "check.json").read_text())["spec_hash"] == new_hash
    assert "MISSING" in _row(captured.out, "grazing")


def test_update_keeps_the_points_of_unchecked_kinds(base, tmp_path, capsys):
    """--update rewrites the points of the checked kinds and leaves those of
    other kinds in the file as they were."""
    graze = next(p["omega"] for p in base["points"] if p["kind"] == "grazing")
    kept = [{"kind": "jump", "omega": 0.61, "tolerance": 0.002},
            {"kind": "period_doubling", "omega": 0.65, "direction": "up"}]
    ref = tmp_path / "ref.json"
    ref.write_text(json.dumps({"tolerance": 5e-4, "kinds": ["grazing"],
                               "points": [{"kind": "grazing", "omega": graze + 3e-4}] + kept}))
    args = ["check", str(base["study"]), "--reference", str(ref), "--results", str(base["out"])]
    assert main(args + ["--update"]) == 0
    data = json.loads(ref.read_text())
    assert data["tolerance"] == 5e-4 and data["kinds"] == ["grazing"]
    assert data["points"] == [{"kind": "grazing", "omega": graze}] + kept
    capsys.readouterr()
    assert main(args) == 1          # the kept jump and doubling are not measured: missing
    out = capsys.readouterr().out
    assert _row(out, "grazing").split()[-1] == "ok" and _row(out, "jump").split()[-1] == "MISSING"


def test_junit_counts_failures(base, tmp_path):
    graze, jump = (next(p["omega"] for p in base["points"] if p["kind"] == k) for k in ("grazing", "jump"))
    expect = (f"expect:\n  tolerance: 1.0e-3\n  points:\n    - {{kind: grazing, omega: {graze!r}}}\n"
              f"    - {{kind: jump, omega: {jump + 0.005!r}}}\n    - {{kind: period_doubling, omega: 0.6}}\n")
    study = _study(tmp_path, expect=expect)
    junit = tmp_path / "reports" / "check.xml"
    assert main(["check", str(study), "--results", str(base["out"]), "--junit", str(junit)]) == 1
    suite = ET.parse(junit).getroot()
    assert suite.tag == "testsuite" and suite.get("tests") == "3" and suite.get("failures") == "2"
    cases = suite.findall("testcase")
    failures = [c.find("failure") for c in cases]
    assert [f is None for f in failures] == [True, False, False]
    assert [f.get("type") for f in failures[1:]] == ["moved", "missing"]
    assert re.search(r"expected 0\.53\d*, measured 0\.53\d*, difference -5\.0+e-03 exceeds", failures[1].get("message"))


def test_unexpected_points_fail(base, tmp_path, capsys):
    graze = next(p["omega"] for p in base["points"] if p["kind"] == "grazing")
    expect = f"expect:\n  kinds: [grazing, jump]\n  points:\n    - {{kind: grazing, omega: {graze!r}}}\n"
    study = _study(tmp_path, expect=expect)
    junit = tmp_path / "check.xml"
    assert main(["check", str(study), "--results", str(base["out"]), "--junit", str(junit)]) == 1
    assert _row(capsys.readouterr().out, "jump").split()[-1] == "UNEXPECTED"
    suite = ET.parse(junit).getroot()
    assert (suite.get("tests"), suite.get("failures")) == ("2", "1")
    assert suite.findall("testcase")[1].get("name").startswith("unexpected jump at omega=0.53")


def test_results_reuse_needs_the_same_spec(base, tmp_path, capsys):
    assert main(["check", str(base["study"]), "--reference", str(base["ref"]), "--results", str(base["out"])]) == 0
    capsys.readouterr()
    other = _study(tmp_path, xi_p=0.06)
    assert main(["check", str(other), "--reference", str(base["ref"]), "--results", str(base["out"])]) == 2
    err = capsys.readouterr().err
    assert "belong to another spec" in err and "Traceback" not in err


@pytest.mark.parametrize("text, message", [
    ("{not json", "is not valid JSON"),
    ('["a list"]', "expected a JSON object"),
    ('{"tolerance": 0.001, "points": [{"kind": "grazing"}]}', "points.0.omega"),
    ('{"points": [{"kind": "grazing", "omega": 0.5, "xi_p": 1.0}]}', "'xi_p' is not another sweep axis"),
])
def test_bad_reference_is_invalid_input(base, tmp_path, capsys, text, message):
    ref = tmp_path / "bad.json"
    ref.write_text(text)
    assert main(["check", str(base["study"]), "--reference", str(ref), "--results", str(base["out"])]) == 2
    err = capsys.readouterr().err
    assert str(ref) in err and message in err and "Traceback" not in err


def test_nothing_to_check_and_update_without_reference(base, capsys):
    assert main(["check", str(base["study"]), "--results", str(base["out"])]) == 2
    assert "nothing to check" in capsys.readouterr().err
    assert main(["check", str(base["study"]), "--update", "--results", str(base["out"])]) == 2
    assert "--update needs --reference" in capsys.readouterr().err


def test_expect_block_line_keys_must_be_axes(base, tmp_path, capsys):
    study = _study(tmp_path, expect="expect:\n  points:\n    - {kind: grazing, omega: 0.53, b: 1.0}\n")
    assert main(["check", str(study), "--results", str(base["out"])]) == 2
    assert "expect.points.0.b: 'b' is not another sweep axis" in capsys.readouterr().err


def test_run_of_a_study_with_expectations_reports_them(base, tmp_path):
    """bevel-taichi run puts expected-vs-measured rows in summary.json, and the
    report shows them beside the located points."""
    g = next(p for p in base["points"] if p["kind"] == "grazing")
    expect = (f"expect:\n  tolerance: 1.0e-3\n  kinds: [grazing]\n  points:\n"
              f"    - {{kind: grazing, omega: {g['omega'] + 0.005:.6f}}}\n")
    study = _study(tmp_path, expect=expect)
    out = tmp_path / "out"
    assert main(["run", str(study), "-o", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    (row,) = summary["expect"]
    assert row["status"] == "moved" and row["difference"] == pytest.approx(-0.005, abs=2e-4)
    html = (out / "report.html").read_text()
    assert "Expected against measured" in html and "moved" in html


def test_a_junit_file_inside_the_results_is_the_tools_on_the_next_run(base, tmp_path, capsys):
    """The README's test command writes the JUnit XML into check's own results
    directory; running it twice must not find a file the tool did not write."""
    spec, out = base["study"], tmp_path / "out"
    for _ in range(2):
        rc = main(["check", str(spec), "--reference", str(base["ref"]), "-o", str(out),
                   "--junit", str(out / "junit.xml")])
        assert rc == 0, capsys.readouterr().err
    assert "junit.xml" in outdir.owned(out) and "check.json" in outdir.owned(out)
    assert outdir.foreign(out) == []


def test_a_difference_on_the_tolerance_prints_enough_digits_to_see_why():
    rows = compare([Expected("jump", 0.5673, 1e-3, {})], [_rec("jump", 0.5673 - 1.0004e-3)])
    text = table(rows)
    kind, expected, measured, difference, tolerance, status = _row(text, "jump").split()
    assert status == "MOVED"
    assert difference == "-1.0004e-03" and tolerance == "1.0000e-03"
    assert float(expected) - float(measured) == pytest.approx(1.0004e-3, abs=1e-9)
