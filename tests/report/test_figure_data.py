"""Every figure draws all of its data: the number of samples each artist
holds is the number the results give (a cheaper artist, a decimation or a
histogram image must keep them), on a hand-made Dataset, without a run."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from matplotlib.collections import QuadMesh

from bevel_taichi.report import diagram, figures, impacts, spectrum
from bevel_taichi.report.figures import Line

N, SAMPLES, ORDERS = 60, 12, 129
CLASSES = np.array((["P1"] * 20) + (["P2"] * 15) + (["CH"] * 15) + (["P1"] * 10))


@pytest.fixture(scope="module")
def ds() -> xr.Dataset:
    rng = np.random.default_rng(7)
    omega = np.linspace(0.2, 2.2, N)
    poincare = 1.0 + 0.1 * rng.standard_normal((N, SAMPLES))
    poincare[3, 5] = np.nan                                     # one sample missing
    order = np.linspace(0.0, 16.0, ORDERS)
    amp = np.exp(-order)[None, :] * (1.0 + omega[:, None])
    amp[:, 0] = 0.0                                             # no mean: no colour there
    front = np.where(omega > 1.0, 1.0, 0.0)
    return xr.Dataset({
        "poincare_x_n": (("omega", "sample"), poincare),
        "motion": ("omega", CLASSES),
        "failed": ("omega", np.zeros(N, bool)),
        "x_n_max": ("omega", poincare.max(axis=1, initial=-np.inf, where=np.isfinite(poincare)) + 0.05),
        "x_n_min": ("omega", poincare.min(axis=1, initial=np.inf, where=np.isfinite(poincare)) - 0.05),
        "spectrum_x_n": (("omega", "order"), amp),
        "impacts_front": ("omega", front), "impacts_back": ("omega", 0.5 * front),
        "back_contact_fraction": ("omega", 0.1 * front),
        "impact_velocity_max": ("omega", np.where(front > 0, omega, np.nan)),
        "impact_velocity_mean": ("omega", np.where(front > 0, 0.5 * omega, np.nan)),
    }, coords={"omega": omega, "order": order, "sample": np.arange(SAMPLES)})


def test_the_diagram_draws_every_poincare_sample_in_its_class_colour(ds):
    fig = diagram.bifurcation(ds, "x_n", "omega", [Line("", {}, {})])
    figures.png(fig)
    clouds = [a for a in fig.axes[0].lines if a.get_marker() == "o"]
    drawn = {}
    for a in clouds:
        x, y = np.asarray(a.get_xdata(), float), np.asarray(a.get_ydata(), float)
        drawn[a.get_markerfacecolor()] = drawn.get(a.get_markerfacecolor(), 0) + int(np.isfinite(y).sum())
        assert x.size == y.size
    expected = {}
    for group in ("P1", "P2", "CH"):
        rows = np.array([figures.motion_group(c) == group for c in CLASSES])
        colour = figures.MOTION_PALETTE[group]
        expected[colour] = int(np.isfinite(ds["poincare_x_n"].values[rows]).sum())
    assert {str(k): v for k, v in drawn.items()} == expected
    assert sum(expected.values()) == N * SAMPLES - 1


def test_the_trajectory_figure_draws_every_sample():
    t = np.linspace(0.0, 40.0, 2048)
    data = {"t": t, "x_n": np.sin(t), "v_n": np.cos(t), "F": np.cos(t), "poincare_x_n": np.sin(t[::16]),
            "poincare_v_n": np.cos(t[::16]), "order": np.linspace(0.0, 16.0, 1025),
            "amplitude": np.exp(-np.linspace(0.0, 16.0, 1025))}
    kept = figures.PointFigure(True)
    fig = kept.show(data, "ω = 1", b=1.0)
    figures.png(fig)
    assert [len(line.get_xdata()) for line in (kept.history, kept.force_line, kept.phase, kept.orbit)] == [2048] * 4
    assert len(kept.section.get_xdata()) == 128 and len(kept.spectrum.get_xdata()) == 1025


def test_the_spectrum_map_colours_every_cell_up_to_its_last_order(ds):
    fig = spectrum.spectrum_map(ds, "omega")
    figures.png(fig)
    mesh, = [c for ax in fig.axes if ax.get_ylabel().startswith("order") for c in ax.collections
             if isinstance(c, QuadMesh)]
    shown = int((ds["order"].values <= spectrum.MAX_ORDER).sum())
    cells = np.ma.asarray(mesh.get_array())
    assert cells.shape == (shown, N)
    assert int(np.isfinite(cells.filled(np.nan)).sum()) == (shown - 1) * N     # all but the zero mean


def test_the_impact_figure_draws_every_point(ds):
    fig = impacts.impacts(ds, "omega")
    figures.svg(fig)
    counts = [len(line.get_xdata()) for ax in fig.axes for line in ax.lines if len(line.get_xdata()) > 1]
    assert counts and all(c == N for c in counts)
