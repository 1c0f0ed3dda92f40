"""The spectrum map: the amplitude spectrum of x_n (results variable
``spectrum_x_n``, stored by :mod:`bevel_taichi.dense_windows`) against ω and the
frequency order, a Campbell-style colour map in log amplitude, one panel per
line (at most :data:`MAX_PANELS`, evenly chosen). A harmonic of the mesh
frequency is a horizontal band at an integer order, a period-n motion adds
bands at multiples of 1/n, quasi-periodic and chaotic motion a spread."""

from __future__ import annotations

import functools
import itertools

import numpy as np
from matplotlib.figure import Figure

from ..model import SYMBOLS
from .figures import WIDTH, label, span, speed_axis, styled
from .tables import values_label

__all__ = ["DECADES", "MAX_ORDER", "MAX_PANELS", "section", "spectrum_map", "spectrum_panels"]

MAX_PANELS = 3
#: Orders shown (the stored spectrum reaches the Nyquist order 16).
MAX_ORDER = 6.0
#: Decades of amplitude below the map's largest that the colours span.
DECADES = 6


def spectrum_panels(ds, x: str, var: str = "spectrum_x_n", most: int = MAX_PANELS) -> list[tuple[str, dict]]:
    """(label, isel) of each combination of the dims of ``var`` other than
    ``x`` and ``order``, at most ``most`` of them, evenly spaced."""
    others = [d for d in ds[var].dims if d not in (x, "order")]
    combos = list(itertools.product(*(range(ds.sizes[d]) for d in others)))
    if len(combos) > most:
        combos = [combos[i] for i in np.unique(np.linspace(0, len(combos) - 1, most).round().astype(int))]
    out = []
    for combo in combos:
        isel = dict(zip(others, combo))
        values = {d: ds[d].values[i] for d, i in isel.items()}
        text = ", ".join(str(v) if d == "direction" else values_label({d: float(v)}) for d, v in values.items())
        out.append((text, isel))
    return out


@styled
def spectrum_map(ds, x: str, units=None) -> Figure:
    """One colour map per panel: log10 amplitude of x_n over (x, order);
    a pinion-speed axis under the last when ``units`` is given and x is omega."""
    panels = spectrum_panels(ds, x)
    fig = Figure(figsize=(WIDTH, 0.8 + 2.6 * len(panels)), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    order = ds["order"].values
    keep = order <= MAX_ORDER
    values = ds["spectrum_x_n"].values.astype(float)
    positive = values[np.isfinite(values) & (values > 0)]
    top = float(np.log10(positive.max())) if positive.size else 0.0
    mesh = None
    for ax, (text, isel) in zip(axes, panels):
        amp = ds["spectrum_x_n"].isel(isel).transpose(x, "order")
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.log10(np.where(amp.values > 0, amp.values, np.nan))[:, keep]
        mesh = ax.pcolormesh(ds[x].values, order[keep], z.T, shading="nearest", cmap="cividis",
                             vmin=top - DECADES, vmax=top, rasterized=True)
        ax.set(ylabel="order (frequency / mesh frequency)", title=text or None)
        ax.grid(False)
    axes[-1].set_xlim(span(ds[x].values))
    axes[-1].set_xlabel(label(x))
    speed_axis(axes[-1], units if x == "omega" else None)
    if mesh is not None:
        fig.colorbar(mesh, ax=list(axes), label=f"log₁₀ amplitude of {SYMBOLS['x_n']}", shrink=0.9)
    return fig


def section(ds, summary: dict, add, units=None) -> dict | None:
    """The spectrum map's context (None when the results hold no
    ``spectrum_x_n``): the figure (through ``add``, the render's figure
    registry) and the window it was computed over."""
    if "spectrum_x_n" not in ds:
        return None
    x = "omega" if "omega" in ds["spectrum_x_n"].dims else ds["spectrum_x_n"].dims[0]
    window = summary.get("spectrum_map") or {}
    fig = add("spectrum_map", functools.partial(spectrum_map, ds, x, units),
              f"Spectrum map: amplitude spectrum of {SYMBOLS['x_n']} (Hann window) against {SYMBOLS.get(x, x)} "
              f"and the frequency order, log colour scale ({DECADES} decades)", f"spectrum map over {x}")
    return {"figure": fig, "periods": window.get("periods"), "samples": window.get("samples_per_period"),
            "seconds": window.get("seconds"), "max_order": MAX_ORDER}
