"""Tests of the HTML report (bevel_taichi.report and the ``report`` command).

Each fixture runs one tiny study (20 omegas, 32 steps per period, a few
periods) into a module-scoped folder and renders it; the page is parsed with
the standard library's html.parser. The optional inputs the report shows when
present (lle, motion, located bifurcations, expectations, Lyapunov spectra,
stored trajectories) are written into the results here, as a later analysis
step would, so every section is exercised.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
from html.parser import HTMLParser
from xml.etree import ElementTree
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

import bevel_taichi as bt
from bevel_taichi import store
from bevel_taichi.cli import main
from bevel_taichi.model import PARAM_NAMES, SYMBOLS
from bevel_taichi.report import drawing, render_report
from bevel_taichi.report.environment import template_dir
from bevel_taichi.report.render import point_data

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
EVIL = "<script>alert(1)</script> & \"quotes\""
INTEGRATION = {"method": "rk4", "steps_per_period": 32, "transient_periods": 6, "record_periods": 8}
OMEGA = {"start": 0.3, "stop": 2.2, "num": 20}


class Page(HTMLParser):
    """What the tests look at in a rendered page: ids, links, sources, tags, text."""

    def __init__(self, html: str):
        super().__init__()
        self.ids, self.hrefs, self.srcs, self.tags, self.text = set(), [], [], [], []
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if "href" in attrs:
            self.hrefs.append(attrs["href"])
        if "src" in attrs:
            self.srcs.append(attrs["src"])

    def handle_data(self, data):
        self.text.append(data)

    @property
    def plain(self) -> str:
        return re.sub(r"\s+", " ", " ".join(self.text))


def make_run(out: Path, sweep: dict, description: str = "", auto_points: bool = True, **integration) -> Path:
    spec = {"name": "tiny_report", "description": description, "model": {"xi_p": 0.08},
            "sweep": sweep, "integration": {**INTEGRATION, **integration}, "record": ["x_n", "F"],
            "report": {"auto_points": auto_points}}
    bt.run_study(bt.load_study(spec), out)
    return out


OPTIONAL_VARIABLES = ("lle", "motion")
OPTIONAL_SUMMARY = ("bifurcations", "expect", "spectra", "points")


def strip(out: Path) -> None:
    """Remove every optional input the run's own analysis may have written."""
    ds, summary = store.read(out)
    ds = ds.drop_vars([v for v in OPTIONAL_VARIABLES if v in ds])
    store.write(out, ds, {k: v for k, v in summary.items() if k not in OPTIONAL_SUMMARY})


def enrich(out: Path, with_points: bool = True) -> None:
    """Add what analysis steps would add: lle and motion variables, and
    summary bifurcations, expectations, spectra and stored trajectories."""
    ds, summary = store.read(out)
    dims, shape = ds["diverged"].dims, ds["diverged"].shape
    rng = np.random.default_rng(0)
    ds["lle"] = (dims, rng.normal(0.0, 0.02, shape))
    ds["motion"] = (dims, rng.choice(["P1", "P2", "QP", "CH"], shape))
    other = {a: float(ds[a].values[0]) for a in ds["diverged"].dims if a not in ("omega", "direction")}
    summary["bifurcations"] = [
        {"kind": "period-doubling", "omega": 0.85, "omega_lo": 0.8, "omega_hi": 0.9, "from": "P1", "to": "P2",
         "direction": "up", **other},
        {"kind": "jump", "omega": 1.6, "omega_lo": 1.55, "omega_hi": 1.65, "from": "CH", "to": "P1",
         "direction": "down", **other},
    ]
    summary["expect"] = [{"kind": "period-doubling", "omega_expected": 0.84, "omega_measured": 0.85,
                          "difference": 0.01, "status": "pass"}]
    summary["spectra"] = [{"omega": 0.9, **other, "exponents": list(np.linspace(0.05, -0.4, 14)),
                           "kaplan_yorke": 2.31, "motion": "CH"}]
    if with_points:
        (out / "points").mkdir(exist_ok=True)
        w = 1.2
        t = np.linspace(0.0, 10 * 2 * np.pi / w, 2001)
        x = 1.0 + 0.1 * np.cos(w * t) + 0.03 * np.cos(2 * w * t)
        v = -0.1 * w * np.sin(w * t) - 0.06 * w * np.sin(2 * w * t)
        np.savez(out / "points" / "w1.2.npz", t=t, x_n=x, v_n=v, F=0.5 * x)
        summary["points"] = [{"omega": w, "data": "points/w1.2.npz", **other},
                             {"omega": 2.0, "data": "points/gone.npz", **other}]
        # as `bevel-taichi point` writes them: npz with its own spectrum, json beside it
        np.savez(out / "point_omega1.5.npz", t=t, x_n=x, v_n=v, freq=np.arange(50) / 10.0,
                 amplitude=np.exp(-np.arange(50.0)), poincare_x_n=x[:10], poincare_v_n=v[:10])
        (out / "point_omega1.5.json").write_text(json.dumps(
            {"parameters": {"omega": 1.5, **other}, "motion": "P1", "lle": -0.0123, "kaplan_yorke": 0.0,
             "data": "point_omega1.5.npz"}))
    store.write(out, ds, summary)


@pytest.fixture(scope="module")
def plain(tmp_path_factory) -> Path:
    """omega x xi_p (2 values), independent, none of the optional inputs."""
    out = make_run(tmp_path_factory.mktemp("plain"), {"omega": OMEGA, "xi_p": [0.08, 1.0]}, EVIL)
    strip(out)
    render_report(out)
    return out


@pytest.fixture(scope="module")
def both(tmp_path_factory) -> Path:
    """omega x xi_p (3 values), continuation in both directions, every optional input."""
    out = make_run(tmp_path_factory.mktemp("both"), {"omega": OMEGA, "xi_p": [0.08, 0.5, 1.0]},
                   mode="continuation", direction="both")
    enrich(out)
    render_report(out)
    return out


@pytest.fixture(scope="module")
def dense(tmp_path_factory) -> Path:
    """omega x xi_p (8 values): parameter maps, no representative points."""
    out = make_run(tmp_path_factory.mktemp("dense"), {"omega": OMEGA, "xi_p": list(np.linspace(0.04, 0.18, 8))},
                   auto_points=False)
    enrich(out, with_points=False)
    render_report(out)
    return out


def page(out: Path) -> tuple[str, Page]:
    html = (out / "report.html").read_text(encoding="utf-8")
    return html, Page(html)


def images(p: Page, kind: str = "png") -> list[bytes]:
    """The page's embedded images of ``kind`` (png, svg+xml); every image is one of the two."""
    out = []
    for src in p.srcs:
        assert re.match(r"data:image/(png|svg\+xml);base64,", src), src[:60]
        if src.startswith(f"data:image/{kind};"):
            out.append(base64.b64decode(src.split(",", 1)[1], validate=True))
    return out


# --- structure ------------------------------------------------------------------

BASE_SECTIONS = {"summary", "model", "parameters", "bifurcation", "located", "amplitude", "spec"}


@pytest.mark.parametrize("fixture, extra, absent", [
    ("plain", set(), {"maps", "lyapunov", "points", "diverged"}),
    ("both", {"lyapunov", "points", "expected"}, {"maps"}),
    ("dense", {"maps", "lyapunov"}, {"points"}),
])
def test_sections_present(request, fixture, extra, absent):
    _, p = page(request.getfixturevalue(fixture))
    assert BASE_SECTIONS | extra <= p.ids
    assert not absent & p.ids
    assert "math" in p.tags   # equations as MathML


@pytest.mark.parametrize("fixture", ["plain", "both", "dense"])
def test_self_contained(request, fixture):
    out = request.getfixturevalue(fixture)
    html, p = page(out)
    assert not re.search(r"(src|href)\s*=\s*[\"']?\s*(https?:)?//", html, re.I)
    assert not re.search(r"https?://", html)
    assert "script" not in p.tags and "link" not in p.tags
    assert "<style>" in html and "@media print" in html
    for href in p.hrefs:
        assert href.startswith("#"), href
        assert href[1:] in p.ids, f"dangling link {href}"


@pytest.mark.parametrize("fixture, n_images", [("plain", 5), ("both", 7), ("dense", 6)])
def test_images_are_valid_and_saved_for_slides(request, fixture, n_images):
    """Every figure is embedded once, as PNG or as SVG, and the same bytes
    are in OUT/figures; the amplitudes (a line plot) are SVG."""
    out = request.getfixturevalue(fixture)
    _, p = page(out)
    pngs, svgs = images(p, "png"), images(p, "svg+xml")
    assert len(pngs) + len(svgs) == len(p.srcs) == n_images and svgs
    saved = sorted((out / "figures").glob("*.png"))
    assert {f.read_bytes() for f in saved} == set(pngs) and len(saved) == len(pngs)
    saved_svg = sorted((out / "figures").glob("*.svg"))
    assert {f.read_bytes() for f in saved_svg} == set(svgs) and "amplitude.svg" in {f.name for f in saved_svg}
    for data in pngs:
        assert data.startswith(PNG_SIGNATURE)
        pixels = matplotlib.image.imread(io.BytesIO(data), format="png")
        assert pixels.ndim == 3 and pixels.shape[0] > 200 and pixels.shape[1] > 600
        assert pixels.std() > 0.01          # not blank
    for data in svgs:
        root = ElementTree.fromstring(data)
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
        assert float(root.get("width").removesuffix("pt")) > 400 and float(root.get("height").removesuffix("pt")) > 150
        assert len(root.findall(".//{http://www.w3.org/2000/svg}path")) > 20     # lines and glyphs, not blank


def test_description_is_escaped(plain):
    html, p = page(plain)
    assert "<script" not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert EVIL in p.plain                  # reads back as the text it was


# --- content ----------------------------------------------------------------------

def test_header_and_parameter_table(plain):
    _, p = page(plain)
    text = p.plain
    ds, summary = store.read(plain)
    for needle in ("tiny_report", ds.attrs["spec_hash"], ds.attrs["taichi_version"], "cpu",
                   "20 × 2 (omega, xi_p) = 40 trajectories", "M RK steps/s", "none of 40 trajectories"):
        assert needle in text, needle
    for name in PARAM_NAMES:
        assert SYMBOLS[name] in text and name in text
    assert "0.3 … 2.2 (20 values)" in text          # omega's range
    assert "0.08, 1" in text                        # xi_p's values
    assert "No bifurcation points were located" in text
    assert "description: " in text and "steps_per_period: 32" in text   # the spec as YAML


def test_damping_effect_sentence(plain):
    _, p = page(plain)
    text = p.plain
    m = re.search(r"Mean F RMS over ω changes by ([+−]\d+\.\d) % "
                  r"from ξₚ = 0.08 \(([\d.]+)\) to ξₚ = 1 \(([\d.]+)\)", text)
    assert m, text
    ds, _ = store.read(plain)
    means = ds["F_rms"].mean("omega").values
    assert float(m.group(2)) == pytest.approx(means[0], rel=1e-3)
    assert float(m.group(3)) == pytest.approx(means[1], rel=1e-3)
    assert re.search(r"Higher mesh damping (lowers|does not lower) the vibration amplitude", text)


def test_effect_sentence_leaves_per_value_numbers_to_the_table(both):
    html, _ = page(both)
    section = re.search(r'<h3 id="effect-xi_p">.*?</h3>\s*<p>(.*?)</p>\s*<table>(.*?)</table>', html, re.S)
    sentence, table = Page(section.group(1)).plain, Page(section.group(2)).plain
    assert re.match(r"Mean F RMS over ω changes by [+−]\d+\.\d % from ξₚ = 0.08 \([\d.]+\) to ξₚ = 1 \([\d.]+\); "
                    r"it (falls monotonically|rises monotonically|does not change monotonically) with ξₚ", sentence)
    assert "ξₚ = 0.5" not in sentence and sentence.count("%") <= 3   # overall change, not one per value
    assert " 0.5 " in f" {table} " and table.count("%") == 6         # the middle value's numbers: in the table


def test_optional_inputs_are_shown(both):
    _, p = page(both)
    text = p.plain
    assert "period-doubling" in text and "[0.8, 0.9]" in text and "P1 → P2" in text and "CH → P1" in text
    assert "0.84" in text and "pass" in text                     # expected beside measured
    assert "2.31" in text                                        # Kaplan-Yorke dimension
    assert "coloured by motion class; under each: the impact regime, λ₁ ± 2 standard errors" in text
    assert "the up sweep is drawn as filled dots, the down sweep as rings" in text
    assert "points/gone.npz is missing" in text
    assert "Trajectory at ω = 1.5, ξₚ = 0.08 (motion P1; λ₁ = −0.0123; D_KY = 0)" in text
    assert "up" in text and "down" in text


def test_dense_axis_gives_maps(dense):
    _, p = page(dense)
    assert "fig-map_xi_p" in p.ids
    assert "3 of 8 lines, evenly spaced" in p.plain


def test_diverged_points_are_counted(tmp_path):
    out = make_run(tmp_path, {"omega": [1.0], "xi_p": [0.08, -2.0]})
    render_report(out)
    _, p = page(out)
    assert "1 of 2 trajectories" in p.plain
    assert "diverged" in p.ids
    assert "ω = 1, ξₚ = −2" in p.plain


def test_point_data_samples_and_spectrum():
    w = 0.8
    t = np.linspace(0.0, 16 * 2 * np.pi / w, 4097)
    data = point_data({"t": t, "x_n": np.cos(w * t), "v_n": -w * np.sin(w * t)}, w)
    assert data["poincare_x_n"].size == 17
    np.testing.assert_allclose(data["poincare_x_n"], 1.0, atol=1e-6)
    assert data["order"][np.argmax(data["amplitude"])] == pytest.approx(1.0, abs=0.07)
    assert data["amplitude"].max() == pytest.approx(1.0, rel=0.05)


def test_templates_are_found():
    assert (template_dir() / "report.html.j2").is_file()


# --- the command ------------------------------------------------------------------

def test_report_command_rewrites_the_report(plain, capsys):
    report = plain / "report.html"
    report.write_text("stale")
    assert main(["report", str(plain)]) == 0
    assert str(report) in capsys.readouterr().out
    assert report.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


def test_report_command_without_results(tmp_path, capsys):
    rc = main(["report", str(tmp_path / "nowhere")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "no results.zarr" in err and "bevel-taichi run" in err
    assert "Traceback" not in err


def test_run_writes_the_report_unless_told_not_to(tmp_path, capsys):
    spec = tmp_path / "s.yaml"
    spec.write_text(json.dumps({"name": "cli_report", "sweep": {"omega": [0.5, 1.0]}, "integration": INTEGRATION}))
    assert main(["run", str(spec), "-o", str(tmp_path / "a"), "--quiet"]) == 0
    assert (tmp_path / "a" / "report.html").is_file()
    assert main(["run", str(spec), "-o", str(tmp_path / "b"), "--quiet", "--no-report"]) == 0
    assert not (tmp_path / "b" / "report.html").exists()
    capsys.readouterr()


def _page_and_figures(out: Path) -> tuple[str, dict[str, bytes]]:
    """The page (its render time taken out) and every figure file's bytes."""
    html = re.sub(r"<tr><th>report rendered</th><td>[^<]*</td>", "", (out / "report.html").read_text())
    return html, {p.name: p.read_bytes() for p in sorted((out / "figures").iterdir())}


def _rendered_with(helper, results: Path, where: Path) -> tuple[str, dict[str, bytes]]:
    shutil.copytree(results, where)
    render_report(where, helper)
    return _page_and_figures(where)


def _answers(monkeypatch) -> list:
    """What each helper's answer held (None: nothing usable)."""
    seen, answer = [], drawing.Helper.answer

    def spy(self, *args, **kwargs):
        seen.append(answer(self, *args, **kwargs))
        return seen[-1]

    monkeypatch.setattr(drawing.Helper, "answer", spy)
    return seen


def test_a_report_helpers_share_gives_the_bytes_of_one_process(both, tmp_path, monkeypatch):
    seen = _answers(monkeypatch)
    alone = _page_and_figures(both)
    assert _rendered_with(drawing.start(always=True), both, tmp_path / "out") == alone
    others = [name for name in alone[1] if not name.startswith("bifurcation_")]   # diagrams: drawn here
    assert len(seen) == 1 and seen[0] is not None
    assert set(seen[0]) < set(others) and len(seen[0]) >= 2    # the helper drew most, this process the rest


def test_the_helpers_share_imports_no_store_module_after_its_warm_up(both):
    """A helper's warm-up (a figure drawn, a tiny store written and read back)
    leaves its share of a report none of the store's modules to import: not
    the zarr stack, and not dask.array (xarray's Dask probe is off, as in this
    process's render). Run in a fresh process, whose modules are a helper's."""
    code = textwrap.dedent(f"""
        import sys
        from pathlib import Path
        from bevel_taichi.report import drawing, figures, render
        drawing._warm(figures)
        drawing._warm_store()
        before = set(sys.modules)
        assert render.draw_share(Path({str(both)!r}))
        heavy = ("dask", "zarr", "numcodecs", "fsspec", "xarray.backends")
        print(sorted(m for m in set(sys.modules) - before if m.startswith(heavy)))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_a_dead_report_helpers_figures_are_drawn_here(both, tmp_path, monkeypatch):
    seen = _answers(monkeypatch)
    helper = drawing.start(always=True)
    os.kill(helper.pid, signal.SIGKILL)
    assert _rendered_with(helper, both, tmp_path / "out") == _page_and_figures(both)
    assert seen == [None]
