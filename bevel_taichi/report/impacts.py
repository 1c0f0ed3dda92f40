"""The impact statistics figure: entries into contact per mesh period on the
front and back flanks, the share of time in back-side contact, and the
largest and mean impact velocity |v_n| at an entry (results variables
``impacts_front``, ``impacts_back``, ``back_contact_fraction``,
``impact_velocity_max``, ``impact_velocity_mean``: the kernels' window
statistics), against ω, one colour per line (at most :data:`MAX_LINES`)."""

from __future__ import annotations

import functools

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..model import SYMBOLS
from ..vocabulary import OKABE_ITO
from .figures import WIDTH, label, span, speed_axis, styled
from .spectrum import spectrum_panels

__all__ = ["MAX_LINES", "VARIABLES", "impacts", "section"]

VARIABLES = ("impacts_front", "impacts_back", "back_contact_fraction", "impact_velocity_max",
             "impact_velocity_mean")
MAX_LINES = 3


@styled
def impacts(ds, x: str, units=None) -> Figure:
    """Panels sharing x over the sweep's range (as the diagrams): impacts
    per period (front solid, back dashed), back-contact share (left out
    when the back flanks never touch: an empty panel says nothing), impact
    velocity (max solid, mean dotted)."""
    back = bool(np.nan_to_num(ds["back_contact_fraction"].values).any())
    fig = Figure(figsize=(WIDTH, 6.2 if back else 4.4), layout="constrained")
    panels = fig.subplots(3 if back else 2, 1, sharex=True)
    count, speed = panels[0], panels[-1]
    share = panels[1] if back else None
    xs = ds[x].values
    count.set_xlim(span(xs))
    handles = []
    for k, (text, isel) in enumerate(spectrum_panels(ds, x, "impacts_front", MAX_LINES)):
        colour = OKABE_ITO[k]
        d = ds.isel(isel)
        count.step(xs, d["impacts_front"].values, where="mid", color=colour, lw=1.0)
        count.step(xs, d["impacts_back"].values, where="mid", color=colour, lw=1.0, ls="--")
        if share is not None:
            share.plot(xs, d["back_contact_fraction"].values, color=colour, lw=1.0)
        speed.plot(xs, d["impact_velocity_max"].values, color=colour, lw=1.0)
        speed.plot(xs, d["impact_velocity_mean"].values, color=colour, lw=0.9, ls=":")
        if text:
            handles.append(Line2D([], [], color=colour, label=text))
    count.set(ylabel="impacts per period", title="entries into contact: front (solid), back (dashed)")
    if share is not None:
        share.set(ylabel="share of time", title=f"back flanks in contact ({SYMBOLS['x_n']} < −{SYMBOLS['b']})")
    speed.set(ylabel=f"|{SYMBOLS['v_n']}|", title="impact velocity: largest (solid), mean (dotted)")
    speed.set_xlabel(label(x))
    speed_axis(speed, units if x == "omega" else None)
    for ax in (a for a in (count, share) if a is not None):
        ax.set_ylim(bottom=0)
    if handles:
        count.legend(handles=handles, loc="upper right")
    return fig


def section(ds, add, units=None) -> dict | None:
    """The impact figure's context (None when the results hold no impact
    statistics) and a few facts: where impacts occur on either side."""
    if not all(v in ds for v in VARIABLES):
        return None
    x = "omega" if "omega" in ds["impacts_front"].dims else ds["impacts_front"].dims[0]
    fig = add("impacts", functools.partial(impacts, ds, x, units),
              f"Impact statistics against {SYMBOLS.get(x, x)}: entries into contact per mesh period, back-contact "
              f"share and impact velocity", f"impact statistics against {x}", vector=True)
    front, back = ds["impacts_front"].values, ds["impacts_back"].values
    return {"figure": fig, "points": int(np.isfinite(front).sum()),
            "front": int((front > 0).sum()), "back": int((back > 0).sum()),
            "v_max": float(np.nanmax(ds["impact_velocity_max"].values))
            if np.isfinite(ds["impact_velocity_max"].values).any() else None}
