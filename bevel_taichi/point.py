"""Single-point study: everything about one parameter point.

:func:`analyze_point` integrates the study's transient at one point, then
records over ``record_periods`` periods: the dense time history of x_n,
dx_n/dt and F, the Poincaré samples, the amplitude spectrum of x_n
(:func:`bevel_taichi.analysis.spectra.amplitude_spectrum`, the convention the
report uses too), the full
Lyapunov spectrum over ``spectrum_periods`` periods with its Kaplan–Yorke
dimension, and the motion and impact class (the motion from the largest
exponent over the recorded window, as in a sweep). The point workflow
(:func:`bevel_taichi.workflows.deep_point.write_point`)
stores it as ``point_<tag>.npz`` (arrays), ``point_<tag>.json`` (scalars)
and its own page ``point_<tag>.html`` with ``figures/point_<tag>.png``;
the design report shows every point_*.json it finds as well.

Where the point starts (:func:`point_start`) follows the study, so that the
point is the sweep's: a continuation study (``integration.mode:
continuation``) sweeps each omega from the last one's final state, so its
attractor at an omega inside a hysteresis loop depends on the path. The
point then starts from the state the sweep had there: by default the study's
own path is integrated up to it (the grid omegas before the point in the
sweep's direction, one continuation line, :func:`bevel_taichi.engine.integrate_line`),
or, given a run's results, the final state that run stored at the grid point
before it. An independent study starts every point from its initial state.
With ``analysis.starts`` > 1 the point's starts are integrated and grouped
into attractors as a run groups them (:func:`attractors_at`).

npz keys: ``t``, ``x_n``, ``v_n``, ``F`` (dense, step starts), ``states``
(dense, 14 columns), ``poincare_t``, ``poincare_x_n``, ``poincare_v_n``
(one sample per period), ``freq`` (multiples of omega) and ``amplitude``
(single-sided amplitude spectrum of x_n, mean removed).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import engine, model, store
from .analysis import impact_regime
from .analysis.spectra import amplitude_spectrum
from .errors import InputError
from .layout import stat
from .measure import spectrum_at

__all__ = ["GRID_RTOL", "PointResult", "Start", "analyze_point", "attractors_at", "grid_omega", "impact_statistics",
           "path_omegas", "path_start", "point_files", "point_parameters", "point_start", "results_start",
           "sweep_direction", "tag"]


#: An --omega this close to a grid omega (relative) is that grid point.
GRID_RTOL = 1e-9


@dataclass
class Start:
    """Where a point's integration starts and how the page and the printed
    summary say so. ``state`` None: the study's initial state."""

    state: np.ndarray | None
    kind: str                     # initial | path | results
    text: str                     # "the up-sweep's state after omega 0.615 (integrated path of 104 points)"
    direction: str | None = None  # the continuation direction followed
    after: float | None = None    # the omega whose final state it is
    path_points: int = 0          # points integrated on the path (kind path)
    results: str | None = None    # the run read (kind results)

    def as_dict(self) -> dict:
        return {"kind": self.kind, "text": self.text, "direction": self.direction, "after_omega": self.after,
                "path_points": self.path_points, "results": self.results}


@dataclass
class PointResult:
    values: dict          # the point's parameters that differ from the base (omega, --set, axes)
    summary: dict         # scalars: motion, impact, lle, exponents, ...
    arrays: dict          # npz content
    first_values: dict    # other sweep axes the point takes at their first value (no --set)
    start: Start | None = None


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


def analyze_point(study, omega: float, overrides: dict | None = None, *, direction: str | None = None,
                  results: str | os.PathLike | None = None) -> PointResult:
    """One point in depth (module docs), started as the study's sweep would
    reach it (:func:`point_start`; ``direction`` and ``results`` as there)."""
    values = point_parameters(study, omega, overrides)
    values["omega"] = grid_omega(study, values["omega"])
    first = {k: values[k] for k in study.axes if k != "omega" and k not in (overrides or {})}
    p = {**study.base_parameters, **values}
    row = np.array([p[n] for n in model.PARAM_NAMES])
    start = point_start(study, row, direction=direction, results=results)
    a = study.analysis
    point = spectrum_at(study, row, a.spectrum_periods, start.state, carry_tangent=False)
    run = point["run"]
    summary = {"parameters": values, "motion": point["motion"], "period": point["period"],
               "diverged": bool(run["status"][0] != 0), "start": start.as_dict(),
               "record_periods": study.integration.record_periods, "spectrum_periods": a.spectrum_periods}
    if a.starts > 1:
        summary["starts"] = int(a.starts)
        summary["attractors"] = attractors_at(study, row)
    if summary["diverged"]:
        summary.update(lle=None, exponents=None, kaplan_yorke=None, impact="")
        return PointResult(values, summary, {}, first, start)
    # the recorded window's extremes, as the sweep stores them for its grid points
    summary["window_x_n_min"] = float(stat(run["stats"], "x_n_min")[0])
    summary["window_x_n_max"] = float(stat(run["stats"], "x_n_max")[0])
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
    return PointResult(values, summary, arrays, first, start)


# --- where the point starts ----------------------------------------------------------

def grid_omega(study, omega: float) -> float:
    """``omega``, or the study's grid omega it names (within :data:`GRID_RTOL`):
    a grid point is integrated at the sweep's own value, to the last bit."""
    grid = np.asarray(study.axes.get("omega", ()), float)
    near = np.nonzero(np.abs(grid - omega) <= GRID_RTOL * max(1.0, abs(omega)))[0]
    return float(grid[near[0]]) if near.size else float(omega)


def _initial_name(study) -> str:
    choice = study.integration.initial_state
    return choice if isinstance(choice, str) else "the state the spec gives"


def sweep_direction(study, direction: str | None) -> str | None:
    """The continuation direction a point follows: ``direction`` (up or
    down) where the study sweeps that way, else the study's own (up for
    ``both``); None for an independent study. InputError for a direction
    the study does not sweep."""
    integ = study.integration
    if integ.mode != "continuation":
        if direction is not None:
            raise InputError(f"--direction {direction}: the study's points are independent "
                             "(integration.mode: independent); only a continuation study has a sweep direction")
        return None
    swept = ("up", "down") if integ.direction == "both" else (integ.direction,)
    if direction is None:
        return swept[0]
    if direction not in swept:
        raise InputError(f"--direction {direction}: the study sweeps {integ.direction} only "
                         f"(integration.direction: {integ.direction})")
    return direction


def path_omegas(study, omega: float, direction: str) -> np.ndarray:
    """The study's grid omegas the sweep visits before ``omega``, in its
    order (ascending up, descending down); a grid point itself is not one."""
    grid = np.sort(np.asarray(study.axes["omega"], float))
    tol = GRID_RTOL * max(1.0, abs(omega))
    return grid[grid < omega - tol] if direction == "up" else grid[grid > omega + tol][::-1]


def point_start(study, row: np.ndarray, *, direction: str | None = None,
                results: str | os.PathLike | None = None) -> Start:
    """Where the point of parameter row ``row`` starts (module docs): the
    study's initial state for an independent study; for a continuation
    study the sweep's state before the point along ``direction`` (default
    the study's; up for ``both``) on the line of the row's other axis
    values, integrated (:func:`path_start`) or, with ``results`` (a run's
    output directory), read from that run (:func:`results_start`)."""
    direction = sweep_direction(study, direction)
    if direction is None:
        if results is not None:
            raise InputError(f"--results {results}: the study's points are independent "
                             "(integration.mode: independent): each starts from the initial state, "
                             "no run's state is needed")
        return Start(None, "initial", f"the study's initial state ({_initial_name(study)})")
    if results is not None:
        return results_start(study, row, direction, results)
    return path_start(study, row, direction)


def _first_point(study, direction: str, omega: float) -> Start:
    return Start(None, "initial", f"the study's initial state ({_initial_name(study)}), where the "
                                  f"{direction}-sweep starts: no grid omega comes before {omega:.6g}",
                 direction=direction)


def path_start(study, row: np.ndarray, direction: str) -> Start:
    """The sweep's state before the point, integrated: the grid omegas
    before it (:func:`path_omegas`) as one continuation line of the row's
    parameters, each for the study's transient and window from the last
    one's final state, with the exponent as the run integrates it."""
    omega = float(row[model.PARAM_INDEX["omega"]])
    omegas = path_omegas(study, omega, direction)
    if not omegas.size:
        return _first_point(study, direction, omega)
    rows = np.repeat(row[None, :], omegas.size, axis=0)
    rows[:, model.PARAM_INDEX["omega"]] = omegas
    out = engine.integrate_line(study, rows, lyapunov=study.analysis.lyapunov)
    n, last = omegas.size, float(omegas[-1])
    if out["status"][-1] != 0:   # the sweep restarts the line after a failed point
        return Start(None, "initial", f"the study's initial state ({_initial_name(study)}): the "
                                      f"{direction}-sweep restarts there after omega {last:.6g} failed "
                                      f"(integrated path of {n} points)", direction, last, n)
    return Start(out["final_state"][-1].copy(), "path",
                 f"the {direction}-sweep's state after omega {last:.6g} (integrated path of {n} points)",
                 direction, last, n)


def results_start(study, row: np.ndarray, direction: str, results: str | os.PathLike) -> Start:
    """The sweep's state before the point as run ``results`` stored it: its
    results.zarr ``final_state`` at the grid point before the point on the
    row's line. InputError unless the run is of this very spec (the same
    hash) and the row's other axis values are grid values."""
    import xarray as xr

    where = Path(results)
    zarr = where / store.RESULTS
    if not zarr.is_dir():
        raise InputError(f"--results {results}: no {store.RESULTS} there (bevel-taichi run writes it)")
    try:
        ds = xr.open_zarr(zarr, consolidated=None)
    except Exception as exc:   # a damaged store: say which and why
        raise InputError(f"--results {results}: cannot read {store.RESULTS} ({type(exc).__name__}: {exc})") from None
    theirs = ds.attrs.get("spec_hash")
    if theirs != study.hash:
        raise InputError(f"--results {results}: those results are of another spec (spec hash {theirs}, "
                         f"this study's {study.hash}); run this study into it, or drop --results to "
                         "integrate the sweep's path")
    omega = float(row[model.PARAM_INDEX["omega"]])
    omegas = path_omegas(study, omega, direction)
    if not omegas.size:
        return _first_point(study, direction, omega)
    at = {}
    for name, values in study.axes.items():
        if name == "omega":
            continue
        want = float(row[model.PARAM_INDEX[name]])
        hit = np.nonzero(np.isclose(np.asarray(values, float), want, rtol=GRID_RTOL, atol=0))[0]
        if not hit.size:
            raise InputError(f"--set {name}={want:g}: not a value of the sweep axis {name} "
                             f"({', '.join(f'{v:g}' for v in values)}); --results reads one of the run's lines")
        at[name] = int(hit[0])
    last = float(omegas[-1])
    at["omega"] = int(np.argmin(np.abs(np.asarray(ds["omega"].values, float) - last)))
    if "direction" in ds.dims:
        at["direction"] = list(ds["direction"].values).index(direction)
    point = ds.isel(at)
    label = f"results of {results} at omega {last:.6g}"
    if int(point["status"].values) != 0:
        return Start(None, "initial", f"the study's initial state ({_initial_name(study)}): {label} failed, "
                                      f"and the {direction}-sweep restarts there", direction, last,
                     results=str(results))
    extra = int(point["extra_periods"].values) if "extra_periods" in point else 0
    note = (f"; stored after the {extra} periods more that decided its class, so later than the state "
            "the sweep passed on" if extra else "")
    return Start(np.asarray(point["final_state"].values, float).copy(), "results",
                 f"{label} (the {direction}-sweep's final state there{note})", direction, last,
                 results=str(results))


def attractors_at(study, row: np.ndarray) -> list[dict]:
    """The attractors at one point from the study's ``analysis.starts``
    starts, as a run finds them at a grid point: the same starts, each
    classified as a grid point is, grouped into attractors
    (:mod:`bevel_taichi.attractors.grouping`), one entry each as summary
    ``attractors`` lists them (motion, fraction, lle, x_n_min, x_n_max, impact)."""
    from .attractors import grouping
    from .attractors.multistart import attractor_table
    from .engine.runner import start_rows
    from .measure import classification

    a = study.analysis
    rows, states = start_rows(study, row[None, :])
    out = engine.integrate_rows(study, rows, states, lyapunov=a.lyapunov)
    out["final_tangent"] = None   # a run's stored windows keep none
    got = classification.classify(study, rows, out, lyapunov=a.lyapunov)
    x_min, x_max = stat(out["stats"], "x_n_min"), stat(out["stats"], "x_n_max")
    starts = {"motion": got["motion"][None], "x_n_min": x_min[None], "x_n_max": x_max[None]}
    if a.lyapunov:
        starts["lle"] = out["lle"][None]
    ok = (out["status"] == 0) & ~np.isin(got["motion"], ("DIV", "FAIL"))
    attractor = grouping.group_grid(out["poincare"][None], ok[None], x_min[None], x_max[None], got["period"][None],
                                    atol=a.period_atol, rtol=a.period_rtol)
    return attractor_table(starts, 0, attractor, float(row[model.PARAM_INDEX["b"]]))


def tag(values: dict) -> str:
    """File tag of a point, e.g. ``omega1.3_xi_p0.08``."""
    return "_".join(f"{k}{v:.6g}" for k, v in values.items())


def point_files(result: PointResult) -> dict[str, str]:
    """The files a point writes, relative to OUT, by kind."""
    name = f"point_{tag(result.values)}"
    return {"npz": f"{name}.npz", "json": f"{name}.json", "html": f"{name}.html",
            "png": f"figures/{name}.png"}
