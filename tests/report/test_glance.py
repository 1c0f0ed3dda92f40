"""The report's first screen for an engineer: the hazards table (speed
ranges to avoid, with each jump's size), rpm beside omega, the pinion-speed
axis of the omega figures, the key, and ``report.load_factor_limit``."""

from __future__ import annotations

import re
import textwrap

import numpy as np
import pytest
import xarray as xr

import bevel_taichi as bt
from bevel_taichi.cli import main
from bevel_taichi.model import units
from bevel_taichi.report import figures, hazards, key
from bevel_taichi.report.environment import environment


def sweep(n: int = 41) -> xr.Dataset:
    """A synthetic up-sweep over omega 0.4 .. 1.2: no impacts below 0.6, a
    jump at 0.8 onto a larger orbit, back-flank impacts above 1.0, chaos
    at 1.05 .. 1.1, F_max / f_g above 2 from the jump on."""
    omega = np.linspace(0.4, 1.2, n)
    big = omega > 0.8
    pp = np.where(big, 1.2, 0.3)
    x_min = 1.0 - pp / 2
    f_g = 0.05
    dlf = np.where(big, 4.5, 1.5)
    impact = np.where(omega < 0.6, "no_impact", np.where(omega > 1.0, "double_sided", "single_sided"))
    motion = np.where((omega >= 1.05) & (omega <= 1.1), "CH", "P1")
    return xr.Dataset({"x_n_min": ("omega", x_min), "x_n_max": ("omega", x_min + pp),
                       "F_max": ("omega", dlf * f_g), "failed": ("omega", np.zeros(n, bool)),
                       "impact": ("omega", impact), "motion": ("omega", motion)}, coords={"omega": omega})


FOLD = {"kind": "fold", "omega": 0.81, "omega_lo": 0.805, "omega_hi": 0.815, "from": "P1", "to": "P1",
        "direction": "up", "n": 2}


def test_hazards_name_every_range_with_its_speed():
    u = units()
    t = hazards.table(sweep(), {}, 0.05, u, 2.0, [FOLD])
    by_kind = {}
    for r in t["rows"]:
        by_kind.setdefault(r["kind"], []).append(r)
    assert set(by_kind) == {"impacts", "double_sided", "chaos", "load_factor", "jump"}
    (imp,) = by_kind["impacts"]
    assert imp["omega_lo"] == pytest.approx(0.6) and imp["omega_hi"] == pytest.approx(1.2)
    assert imp["rpm_lo"] == pytest.approx(float(u.rpm(0.6))) and imp["rpm_hi"] == pytest.approx(float(u.rpm(1.2)))
    (back,) = by_kind["double_sided"]
    assert back["omega_lo"] == pytest.approx(1.02)
    (chaos,) = by_kind["chaos"]
    assert (chaos["omega_lo"], chaos["omega_hi"]) == pytest.approx((1.06, 1.1))
    (load,) = by_kind["load_factor"]
    assert load["omega_lo"] == pytest.approx(0.82) and load["peak"] == pytest.approx(4.5)
    # the jump's size, before and after in the sweep's direction
    (jump,) = by_kind["jump"]
    assert jump["before"]["pp"] == pytest.approx(0.3) and jump["after"]["pp"] == pytest.approx(1.2)
    assert jump["before"]["dlf"] == pytest.approx(1.5) and jump["after"]["dlf"] == pytest.approx(4.5)
    assert "larger orbit" in jump["detail"] and "0.3 (30 µm) → 1.2 (120 µm)" in jump["detail"]
    assert "1.5 → 4.5" in jump["detail"]
    assert t["one_way"]


def test_a_down_sweep_reads_its_jump_from_above():
    ds = sweep()
    t = hazards.table(ds, {}, 0.05, units(), 2.0, [{**FOLD, "direction": "down"}], sweep="down")
    (jump,) = [r for r in t["rows"] if r["kind"] == "jump"]
    assert jump["before"]["pp"] == pytest.approx(1.2) and "smaller orbit" in jump["detail"]


def test_the_limit_moves_the_load_factor_rows():
    t = hazards.table(sweep(), {}, 0.05, units(), 5.0, [])
    assert not [r for r in t["rows"] if r["kind"] == "load_factor"]


def test_a_hysteresis_loop_says_which_orbit_each_sweep_sees():
    up, down = sweep(), sweep()
    down["x_n_max"] = down["x_n_min"] + 1.2        # the down sweep stays on the large orbit
    ds = xr.concat([up, down], dim=xr.DataArray(["up", "down"], dims="direction", name="direction"))
    loop = {"omega_lo": 0.6, "omega_hi": 0.8, "jump_up": 0.8, "jump_down": 0.6}
    t = hazards.table(ds, {"hysteresis": [loop]}, 0.05, units(), 2.0, [])
    (row,) = [r for r in t["rows"] if r["kind"] == "hysteresis"]
    assert (row["omega_lo"], row["omega_hi"]) == (0.6, 0.8)
    assert "up-sweep stays on the smaller orbit" in row["detail"]
    assert "down-sweep stays on the larger orbit" in row["detail"] and "down to ω 0.6" in row["detail"]
    assert not t["one_way"]


def test_the_speed_axis_is_in_rpm():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    ax.set_xlim(0.5, 1.0)
    figures.speed_axis(ax, units())
    (sec,) = [c for c in ax.child_axes if c.get_gid() == figures.SPEED_AXIS]
    fig.draw_without_rendering()
    lo, hi = sec.get_xlim()
    assert (lo, hi) == pytest.approx((float(units().rpm(0.5)), float(units().rpm(1.0))))
    assert "rpm" in sec.get_xlabel() and "Hz" in sec.get_xlabel()


def test_the_key_defines_what_the_page_shows_and_only_that():
    page = ("<html><style>.UN {}</style><body><p>P2 and CH (label change); the unresolved UN points;"
            " D<sub>KY</sub> = 1.2</p><table><tr><td>period doubling</td></tr></table></body></html>")
    found = {t["term"] for t in key.terms(page)}
    assert {"P1, P2, …, Pn", "CH", "UN", "label change", "D_KY", "period doubling"} <= found
    assert not found & {"QP", "DIV", "fold", "inverse period doubling", "Floquet |μ|max", "drifting"}
    html = key.with_key(page.replace("</body>", key.KEY_SLOT + "</body>"), environment())
    assert '<section id="key">' in html and 'id="key-un"' in html and "unresolved:" in html


SPEC = """\
name: limit
sweep:
  omega: {{start: 0.5, stop: 1.0, num: 3}}
report:
  auto_points: false
  load_factor_limit: {limit}
"""


def test_the_load_factor_limit_is_validated_with_its_place(tmp_path, capsys):
    path = tmp_path / "limit.yaml"
    path.write_text(textwrap.dedent(SPEC.format(limit=0.5)))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert re.search(r"limit\.yaml:6:\d+: report\.load_factor_limit", err), err
    path.write_text(textwrap.dedent(SPEC.format(limit=3.0)))
    assert bt.load_study(path).spec.report.load_factor_limit == 3.0


def test_the_limit_does_not_change_the_hash(tmp_path):
    path = tmp_path / "limit.yaml"
    hashes = []
    for limit in (2.0, 3.0):
        path.write_text(textwrap.dedent(SPEC.format(limit=limit)))
        hashes.append(bt.load_study(path).hash)
    path.write_text(textwrap.dedent(SPEC.format(limit=2.0)).replace("  load_factor_limit: 2.0\n", ""))
    hashes.append(bt.load_study(path).hash)
    assert len(set(hashes)) == 1


# --- the diagram as a reviewer reads it: legend inside, every number shown, UN faint ----------

def diagram_data(n: int = 60) -> xr.Dataset:
    """Poincaré samples of every motion group and impact regime along omega."""
    omega = np.linspace(0.1, 2.5, n)
    classes = np.array(["P1", "P2", "P3", "P4", "P8", "QP", "CH", "UN", "DIV", "P14"])[np.arange(n) % 10]
    rng = np.random.default_rng(1)
    ds = xr.Dataset({"poincare_x_n": (("omega", "sample"), rng.normal(1.0, 0.2, (n, 16))),
                     "motion": ("omega", classes), "failed": ("omega", classes == "DIV"),
                     "impact": ("omega", np.array(["no_impact", "single_sided", "double_sided"])[np.arange(n) % 3]),
                     "lle": ("omega", rng.normal(0, 0.02, n)), "lle_se": ("omega", np.full(n, 0.005))},
                    coords={"omega": omega})
    return ds


def _draw(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    return renderer


def test_the_legend_of_a_crowded_diagram_stays_inside_the_figure():
    from bevel_taichi.report import diagram
    from bevel_taichi.report.figures import Line

    kinds = ["grazing", "double_sided_onset", "jump", "period_doubling", "inverse_period_doubling",
             "chaos_onset", "chaos_exit", "period_change", "fold", "neimark_sacker"]
    marks = tuple({"kind": k, "omega": 0.2 + 0.2 * i, "n": i + 1} for i, k in enumerate(kinds))
    fig = diagram.bifurcation(diagram_data(), "x_n", "omega", [Line("", {}, {}, marks=marks)], units())
    renderer = _draw(fig)
    (legend,) = fig.legends
    box, frame = legend.get_window_extent(renderer), fig.bbox
    assert box.x0 >= frame.x0 - 0.5 and box.x1 <= frame.x1 + 0.5 and box.y1 <= frame.y1 + 0.5
    texts = [t for t in legend.get_texts()]
    assert "inverse period doubling" in [t.get_text() for t in texts]
    for t in texts:                                   # no entry cut at the edge
        assert t.get_window_extent(renderer).x1 <= frame.x1 + 0.5
    # the pinion-speed axis sits inside the figure too, its label clear of the omega label
    (speed,) = [c for ax in fig.axes for c in ax.child_axes if c.get_gid() == figures.SPEED_AXIS]
    label_box = speed.xaxis.label.get_window_extent(renderer)
    assert label_box.y0 >= frame.y0 - 0.5
    omega_label = [ax for ax in fig.axes if ax.get_xlabel()][-1].xaxis.label.get_window_extent(renderer)
    assert label_box.y1 <= omega_label.y0 + 0.5


def test_colliding_marks_show_every_number_without_overlap():
    from bevel_taichi.report import diagram
    from bevel_taichi.report.figures import Line

    ds = diagram_data()
    gap = figures.LABEL_GAP * float(np.ptp(ds["omega"].values))
    close = tuple({"kind": "period_doubling", "omega": 0.876 + k * 0.2 * gap, "n": k + 3} for k in range(3))
    fig = diagram.bifurcation(ds, "x_n", "omega", [Line("", {}, {}, marks=close)])
    figures.png(fig)
    renderer = fig.canvas.get_renderer()
    strips = [c for ax in fig.axes for c in ax.child_axes if c.get_gid() == figures.MARK_STRIP]
    labels = [t for s in strips for t in s.get_xticklabels() if t.get_text()]
    shown = sorted(int(n) for t in labels for n in t.get_text().split(","))
    assert shown == [3, 4, 5]                        # every number, none left out
    boxes = [t.get_window_extent(renderer) for t in labels]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not a.overlaps(b)
    assert sorted(link["n"] for link in figures.mark_links(fig)) == [3, 4, 5]


def test_unresolved_samples_are_fainter_than_decided_ones():
    from bevel_taichi.report import diagram
    from bevel_taichi.report.figures import Line

    fig = diagram.bifurcation(diagram_data(), "x_n", "omega", [Line("", {}, {})])
    from matplotlib.colors import to_hex

    alpha = {to_hex(a.get_markerfacecolor()): a.get_alpha() for a in fig.axes[0].lines if a.get_marker() == "o"}
    assert alpha[figures.MOTION_PALETTE["UN"].lower()] < min(v for k, v in alpha.items()
                                                            if k != figures.MOTION_PALETTE["UN"].lower())


def test_the_impact_figure_leaves_out_an_empty_back_panel_and_shares_the_sweep_range():
    from bevel_taichi.report import impacts

    omega = np.linspace(0.1, 2.5, 30)
    front = np.where(omega > 0.5, 1.0, 0.0)
    data = {"impacts_front": front, "impacts_back": np.zeros(30), "back_contact_fraction": np.zeros(30),
            "impact_velocity_max": front * 0.3, "impact_velocity_mean": front * 0.2}
    ds = xr.Dataset({k: ("omega", v) for k, v in data.items()}, coords={"omega": omega})
    fig = impacts.impacts(ds, "omega", units())
    main_axes = [ax for ax in fig.axes if ax.get_gid() != figures.SPEED_AXIS and ax not in
                 [c for a in fig.axes for c in a.child_axes]]
    assert len(main_axes) == 2                       # no back-contact panel: the back flanks never touch
    assert main_axes[0].get_xlim() == pytest.approx((0.1, 2.5))
    ds["back_contact_fraction"] = ("omega", np.where(omega > 2.0, 0.1, 0.0))
    assert len([ax for ax in impacts.impacts(ds, "omega").axes if not ax.get_gid()]) == 3


def test_the_first_use_of_each_term_links_to_its_definition():
    page = ('<html><head><title>UN</title></head><body><h2>UN and CH</h2><p>three UN points, then UN again;'
            ' <a href="#x">CH</a> and <code>CH</code></p><p>CH here, and a label change</p>'
            '<!-- contents -->' + key.KEY_SLOT + '<p>UN after the key</p></body></html>')
    html = key.with_key(page, environment())
    assert html.count('href="#key-un"') == 1 and 'three <a class="term" href="#key-un">UN</a> points' in html
    assert html.count('href="#key-ch"') == 1 and '<p><a class="term" href="#key-ch">CH</a> here' in html
    assert '<h2>UN and CH</h2>' in html and "<code>CH</code>" in html and "<title>UN</title>" in html
    assert '<a class="term" href="#key-label-change">label change</a>' in html
    assert "<!-- contents -->" in html and "<p>UN after the key</p>" in html
    assert 'id="key-un"' in html and 'id="key-ch"' in html


def test_a_study_without_an_omega_axis_has_no_speed_ranges():
    ds = sweep().rename({"omega": "xi_p"})
    t = hazards.table(ds, {}, 0.05, None, 2.0, [])
    assert t["rows"] == [] and not t["along"]


UNITS_SPEC = """\
name: units
sweep:
  omega: {{start: 0.5, stop: 1.0, num: 3}}
report:
  auto_points: false
  units: {units}
"""


def test_report_units_are_validated_with_their_place_and_leave_the_hash(tmp_path, capsys):
    path = tmp_path / "units.yaml"
    path.write_text(UNITS_SPEC.format(units="rpm"))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert re.search(r"units\.yaml:6:\d+: report\.units", err) and "Traceback" not in err, err
    hashes = set()
    for choice in ("physical", "dimensionless"):
        path.write_text(UNITS_SPEC.format(units=choice))
        study = bt.load_study(path)
        assert study.spec.report.units == choice
        hashes.add(study.hash)
    path.write_text(UNITS_SPEC.format(units="x").replace("  units: x\n", ""))
    assert bt.load_study(path).spec.report.units == "dimensionless"       # the article's axis by default
    assert len(hashes) == 1


def test_physical_units_put_the_pinion_speed_on_the_main_axis():
    from bevel_taichi.report import diagram
    from bevel_taichi.report.figures import Line

    u = units()
    fig = diagram.bifurcation(diagram_data(), "x_n", "omega", [Line("", {}, {})], figures.physical_first(u))
    fig.draw_without_rendering()
    main_ax = [ax for ax in fig.axes if ax.get_xlabel()][-1]
    assert "rpm" in main_ax.get_xlabel()
    ticks = [w for w in main_ax.get_xticks() if 0.1 <= w <= 2.5]
    speeds = np.asarray(u.rpm(ticks))
    np.testing.assert_allclose(speeds, np.round(speeds / 1000) * 1000, atol=1e-6)     # round speeds
    labels = [t.get_text() for t in main_ax.get_xticklabels() if t.get_text()]
    assert f"{float(speeds[1]):.0f}" in labels
    (sec,) = [c for ax in fig.axes for c in ax.child_axes if c.get_gid() == figures.SPEED_AXIS]
    assert sec.get_xlabel().startswith("ω") and sec.get_xlim() == pytest.approx(main_ax.get_xlim())
