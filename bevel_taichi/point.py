"""Single-point study: everything about one parameter point.

:func:`analyze_point` integrates the study's transient at one point, then
records over ``record_periods`` periods: the dense time history of x_n,
dx_n/dt and F, the Poincaré samples, the amplitude spectrum of x_n
(FFT over the recorded window; since the window holds whole periods, bin k
is the frequency k/record_periods in multiples of omega), the full Lyapunov
spectrum with its Kaplan–Yorke dimension, and the motion and impact class.
:func:`write_point` stores it as ``point_<tag>.npz`` (arrays) and
``point_<tag>.json`` (scalars), which the report renders.

npz keys: ``t``, ``x_n``, ``v_n``, ``F`` (dense, step starts), ``states``
(dense, 14 columns), ``poincare_t``, ``poincare_x_n``, ``poincare_v_n``
(one sample per period), ``freq`` (multiples of omega) and ``amplitude``
(single-sided amplitude spectrum of x_n, mean removed).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import engine, model
from .analysis import classify, impact_regime
from .analysis.lyapunov import kaplan_yorke
from .errors import InputError


@dataclass
class PointResult:
    values: dict          # the point's parameters that differ from the base (omega, --set, axes)
    summary: dict         # scalars: motion, impact, lle, exponents, ...
    arrays: dict          # npz content


def point_parameters(study, omega: float, overrides: dict | None = None) -> dict[str, float]:
    """The point's parameters: the study's base values, the first value of
    every sweep axis, then omega and ``overrides``."""
    values = {k: float(v[0]) for k, v in study.axes.items()}
    values["omega"] = float(omega)
    for key, value in (overrides or {}).items():
        if key not in model.PARAM_INDEX:
            raise InputError(f"--set {key}=...: unknown model parameter {key!r}")
        values[key] = float(value)
    if not values["omega"] > 0:
        raise InputError(f"--omega must be > 0 (got {omega})")
    return values


def analyze_point(study, omega: float, overrides: dict | None = None) -> PointResult:
    values = point_parameters(study, omega, overrides)
    p = {**study.base_parameters, **values}
    row = np.array([p[n] for n in model.PARAM_NAMES])
    run = engine.integrate_rows(study, row[None, :], lyapunov=True)
    a = study.analysis
    motion, period = classify(run["poincare"], run["lle"], run["status"] != 0, var_axis=-2,
                              max_period=a.max_period, rtol=a.period_rtol,
                              chaos_threshold=a.chaos_threshold)
    summary = {"parameters": values, "motion": str(motion[0]), "period": int(period[0]),
               "diverged": bool(run["status"][0] != 0)}
    if summary["diverged"]:
        summary.update(lle=None, exponents=None, kaplan_yorke=None, impact="")
        return PointResult(values, summary, {})
    # dense record of the window that follows, from the attractor state
    rec = study.integration.record_periods
    dense = engine.trace(study, row, run["final_state"][0], rec)
    n_steps = study.integration.steps_per_period
    T = 2 * np.pi / p["omega"]
    t = (study.integration.transient_periods + rec + np.arange(rec * n_steps) / n_steps) * T
    x_n, v_n, force = dense[:, 0], dense[:, 1], dense[:, 2]
    spectrum = np.abs(np.fft.rfft(x_n - x_n.mean())) * 2 / len(x_n)
    freq = np.arange(len(spectrum)) / rec
    exps = engine.lyapunov_spectrum(study, row, run["final_state"][0], a.spectrum_periods)
    finite = bool(np.isfinite(exps).all())
    summary.update({
        "lle": float(run["lle"][0]),
        "exponents": [float(x) for x in exps] if finite else None,
        "kaplan_yorke": kaplan_yorke(exps) if finite else None,
        "impact": str(impact_regime(x_n.min(), p["b"])),
        "separation_fraction": float(np.mean(np.abs(x_n) <= p["b"])),
        "x_n_min": float(x_n.min()), "x_n_max": float(x_n.max()),
        "x_n_rms": float(np.sqrt(np.mean(x_n ** 2))),
        "F_max": float(force.max()), "F_rms": float(np.sqrt(np.mean(force ** 2))),
        "dominant_harmonic": float(freq[1:][np.argmax(spectrum[1:])]) if len(freq) > 1 else None,
    })
    arrays = {"t": t, "x_n": x_n, "v_n": v_n, "F": force, "states": dense[:, 3:],
              "poincare_t": t[::n_steps], "poincare_x_n": x_n[::n_steps],
              "poincare_v_n": v_n[::n_steps], "freq": freq, "amplitude": spectrum}
    return PointResult(values, summary, arrays)


def tag(values: dict) -> str:
    """File tag of a point, e.g. ``omega1.3_xi_p0.08``."""
    return "_".join(f"{k}{v:.6g}" for k, v in values.items())


def write_point(out: str | os.PathLike, result: PointResult) -> tuple[Path, Path]:
    """Write point_<tag>.npz and point_<tag>.json into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    name = f"point_{tag(result.values)}"
    npz, js = out / f"{name}.npz", out / f"{name}.json"
    tmp = out / f".{name}.tmp.npz"
    np.savez_compressed(tmp, **result.arrays)
    os.replace(tmp, npz)
    body = {**result.summary, "data": npz.name}
    js.with_suffix(".json.tmp").write_text(json.dumps(body, indent=2, allow_nan=False) + "\n")
    os.replace(js.with_suffix(".json.tmp"), js)
    return npz, js
