"""The bifurcation diagram that reads at a glance (bevel_taichi.report.diagram)
and the report around it: the one motion palette, the impact band, shaded
chaotic bands and hysteresis, located points as symbols whose numbers link to
the table, lle ± 2 se and k01 strips, the summary box, the table of contents,
the SVG files and the page's size.

One tiny omega sweep is run once; the figure tests give it hand-made
motion classes, impact regimes, errors and 0-1 values in memory (and a
second direction by concatenation), the page tests a hand-made summary.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from matplotlib.collections import PolyCollection, QuadMesh
from matplotlib.colors import to_hex

import bevel_taichi as bt
from bevel_taichi import outdir, store
from bevel_taichi.cli import main
from bevel_taichi.errors import InputError
from bevel_taichi.report import diagram, figures, render_report
from bevel_taichi.report.figures import Line

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

INTEGRATION = {"method": "rk4", "steps_per_period": 32, "transient_periods": 6, "record_periods": 8}
OMEGA = {"start": 0.3, "stop": 2.2, "num": 20}
CLASSES = ["P1", "P2", "P3", "P4", "P8", "QP", "CH", "UN", "DIV", "P1"] * 2
IMPACTS = ["no_impact"] * 5 + ["single_sided"] * 10 + ["double_sided"] * 5
BAND = {"kind": "chaotic_band", "omega_start": 0.5, "omega_end": 1.5, "points": 9,
        "windows": [{"omega_lo": 0.8, "omega_hi": 0.9, "motion": "P3"}]}
LOOP = {"omega_lo": 1.6, "omega_hi": 1.9, "jump_up": 1.9, "jump_down": 1.6}
MARKS = [{"kind": "grazing", "omega": 0.6, "omega_lo": 0.599, "omega_hi": 0.601, "from": "single_sided",
          "to": "no_impact"},
         {"kind": "period_doubling", "omega": 1.2, "omega_lo": 1.199, "omega_hi": 1.201, "from": "P1", "to": "P2"},
         {"kind": "fold", "omega": 1.9, "omega_lo": 1.899, "omega_hi": 1.901, "from": "P1", "to": "P1"}]


@pytest.fixture(scope="module")
def out(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("diagram")
    bt.run_study(bt.load_study({"name": "diagram", "sweep": {"omega": OMEGA}, "integration": INTEGRATION,
                                "record": ["x_n"], "report": {"auto_points": False}}), folder)
    return folder


def handmade(ds, k01: bool = True) -> xr.Dataset:
    """``ds`` with the hand-made classes, impacts, lle_se and k01 (finite on the odd points)."""
    ds = ds.load().copy()
    n = ds.sizes["omega"]
    ds["motion"] = ("omega", np.array(CLASSES[:n]))
    ds["impact"] = ("omega", np.array(IMPACTS[:n]))
    ds["lle"] = ("omega", np.linspace(-0.02, 0.02, n))
    ds["lle_se"] = ("omega", np.full(n, 0.005))
    ds["k01"] = ("omega", np.where(np.arange(n) % 2 == 1, np.linspace(0, 1, n), np.nan) if k01 else np.full(n, np.nan))
    return ds


def both_ways(ds) -> xr.Dataset:
    """``ds`` twice along a direction dimension (up, down), the down copy shifted."""
    down = ds.copy()
    down["poincare_x_n"] = ds["poincare_x_n"] + 0.01
    return xr.concat([ds, down], dim=xr.DataArray(["up", "down"], dims="direction", name="direction"))


def panels(fig) -> dict:
    """The Axes of a one-line diagram by what they show (their y label)."""
    found = {}
    for ax in fig.axes:
        label = ax.get_ylabel()
        key = ("samples" if label.endswith("(kT)") else "impact" if label == "impacts"
               else "lle" if label.startswith("λ₁") else "k01" if label.startswith("K") else None)
        if key:
            found[key] = ax
    return found


def draw(ds, line: Line = None):
    return diagram.bifurcation(ds, "x_n", "omega", [line or Line("", {}, {})])


def sample_artists(ax):
    return [a for a in ax.lines if a.get_marker() == "o" and a.get_rasterized()]


# --- the palette ------------------------------------------------------------------

def test_one_palette_groups_every_class():
    expected = {"P1": "P1", "P2": "P2", "P3": "P3", "P4": "P4", "P8": "P8", "P9": "P9+", "P24": "P9+", "QP": "QP",
                "CH": "CH", "UN": "UN", "DIV": "DIV/FAIL", "FAIL": "DIV/FAIL", "": "DIV/FAIL", "odd": "UN"}
    assert {c: figures.motion_group(c) for c in expected} == expected
    colours = list(figures.MOTION_PALETTE.values())
    assert len(set(colours)) == len(colours) == 13       # P1 .. P8, P9+, QP, CH, UN, DIV/FAIL
    assert list(figures.motion_groups(["CH", "P8", "P1", "P4"])) == ["P1", "P4", "P8", "CH"]
    assert figures.motion_groups(["P16", "P12"])["P9+"][1] == ["P12", "P16"]
    assert figures.group_label("P9+", ["P12", "P16"]) == "P9+ (P12, P16)"


def test_maps_use_the_same_palette(out):
    ds = handmade(store.read(out)[0])
    two = xr.concat([ds, ds], dim=xr.DataArray([0.08, 1.0], dims="xi_p", name="xi_p"))
    fig = figures.parameter_maps(two, "omega", "xi_p", {}, "")
    legend = fig.axes[0].get_legend()
    shown = {t.get_text(): to_hex(p.get_facecolor()) for t, p in zip(legend.get_texts(), legend.get_patches())}
    assert shown["P1"] == figures.MOTION_PALETTE["P1"].lower() and shown["CH"] == figures.MOTION_PALETTE["CH"].lower()
    assert shown["P4"] == figures.MOTION_PALETTE["P4"].lower() and shown["P8"] == figures.MOTION_PALETTE["P8"].lower()


# --- the diagram -----------------------------------------------------------------------

def test_samples_take_the_colour_of_their_class(out):
    ds = handmade(store.read(out)[0])
    fig = draw(ds)
    artists = sample_artists(panels(fig)["samples"])
    omegas = ds["omega"].values
    seen = set()
    for a in artists:
        groups = {figures.motion_group(CLASSES[int(np.argmin(abs(omegas - w)))]) for w in np.unique(a.get_xdata())}
        assert len(groups) == 1, groups          # one artist per class group
        (group,) = groups
        assert to_hex(a.get_markerfacecolor()) == figures.MOTION_PALETTE[group].lower()
        seen.add(group)
    assert seen == {"P1", "P2", "P3", "P4", "P8", "QP", "CH", "UN", "DIV/FAIL"}
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert texts[:9] == ["P1", "P2", "P3", "P4", "P8", "QP", "CH", "UN", "DIV/FAIL (DIV)"]


def test_up_and_down_are_overlaid_filled_and_ringed(out):
    ds = both_ways(handmade(store.read(out)[0]))
    fig = draw(ds)
    artists = sample_artists(panels(fig)["samples"])
    filled = [a for a in artists if a.get_markerfacecolor() != "none"]
    rings = [a for a in artists if a.get_markerfacecolor() == "none"]
    assert len(filled) == len(rings) == 9       # every class group, once per direction, in one panel
    groups = {figures.motion_group(c) for c in CLASSES}
    assert {to_hex(a.get_markeredgecolor()) for a in rings} == {figures.MOTION_PALETTE[g].lower() for g in groups}
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "up sweep" in texts and "down sweep" in texts
    (mesh,) = [c for c in panels(fig)["impact"].collections if isinstance(c, QuadMesh)]
    assert mesh.get_array().shape == (2, ds.sizes["omega"])    # one impact row per direction


def test_impact_regimes_are_a_band_under_the_samples(out):
    ds = handmade(store.read(out)[0])
    fig = draw(ds)
    p = panels(fig)
    assert list(p) == ["samples", "impact", "lle", "k01"]
    assert p["impact"].get_position().height < 0.15 * p["samples"].get_position().height
    (mesh,) = [c for c in p["impact"].collections if isinstance(c, QuadMesh)]
    codes = list(figures.IMPACT_PALETTE)
    np.testing.assert_array_equal(mesh.get_array()[0], [codes.index(v) for v in IMPACTS])
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"impacts: none", "impacts: single-sided", "impacts: double-sided"} <= set(texts)


def spans(ax, match) -> list[tuple[float, float]]:
    out = []
    for patch in ax.patches:
        if match(patch):
            x0, width = patch.get_x(), patch.get_width()      # axvspan: x in data units
            out.append((round(float(x0), 6), round(float(x0 + width), 6)))
    return sorted(out)


def test_chaotic_bands_are_shaded_less_their_windows_and_hysteresis_hatched(out):
    ds = handmade(store.read(out)[0])
    assert diagram.band_spans(BAND) == [(0.5, 0.8), (0.9, 1.5)]
    fig = draw(ds, Line("", {}, {}, bands=(BAND,), hysteresis=(LOOP,)))
    p = panels(fig)
    band = lambda patch: to_hex(patch.get_facecolor(), keep_alpha=False) == figures.BAND_COLOUR.lower() \
        and not patch.get_hatch()  # noqa: E731
    hatched = lambda patch: patch.get_hatch() == figures.HYSTERESIS_HATCH  # noqa: E731
    for name in ("samples", "lle", "k01"):
        assert spans(p[name], band) == [(0.5, 0.8), (0.9, 1.5)]
        assert spans(p[name], hatched) == [(1.6, 1.9)]
    assert not spans(p["impact"], band)
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "chaotic band" in texts and "hysteresis (up and down differ)" in texts


def test_located_points_are_symbols_on_the_top_axis_not_lines(out):
    ds = handmade(store.read(out)[0])
    marks = tuple({**m, "n": i + 1} for i, m in enumerate(MARKS))
    fig = draw(ds, Line("", {}, {}, marks=marks))
    ax = panels(fig)["samples"]
    symbols = [a for a in ax.lines if a.get_marker() in figures.KIND_MARKERS.values() and not a.get_rasterized()]
    assert [(a.get_marker(), float(a.get_xdata()[0]), float(a.get_ydata()[0])) for a in symbols] == [
        (figures.KIND_MARKERS[m["kind"]], m["omega"], 1.0) for m in MARKS]   # y = 1: the top edge, in axes units
    assert not [a for a in ax.lines if a.get_linestyle() not in ("None", "none", "")      # no full-height line
                and a.get_color() != diagram.ENVELOPE_COLOUR]
    figures.png(fig)
    links = figures.mark_links(fig)
    assert [link["n"] for link in links] == [1, 2, 3]
    for link in links:
        assert 0 <= link["left"] < 100 and 0 <= link["top"] < 20 and 0 < link["width"] < 5
    lefts = [link["left"] for link in links]
    assert lefts == sorted(lefts)                 # in omega order across the figure


def test_lle_strip_shows_two_standard_errors_and_k01_has_its_own(out):
    ds = handmade(store.read(out)[0])
    p = panels(draw(ds))
    (band,) = [c for c in p["lle"].collections if isinstance(c, PolyCollection)]
    ys = np.concatenate([path.vertices[:, 1] for path in band.get_paths()])
    assert ys.max() == pytest.approx(0.02 + 2 * 0.005) and ys.min() == pytest.approx(-0.02 - 2 * 0.005)
    assert p["lle"].get_ylabel() == "λ₁ ± 2 se"
    (k,) = [a for a in p["k01"].lines if a.get_marker() == "o"]
    assert np.isfinite(k.get_ydata()).sum() == ds.sizes["omega"] // 2   # NaN where not computed
    assert "k01" not in panels(draw(handmade(store.read(out)[0], k01=False)))


def test_svg_of_a_figure_is_reproducible_and_names_no_date(out):
    ds = handmade(store.read(out)[0])
    files = []
    for _ in range(2):
        files.append(figures.svg(draw(ds)))
    first, second = files
    assert first == second and first.lstrip().startswith(b"<?xml") and b"<svg" in first
    assert b"<dc:date>" not in first and b"matplotlib.org" not in first


# --- the page -------------------------------------------------------------------------------

class Page(HTMLParser):
    """Ids, the contents' links, the figure overlays and the summary box's text."""

    def __init__(self, html: str):
        super().__init__()
        self.ids, self.sections, self.contents, self.marks, self.overview = [], [], [], [], []
        self._in = []
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.append(attrs["id"])
        if tag == "section":
            self.sections.append(attrs.get("id"))
        if tag in ("nav", "section"):
            self._in.append(attrs.get("id"))
        if tag == "a" and self._in and self._in[-1] == "contents":
            self.contents.append(attrs["href"])
        if tag == "a" and "mark" in (attrs.get("class") or "").split():
            self.marks.append(attrs)

    def handle_endtag(self, tag):
        if tag in ("nav", "section") and self._in:
            self._in.pop()

    def handle_data(self, data):
        if self._in and self._in[-1] == "overview":
            self.overview.append(data)

    @property
    def box(self) -> str:
        return " ".join(" ".join(self.overview).split())


@pytest.fixture(scope="module")
def page(out) -> tuple[Path, Page]:
    ds, summary = store.read(out)
    ds = handmade(ds)
    store.write(out, ds, {**summary, "bifurcations": MARKS, "chaotic_bands": [BAND], "hysteresis": [LOOP],
                          "multistable": [{"intervals": [[1.6, 1.9], [2.0, 2.1]]}]})
    report = render_report(out)
    return out, Page(report.read_text(encoding="utf-8"))


def test_summary_box_says_what_the_run_found(page):
    _, p = page
    box = p.box
    assert "At a glance" in box
    assert "9 motion classes" in box and "P1 (4)" in box and "P4 (2)" in box and "P8 (2)" in box and "DIV (2)" in box
    assert "3 impact regimes" in box and "no impact (5)" in box and "single-sided impacts (10)" in box
    assert "ω 0.5 – 1.5 (1 periodic window)" in box
    assert re.search(r"located points 3 : ▲ grazing × 1 ◆ period doubling × 1 ■ fold × 1", box), box
    assert "hysteresis ω 1.6 – 1.9" in box
    assert "multistability ω 1.6 – 1.9; ω 2 – 2.1" in box
    assert re.search(r"largest load factor max F / f_g = [\d.]+ at ω = [\d.]+", box), box


def test_contents_link_every_section_in_page_order(page):
    _, p = page
    top = [h[1:] for h in p.contents if h[1:] in p.sections]
    assert top == [s for s in p.sections if s]                 # every section, in order, nothing else
    assert {"overview", "bifurcation", "located", "amplitude", "run", "model", "spec"} <= set(top)
    assert {"#bands", "#parameters"} <= set(p.contents)
    assert all(h[1:] in p.ids for h in p.contents)


def test_figure_numbers_link_to_the_located_rows(page):
    _, p = page
    assert {"bif-1", "bif-2", "bif-3"} <= set(p.ids)
    hrefs = [m["href"] for m in p.marks]
    assert hrefs == ["#bif-1", "#bif-2", "#bif-3"]
    for m in p.marks:
        box = dict(re.findall(r"([a-z]+): ([\d.]+)%", m["style"]))
        assert set(box) == {"left", "top", "width", "height"} and all(0 <= float(v) <= 100 for v in box.values())
    assert "grazing at ω = 0.6" in p.marks[0]["title"]


def test_every_figure_is_one_file_in_one_format_claimed_by_the_report(page):
    out, _ = page
    pngs = {f.stem for f in (out / "figures").glob("*.png")}
    svgs = {f.stem for f in (out / "figures").glob("*.svg")}
    assert not pngs & svgs                          # drawn once: the format the page embeds
    assert "bifurcation_x_n" in pngs and "amplitude" in svgs   # a dense cloud as PNG, line plots as SVG
    assert {f"figures/{f.name}" for f in (out / "figures").iterdir()} <= outdir.owned(out, by="report")


def test_a_users_svg_is_never_replaced(page, capsys):
    out, _ = page
    mine = out / "figures" / "amplitude.svg"
    owned = outdir.owned(out)
    outdir.disown(out, "figures/amplitude.svg")
    mine.write_bytes(b"<svg>my drawing</svg>")
    try:
        with pytest.raises(InputError, match="figures/amplitude.svg"):
            render_report(out)
        assert main(["report", str(out)]) == 2
        assert "figures/amplitude.svg" in capsys.readouterr().err
        assert mine.read_bytes() == b"<svg>my drawing</svg>"
    finally:
        mine.unlink()
        assert "figures/amplitude.svg" in owned
        render_report(out)


def test_a_stale_svg_of_the_report_is_removed(page):
    out, _ = page
    stale = out / "figures" / "gone.svg"
    stale.write_bytes(b"<svg/>")
    outdir.claim(out, "figures/gone.svg", by="report")
    render_report(out)
    assert not stale.exists() and "figures/gone.svg" not in outdir.owned(out)


def test_a_small_runs_report_stays_small(page):
    out, _ = page
    assert (out / "report.html").stat().st_size < 450_000     # its figures as PNG (370 kB in base64); the SVGs stay out


def test_close_numbers_are_spread_apart_with_leaders_to_their_places(out):
    ds = handmade(store.read(out)[0])
    gap = figures.LABEL_GAP * float(np.ptp(ds["omega"].values))
    close = tuple({"kind": "jump", "omega": 1.0 + k * 0.3 * gap, "n": k + 1} for k in range(3))
    fig = draw(ds, Line("", {}, {}, marks=close))
    figures.png(fig)
    (strip,) = [c for ax in fig.axes for c in ax.child_axes if c.get_gid() == figures.MARK_STRIP]
    assert [t.get_text() for t in strip.get_xticklabels() if t.get_text()] == ["1", "2", "3"]
    places = strip.get_xticks()
    np.testing.assert_allclose(np.diff(places), gap)                 # spread to the gap, in order
    assert np.mean(places) == pytest.approx(np.mean([m["omega"] for m in close]))   # centred on the group
    leaders = [t for t in panels(fig)["samples"].texts if t.arrow_patch is not None]
    assert sorted(t.xy[0] for t in leaders) == pytest.approx([m["omega"] for m in close])   # each to its omega
    boxes = {link["n"]: link for link in figures.mark_links(fig)}
    assert sorted(boxes) == [1, 2, 3]
    for a, b in ((1, 2), (2, 3)):
        assert boxes[a]["left"] + boxes[a]["width"] - 1.0 <= boxes[b]["left"]    # side by side, not over


def test_spread_keeps_labels_apart_inside_the_range():
    assert diagram.spread([0.5, 1.0], 0.1, 0.0, 2.0) == [0.5, 1.0]                  # clear: where they belong
    assert diagram.spread([1.0, 1.0, 1.0], 0.1, 0.0, 2.0) == pytest.approx([0.9, 1.0, 1.1])
    assert diagram.spread([0.0, 0.01], 0.1, 0.0, 2.0) == pytest.approx([0.0, 0.1])  # pushed inside the range
    assert diagram.spread([1.95, 2.0, 2.0], 0.1, 0.0, 2.0) == pytest.approx([1.8, 1.9, 2.0])
    assert diagram.spread([], 0.1, 0.0, 1.0) == []


def test_print_stylesheet_keeps_figures_whole_and_opens_folded_tables(page):
    out, _ = page
    html = (out / "report.html").read_text(encoding="utf-8")
    block = html[html.index("@media print"):]
    block = block[:block.index("</style>")]
    assert re.search(r"details::details-content\s*\{[^}]*content-visibility:\s*visible", block)
    assert re.search(r"figure[^{]*\{[^}]*break-inside:\s*avoid", block)
    assert re.search(r"figure img\s*\{[^}]*max-height:\s*\d+mm", block)        # a figure fits one page
    assert re.search(r"nav[^{]*\{[^}]*display:\s*none", block)                 # no contents on paper
