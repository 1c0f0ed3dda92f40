"""Figures drawn by the report's worker process are the figures drawn here,
byte for byte, whichever process ends up drawing each of them."""

from __future__ import annotations

import os

import numpy as np
import pytest
from matplotlib.figure import Figure

from bevel_taichi.report import drawing
from bevel_taichi.report.render import FigureSet

PARENT = os.getpid()


def _curve(k: float) -> Figure:
    fig = Figure(figsize=(3, 2), dpi=60)
    t = np.linspace(0, 6, 200)
    fig.add_subplot().plot(t, np.sin(k * t))
    return fig


def _dies_in_the_worker(k: float) -> Figure:
    if os.getpid() != PARENT:
        os._exit(3)
    return _curve(k)


@pytest.fixture
def idle(monkeypatch):
    """A machine with a core to spare, whatever the load of this one."""
    monkeypatch.setattr(drawing, "_idle_cores", lambda: 1.0)


def test_no_worker_for_fewer_than_two_figures(idle):
    with drawing.pool(1) as executor:
        assert executor is None


def test_no_worker_on_a_busy_machine(monkeypatch):
    monkeypatch.setattr(drawing, "_idle_cores", lambda: 0.2)
    with drawing.pool(6) as executor:
        assert executor is None


@pytest.mark.skipif(not hasattr(os, "fork") or len(os.sched_getaffinity(0)) < 2, reason="needs fork and 2 cores")
def test_the_worker_draws_the_same_bytes_and_the_entries_keep_their_order(idle):
    here = [drawing.drawn(_curve, (k,)) for k in (1.0, 2.0, 3.0, 4.0)]
    with drawing.pool(4) as executor:
        assert executor is not None
        figs = FigureSet(executor)
        entries = [figs.add_later(f"c{k:.0f}", _curve, (k,), "caption", "alt") for k in (1.0, 2.0, 3.0)]
        figs.add("c4", _curve(4.0), "caption", "alt")
        figs.finish()
    assert list(figs.files) == ["c1.png", "c1.svg", "c2.png", "c2.svg", "c3.png", "c3.svg", "c4.png", "c4.svg"]
    for i, entry in enumerate(entries):
        assert entry["src"] == here[i][0] == figs.files[f"c{i + 1}.png"]
        assert figs.files[f"c{i + 1}.svg"] == here[i][1]
    assert figs.files["c4.png"] == here[3][0] and figs.files["c4.svg"] == here[3][1]


@pytest.mark.skipif(not hasattr(os, "fork") or len(os.sched_getaffinity(0)) < 2, reason="needs fork and 2 cores")
def test_a_worker_that_dies_leaves_its_figures_to_this_process(idle):
    with drawing.pool(2) as executor:
        pending = [drawing.Pending(executor, _dies_in_the_worker, (k,)) for k in (1.0, 2.0)]
        results = [p.result() for p in pending]
    assert [r[0] for r in results] == [drawing.drawn(_curve, (k,))[0] for k in (1.0, 2.0)]
