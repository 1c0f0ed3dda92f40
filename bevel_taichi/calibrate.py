"""Calibration: choose free model parameters so that the located bifurcation
points land on target frequencies (``bevel-taichi calibrate``).

A study's ``calibrate:`` block (:class:`~bevel_taichi.spec.CalibrateSpec`)
names free parameters with bounds and targets. A *candidate* is one value
per free parameter; it is scored on the study's own sweep with those values
as model overrides:

* a point target (kind, omega, weight, line keys) costs ``weight * |omega_m -
  omega|`` with omega_m the nearest located point of that kind on that line
  (:func:`bevel_taichi.regression.nearest`), or ``weight * missing_penalty``
  when there is none; the penalty is the span of the omega axis, so a
  missing point never scores better than the farthest one possible;
* a ``no_chaos`` target costs ``weight * (f + ONSET_PENALTY * n)``: f the
  fraction of the line's grid points in [omega_lo, omega_hi] classified CH,
  n the number of chaos_onset points located inside the interval (chaos the
  grid steps over shows up there).

The search is scipy's differential evolution (seeded, ``polish=False``,
``updating="deferred"``, ``vectorized=True``), started from the study's
values: each generation's whole population is integrated as ONE batch of
trajectories (every candidate's grid), and the bifurcation brackets of all
candidates are refined together, one batch per refinement round (per group
of candidates that choose the same points per round). A population is not
a Cartesian grid, so it is not evaluated with
:func:`~bevel_taichi.pipeline.run_study`: :class:`Population` measures it with
the same service (:func:`bevel_taichi.measure.locate_transitions`: the same
classification and extension, detection, chaotic bands, refinement with the
same points per round, attractor switches set aside and kinds typed by the
Floquet multipliers) on lines keyed by (candidate, line), each candidate a
group of its own, so a candidate scores what a run of the study with its
values would report.
Measured cost per candidate: docs/calibration.md.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from . import model
from .errors import SpecError, SpecIssue
from .grid import Grid
from .measure import Measurement, locate_transitions
from .regression import nearest, on_line
from .spec import CalibrateSpec, CalibrationTarget, Study

#: Cost added per chaos_onset located inside a no_chaos interval.
ONSET_PENALTY = 0.25

# --- scoring (pure) -------------------------------------------------------------

def target_line(target: CalibrationTarget) -> dict:
    """The line keys of a target (its extra keys: other axes' values)."""
    return dict(target.model_extra or {})


def distance(target: CalibrationTarget, records: Sequence[Mapping], points: Sequence[Mapping], *,
             missing_penalty: float) -> tuple[float, dict]:
    """(unweighted distance, what was measured) of one target.

    ``records``: bifurcation entries as in summary.json; ``points``: grid
    points as mappings with omega, motion and the line keys."""
    line = target_line(target)
    if target.kind == "no_chaos":
        lo, hi = target.omega_lo, target.omega_hi
        inside = [p for p in points if on_line(line, p) and lo <= p["omega"] <= hi]
        fraction = float(np.mean([p["motion"] == "CH" for p in inside])) if inside else 1.0
        onsets = sum(r["kind"] == "chaos_onset" and on_line(line, r) and lo <= r["omega"] <= hi
                     for r in records)
        return fraction + ONSET_PENALTY * onsets, {"chaos_fraction": fraction, "chaos_onsets": int(onsets)}
    i = nearest(target.kind, line, target.omega, records)
    if i is None:
        return missing_penalty, {"omega": None}
    omega = float(records[i]["omega"])
    return abs(omega - target.omega), {"omega": omega, "from": records[i].get("from"), "to": records[i].get("to")}


def score(targets: Sequence[CalibrationTarget], records: Sequence[Mapping], points: Sequence[Mapping], *,
          missing_penalty: float) -> tuple[float, list[dict]]:
    """(sum of weight * distance, one detail mapping per target)."""
    total, details = 0.0, []
    for t in targets:
        d, measured = distance(t, records, points, missing_penalty=missing_penalty)
        total += t.weight * d
        where = ({"omega_lo": t.omega_lo, "omega_hi": t.omega_hi} if t.kind == "no_chaos"
                 else {"omega": t.omega})
        details.append({"kind": t.kind, **where, "line": target_line(t), "weight": t.weight,
                        "distance": d, "measured": measured})
    return total, details


# --- validation -----------------------------------------------------------------

def check_spec(study: Study, spec: CalibrateSpec) -> None:
    """SpecError listing every way ``spec`` does not fit ``study``."""
    problems = []
    if study.integration.mode != "independent":
        problems.append(("integration.mode", "calibrate evaluates candidates as independent trajectories; "
                                             "use mode: independent"))
    omega = study.axes.get("omega")
    if omega is None or len(omega) < 2:
        problems.append(("sweep", "calibrate needs an omega axis of at least 2 values"))
    grid = Grid.from_study(study)
    for name, (lo, hi) in spec.free.items():
        if name in study.axes:
            problems.append((f"calibrate.free.{name}", f"'{name}' is a sweep axis; a free parameter must not be"))
        if not lo < hi:
            problems.append((f"calibrate.free.{name}", f"bounds must be [low, high] with low < high (got {lo}, {hi})"))
    for i, t in enumerate(spec.targets):
        at = f"calibrate.targets.{i}"
        problems += [(f"{at}.{k}", why) for k in target_line(t) if (why := grid.line_key_problem(k))]
        if t.kind == "no_chaos":
            if t.omega is not None or t.omega_lo is None or t.omega_hi is None or not t.omega_lo < t.omega_hi:
                problems.append((at, "no_chaos needs omega_lo < omega_hi (and no omega)"))
            elif omega is not None and not np.any((omega >= t.omega_lo) & (omega <= t.omega_hi)):
                problems.append((at, f"no grid omega lies in [{t.omega_lo}, {t.omega_hi}]"))
        elif t.omega is None or t.omega_lo is not None or t.omega_hi is not None:
            problems.append((at, f"a {t.kind} target needs omega (and no omega_lo/omega_hi)"))
    if problems:
        file = str(study.source) if study.source else "<dict>"
        raise SpecError([SpecIssue(loc, msg, file) for loc, msg in problems])


# --- evaluating a population ------------------------------------------------------

class Population:
    """Scores candidates of the free parameters, a whole population per batch:
    each candidate's grid is measured as a run of the study with its values
    would be (:class:`~bevel_taichi.measure.Measurement`), all candidates in
    one batch, their brackets refined together."""

    def __init__(self, study: Study, free: Sequence[str]):
        self.study, self.free = study, list(free)
        grid = Grid.from_study(study)
        self.template = grid.parameters()                                   # (n_grid, n_params)
        self.lines = grid.lines()
        self.measurement = Measurement(study)

    @property
    def trajectories(self) -> int:
        return self.measurement.trajectories

    def evaluate(self, values: np.ndarray) -> list[tuple[list[dict], list[dict]]]:
        """(bifurcation records, grid points) per candidate; ``values``: (S, n_free)."""
        m, n = self.measurement, len(self.template)
        rows = np.tile(self.template, (len(values), 1))
        for c, name in enumerate(self.free):
            rows[:, model.PARAM_INDEX[name]] = np.repeat(values[:, c], n)
        measured = m.integrate(rows)
        lines = [((s, line.index), line.key, [measured[s * n + i] for i in line.rows])
                 for s in range(len(values)) for line in self.lines]
        base_row = lambda key: rows[key[0] * n + self.lines[key[1]].rows[0]]   # noqa: E731
        located, _, _ = locate_transitions(self.study, m, lines, base_row, group=lambda key: key[0])
        out = [([], []) for _ in values]
        for (s, _), record in located:
            out[s][0].append(record)
        for s in range(len(values)):
            for line in self.lines:
                out[s][1].extend({"omega": measured[s * n + i].omega, "motion": measured[s * n + i].motion,
                                  **line.key} for i in line.rows)
        return out


# --- the search -------------------------------------------------------------------

def run(study: Study, spec: CalibrateSpec, *, progress: Callable[[str], None] | None = None) -> dict:
    """Differential evolution over ``spec.free`` from the study's values;
    returns the calibration.json mapping (best values, score, per-target
    details, evaluations, seconds, the best score after each batch).
    ``progress`` receives one line per batch."""
    from scipy.optimize import differential_evolution

    check_spec(study, spec)
    names = list(spec.free)
    lo, hi = np.array([spec.free[n] for n in names], dtype=float).T
    omega = study.axes["omega"]
    penalty = float(omega.max() - omega.min())
    population = Population(study, names)
    log: list[tuple[np.ndarray, float, list[dict]]] = []
    history: list[dict] = []
    t0 = time.perf_counter()

    def objective(x: np.ndarray) -> np.ndarray:   # x: (n_free, S), one batch
        values = np.atleast_2d(np.asarray(x).T)
        scores = []
        for v, (records, points) in zip(values, population.evaluate(values)):
            total, details = score(spec.targets, records, points, missing_penalty=penalty)
            log.append((v.copy(), total, details))
            scores.append(total)
        best = min(log, key=lambda entry: entry[1])[1]
        history.append({"batch": len(history) + 1, "candidates": len(values), "best_score": best,
                        "seconds": time.perf_counter() - t0})
        if progress is not None:
            progress(f"batch {len(history)}: {len(values)} candidates, best score {best:.5g}, "
                     f"{time.perf_counter() - t0:.0f} s")
        return np.array(scores)

    x0 = np.clip([study.base_parameters[n] for n in names], lo, hi)
    result = differential_evolution(objective, list(zip(lo, hi)), maxiter=spec.maxiter, popsize=spec.popsize,
                                    seed=spec.seed, polish=False, updating="deferred", vectorized=True, x0=x0)
    seconds = time.perf_counter() - t0
    best_values, best_score, best_details = min(log, key=lambda entry: entry[1])
    start = next((entry for entry in log if np.allclose(entry[0], x0, rtol=1e-9, atol=1e-12)), None)
    return {
        "study": study.name,
        "spec_hash": study.hash,
        "free": {n: [float(a), float(b)] for n, a, b in zip(names, lo, hi)},
        "start": {n: float(v) for n, v in zip(names, x0)},
        "start_score": None if start is None else start[1],
        "start_targets": None if start is None else start[2],
        "best": {n: float(v) for n, v in zip(names, best_values)},
        "score": best_score,
        "targets": best_details,
        "evaluations": len(log),
        "generations": int(result.nit),
        "seconds": seconds,
        "seconds_per_candidate": seconds / len(log),
        "trajectories": population.trajectories,
        "converged": bool(result.success),
        "message": str(result.message),
        "settings": {"maxiter": spec.maxiter, "popsize": spec.popsize, "seed": spec.seed,
                     "missing_penalty": penalty, "onset_penalty": ONSET_PENALTY},
        "history": history,
    }


def table(result: Mapping) -> str:
    """Best parameters and the per-target outcome, as aligned text (no line
    column when no target names a line)."""
    from .regression import line_label
    from .textable import aligned

    lines = [f"score {result['score']:.5g} (start {result['start_score']:.5g})"
             if result.get("start_score") is not None else f"score {result['score']:.5g}"]
    lines += [f"  {n} = {v:.6g}  (start {result['start'][n]:.6g}, bounds {result['free'][n]})"
              for n, v in result["best"].items()]
    head = ("target", "line", "wanted", "measured", "distance", "weight")
    body = []
    for t in result["targets"]:
        m = t["measured"]
        if t["kind"] == "no_chaos":
            wanted, got = f"[{t['omega_lo']:g}, {t['omega_hi']:g}]", \
                f"CH {m['chaos_fraction']:.0%}, {m['chaos_onsets']} onsets"
        else:
            wanted, got = f"{t['omega']:.5f}", "none" if m["omega"] is None else f"{m['omega']:.5f}"
        body.append((t["kind"], line_label(t["line"]), wanted, got, f"{t['distance']:.4g}", f"{t['weight']:g}"))
    lines += aligned(head, body, drop=() if any(t["line"] for t in result["targets"]) else ("line",))
    lines.append(f"{result['evaluations']} candidates in {result['seconds']:.1f} s "
                 f"({result['seconds_per_candidate']:.2f} s each), {result['generations']} generations")
    return "\n".join(lines)
