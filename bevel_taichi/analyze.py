"""Analysis of a finished run: classification, impacts, Floquet multipliers,
located bifurcation points and Lyapunov spectra.

This module is where analysis meets the engine: the pure-numpy pieces in
:mod:`bevel_taichi.analysis` decide, and whenever they need more
trajectories (refinement inside brackets, monodromy matrices, full spectra)
this module asks :mod:`bevel_taichi.engine` for them, in batches.
"""

from __future__ import annotations

import time

import numpy as np

from . import engine, model
from .analysis import bifurcations as bif
from .analysis import classify, floquet, impact_regime
from .analysis.lyapunov import kaplan_yorke
from .grid import Grid

_B = model.PARAM_INDEX["b"]
_OMEGA = model.PARAM_INDEX["omega"]


def _classify(study, poincare, lle, status):
    a = study.analysis
    return classify(poincare, lle, status != 0, max_period=a.max_period, rtol=a.period_rtol,
                    chaos_threshold=a.chaos_threshold, var_axis=-2)


def _floquet_of(study, params, states, periods) -> dict[str, np.ndarray]:
    """floquet_* summaries for rows with period > 0 (NaN elsewhere)."""
    n = len(periods)
    out = {k: np.full(n, np.nan) for k in ("floquet_abs_max", "floquet_neg", "floquet_pos")}
    for p in np.unique(periods[periods > 0]):
        idx = np.nonzero(periods == p)[0]
        mu = floquet.multipliers(engine.monodromy(study, params[idx], states[idx], int(p)))
        for key, values in floquet.summarize(mu).items():
            out[key][idx] = values
    return out


class _Lines:
    """The omega lines of a grid and how to integrate new points on them."""

    def __init__(self, study, grid: Grid, params: np.ndarray):
        self.study, self.params = study, params
        directions = grid.directions or ("up",)
        self.order = Grid(grid.axes, grid.base, directions).line_order().T   # (n_lines, n_omega)
        flat = {name: np.broadcast_to(values, params.shape[:1])
                for name, values in zip(grid.axes, params[:, [model.PARAM_INDEX[n] for n in grid.axes]].T)}
        self.values = []
        direction = grid.direction_of()
        for line in self.order:
            first = line[0]
            vals = {k: float(v[first]) for k, v in flat.items() if k != "omega"}
            vals["direction"] = str(direction[first]) or "up"
            self.values.append(vals)
        self.continuation = study.integration.mode == "continuation"

    def points(self, j: int, motion, x_n_min, amplitude, impact, final) -> list[bif.Point]:
        return [bif.Point(float(self.params[i, _OMEGA]), str(motion[i]), float(x_n_min[i]),
                          float(amplitude[i]), float(self.params[i, _B]), str(impact[i]),
                          final[i] if self.continuation else None)
                for i in self.order[j]]

    def evaluate(self, requests) -> list[bif.Point]:
        """Integrate (line, omega, start) requests in one batch."""
        rows = np.array([self.params[self.order[j][0]] for j, _, _ in requests])
        rows[:, _OMEGA] = [w for _, w, _ in requests]
        states = engine.initial_states(self.study, rows)
        for k, (_, _, start) in enumerate(requests):
            if start is not None:
                states[k] = start
        lyap = self.study.analysis.lyapunov
        out = engine.integrate_rows(self.study, rows, states, lyapunov=lyap)
        motion, _ = _classify(self.study, out["poincare"], out["lle"], out["status"])
        st = out["stats"]
        impact = impact_regime(st[:, 0], rows[:, _B])
        return [bif.Point(float(rows[k, _OMEGA]), str(motion[k]), float(st[k, 0]),
                          float(st[k, 1] - st[k, 0]), float(rows[k, _B]), str(impact[k]),
                          out["final_state"][k] if self.continuation else None)
                for k in range(len(requests))]


def refine_points(n_brackets: int) -> int:
    """New omegas per bracket and round when the spec leaves it open.

    Bisection (1 point) needs the fewest integrations in all (log2 of the
    width ratio per bracket: 5 for 0.003 -> 1e-4, against 9 with 3 points and
    14 with 7), but rounds of few brackets leave cores idle; so bisection
    from 16 brackets on, 3 points from 4, 7 below. It depends on the bracket
    count only, never on the machine, so located points are reproducible."""
    return 1 if n_brackets >= 16 else 3 if n_brackets >= 4 else 7


def locate_bifurcations(study, grid: Grid, params, motion, x_n_min, amplitude, impact,
                        final) -> list[dict]:
    """Detect along every omega line, refine, and attach from-side Floquet data."""
    a = study.analysis
    if "omega" not in grid.axes or len(grid.axes["omega"]) < 2:
        return []
    lines = _Lines(study, grid, params)
    brackets = []
    for j in range(len(lines.order)):
        pts = lines.points(j, motion, x_n_min, amplitude, impact, final)
        brackets += bif.detect(j, pts, jump_threshold=a.jump_threshold)
    if a.refine and brackets:
        chosen = brackets[: a.max_brackets]
        points = a.refine_points or refine_points(len(chosen))
        brackets = bif.refine(chosen, lines.evaluate, tol=a.refine_tol, points=points,
                              jump_threshold=a.jump_threshold) + brackets[a.max_brackets:]
    brackets.sort(key=lambda br: (br.line, min(br.a.omega, br.b.omega)))
    records = [bif.as_record(br, lines.values[br.line]) for br in brackets]
    if a.floquet and a.refine and brackets:
        # Floquet multipliers just before each refined transition (the from side)
        idx = [k for k, br in enumerate(brackets) if br.refined and bif.period_of(br.a.motion)]
        if idx:
            rows = np.array([params[lines.order[brackets[k].line][0]] for k in idx])
            rows[:, _OMEGA] = [brackets[k].a.omega for k in idx]
            starts = np.array([brackets[k].a.state if brackets[k].a.state is not None else np.nan
                               for k in idx], dtype=object)
            states = _attractor_states(study, rows, starts)
            periods = np.array([bif.period_of(brackets[k].a.motion) for k in idx])
            fl = _floquet_of(study, rows, states, periods)
            for pos, k in enumerate(idx):
                for key, values in fl.items():
                    records[k][f"{key}_from"] = None if np.isnan(values[pos]) else float(values[pos])
    return records


def _attractor_states(study, rows, starts) -> np.ndarray:
    """States on the attractor at a period start: re-integrate each row (from
    its continuation start when given) through the study's window."""
    states = engine.initial_states(study, rows)
    for k, s in enumerate(starts):
        if isinstance(s, np.ndarray):
            states[k] = s
    return engine.integrate_rows(study, rows, states)["final_state"]


def spectra(study) -> list[dict]:
    """Full Lyapunov spectra at the points of ``analysis.spectrum_at``: the
    named values, the first value of every other sweep axis, the study's base
    parameters for the rest; each with its motion class and the largest
    exponent over the recorded window (``lle``) that class comes from."""
    out = []
    for where in study.analysis.spectrum_at:
        values = {k: float(v[0]) for k, v in study.axes.items()}
        values.update({k: float(v) for k, v in where.items()})
        row = np.array([[{**study.base_parameters, **values}[n] for n in model.PARAM_NAMES]])
        run = engine.integrate_rows(study, row, lyapunov=True)
        motion, _ = _classify(study, run["poincare"], run["lle"], run["status"])
        exps = engine.lyapunov_spectrum(study, row[0], run["final_state"][0],
                                        study.analysis.spectrum_periods)
        finite = np.isfinite(exps).all()
        lle = float(run["lle"][0])
        out.append({**values, "exponents": [float(x) for x in exps] if finite else None,
                    "kaplan_yorke": kaplan_yorke(exps) if finite else None, "motion": str(motion[0]),
                    "lle": lle if np.isfinite(lle) else None})
    return out


def analyze(study, grid: Grid, run) -> tuple[dict[str, np.ndarray], dict]:
    """(flat per-point variables, summary additions) for a finished run."""
    t0 = time.perf_counter()
    a = study.analysis
    params = grid.parameters()
    motion, period = _classify(study, run.poincare, run.lle, run.status)
    x_min, x_max = run.stats[:, 0], run.stats[:, 1]
    impact = impact_regime(x_min, params[:, _B])
    variables = {"motion": motion, "period": period, "impact": impact}
    if a.floquet:
        variables.update(_floquet_of(study, params, run.final_state, period))
    bifurcations = locate_bifurcations(study, grid, params, motion, x_min, x_max - x_min, impact,
                                       run.final_state)
    summary = {
        "motion_counts": {str(k): int(v) for k, v in zip(*np.unique(motion, return_counts=True))},
        "bifurcations": bifurcations,
        "spectra": spectra(study),
        "analysis_seconds": time.perf_counter() - t0,
    }
    return variables, summary
