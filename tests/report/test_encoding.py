"""The report's PNG encoding (figures.png): lossless, opaque figures as RGB,
a figure with transparency keeps its alpha channel; the render's frozen
heap (render.frozen_heap) leaves nothing frozen."""

from __future__ import annotations

import io

import numpy as np
from matplotlib.figure import Figure
from PIL import Image

from bevel_taichi.report import figures


def _figure(facecolor="white") -> Figure:
    fig = Figure(figsize=(3, 2), dpi=figures.DPI, facecolor=facecolor)
    ax = fig.subplots()
    ax.plot(np.linspace(0, 1, 50), np.sin(np.linspace(0, 6, 50)), marker="o")
    ax.set_title("a title")
    return fig


def test_opaque_figure_is_rgb_and_lossless():
    fig = _figure()
    data = figures.png(fig)
    image = Image.open(io.BytesIO(data))
    assert image.mode == "RGB" and image.size == (390, 260)
    assert np.allclose(image.info["dpi"], figures.DPI, atol=0.01)
    drawn = np.asarray(fig.canvas.buffer_rgba())
    assert np.array_equal(np.asarray(image), drawn[..., :3])       # every pixel as drawn
    assert "Software" not in image.info


def test_transparent_figure_keeps_alpha():
    fig = _figure(facecolor="none")
    image = Image.open(io.BytesIO(figures.png(fig)))
    assert image.mode == "RGBA"
    assert np.array_equal(np.asarray(image), np.asarray(fig.canvas.buffer_rgba()))
    assert np.asarray(image)[..., 3].min() == 0


def test_frozen_heap_hands_everything_back():
    """Inside the block the objects made before it are frozen; after it
    nothing stays frozen, so a cycle that dies later is collected."""
    import gc
    import weakref

    from bevel_taichi.report.render import frozen_heap

    class Node:
        pass

    node = Node()
    node.self = node                      # a reference cycle made before the block
    alive = weakref.ref(node)
    with frozen_heap():
        assert gc.get_freeze_count() > 0
    assert gc.get_freeze_count() == 0
    del node
    gc.collect()
    assert alive() is None
