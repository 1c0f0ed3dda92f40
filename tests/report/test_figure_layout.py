"""Every figure of the report, as a reviewer reads it: each text (titles,
labels, tick labels, legend entries, mark numbers) lies inside the figure
and overlaps no other; axes that share omega span the sweep's range; the
trajectory panels scale to the orbit; a multi-line diagram's title sits with
its own panel; the branch diagram has the pinion-speed axis."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from matplotlib.axis import Axis
from matplotlib.text import Text

from bevel_taichi.model import units
from bevel_taichi.report import branches, diagram, figures, impacts, spectrum
from bevel_taichi.report.figures import Line

OMEGA = np.linspace(0.1, 2.5, 80)


def sweep(xi=(0.08, 0.1)) -> xr.Dataset:
    """A two-line sweep with every variable the figures draw."""
    n, m = OMEGA.size, len(xi)
    rng = np.random.default_rng(2)
    classes = np.array(["P1", "P2", "P3", "P4", "P8", "QP", "CH", "UN", "P14", "P1"])[np.arange(n) % 10]
    big = np.where(OMEGA > 0.647, 1.34, 1.17)
    front = np.where(OMEGA > 0.52, 1.0, 0.0)
    dims = ("xi_p", "omega")
    data = {
        "poincare_x_n": (dims + ("sample",), rng.normal(0.8, 0.2, (m, n, 16))),
        "motion": (dims, np.tile(classes, (m, 1))), "failed": (dims, np.zeros((m, n), bool)),
        "impact": (dims, np.tile(np.where(OMEGA > 0.52, "single_sided", "no_impact"), (m, 1))),
        "lle": (dims, rng.normal(0, 0.02, (m, n))), "lle_se": (dims, np.full((m, n), 0.005)),
        "x_n_max": (dims, np.tile(big, (m, 1))), "x_n_min": (dims, np.tile(2.0 - big - 0.5, (m, 1))),
        "x_n_rms": (dims, np.tile(big * 0.8, (m, 1))), "F_rms": (dims, np.tile(big * 0.1, (m, 1))),
        "F_max": (dims, np.tile(big * 0.2, (m, 1))),
        "impacts_front": (dims, np.tile(front, (m, 1))), "impacts_back": (dims, np.zeros((m, n))),
        "back_contact_fraction": (dims, np.zeros((m, n))),
        "impact_velocity_max": (dims, np.tile(front * 0.3, (m, 1))),
        "impact_velocity_mean": (dims, np.tile(front * 0.2, (m, 1))),
        "spectrum_x_n": (dims + ("order",), rng.uniform(1e-6, 1e-2, (m, n, 40))),
    }
    return xr.Dataset(data, coords={"omega": OMEGA, "xi_p": list(xi), "order": np.linspace(0, 8, 40)})


#: Located points as in the seed baseline: three within 0.011 of each other.
MARKS = ({"kind": "grazing", "omega": 0.521}, {"kind": "jump", "omega": 0.647},
         {"kind": "period_doubling", "omega": 0.876}, {"kind": "inverse_period_doubling", "omega": 0.882},
         {"kind": "period_doubling", "omega": 0.887}, {"kind": "chaos_onset", "omega": 1.30},
         {"kind": "chaos_exit", "omega": 1.52}, {"kind": "fold", "omega": 2.49})


def lines(ds) -> list[Line]:
    out = []
    for i, xi in enumerate(ds["xi_p"].values):
        marks = tuple({**m, "n": len(MARKS) * i + k + 1} for k, m in enumerate(MARKS))
        out.append(Line(f"ξₚ = {xi:g}", {"xi_p": i}, {"xi_p": float(xi)}, marks=marks))
    return out


def texts(fig, renderer) -> list[tuple[str, object]]:
    """(text, window box) of every text ``fig`` draws: the tick labels an
    axis draws at its limits (a tick beyond them keeps a stale label that is
    never drawn), and every other visible, non-empty text."""
    drawn, ticks = [], set()
    for axis in fig.findobj(Axis):
        for tick in axis.get_major_ticks() + axis.get_minor_ticks():
            ticks.update((tick.label1, tick.label2))
        if axis.get_visible() and axis.axes.get_visible() and axis.axes.axison:
            drawn += [label for tick in axis._update_ticks() for label in (tick.label1, tick.label2)]
    drawn += [t for t in fig.findobj(Text) if t not in ticks]
    return [(t.get_text(), t.get_window_extent(renderer)) for t in drawn
            if t.get_visible() and t.get_text().strip() and t.get_figure(root=True) is fig]


def layout_problems(fig) -> list[str]:
    """Texts outside the figure or overlapping another (after drawing it as the report does)."""
    figures.png(fig)
    renderer = fig.canvas.get_renderer()
    page, found = fig.bbox, texts(fig, renderer)
    problems = [f"outside: {s!r}" for s, box in found
                if box.x0 < page.x0 - 0.5 or box.x1 > page.x1 + 0.5 or box.y0 < page.y0 - 0.5
                or box.y1 > page.y1 + 0.5]
    for i, (a, box_a) in enumerate(found):
        for b, box_b in found[i + 1:]:
            inner = box_a.intersection(box_a, box_b)
            if inner is not None and inner.width > 1.0 and inner.height > 1.0:
                problems.append(f"overlap: {a!r} and {b!r}")
    return problems


def branch_data():
    """Two branches of a continuation over omega, stable then unstable, with a fold and a flip."""
    p = np.concatenate([np.linspace(0.55, 1.05, 30), np.linspace(0.8, 1.05, 20)])
    bds = xr.Dataset({"omega": ("point", p), "poincare_x_n": ("point", np.sin(p)),
                      "branch_index": ("point", np.r_[np.zeros(30, int), np.ones(20, int)]),
                      "stable": ("point", p < 0.9),
                      "special_kind": ("special", np.array(["fold", "period_doubling"])),
                      "special_omega": ("special", [0.9, 0.8]), "special_branch": ("special", [0, 1]),
                      "special_poincare_x_n": (("special", "sample"), [[0.78, np.nan], [0.7, 0.72]])})
    body = {"parameter": "omega", "line_keys": [], "range": [0.55, 1.05],
            "branches": [{"id": 0, "period": 1}, {"id": 1, "period": 2}]}
    return bds, body


def all_figures():
    ds, u = sweep(), units()
    one = ds.isel(xi_p=0)
    t = np.linspace(0, 60, 3000)
    point = {"t": t, "x_n": 1.07 + 0.01 * np.sin(t), "v_n": 0.01 * np.cos(t), "F": 0.06 + 0.01 * np.sin(t),
             "poincare_x_n": 1.07 + 0.01 * np.sin(t[::100]), "poincare_v_n": 0.01 * np.cos(t[::100]),
             "order": np.linspace(0, 10, 200), "amplitude": np.exp(-np.linspace(0, 10, 200))}
    return {
        "diagram": diagram.bifurcation(ds, "x_n", "omega", lines(ds), u),
        "amplitudes": figures.amplitudes(ds, "omega", lines(ds), [0.05, 0.05], u),
        "impacts": impacts.impacts(one, "omega", u),
        "spectrum": spectrum.spectrum_map(ds, "omega", u),
        "point": figures.point(point, "ω = 0.31", b=1.0),
        "branches": branches.diagram(*branch_data(), units=u),
    }


@pytest.fixture(scope="module")
def drawn():
    """Every figure, drawn once (its layout solved), whichever test asks first."""
    made = all_figures()
    for fig in made.values():
        figures.png(fig)
    return made


@pytest.mark.parametrize("name", ["diagram", "amplitudes", "impacts", "spectrum", "point", "branches"])
def test_every_text_is_inside_the_figure_and_clear_of_the_others(drawn, name):
    assert layout_problems(drawn[name]) == []


def test_the_checker_sees_a_clipped_legend_and_an_overlap():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    ax.text(0.5, 0.5, "one label", transform=ax.transAxes)
    ax.text(0.52, 0.5, "one label again", transform=ax.transAxes)
    ax.legend(handles=[figures.Patch(label="a long entry that runs off the edge")], loc="center left",
              bbox_to_anchor=(0.9, 0.5))
    found = layout_problems(fig)
    assert any(p.startswith("overlap") for p in found) and any(p.startswith("outside") for p in found)


def _omega_axes(fig):
    children = {c for ax in fig.axes for c in ax.child_axes}
    return [ax for ax in fig.axes if ax not in children and ax.get_visible() and ax.axison
            and ax.get_label() != "<colorbar>"]


@pytest.mark.parametrize("name", ["diagram", "amplitudes", "impacts", "spectrum"])
def test_axes_against_omega_share_the_sweeps_range(drawn, name):
    for ax in _omega_axes(drawn[name]):
        assert ax.get_xlim() == pytest.approx((0.1, 2.5)), (name, ax.get_ylabel())


def test_the_branch_diagram_spans_its_range_with_a_speed_axis(drawn):
    fig = drawn["branches"]
    assert [c for ax in fig.axes for c in ax.child_axes if c.get_gid() == figures.SPEED_AXIS]
    assert _omega_axes(fig)[0].get_xlim() == pytest.approx((0.55, 1.05))


def test_close_marks_get_distinct_labels_and_each_line_its_own_title(drawn):
    fig = drawn["diagram"]
    renderer = fig.canvas.get_renderer()
    strips = [c for ax in fig.axes for c in ax.child_axes if c.get_gid() == figures.MARK_STRIP]
    shown = [t.get_text() for s in strips for t in s.get_xticklabels() if t.get_text()]
    assert shown == [str(n) for n in range(1, 2 * len(MARKS) + 1)]      # every number, one each
    samples = [ax for ax in fig.axes if ax.get_title(loc="left")]
    assert [ax.get_title(loc="left") for ax in samples] == ["ξₚ = 0.08", "ξₚ = 0.1"]
    others = [ax for ax in _omega_axes(fig) if ax not in samples]
    for ax in samples:           # the title is nearer its own panel's top than any panel above it
        title = ax.title if ax.title.get_text() else ax._left_title
        y = title.get_window_extent(renderer).y0
        own = y - ax.get_window_extent(renderer).y1
        above = [o.get_window_extent(renderer).y0 - y for o in others if o.get_window_extent(renderer).y0 > y]
        assert not above or own < min(above), ax.get_title(loc="left")


def test_the_diagram_shows_the_windows_peak_beside_the_samples(drawn):
    fig = drawn["diagram"]
    ax = next(ax for ax in fig.axes if ax.get_title(loc="left") == "ξₚ = 0.08")
    peak = [a for a in ax.lines if a.get_color() == diagram.ENVELOPE_COLOUR]
    assert len(peak) == 2                                     # peak and trough, one direction
    top = max(peak, key=lambda a: np.nanmax(a.get_ydata()))
    y = np.asarray(top.get_ydata())
    assert y[OMEGA < 0.647].max() == pytest.approx(1.17) and y[OMEGA > 0.647].min() == pytest.approx(1.34)
    assert ax.get_ylim()[1] >= 1.34                           # inside the panel's range


def test_the_phase_portrait_scales_to_a_small_orbit(drawn):
    fig = drawn["point"]
    phase = next(ax for ax in fig.axes if ax.get_title() == "phase portrait")
    lo, hi = phase.get_xlim()
    assert 1.05 < lo < 1.06 and 1.08 < hi < 1.09            # the orbit's 1.06 .. 1.08, not -1 .. 1.5
    assert any("+b = +1" in t.get_text() and "−b = −1" in t.get_text() for t in phase.texts)   # named, beside


def test_amplitudes_read_in_micrometres_and_newtons(drawn):
    fig, u = drawn["amplitudes"], units()
    sides = {c.get_ylabel(): c for ax in fig.axes for c in ax.child_axes if c.get_ylabel() in ("µm", "N")}
    assert set(sides) == {"µm", "N"}
    lo, hi = sides["µm"].get_ylim()
    parent = next(ax for ax in fig.axes if sides["µm"] in ax.child_axes)
    assert (lo, hi) == pytest.approx(tuple(float(u.micrometres(v)) for v in parent.get_ylim()))
    lo, hi = sides["N"].get_ylim()
    parent = next(ax for ax in fig.axes if sides["N"] in ax.child_axes)
    assert (lo, hi) == pytest.approx(tuple(float(u.newtons(v)) for v in parent.get_ylim()))
