"""Single-point analysis (bevel-taichi point)."""

from __future__ import annotations

import base64
import contextlib
import io
import json
import re
from html.parser import HTMLParser

import matplotlib.image
import numpy as np
import pytest
import yaml

from bevel_taichi import outdir
from bevel_taichi.cli import main
from bevel_taichi.analysis.spectra import amplitude_spectrum
from bevel_taichi.point import PointResult
from bevel_taichi.workflows.deep_point import write_point
from bevel_taichi.report import figures
from bevel_taichi.report.environment import num
from bevel_taichi.report.render import point_data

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
    # a period-1 orbit: Poincaré samples coincide; under the Hann window each integer
    # harmonic of omega fills its own bin and its two neighbours (1/32 order away), nothing else
    assert np.ptp(data["poincare_x_n"]) < 1e-6
    off = data["amplitude"][np.abs(data["freq"] - np.round(data["freq"])) > 1.5 / 32]
    assert off.max() < 1e-4 * data["amplitude"].max()
    assert s["x_n_min"] <= s["x_n_rms"] <= s["x_n_max"]
    assert "P1" in capsys.readouterr().out


def test_point_set_overrides_a_parameter(spec, tmp_path):
    out = tmp_path / "out"
    assert main(["point", str(spec), "--omega", "0.3", "--set", "xi_p=0.5", "-o", str(out)]) == 0
    s = json.loads((out / "point_omega0.3_xi_p0.5.json").read_text())
    assert s["parameters"] == {"omega": 0.3, "xi_p": 0.5}


@pytest.mark.parametrize("args", [["--set", "xi_p"], ["--set", "xx=1"], ["--omega", "-1"],
                                  ["--set", "omega=0.5"]])
def test_point_bad_input_is_exit_2(spec, tmp_path, capsys, args):
    omega = ["--omega", "0.3"] if "--omega" not in args else []
    argv = ["point", str(spec), "-o", str(tmp_path / "o")] + omega + args
    assert main(argv) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_set_omega_is_refused_with_a_message(spec, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["point", str(spec), "--omega", "0.3", "--set", "omega=0.5", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--set omega" in err and "--omega" in err
    assert not out.exists()                # refused before anything was computed or written


# --- the spectrum convention -------------------------------------------------------

def test_amplitude_spectrum_is_hann_windowed_in_orders():
    w, n_per, periods = 0.7, 64, 16
    T = 2 * np.pi / w
    t = np.arange(periods * n_per) * T / n_per
    x = 3.0 + 0.5 * np.cos(w * t) + 0.1 * np.sin(3 * w * t + 0.4) + 0.02 * np.cos(0.5 * w * t)
    order, amp = amplitude_spectrum(x, T / n_per, w)
    np.testing.assert_allclose(order[:5], np.arange(5) / periods)
    for k, a in ((1.0, 0.5), (3.0, 0.1), (0.5, 0.02)):   # on a bin: the amplitude itself
        assert amp[np.argmin(np.abs(order - k))] == pytest.approx(a, rel=1e-9)
        assert amp[np.argmin(np.abs(order - k)) + 1] == pytest.approx(a / 2, rel=1e-9)   # Hann's neighbours
    far = np.min(np.abs(order[:, None] - np.array([0.0, 0.5, 1.0, 3.0])[None, :]), axis=1) > 1.5 / periods
    assert amp[far].max() < 1e-12


def test_report_computes_a_missing_spectrum_the_same_way():
    """A trajectory without freq/amplitude gets point's spectrum, not another one."""
    w = 1.1
    T = 2 * np.pi / w
    t = np.arange(8 * 50) * T / 50
    x = np.cos(w * t) + 0.3 * np.cos(2.5 * w * t)
    data = point_data({"t": t, "x_n": x, "v_n": -w * np.sin(w * t)}, w)
    order, amp = amplitude_spectrum(x, T / 50, w)
    np.testing.assert_allclose(data["order"], order)
    np.testing.assert_allclose(data["amplitude"], amp, rtol=1e-9, atol=1e-12)


# --- output: page, figure, printed summary, ownership -------------------------------

AXES_SPEC = {**SPEC, "name": "pt2", "sweep": {"omega": [0.3, 0.9], "xi_p": [0.08, 1.0]}}


class Page(HTMLParser):
    """Ids, image sources, per-table cell text and the plain text of a page."""

    def __init__(self, html: str):
        super().__init__()
        self.ids, self.srcs, self.text, self.tables, self._table = set(), [], [], {}, None
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.ids.add(attrs.get("id"))
        if tag == "img":
            self.srcs.append(attrs["src"])
        if tag == "table" and attrs.get("id"):
            self._table = self.tables.setdefault(attrs["id"], [])
        if tag == "tr" and self._table is not None:
            self._table.append([])

    def handle_endtag(self, tag):
        if tag == "table":
            self._table = None

    def handle_data(self, data):
        self.text.append(data)
        if self._table and data.strip():
            self._table[-1].append(data.strip())

    @property
    def plain(self) -> str:
        return re.sub(r"\s+", " ", " ".join(self.text))


@pytest.fixture(scope="module")
def two_axes(tmp_path_factory):
    """One point of a study with a second axis, through the CLI: (out, printed, summary)."""
    folder = tmp_path_factory.mktemp("two_axes")
    path = folder / "pt2.yaml"
    path.write_text(yaml.safe_dump(AXES_SPEC))
    out = folder / "out"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["point", str(path), "--omega", "0.9", "-o", str(out)]) == 0
    s = json.loads((out / "point_omega0.9_xi_p0.08.json").read_text())
    return out, buf.getvalue(), s, outdir.owned(out, by="point")


def test_point_prints_rounded_numbers_and_the_other_axes(two_axes):
    out, printed, s, _ = two_axes
    first = printed.splitlines()[0]
    assert first == f"{s['motion']} ({s['impact']}), lle {s['lle']:.4g}, Kaplan-Yorke {s['kaplan_yorke']:.4g}"
    assert len(re.search(r"lle -?([\d.]+)", first).group(1).replace(".", "").lstrip("0")) <= 4
    assert "other axes at their first values: xi_p = 0.08 (use --set to choose)" in printed
    assert str(out / "point_omega0.9_xi_p0.08.html") in printed


def test_point_set_axis_is_not_reported_as_first_value(tmp_path, capsys):
    path = tmp_path / "pt2.yaml"
    path.write_text(yaml.safe_dump(AXES_SPEC))
    assert main(["point", str(path), "--omega", "0.3", "--set", "xi_p=1.0", "-o", str(tmp_path / "o")]) == 0
    assert "first values" not in capsys.readouterr().out


def test_point_page_has_the_four_panels_and_the_exponent_table(two_axes):
    out, _, s, claimed = two_axes
    name = "point_omega0.9_xi_p0.08"
    html = (out / f"{name}.html").read_text(encoding="utf-8")
    assert s["html"] == f"{name}.html"
    p = Page(html)
    assert not re.search(r"https?://", html) and "<style>" in html and "<script" not in html
    assert len(p.srcs) == 1 and p.srcs[0].startswith("data:image/png;base64,")
    png = base64.b64decode(p.srcs[0].split(",", 1)[1])
    assert png == (out / "figures" / f"{name}.png").read_bytes()
    assert matplotlib.image.imread(io.BytesIO(png), format="png").std() > 0.01
    for panel in ("time history", "phase portrait", "Poincaré map", "amplitude spectrum", "±b"):
        assert panel in p.plain, panel
    rows = p.tables["exponents"]
    body = [r for r in rows if r and r[0].isdigit()]
    assert [int(r[0]) for r in body] == list(range(1, 15))
    assert [r[1] for r in body] == [num(v) for v in s["exponents"]]
    assert ["Σλ", num(float(np.sum(s["exponents"])))] in rows
    assert ["D", "KY", num(s["kaplan_yorke"])] in rows
    for needle in (f"{s['motion']}", s["impact"].replace("_", " "), num(s["lle"]), "32 periods", "60 periods",
                   "ξₚ = 0.08", "at their first values"):
        assert needle in p.plain, needle
    written = {f"{name}.npz", f"{name}.json", f"{name}.html", f"figures/{name}.png"}
    assert claimed == written and written <= outdir.owned(out)


def test_point_figure_draws_four_panels_and_the_backlash():
    w = 1.0
    t = np.linspace(0, 8 * 2 * np.pi, 801)
    data = point_data({"t": t, "x_n": 1 + 0.2 * np.cos(t), "v_n": -0.2 * np.sin(t), "F": np.cos(t)}, w)
    fig = figures.point(data, "title", b=1.0)
    titles = [ax.get_title() for ax in fig.axes]
    assert {"time history", "phase portrait", "Poincaré map (t = kT)", "amplitude spectrum"} <= set(titles)
    phase = fig.axes[titles.index("phase portrait")]
    vertical = sorted(ln.get_xdata()[0] for ln in phase.get_lines() if len(set(ln.get_xdata())) == 1)
    assert vertical == [1.0]                 # the panel spans the orbit, 0.8 .. 1.2: +b inside it
    assert any("−b = −1" in text.get_text() for text in phase.texts)     # -b named at the side it lies beyond
    wide = point_data({"t": t, "x_n": 1.5 * np.cos(t), "v_n": -1.5 * np.sin(t), "F": np.cos(t)}, w)
    phase = next(ax for ax in figures.point(wide, "title", b=1.0).axes if ax.get_title() == "phase portrait")
    assert sorted(ln.get_xdata()[0] for ln in phase.get_lines() if len(set(ln.get_xdata())) == 1) == [-1.0, 1.0]


def test_point_refuses_to_overwrite_a_users_file(spec, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    mine = out / "point_omega0.3.html"
    mine.write_text("my notes")
    assert main(["point", str(spec), "--omega", "0.3", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "point_omega0.3.html" in err and "Traceback" not in err
    assert mine.read_text() == "my notes"
    assert sorted(f.name for f in out.iterdir()) == ["point_omega0.3.html"]   # nothing else written


def test_point_replaces_its_own_files(spec, tmp_path, monkeypatch):
    out = tmp_path / "out"
    assert main(["point", str(spec), "--omega", "0.3", "-o", str(out)]) == 0
    ours = {"point_omega0.3.npz", "point_omega0.3.json", "point_omega0.3.html", "figures/point_omega0.3.png"}
    assert ours <= outdir.owned(out)
    (out / "point_omega0.3.html").write_text("stale")
    assert main(["point", str(spec), "--omega", "0.3", "-o", str(out)]) == 0
    assert (out / "point_omega0.3.html").read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


def test_page_of_a_diverged_point_says_so_without_a_figure(tmp_path):
    summary = {"parameters": {"omega": 1.0}, "motion": "DIV", "period": 0, "diverged": True,
               "record_periods": 32, "spectrum_periods": 60, "lle": None, "exponents": None,
               "kaplan_yorke": None, "impact": ""}
    paths = write_point(tmp_path, PointResult({"omega": 1.0}, summary, {}, {}))
    assert set(paths) == {"npz", "json", "html"} and not (tmp_path / "figures").exists()
    p = Page(paths["html"].read_text(encoding="utf-8"))
    assert not p.srcs and "exponents" not in p.tables
    assert "The trajectory diverged" in p.plain and "DIV" in p.plain


def test_point_counts_impacts_as_the_sweep_kernels_do():
    """A point with one impact per period: its dense window (the record_periods after
    the sweep's window) counts the entries per period the sweep's stats
    count over the recorded window, and its impact speed agrees."""
    from conftest import study_dict

    import bevel_taichi as bt
    from bevel_taichi.point import analyze_point

    spec = study_dict(sweep={"omega": [2.0]}, integration={"steps_per_period": 128, "transient_periods": 150,
                                                           "record_periods": 8},
                      analysis={"spectrum_periods": 5, "refine": False})
    study = bt.load_study(spec)
    ds = bt.run_study(study)
    s = analyze_point(study, 2.0).summary
    assert s["impacts_front"] == float(ds.impacts_front[0]) == 1.0
    assert s["impacts_back"] == 0.0 and s["back_contact_fraction"] == 0.0
    # the later window of a still settling orbit: 5e-6 apart (measured)
    assert s["impact_velocity_max"] == pytest.approx(float(ds.impact_velocity_max[0]), rel=1e-4)
