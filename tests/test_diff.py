"""``bevel-taichi diff``: spec changes, located points moved/added/removed,
motion changes per grid point (bevel_taichi.diff)."""

from __future__ import annotations

import textwrap
from html.parser import HTMLParser

import pytest

from bevel_taichi.cli import main
from bevel_taichi.diff import point_changes, spec_changes

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

STUDY = """\
name: diffed
model: {{xi_p: {xi_p}, b: 1.0, b_j: 1.0}}
sweep:
  omega: {{start: 0.4, stop: 1.4, num: 12}}
integration: {{steps_per_period: 32, transient_periods: 40, record_periods: 16}}
analysis: {{floquet: false, lyapunov: false, refine: false}}
"""


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two runs of one study, the second with more mesh damping."""
    folder = tmp_path_factory.mktemp("diff")
    outs = []
    for name, xi_p in (("a", 0.08), ("b", 0.5)):
        spec = folder / f"{name}.yaml"
        spec.write_text(textwrap.dedent(STUDY.format(xi_p=xi_p)))
        out = folder / name
        assert main(["run", str(spec), "-o", str(out), "--quiet", "--no-report"]) == 0
        outs.append(out)
    return outs


def test_a_run_against_itself_is_unchanged(runs, capsys):
    a, _ = runs
    assert main(["diff", str(a), str(a)]) == 0
    out = capsys.readouterr().out
    assert "spec: unchanged" in out and "motion per grid point: 0 changed" in out
    assert "moved" in out and " 0 moved, 0 removed, 0 added" in out


def test_an_edited_run_names_the_spec_change_and_the_points(runs, capsys, tmp_path):
    a, b = runs
    page = tmp_path / "diff.html"
    assert main(["diff", str(a), str(b), "--html", str(page)]) == 1
    out = capsys.readouterr().out
    assert "model.xi_p" in out and "0.08" in out and "0.5" in out
    assert "motion per grid point:" in out and "not compared" not in out

    class Parser(HTMLParser):
        def __init__(self):
            super().__init__()
            self.ids, self.text = set(), []

        def handle_starttag(self, tag, attrs):
            self.ids.update(v for k, v in attrs if k == "id")

        def handle_data(self, data):
            self.text.append(data)

    p = Parser()
    p.feed(page.read_text(encoding="utf-8"))
    assert {"spec", "points", "motion"} <= p.ids and "model.xi_p" in "".join(p.text)


def test_points_pair_by_kind_and_line_nearest_first():
    a = [{"kind": "grazing", "omega": 0.50}, {"kind": "jump", "omega": 0.90}, {"kind": "grazing", "omega": 1.2}]
    b = [{"kind": "grazing", "omega": 0.5004}, {"kind": "grazing", "omega": 0.505}, {"kind": "jump", "omega": 1.5}]
    rows = point_changes(a, b, [])
    assert [(r["kind"], r["status"]) for r in rows] == [
        ("grazing", "same"), ("jump", "removed"), ("grazing", "removed"), ("grazing", "added"), ("jump", "added")]
    lines = point_changes([{"kind": "grazing", "omega": 0.5, "xi_p": 0.08}],
                          [{"kind": "grazing", "omega": 0.5, "xi_p": 1.0}], ["xi_p"])
    assert [r["status"] for r in lines] == ["removed", "added"]


def test_spec_changes_list_only_what_differs():
    a = {"model": {"xi_p": 0.08}, "sweep": {"omega": [0.1, 0.2]}, "output": "x"}
    b = {"model": {"xi_p": 0.08, "b": 2.0}, "sweep": {"omega": [0.1, 0.3]}, "output": "y"}
    assert spec_changes(a, b) == [("model.b", "—", "2.0"), ("sweep.omega", "[0.1, 0.2]", "[0.1, 0.3]")]


def test_not_a_results_directory_is_invalid_input(tmp_path, capsys):
    assert main(["diff", str(tmp_path), str(tmp_path)]) == 2
    assert "not a results directory" in capsys.readouterr().err
