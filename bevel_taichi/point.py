"""Single-point study: everything about one parameter point.

:func:`analyze_point` integrates the study's transient at one point, then
records over ``record_periods`` periods: the dense time history of x_n,
dx_n/dt and F, the Poincaré samples, the amplitude spectrum of x_n
(:func:`amplitude_spectrum`, the convention the report uses too), the full
Lyapunov spectrum over ``spectrum_periods`` periods with its Kaplan–Yorke
dimension, and the motion and impact class (the motion from the largest
exponent over the recorded window, as in a sweep). :func:`write_point`
stores it as ``point_<tag>.npz`` (arrays), ``point_<tag>.json`` (scalars)
and its own page ``point_<tag>.html`` with ``figures/point_<tag>.png``;
the design report shows every point_*.json it finds as well.

npz keys: ``t``, ``x_n``, ``v_n``, ``F`` (dense, step starts), ``states``
(dense, 14 columns), ``poincare_t``, ``poincare_x_n``, ``poincare_v_n``
(one sample per period), ``freq`` (multiples of omega) and ``amplitude``
(single-sided amplitude spectrum of x_n, mean removed).
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import engine, model, store
from .analysis import impact_regime
from .errors import InputError
from .files import write_atomic
from .measure import spectrum_at


@dataclass
class PointResult:
    values: dict          # the point's parameters that differ from the base (omega, --set, axes)
    summary: dict         # scalars: motion, impact, lle, exponents, ...
    arrays: dict          # npz content
    first_values: dict    # other sweep axes the point takes at their first value (no --set)


def amplitude_spectrum(x: np.ndarray, dt: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """(order, amplitude): the single-sided amplitude spectrum of ``x``
    (uniform samples ``dt`` apart, mean removed) under a periodic Hann window
    w_n = (1 - cos(2πn/N))/2, scaled by 2/sum(w) so that a sinusoid on a bin
    reads its amplitude; frequency as order, in multiples of the mesh
    frequency ω/2π. Over a window of whole periods a harmonic of ω falls on a
    bin and spreads to its two neighbours only; the window keeps the leakage
    of subharmonic, quasi-periodic and chaotic content from hiding the floor.
    The report uses this same function for a trajectory without a spectrum.
    A 2-d ``x`` holds one series per row (the spectrum map): the spectrum
    of each row."""
    x = np.asarray(x, float)
    n = x.shape[-1]
    window = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
    amplitude = 2.0 * np.abs(np.fft.rfft((x - x.mean(axis=-1, keepdims=True)) * window, axis=-1)) / window.sum()
    order = np.fft.rfftfreq(n, dt) / (omega / (2 * np.pi))
    return order, amplitude


def impact_statistics(x_n: np.ndarray, v_n: np.ndarray, b: float, periods: float) -> dict:
    """The sweep kernels' impact statistics of a dense record (uniform
    samples over ``periods`` whole periods): entries into contact between
    consecutive samples per period, front (x_n rising through b) and back
    (falling through -b), the share of samples with x_n < -b, and the
    largest and mean |v_n| at an entry, interpolated linearly to the
    crossing (None without an entry)."""
    x0, x1, v0, v1 = x_n[:-1], x_n[1:], v_n[:-1], v_n[1:]
    front, back = (x0 <= b) & (x1 > b), (x0 >= -b) & (x1 < -b)
    hit = front | back
    edge = np.where(front, b, -b)
    speed = np.abs(v0 + (edge - x0) / np.where(hit, x1 - x0, 1.0) * (v1 - v0))[hit]
    return {"impacts_front": float(front.sum() / periods), "impacts_back": float(back.sum() / periods),
            "back_contact_fraction": float(np.mean(x_n < -b)),
            "impact_velocity_max": float(speed.max()) if speed.size else None,
            "impact_velocity_mean": float(speed.mean()) if speed.size else None}


def point_parameters(study, omega: float, overrides: dict | None = None) -> dict[str, float]:
    """The point's parameters: the study's base values, the first value of
    every sweep axis, then omega and ``overrides``."""
    values = {k: float(v[0]) for k, v in study.axes.items()}
    values["omega"] = float(omega)
    for key, value in (overrides or {}).items():
        if key == "omega":
            raise InputError("--set omega=...: the mesh frequency is given by --omega; drop --set omega")
        if key not in model.PARAM_INDEX:
            raise InputError(f"--set {key}=...: unknown model parameter {key!r}")
        values[key] = float(value)
    if not values["omega"] > 0:
        raise InputError(f"--omega must be > 0 (got {omega})")
    return values


def analyze_point(study, omega: float, overrides: dict | None = None) -> PointResult:
    values = point_parameters(study, omega, overrides)
    first = {k: values[k] for k in study.axes if k != "omega" and k not in (overrides or {})}
    p = {**study.base_parameters, **values}
    row = np.array([p[n] for n in model.PARAM_NAMES])
    a = study.analysis
    point = spectrum_at(study, row, a.spectrum_periods)
    run = point["run"]
    summary = {"parameters": values, "motion": point["motion"], "period": point["period"],
               "diverged": bool(run["status"][0] != 0),
               "record_periods": study.integration.record_periods, "spectrum_periods": a.spectrum_periods}
    if summary["diverged"]:
        summary.update(lle=None, exponents=None, kaplan_yorke=None, impact="")
        return PointResult(values, summary, {}, first)
    # dense record of the window that follows, from the attractor state
    rec = study.integration.record_periods
    dense = engine.trace(study, row, run["final_state"][0], rec)
    n_steps = study.integration.steps_per_period
    T = 2 * np.pi / p["omega"]
    t = (study.integration.transient_periods + rec + np.arange(rec * n_steps) / n_steps) * T
    x_n, v_n, force = dense[:, 0], dense[:, 1], dense[:, 2]
    freq, spectrum = amplitude_spectrum(x_n, T / n_steps, p["omega"])
    summary.update({
        "lle": float(run["lle"][0]),
        "exponents": point["exponents"],
        "kaplan_yorke": point["kaplan_yorke"],
        "impact": str(impact_regime(x_n.min(), p["b"])),
        "separation_fraction": float(np.mean(np.abs(x_n) <= p["b"])),
        "x_n_min": float(x_n.min()), "x_n_max": float(x_n.max()),
        "x_n_rms": float(np.sqrt(np.mean(x_n ** 2))),
        "F_max": float(force.max()), "F_rms": float(np.sqrt(np.mean(force ** 2))),
        "dominant_harmonic": float(freq[1:][np.argmax(spectrum[1:])]) if len(freq) > 1 else None,
        **impact_statistics(x_n, v_n, p["b"], rec),
    })
    arrays = {"t": t, "x_n": x_n, "v_n": v_n, "F": force, "states": dense[:, 3:],
              "poincare_t": t[::n_steps], "poincare_x_n": x_n[::n_steps],
              "poincare_v_n": v_n[::n_steps], "freq": freq, "amplitude": spectrum}
    return PointResult(values, summary, arrays, first)


def tag(values: dict) -> str:
    """File tag of a point, e.g. ``omega1.3_xi_p0.08``."""
    return "_".join(f"{k}{v:.6g}" for k, v in values.items())


def point_files(result: PointResult) -> dict[str, str]:
    """The files a point writes, relative to OUT, by kind."""
    name = f"point_{tag(result.values)}"
    return {"npz": f"{name}.npz", "json": f"{name}.json", "html": f"{name}.html",
            "png": f"figures/{name}.png"}


def _refuse_foreign(out: Path, files: dict[str, str]) -> None:
    """InputError when a file of ours would replace one this tool did not write."""
    mine = store.owned(out)
    foreign = [rel for rel in files.values() if (out / rel).exists() and rel not in mine]
    if foreign:
        raise InputError(f"{out}: {', '.join(foreign)} already exist{'s' if len(foreign) == 1 else ''} "
                         "and bevel-taichi did not write them; move them away or choose another -o OUT")


def write_point(out: str | os.PathLike, result: PointResult, study=None) -> dict[str, Path]:
    """Write point_<tag>.npz, .json and .html (and figures/point_<tag>.png)
    into ``out``; return their paths by kind. Refuses (InputError) before
    writing anything when one of those names holds a file this tool did not
    write. ``study`` gives the page its parameter table (None: the point's
    own values only). ``out`` is locked while they are written
    (:func:`bevel_taichi.store.writing`)."""
    out = Path(out)
    files = point_files(result)
    with store.writing(out):
        return _write_point_locked(out, files, result, study)


def _write_point_locked(out: Path, files: dict[str, str], result: PointResult, study) -> dict[str, Path]:
    """:func:`write_point` once ``out`` is locked."""
    from .report.point_page import render_point

    out.mkdir(parents=True, exist_ok=True)
    _refuse_foreign(out, files)
    store.claim(out, *files.values(), by="point")   # before writing: an interrupt leaves nothing unclaimed
    paths = {k: out / rel for k, rel in files.items()}
    npz = io.BytesIO()
    np.savez_compressed(npz, **result.arrays)
    write_atomic(paths["npz"], npz.getvalue())
    body = {**result.summary, "data": files["npz"], "html": files["html"]}
    write_atomic(paths["json"], json.dumps(body, indent=2, allow_nan=False) + "\n")
    html, png = render_point(result, study, files["png"])
    if png is not None:
        paths["png"].parent.mkdir(exist_ok=True)
        write_atomic(paths["png"], png)
    else:
        paths.pop("png")
        store.disown(out, files["png"])
    write_atomic(paths["html"], html)
    return paths
