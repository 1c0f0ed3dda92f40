"""The report's sections of this run's dense windows: the representative
points' side table (report/points.py), the spectrum map (report/spectrum.py)
and the impact statistics (report/impacts.py), on a run of a small study and
on rows written by hand."""

from __future__ import annotations

import re
from html.parser import HTMLParser

import numpy as np
import pytest

import bevel_taichi as bt
from bevel_taichi import store
from bevel_taichi.report import points as point_tables
from bevel_taichi.report import render_report

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them


class Rows(HTMLParser):
    """Section ids, and the cells of every row of the table with class 'points'."""

    def __init__(self, html: str):
        super().__init__()
        self.ids, self.rows, self._in, self._cell = set(), [], False, None
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "table" and attrs.get("class") == "points":
            self._in = True
        elif self._in and tag == "tr":
            self.rows.append([])
        elif self._in and tag == "td":
            self._cell = []

    def handle_endtag(self, tag):
        if tag == "table":
            self._in = False
        elif self._in and tag == "td" and self._cell is not None:
            self.rows[-1].append(re.sub(r"\s+", " ", "".join(self._cell)).strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    out = tmp_path_factory.mktemp("points_report")
    spec = {"name": "points_report", "sweep": {"omega": list(np.linspace(0.55, 1.0, 10))},
            "integration": {"steps_per_period": 64, "transient_periods": 80, "record_periods": 16},
            "analysis": {"spectrum_periods": 10, "refine": False}}
    bt.run_study(bt.load_study(spec), out)
    return out


def test_side_table_has_one_row_per_representative_point(rendered):
    _, summary = store.read(rendered)
    page = Rows((rendered / "report.html").read_text(encoding="utf-8"))
    assert {"representative", "spectrum-map", "impacts", "points"} <= page.ids
    body = [r for r in page.rows if r]
    assert len(body) == len(summary["points"]) > 0
    for cells, p in zip(body, summary["points"]):
        assert cells[1].startswith(p["regime"]) and cells[2] == p["motion"]
        assert "±" in cells[3]
        assert ("μ:" in cells[-1]) == (p["floquet"] is not None)
        assert "λ:" in cells[-1]


def test_spectrum_map_and_impact_figures_are_written(rendered):
    names = {f.name for f in (rendered / "figures").iterdir()}
    assert {"spectrum_map.png", "impacts.svg"} <= names      # a colour map as PNG, a line plot as SVG


def test_row_formats_multipliers_and_exponents():
    entry = {"omega": 1.2, "regime": "P2", "chosen": "auto", "motion": "P2", "lle": -0.01, "lle_se": 0.002,
             "exponents": [-0.01] * 14, "kaplan_yorke": 0.0, "floquet": [[-1.25, 0.0], [0.3, 0.4], [0.3, -0.4]],
             "impacts_front": 1.0, "impacts_back": 0.5, "back_contact_fraction": 0.05,
             "impact_velocity_max": 0.4, "impact_velocity_mean": 0.3}
    row = point_tables.row(entry)
    assert row["floquet"]["abs_max"] == pytest.approx(1.25) and not row["floquet"]["stable"]
    assert row["floquet"]["text"] == ["−1.25", "0.3 + 0.4i", "0.3 − 0.4i"]
    assert row["exponents_sum"] == pytest.approx(-0.14)
    assert row["title"] == "ω = 1.2"
    assert point_tables.row({**entry, "floquet": None})["floquet"] is None


def test_no_table_without_representative_points(rendered):
    ds, summary = store.read(rendered)
    assert point_tables.section({k: v for k, v in summary.items() if k != "points"}, None) is None
    # entries of `bevel-taichi point` (no regime) are figures only
    assert point_tables.section({"points": [{"omega": 1.0, "data": "x.npz"}]}, None) is None


def test_report_renders_again_from_the_stored_results(rendered):
    before = (rendered / "figures" / "spectrum_map.png").read_bytes()
    render_report(rendered)
    assert (rendered / "figures" / "spectrum_map.png").read_bytes() == before
