"""The trajectory figure (figures.point) on its fixed grid: every panel's
labels stay inside the figure whatever the data's scale; each format is one
draw of a figure (figures.png, figures.svg)."""

from __future__ import annotations

import matplotlib as mpl
import numpy as np
import pytest

from bevel_taichi.report import figures


def _data(scale: float, offset: float) -> dict:
    t = np.linspace(0.0, 40.0, 2048)
    x = offset + scale * np.sin(t)
    order = np.linspace(0.0, 10.0, 512)
    return {"t": t, "x_n": x, "v_n": scale * np.cos(t), "F": 1e3 * scale * np.cos(t),
            "poincare_x_n": x[::64], "poincare_v_n": scale * np.cos(t[::64]),
            "order": order, "amplitude": scale * np.exp(-order)}


@pytest.mark.parametrize("scale, offset", [(1e-3, 1.07), (0.6, 0.0), (25.0, -120.0)])
def test_every_label_lies_inside_the_figure(scale, offset):
    fig = figures.point(_data(scale, offset), "ω = 0.31", b=1.0)
    figures.png(fig)
    renderer = fig.canvas.get_renderer()
    page = fig.bbox
    for ax in fig.axes:
        box = ax.get_tightbbox(renderer)
        assert box.x0 >= page.x0 - 0.5 and box.x1 <= page.x1 + 0.5, (ax.get_title(), box, page)
        assert box.y0 >= page.y0 - 0.5 and box.y1 <= page.y1 + 0.5, (ax.get_title(), box, page)
    panels = [ax for ax in fig.axes if ax.get_title()]
    for i, a in enumerate(panels):        # the panels' labelled boxes do not overlap
        for b in panels[i + 1:]:
            assert not a.get_tightbbox(renderer).overlaps(b.get_tightbbox(renderer)), (a.get_title(), b.get_title())


def _constrained_figure():
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6, 3), layout="constrained")
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1e4])
    ax.set_ylabel("a long label to make room for")
    return fig


def test_svg_is_the_one_savefig_draws_in_a_single_draw(monkeypatch):
    """figures.svg paints once (the constrained layout solved inside that
    draw) and gives the bytes that savefig's two draws give."""
    import io

    from matplotlib.figure import Figure
    expected = io.BytesIO()
    with mpl.rc_context({"svg.hashsalt": figures.STYLE["svg.hashsalt"]}):
        _constrained_figure().savefig(expected, format="svg", metadata={"Creator": "bevel-taichi", "Date": None,
                                                                         "Format": None, "Type": None})
    draws = []
    real = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: (draws.append(1), real(self, renderer))[1])
    fig = _constrained_figure()
    fig.set_dpi(figures.DPI)
    assert figures.svg(fig) == expected.getvalue()
    assert len(draws) == 1 and fig.dpi == figures.DPI      # one draw; the figure keeps its DPI


def test_each_format_draws_a_figure_once(monkeypatch):
    """A figure with a constrained layout is drawn once per format (the
    layout solved inside that draw), not a layout draw and a paint each."""
    from matplotlib.figure import Figure

    from bevel_taichi.model import units
    from bevel_taichi.report import impacts
    import xarray as xr

    omega = np.linspace(0.1, 2.5, 30)
    names = ("impacts_front", "impacts_back", "back_contact_fraction", "impact_velocity_max",
             "impact_velocity_mean")
    ds = xr.Dataset({k: ("omega", np.linspace(0, 1, 30)) for k in names}, coords={"omega": omega})
    draws = []
    real = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: (draws.append(type(renderer).__name__),
                                                                 real(self, renderer))[1])
    fig = impacts.impacts(ds, "omega", units())
    assert fig.get_layout_engine() is not None
    assert figures.png(fig)[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(draws) == 1
    fig = impacts.impacts(ds, "omega", units())
    assert figures.svg(fig).lstrip().startswith(b"<?xml")
    assert len(draws) == 2


@pytest.mark.filterwarnings("ignore:Data has no positive values")
def test_a_kept_figure_draws_each_trajectory_as_a_new_figure_does():
    """figures.PointFigure: trajectories of other scales, with backlash
    edges inside, outside or absent, shown one after another on one kept
    figure give, pixel for pixel, the PNG that a new figure gives."""
    cases = [(_data(0.6, 0.0), 1.0), (_data(1e-3, 1.07), 1.0), (_data(25.0, -120.0), None), (_data(0.6, 0.2), 0.5)]
    flat = _data(0.6, 0.0)
    flat["amplitude"] = np.zeros_like(flat["amplitude"])      # no positive amplitude: the y axis scales itself
    cases.append((flat, 1.0))
    kept = figures.PointFigure(force=True)
    for data, b in cases:
        assert figures.png(kept.show(data, "ω = 0.31", b=b)) == figures.png(figures.point(data, "ω = 0.31", b=b))
    without = {k: v for k, v in cases[0][0].items() if k != "F"}
    kept = figures.PointFigure(force=False)
    assert figures.png(kept.show(without, "t", b=1.0)) == figures.png(figures.point(without, "t", b=1.0))
    with pytest.raises(ValueError, match="force"):
        kept.show(cases[0][0], "t")
