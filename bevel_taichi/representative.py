"""Representative points: one grid point per regime the sweep shows,
chosen automatically, measured in depth at run time and stored the way the
report reads summary ``points``.

Regimes (:func:`regime_of`): impact-free P1, impacting P1, each other
period (period-doubled classes first), QP and CH; unresolved, diverged and
failed points stand for none. Per regime the point is the middle of the
longest run of that regime along an omega line (the first such run in line
order on a tie), so the choice is deterministic and sits away from the
regime's edges. At most :data:`MAX_AUTO` regimes are shown, in the order
of :data:`PRIORITY`. ``report.points`` adds the grid points nearest to the
values it names; ``report.auto_points: false`` keeps those alone.

The chosen points are integrated on from their final states in one batch
(:func:`bevel_taichi.windows.integrate_window`): a dense time history, a
long Poincaré section for QP and CH (:data:`SECTION_CHAOTIC` samples,
:data:`SECTION_PERIODIC` for the rest) and the amplitude spectrum of x_n;
their full Lyapunov spectra run in one batch of 14 tangent copies each
(:func:`lyapunov_spectra`), their Floquet multipliers in one monodromy
batch per period. Each point is written as ``OUT/points/<tag>.npz`` (the
npz keys of :mod:`bevel_taichi.point`) and described by one entry of
summary ``points``.
"""

from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np

from . import engine, model, outdir
from .analysis import floquet
from .analysis.lyapunov import kaplan_yorke
from .files import write_atomic
from .analysis.spectra import amplitude_spectrum
from .point import tag
from .progress import progress_bar
from .vocabulary import is_periodic, period_of
from .windows import integrate_window

__all__ = ["DENSE_PERIODS", "DENSE_SAMPLES", "HISTORY_PERIODS", "MAX_AUTO", "POINTS_DIR", "PRIORITY", "SECTION_CHAOTIC",
           "SECTION_PERIODIC", "SPECTRUM_ALIGN", "choose", "choose_auto", "floquet_multipliers", "longest_runs",
           "lyapunov_spectra", "measure_points", "regime_of", "requested", "write_points"]

#: Regimes chosen automatically, at most.
MAX_AUTO = 6
#: Order in which regimes get one of the MAX_AUTO places.
PRIORITY = ("P1, impact-free", "P1, impacting", "QP", "CH")
#: Poincaré samples stored for QP and CH points, and for periodic ones.
SECTION_CHAOTIC = 2000
SECTION_PERIODIC = 64
#: Periods of the dense window (time history, phase portrait, spectrum) and
#: of the part of it stored as the time history.
DENSE_PERIODS = 16
HISTORY_PERIODS = 8
#: Periods aligning the tangent vectors before the spectrum is summed.
SPECTRUM_ALIGN = 20
POINTS_DIR = "points"


def regime_of(motion: str, impact: str) -> str:
    """The regime a grid point stands for ("" for none): P1 split by
    whether the teeth part, every other Pn, QP, CH."""
    if motion == "P1":
        return "P1, impact-free" if impact == "no_impact" else "P1, impacting"
    if motion in ("QP", "CH") or is_periodic(motion):
        return motion
    return ""


def _rank(regime: str) -> tuple:
    """Sort key of a regime for the MAX_AUTO places: PRIORITY first, then
    period-doubled classes (P2, P4, ...), then the other periods."""
    if regime in PRIORITY:
        return (0, PRIORITY.index(regime))
    n = period_of(regime)
    return (1 if n & (n - 1) == 0 else 2, n)


def longest_runs(labels: np.ndarray, lines: list[np.ndarray]) -> dict[str, tuple[int, int]]:
    """Per label (non-empty): (length, flat index of the middle point) of
    its longest run of consecutive points along a line (rows in sweep
    order); the first such run wins a tie."""
    best: dict[str, tuple[int, int]] = {}
    for rows in lines:
        seq = labels[rows]
        start = 0
        for k in range(1, len(seq) + 1):
            if k < len(seq) and seq[k] == seq[start]:
                continue
            label, length = seq[start], k - start
            if label and length > best.get(label, (0, 0))[0]:
                best[label] = (length, int(rows[start + (length - 1) // 2]))
            start = k
    return best


def choose_auto(grid, motion: np.ndarray, impact: np.ndarray) -> list[dict]:
    """The automatic choice: [{"regime", "index" (flat), "run" (length)}],
    at most MAX_AUTO, in the order periodic (by period, impact-free first),
    QP, CH. ``motion`` and ``impact`` are flat over the grid."""
    labels = np.array([regime_of(str(m), str(i)) for m, i in zip(motion, impact)], dtype=object)
    lines = [line.rows for line in grid.lines()] or [np.arange(grid.size)]
    runs = longest_runs(labels, lines)
    kept = sorted(sorted(runs, key=_rank)[:MAX_AUTO], key=_shown)
    return [{"regime": r, "index": runs[r][1], "run": runs[r][0], "chosen": "auto"} for r in kept]


def _shown(regime: str) -> tuple:
    """Presentation order: P1 (impact-free first), the other periods, QP, CH."""
    if regime.startswith("P1,"):
        return (0, regime != "P1, impact-free")
    if regime in ("QP", "CH"):
        return (2, regime == "CH")
    return (1, period_of(regime))


def requested(study, grid) -> list[dict]:
    """The grid points nearest to ``report.points`` (axes not named: their
    first value), as choice entries (regime filled in later)."""
    out = []
    for where in study.report.points:
        idx = tuple(int(np.argmin(np.abs(values - where[name]))) if name in where else 0
                    for name, values in grid.axes.items())
        idx += (0,) * (len(grid.shape) - len(idx))     # a continuation's first direction
        out.append({"regime": "", "index": int(np.ravel_multi_index(idx, grid.shape)),
                    "run": None, "chosen": "report.points", "asked": dict(where)})
    return out


def choose(study, grid, motion: np.ndarray, impact: np.ndarray) -> list[dict]:
    """The points to show: the automatic choice unless report.auto_points is
    false, then report.points' nearest grid points not already chosen."""
    chosen = choose_auto(grid, motion, impact) if study.report.auto_points else []
    taken = {c["index"] for c in chosen}
    for c in requested(study, grid):
        if c["index"] not in taken:
            c["regime"] = regime_of(str(motion[c["index"]]), str(impact[c["index"]]))
            chosen.append(c)
            taken.add(c["index"])
    return chosen


def lyapunov_spectra(study, rows: np.ndarray, states: np.ndarray, periods: int,
                     align: int = SPECTRUM_ALIGN, progress=None) -> np.ndarray:
    """(m, 14) Lyapunov spectra (descending, per unit t) of m trajectories
    in one batch: 14 tangent copies of each, advanced one period at a time
    and re-orthonormalised by a stacked QR on the host (the method of
    :func:`bevel_taichi.engine.lyapunov_spectrum`, for many points at once);
    NaN rows for trajectories that fail."""
    from .engine.runner import NEVER, guarded

    engine.ensure(study.arch)
    runner = engine.Runner(study, progress)
    m, k = len(rows), model.N_STATE
    b = runner.batch(np.repeat(rows, k, axis=0), np.repeat(states, k, axis=0))
    b.tangent[:m * k] = np.tile(np.eye(k), (m, 1))
    sums, failed = np.zeros((m, k)), np.zeros(m, bool)
    for q in range(align + periods):
        guarded(runner.advance, b, q, 1, NEVER, tangent=True, renormalize=False)
        failed |= b.status[:m * k].reshape(m, k).any(axis=1)
        cols = np.transpose(b.tangent[:m * k].reshape(m, k, k), (0, 2, 1))   # column j: copy j
        cols[failed] = np.eye(k)
        qm, r = np.linalg.qr(cols)
        if q >= align:
            sums += np.log(np.abs(np.diagonal(r, axis1=1, axis2=2)))
        b.tangent[:m * k] = np.transpose(qm, (0, 2, 1)).reshape(m * k, k)
    T = 2 * np.pi / rows[:, model.PARAM_INDEX["omega"]]
    out = -np.sort(-sums / (periods * T[:, None]), axis=1)
    out[failed] = np.nan
    return out


def floquet_multipliers(study, rows: np.ndarray, states: np.ndarray, periods: np.ndarray) -> list:
    """Per trajectory: its 14 Floquet multipliers as [re, im] pairs by
    descending modulus for a period > 0 (one monodromy batch per period),
    else None."""
    out: list = [None] * len(rows)
    for p in np.unique(periods[periods > 0]):
        idx = np.flatnonzero(periods == p)
        mu = floquet.multipliers(engine.monodromy(study, rows[idx], states[idx], int(p)))
        for i, values in zip(idx, mu):
            if np.isfinite(values).all():
                values = values[np.argsort(-np.abs(values), kind="stable")]
                out[i] = [[float(v.real), float(v.imag)] for v in values]
    return out


#: Dense samples per period of a representative point's window.
DENSE_SAMPLES = 256
#: Per-point results variables copied into its summary entry.
_FACTS = ("motion", "period", "impact", "lle", "lle_se", "impacts_front", "impacts_back",
          "back_contact_fraction", "impact_velocity_max", "impact_velocity_mean")


def _json(value):
    """A plain JSON value: numpy scalars unwrapped, NaN as None."""
    if isinstance(value, (np.floating, float)):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value.item() if isinstance(value, np.generic) else value


def _arrays(window, i: int, t0: float, omega: float, section: int) -> dict:
    """The npz content of point i of ``window`` (keys of bevel_taichi.point)."""
    T, n = 2 * np.pi / omega, window.samples
    t = t0 + np.arange(DENSE_PERIODS * n) * (T / n)
    x_n, v_n, force = (window.dense[i, :, j] for j in range(3))
    freq, amplitude = amplitude_spectrum(x_n, T / n, omega)
    history = slice(0, HISTORY_PERIODS * n)
    return {"t": t[history], "x_n": x_n[history], "v_n": v_n[history], "F": force[history],
            "poincare_t": t0 + np.arange(section) * T, "poincare_x_n": window.poincare[i, :section, 0],
            "poincare_v_n": window.poincare[i, :section, 1], "freq": freq, "amplitude": amplitude}


def measure_points(study, grid, run, facts: dict, chosen: list[dict], progress=None) -> list[tuple[dict, dict]]:
    """(summary entry without ``data``, npz arrays) of every chosen point
    that finished its window: one window batch, one spectrum batch, the
    Floquet multipliers of the periodic ones. ``facts`` holds the flat
    per-point variables (motion, period, impact, lle, lle_se and the impact
    statistics)."""
    chosen = [c for c in chosen if run.status[c["index"]] == 0]
    if not chosen:
        return []
    idx = np.array([c["index"] for c in chosen])
    rows, states = grid.parameters()[idx], run.final_state[idx]
    periods = np.asarray(facts["period"])[idx].astype(int)
    long = any(p == 0 for p in periods)
    window = integrate_window(study, rows, states, dense_periods=DENSE_PERIODS, samples=DENSE_SAMPLES,
                              section_periods=SECTION_CHAOTIC if long else SECTION_PERIODIC,
                              progress=progress)
    exponents = lyapunov_spectra(study, rows, states, study.analysis.spectrum_periods, progress=progress)
    multipliers = floquet_multipliers(study, rows, states, periods)
    integ = study.integration
    extra = np.asarray(facts.get("extra_periods", np.zeros(grid.size)))[idx]
    out = []
    for i, c in enumerate(chosen):
        omega = float(rows[i, model.PARAM_INDEX["omega"]])
        t0 = (integ.transient_periods + float(extra[i]) + integ.record_periods) * 2 * np.pi / omega
        section = SECTION_PERIODIC if periods[i] > 0 else SECTION_CHAOTIC
        entry = {name: float(rows[i, model.PARAM_INDEX[name]]) for name in grid.axes}
        if len(grid.directions) > 1:
            entry["direction"] = str(grid.direction_of()[c["index"]])
        entry.update({k: _json(v) for k, v in c.items() if k != "index"})
        entry.update({k: _json(np.asarray(facts[k])[c["index"]]) for k in _FACTS if k in facts})
        finite = np.isfinite(exponents[i]).all()
        entry["exponents"] = [float(x) for x in exponents[i]] if finite else None
        entry["kaplan_yorke"] = _json(kaplan_yorke(exponents[i])) if finite else None
        entry["floquet"] = multipliers[i]
        out.append((entry, _arrays(window, i, t0, omega, section)))
    return out


def _point_file(entry: dict, grid) -> str:
    values = {name: entry[name] for name in grid.axes}
    suffix = f"_{entry['direction']}" if "direction" in entry else ""
    return f"{POINTS_DIR}/{tag(values)}{suffix}.npz"


def _work(study, chosen: list[dict], run, facts: dict) -> int:
    """Trajectory-periods :func:`measure_points` integrates (its progress
    bar's total): the window, then 14 tangent copies per point."""
    ok = [c["index"] for c in chosen if run.status[c["index"]] == 0]
    long = any(int(np.asarray(facts["period"])[i]) == 0 for i in ok)
    window = max(DENSE_PERIODS, SECTION_CHAOTIC if long else SECTION_PERIODIC)
    return len(ok) * (window + model.N_STATE * (SPECTRUM_ALIGN + study.analysis.spectrum_periods))


def write_points(out: Path | None, study, grid, run, facts: dict, quiet: bool = True) -> dict:
    """Choose, measure and store the representative points of a finished
    run into ``out/points/`` (files the tool wrote there before and no
    longer needs are removed); return the summary additions ``points`` and
    ``points_seconds``. Without ``out`` (an in-memory run) the points are
    measured all the same and their entries carry no ``data`` file."""

    t0 = time.perf_counter()
    chosen = choose(study, grid, np.asarray(facts["motion"]), np.asarray(facts["impact"]))
    bar = progress_bar(_work(study, chosen, run, facts), 0, quiet, "representative points")
    try:
        measured = measure_points(study, grid, run, facts, chosen, bar)
    finally:
        if bar is not None:
            bar.close()
    if out is not None:
        _store(out, measured, grid)
    return {"points": [entry for entry, _ in measured], "points_seconds": time.perf_counter() - t0}


def _store(out: Path, measured: list[tuple[dict, dict]], grid) -> None:
    """Write each measured point's arrays to ``out/points/`` (its entry's
    ``data``), claimed before writing; remove this tool's earlier files
    there that no point needs now."""
    files = {}
    for entry, arrays in measured:
        entry["data"] = _point_file(entry, grid)
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        files[entry["data"]] = buffer.getvalue()
    stale = [rel for rel in outdir.owned(out, by="points") if rel not in files]
    outdir.claim(out, *files, by="points")     # before writing: an interrupt leaves nothing unclaimed
    if files:
        (out / POINTS_DIR).mkdir(exist_ok=True)
    for rel, data in files.items():
        write_atomic(out / rel, data)
    for rel in stale:
        (out / rel).unlink(missing_ok=True)
    outdir.disown(out, *stale)
    if (out / POINTS_DIR).is_dir() and not any((out / POINTS_DIR).iterdir()):
        (out / POINTS_DIR).rmdir()            # emptied of this tool's files: nothing else was there
