"""The trajectory figure (figures.point) on its fixed grid: every panel's
labels stay inside the figure whatever the data's scale, and the SVG saved
after the PNG keeps the PNG's layout (figures.png solves it once)."""

from __future__ import annotations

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


def test_svg_keeps_the_layout_the_png_drew(monkeypatch):
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine
    solves = []
    solve = ConstrainedLayoutEngine.execute
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", lambda self, fig: (solves.append(1), solve(self, fig))[1])
    fig = Figure(figsize=(6, 3), layout="constrained")
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1e4])
    ax.set_ylabel("a long label to make room for")
    figures.png(fig)
    solved = ax.get_position().bounds
    figures.svg(fig)
    assert len(solves) == 1                      # solved once, at the PNG's draw, not again for the SVG
    assert ax.get_position().bounds == solved


def test_each_format_draws_a_figure_once(monkeypatch):
    """The PNG's one draw solves the constrained layout and keeps it: the
    SVG after it is one draw more, not a layout draw and a paint each."""
    from matplotlib.figure import Figure

    from bevel_taichi.model import units
    from bevel_taichi.report import impacts
    import xarray as xr

    omega = np.linspace(0.1, 2.5, 30)
    names = ("impacts_front", "impacts_back", "back_contact_fraction", "impact_velocity_max",
             "impact_velocity_mean")
    ds = xr.Dataset({k: ("omega", np.linspace(0, 1, 30)) for k in names}, coords={"omega": omega})
    fig = impacts.impacts(ds, "omega", units())
    assert fig.get_layout_engine() is not None
    draws = []
    real = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: (draws.append(type(renderer).__name__),
                                                                 real(self, renderer))[1])
    assert figures.png(fig)[:8] == b"\x89PNG\r\n\x1a\n"
    assert figures.svg(fig).lstrip().startswith(b"<?xml")
    assert len(draws) == 2
