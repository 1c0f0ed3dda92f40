"""Short stored windows integrated on from the sweep's final states, in one
batch of trajectories: the sampled x_n behind the spectrum map
(:func:`spectrum_map`) and the dense histories and long Poincaré sections
of the representative points (:mod:`bevel_taichi.representative`).

Each window continues a trajectory from its state at the end of the
recorded window (a whole number of forcing periods from t = 0, so the
forcing's phase carries over) with fixed-step RK4
(:func:`~bevel_taichi.kernels.fixed.window_kernel`), at the study's
steps_per_period when that is a multiple of the samples per period asked
for (an rk4 study then continues its own discretisation), else at the
smallest such multiple of at least :data:`MIN_STEPS`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from . import engine
from .engine.runner import guarded, pad_rows
from .analysis.spectra import amplitude_spectrum

__all__ = ["BLOCK", "MIN_STEPS", "SPECTRUM_PERIODS", "SPECTRUM_SAMPLES", "Window", "attach_spectrum",
           "integrate_window", "spectra_of", "spectrum_map", "summary_entry", "window_steps"]

#: Periods and samples per period of the spectrum map's window: orders up
#: to 16 (the Nyquist order) in steps of 1/16.
SPECTRUM_PERIODS = 16
SPECTRUM_SAMPLES = 32
#: Fewest RK4 steps per period of a window whose study's step does not fit.
MIN_STEPS = 256
#: Trajectories per launch family (bounds the dense records' memory).
BLOCK = 16384
#: Aim for launches of about this many trajectory-steps (progress updates).
_STEPS_PER_LAUNCH = 1.0e7


@dataclass
class Window:
    """What :func:`integrate_window` returns, one row per trajectory."""

    dense: np.ndarray       # (n, dense_periods * samples, 3): x_n, v_n, F
    poincare: np.ndarray    # (n, section_periods, 2): x_n, v_n at t = kT
    steps: int              # RK4 steps per period
    samples: int            # dense samples per period
    seconds: float          # kernel time, compilation included


def window_steps(study, samples: int) -> int:
    """RK4 steps per period of a window with ``samples`` samples per period."""
    steps = study.integration.steps_per_period
    if study.integration.method == "rk4" and steps % samples == 0:
        return steps
    return samples * -(-max(steps, MIN_STEPS) // samples)


def integrate_window(study, params: np.ndarray, states: np.ndarray, *, dense_periods: int,
                     samples: int, section_periods: int = 1, progress=None) -> Window:
    """Integrate ``params`` rows on from ``states`` for max(dense_periods,
    section_periods) periods: (x_n, v_n, F) at ``samples`` evenly spaced
    times per period over the first ``dense_periods``, (x_n, v_n) at every
    period start over the first ``section_periods``. A row whose window
    turns non-finite comes back NaN from there on. ``progress`` (a tqdm
    bar) is advanced by rows x periods."""
    from .kernels import fixed, sweep, tableaus

    engine.ensure(study.arch)
    steps = window_steps(study, samples)
    table = sweep.forcing_table(steps, tableaus.RK4)
    lanes = engine.lanes()
    kernel = fixed.window_kernel(tableaus.RK4, lanes)
    n, periods = params.shape[0], max(dense_periods, section_periods, 1)
    dense = np.full((n, dense_periods * samples, fixed.WINDOW_COLUMNS), np.nan)
    section = np.full((n, max(section_periods, 1), 2), np.nan)
    t0 = time.perf_counter()
    for a in range(0, n, BLOCK):
        z = min(a + BLOCK, n)
        rows = -(-(z - a) // lanes) * lanes
        state, par = pad_rows(states[a:z], rows), pad_rows(params[a:z], rows)
        d = np.zeros((rows, dense_periods * samples, fixed.WINDOW_COLUMNS))
        p = np.zeros((rows, max(section_periods, 1), 2))
        chunk = max(1, int(_STEPS_PER_LAUNCH / (rows * steps)))
        with engine.compile_options_set(engine.compile_options()):
            for q in range(0, periods, chunk):
                m = min(chunk, periods - q)
                guarded(kernel, state, par, table, q, m, dense_periods, steps // samples, d, p)
                if progress is not None:
                    progress.update((z - a) * m)
        dense[a:z], section[a:z] = d[:z - a], p[:z - a]
    for arr in (dense, section):
        arr[~np.isfinite(arr)] = np.nan
    return Window(dense, section[:, :section_periods], steps, samples, time.perf_counter() - t0)


def spectra_of(x: np.ndarray, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """(order, amplitude (n, orders)): the amplitude spectrum of each row of
    ``x`` (``samples`` per period over whole periods) by
    :func:`bevel_taichi.analysis.spectra.amplitude_spectrum`; in orders of the mesh
    frequency the bins depend on the sampling only, not on omega. A row
    with a NaN is NaN throughout."""
    order = np.fft.rfftfreq(x.shape[1], 1.0 / samples)
    amplitude = amplitude_spectrum(x, 2 * np.pi / samples, 1.0)[1]
    amplitude[~np.isfinite(x).all(axis=1)] = np.nan
    return order, amplitude


def spectrum_map(study, params: np.ndarray, final_state: np.ndarray, status: np.ndarray,
                 progress=None) -> dict:
    """The spectrum map's data: every trajectory that finished its window
    (``status`` 0) integrated on for SPECTRUM_PERIODS periods in one batch,
    x_n sampled SPECTRUM_SAMPLES times per period, and its amplitude
    spectrum. Returns {"order", "amplitude" (n, orders; NaN for failed
    rows), "seconds", "steps"}."""
    t0 = time.perf_counter()
    ok = np.flatnonzero(status == 0)
    amplitude = np.full((params.shape[0], SPECTRUM_PERIODS * SPECTRUM_SAMPLES // 2 + 1), np.nan)
    order = np.fft.rfftfreq(SPECTRUM_PERIODS * SPECTRUM_SAMPLES, 1.0 / SPECTRUM_SAMPLES)
    steps = window_steps(study, SPECTRUM_SAMPLES)
    if ok.size:
        w = integrate_window(study, params[ok], final_state[ok], dense_periods=SPECTRUM_PERIODS,
                             samples=SPECTRUM_SAMPLES, progress=progress)
        order, amplitude[ok] = spectra_of(w.dense[:, :, 0], SPECTRUM_SAMPLES)
    return {"order": order, "amplitude": amplitude, "steps": steps, "seconds": time.perf_counter() - t0}


def attach_spectrum(ds, grid, data: dict) -> None:
    """Add ``spectrum_x_n`` (grid dims + ``order``, float32: a colour map's
    precision) from :func:`spectrum_map`'s ``data`` to the results Dataset
    ``ds``, described."""
    from .store import describe

    amplitude = data["amplitude"].astype(np.float32).reshape(grid.shape + (-1,))
    ds["spectrum_x_n"] = (tuple(grid.dims) + ("order",), amplitude)
    ds.coords["order"] = data["order"]
    describe(ds)


def summary_entry(data: dict) -> dict:
    """summary.json's ``spectrum_map``: the window behind the map and its cost."""
    return {"periods": SPECTRUM_PERIODS, "samples_per_period": SPECTRUM_SAMPLES,
            "steps_per_period": int(data["steps"]), "seconds": float(data["seconds"])}
