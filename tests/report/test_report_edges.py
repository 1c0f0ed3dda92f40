"""The report's long tables, its check section, its spectra windows and the
placement of the mark numbers on the diagrams.

Two tiny runs (a 1-D omega sweep and an omega x xi_p grid) are re-rendered
with hand-written summary entries and check.json files; the pages are parsed
with html.parser.
"""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

import bevel_taichi as bt
from bevel_taichi import store
from bevel_taichi.report import diagram, figures, render_report
from bevel_taichi.report.tables import MAX_LOCATED_SHOWN

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

INTEGRATION = {"method": "rk4", "steps_per_period": 32, "transient_periods": 6, "record_periods": 8}
OMEGA = {"start": 0.3, "stop": 2.2, "num": 20}


class Tables(HTMLParser):
    """Per table (by class): header cells and body rows; each table knows
    whether it sits inside a <details>; ids and the plain text."""

    def __init__(self, html: str):
        super().__init__()
        self.tables, self.ids, self.summaries, self.text = [], set(), [], []
        self._details, self._cell, self._in_summary = 0, None, False
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if attrs.get("id"):
            self.ids.add(attrs["id"])
        if tag == "details":
            self._details += 1
        elif tag == "summary":
            self._in_summary = True
            self.summaries.append("")
        elif tag == "table":
            self.tables.append({"class": attrs.get("class"), "folded": self._details > 0, "head": [], "rows": []})
        elif tag == "tr" and self.tables:
            self.tables[-1]["rows"].append({"class": attrs.get("class"), "cells": []})
        elif tag in ("td", "th") and self.tables:
            self._cell = {"tag": tag, "class": attrs.get("class"), "text": ""}
            self.tables[-1]["rows"][-1]["cells"].append(self._cell)

    def handle_endtag(self, tag):
        if tag == "details":
            self._details -= 1
        elif tag == "summary":
            self._in_summary = False
        elif tag in ("td", "th"):
            self._cell = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cell is not None:
            self._cell["text"] += data
        if self._in_summary:
            self.summaries[-1] += data

    def of(self, cls: str) -> list[dict]:
        return [t for t in self.tables if t["class"] == cls]

    @property
    def plain(self) -> str:
        return " ".join(" ".join(self.text).split())


def header(table: dict) -> list[str]:
    return [" ".join(c["text"].split()) for c in table["rows"][0]["cells"]]


def body(table: dict) -> list[dict]:
    """Data rows: those with td cells."""
    return [r for r in table["rows"] if any(c["tag"] == "td" for c in r["cells"])]


def make_run(out: Path, sweep: dict) -> Path:
    """A run without representative points: no test here reads them, and
    their figures are most of a render's time."""
    spec = {"name": "edges", "sweep": sweep, "integration": INTEGRATION, "record": ["x_n"],
            "report": {"auto_points": False}}
    bt.run_study(bt.load_study(spec), out)
    return out


@pytest.fixture(scope="module")
def one_d(tmp_path_factory) -> Path:
    return make_run(tmp_path_factory.mktemp("one_d"), {"omega": OMEGA})


@pytest.fixture(scope="module")
def two_d(tmp_path_factory) -> Path:
    return make_run(tmp_path_factory.mktemp("two_d"), {"omega": OMEGA, "xi_p": [0.08, 1.0]})


def rerender(out: Path, check: dict | str | None = None, **summary_entries) -> Tables:
    """Render ``out`` with ``summary_entries`` replacing the summary's own and
    ``check`` written as OUT/check.json (None: no check.json)."""
    ds, summary = store.read(out)
    store.write(out, ds, {**summary, **summary_entries})
    path = out / "check.json"
    path.unlink(missing_ok=True)
    if check is not None:
        path.write_text(check if isinstance(check, str) else json.dumps(check))
    render_report(out)
    return Tables((out / "report.html").read_text(encoding="utf-8"))


def marks(n: int, **line) -> list[dict]:
    return [{"kind": "jump", "omega": w, "omega_lo": w - 1e-3, "omega_hi": w + 1e-3, "from": "P1", "to": "P2",
             **line} for w in np.linspace(0.4, 2.0, n)]


# --- the located-points table -----------------------------------------------------

@pytest.mark.parametrize("n", [MAX_LOCATED_SHOWN + 170, MAX_LOCATED_SHOWN + 1])
def test_long_located_table_folds_after_the_first_rows(one_d, n):
    p = rerender(one_d, bifurcations=marks(n))
    shown, folded = [t for t in p.of("located") if not t["folded"]], [t for t in p.of("located") if t["folded"]]
    assert len(shown) == 1 and len(folded) == 1
    assert [r["cells"][0]["text"] for r in body(shown[0])] == [str(i) for i in range(1, MAX_LOCATED_SHOWN + 1)]
    assert [int(r["cells"][0]["text"]) for r in body(folded[0])] == list(range(MAX_LOCATED_SHOWN + 1, n + 1))
    assert f"show {n - MAX_LOCATED_SHOWN} more" in [" ".join(s.split()) for s in p.summaries]
    assert "located-more" in p.ids


@pytest.mark.parametrize("n", [MAX_LOCATED_SHOWN, 3])
def test_short_located_table_does_not_fold(one_d, n):
    p = rerender(one_d, bifurcations=marks(n))
    tables = p.of("located")
    assert len(tables) == 1 and not tables[0]["folded"] and len(body(tables[0])) == n
    assert "located-more" not in p.ids and not any("more" in s for s in p.summaries)


def test_a_line_cut_by_the_fold_names_its_line_again(two_d):
    p = rerender(two_d, bifurcations=marks(15, xi_p=0.08) + marks(15, xi_p=1.0))
    shown, folded = p.of("located")
    groups = [[" ".join(c["text"].split()) for c in r["cells"]] for r in folded["rows"] if r["class"] == "group"]
    assert groups == [["ξₚ = 1 (10)"]]
    assert [" ".join(c["text"].split()) for r in shown["rows"] if r["class"] == "group" for c in r["cells"]] \
        == ["ξₚ = 0.08 (15)", "ξₚ = 1 (5)"]


# --- line column, check section -----------------------------------------------------

EXPECT = [{"kind": "jump", "omega_expected": 0.85, "omega_measured": 0.851, "difference": 0.001,
           "tolerance": 0.002, "status": "ok"}]


def check_json(spec_hash: str, line: dict, passed: bool = False) -> dict:
    return {"study": "edges", "spec_hash": spec_hash, "reference": "ref/edges.json", "passed": passed, "rows": [
        {"kind": "grazing", "line": line, "expected": 0.5089, "measured": 0.5426, "difference": 0.0337,
         "tolerance": 0.001, "status": "moved"},
        {"kind": "jump", "line": line, "expected": 0.85, "measured": 0.8504, "difference": 0.0004,
         "tolerance": 0.001, "status": "ok"},
        {"kind": "period_doubling", "line": line, "expected": 1.1, "measured": None, "difference": None,
         "tolerance": 0.001, "status": "missing"}]}


def test_line_column_is_left_out_for_a_one_d_study(one_d):
    ds, _ = store.read(one_d)
    p = rerender(one_d, check=check_json(ds.attrs["spec_hash"], {}), expect=EXPECT)
    for cls in ("expect", "check"):
        (table,) = p.of(cls)
        assert "line" not in header(table) and header(table)[0] == "kind"


def test_line_column_names_the_line_of_a_two_d_study(two_d):
    ds, _ = store.read(two_d)
    p = rerender(two_d, check=check_json(ds.attrs["spec_hash"], {"xi_p": 1.0}),
                 expect=[{**EXPECT[0], "xi_p": 0.08}])
    (expect,), (check,) = p.of("expect"), p.of("check")
    assert header(expect)[1] == "line" and header(check)[1] == "line"
    assert body(expect)[0]["cells"][1]["text"] == "ξₚ = 0.08"
    assert {r["cells"][1]["text"] for r in body(check)} == {"ξₚ = 1"}


def test_check_section_renders_check_json(two_d):
    ds, _ = store.read(two_d)
    p = rerender(two_d, check=check_json(ds.attrs["spec_hash"], {"xi_p": 1.0}))
    assert "check" in p.ids
    text = p.plain
    assert "Regression check FAIL" in text and "ref/edges.json" in text
    assert "another spec" not in text
    (table,) = p.of("check")
    assert header(table) == ["kind", "line", "expected ω", "measured ω", "difference", "tolerance", "status"]
    rows = body(table)
    assert [r["cells"][-1]["text"] for r in rows] == ["moved", "ok", "missing"]
    assert [r["class"] for r in rows] == ["flag", None, "flag"]            # failing rows highlighted
    assert [r["cells"][-1]["class"] for r in rows] == ["status fail", "status pass", "status fail"]
    assert [c["text"] for c in rows[0]["cells"][2:6]] == ["0.5089", "0.5426", "+3.37e-02", "1.0e-03"]
    assert rows[2]["cells"][3]["text"] == "—" and rows[2]["cells"][4]["text"] == "—"    # not measured


def test_a_difference_on_the_tolerance_shows_the_digits_that_moved_it(one_d):
    ds, _ = store.read(one_d)
    checked = check_json(ds.attrs["spec_hash"], {})
    checked["rows"] = [{**checked["rows"][0], "measured": 0.5078999960, "difference": -1.000004e-3}]
    (table,) = rerender(one_d, check=checked).of("check")
    (row,) = body(table)
    assert [c["text"] for c in row["cells"][3:5]] == ["-1.000004e-03", "1.000000e-03"], row


def test_check_section_passes_and_flags_a_stale_check(one_d):
    p = rerender(one_d, check={**check_json("0" * 64, {}, passed=True), "reference": None})
    text = p.plain
    assert "Regression check PASS" in text and "the spec's expect: block" in text
    assert "another spec than these results" in text


def test_unreadable_check_json_is_named_not_fatal(one_d):
    p = rerender(one_d, check="{not json")
    assert "check.json could not be read" in p.plain and "bevel-taichi check again" in p.plain


def test_no_check_section_without_check_json(one_d):
    p = rerender(one_d)
    assert "check" not in p.ids and not p.of("check")


# --- spectra: two windows ----------------------------------------------------------

def spectrum(lam1: float) -> list[float]:
    return [lam1] + list(np.linspace(-0.01, -0.3, 13))


SPECTRA = [
    {"omega": 1.3, "exponents": spectrum(-0.0018), "kaplan_yorke": 0.0, "motion": "CH", "lle": 0.004},
    {"omega": 1.4, "exponents": spectrum(0.0057), "kaplan_yorke": 1.02, "motion": "QP", "lle": 0.0004},
    {"omega": 1.5, "exponents": spectrum(-0.012), "kaplan_yorke": 0.0, "motion": "P1", "lle": -0.011},
    {"omega": 1.6, "exponents": spectrum(0.03), "kaplan_yorke": 2.5, "motion": "CH", "lle": 0.028},
]


def test_spectra_table_shows_both_windows_and_flags_disagreements(one_d):
    p = rerender(one_d, spectra=SPECTRA)
    (table,) = p.of("spectra")
    head = header(table)
    assert "λ₁, recorded window (8 periods)" in head and "λ₁, spectrum (200 periods)" in head
    rows = body(table)
    assert [r["class"] for r in rows] == ["flag", "flag", None, None]
    lam = head.index("λ₁, spectrum (200 periods)")
    window = head.index("λ₁, recorded window (8 periods)")
    assert [r["cells"][lam]["text"] for r in rows] == ["−0.0018", "0.0057", "−0.012", "0.03"]
    assert [r["cells"][window]["text"] for r in rows] == ["0.004", "0.0004", "−0.011", "0.028"]
    assert "spectra-disagree" in p.ids
    assert "estimated over different windows" in p.plain


def test_spectra_without_disagreement_or_window_lle(one_d):
    p = rerender(one_d, spectra=[{k: v for k, v in SPECTRA[2].items() if k != "lle"}])
    (table,) = p.of("spectra")
    assert "λ₁, spectrum (200 periods)" in header(table)
    assert not any(h.startswith("λ₁, recorded window") for h in header(table))
    assert "spectra-disagree" not in p.ids
    assert "recorded window (8 periods" in p.plain      # the class's window is still named


# --- the mark numbers on the diagrams -----------------------------------------------

def test_mark_numbers_sit_in_a_strip_above_every_panel(two_d):
    ds, _ = store.read(two_d)
    lines = [figures.Line(f"ξₚ = {v}", {"xi_p": i}, {"xi_p": float(v)},
                          tuple({**m, "n": i * 10 + k + 1} for k, m in enumerate(marks(n))))
             for i, (v, n) in enumerate(zip(ds["xi_p"].values, (3, 9)))]
    fig = diagram.bifurcation(ds, "x_n", "omega", lines)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    panels = [(ax, strip) for ax in fig.axes for strip in ax.child_axes if strip.get_gid() == figures.MARK_STRIP]
    assert len(panels) == 2                       # the diagrams, not the lle panels below them
    sizes = set()
    for (ax, strip), line in zip(panels, lines):
        labels = [t for t in strip.get_xticklabels() if t.get_text()]
        assert [t.get_text() for t in labels] == [str(m["n"]) for m in line.marks]
        top = ax.get_window_extent(renderer).y1
        for t in labels:
            assert t.get_window_extent(renderer).y0 >= top      # above the data area
            sizes.add(t.get_fontsize())
        assert not [c for c in ax.texts if c.get_text().strip()]   # no label inside the panel
    assert len(sizes) == 1                                         # one style on every panel


# --- the trustworthy analysis: evidence, bands, what is set aside ------------------------

def test_located_points_show_their_evidence_bands_and_what_is_set_aside(two_d):
    typed = {**marks(1, xi_p=0.08)[0], "kind": "period_doubling",
             "evidence": {"multipliers_before": [[-0.98, 0.0]], "multipliers_after": [[0.97, 0.0]],
                          "smooth": True, "distance": 0.02, "reading": "a real multiplier reaches -1"}}
    untyped = marks(1, xi_p=1.0)[0]
    band = {"kind": "chaotic_band", "xi_p": 0.08, "omega_start": 1.27, "omega_end": 1.52,
            "windows": [{"omega_lo": 1.40, "omega_hi": 1.41, "motion": "P3"}]}
    switch = {"kind": "period_doubling", "omega": 0.362, "omega_lo": 0.3619, "omega_hi": 0.3621,
              "from": "P1", "to": "P2", "xi_p": 1.0}
    p = rerender(two_d, bifurcations=[typed, untyped], chaotic_bands=[band], attractor_switches=[switch],
                 unresolved_transitions=[])
    (located,) = p.of("located")
    assert header(located)[-1] == "evidence"
    evidence = [" ".join(r["cells"][-1]["text"].split()) for r in body(located)]
    assert evidence == ["a real multiplier reaches -1 (smooth)", "label change"]
    (bands,) = p.of("bands")
    assert [[" ".join(c["text"].split()) for c in r["cells"]] for r in body(bands)] == [
        ["ξₚ = 0.08", "1.27", "1.52", "P3 [1.4, 1.41]"]]
    (aside,) = p.of("aside")
    row = [" ".join(c["text"].split()) for c in body(aside)[0]["cells"]]
    assert row[:4] == ["ξₚ = 1", "period doubling", "0.362", "P1 → P2"] and "coexisting attractors" in row[4]
    assert {"bands", "set-aside"} <= p.ids


def test_no_band_or_set_aside_sections_without_them(one_d):
    p = rerender(one_d, bifurcations=marks(2), chaotic_bands=[], attractor_switches=[], unresolved_transitions=[])
    assert not p.of("bands") and not p.of("aside") and "bands" not in p.ids
