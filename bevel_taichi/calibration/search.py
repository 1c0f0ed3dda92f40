"""The search: differential evolution, one generation = one batch, resumable.

DE/best/1/bin with dither (F drawn in [0.5, 1) per generation), crossover
0.7, the population ``popsize`` x the number of free parameters, started from
a Latin hypercube whose first member is the study's own values (clipped to
the bounds) and whose next members are the best screened candidates when a
screening of the same calibration lies in OUT. Each generation's trial
vectors are measured as ONE batch (:class:`.Population`); a trial replaces
its parent when it scores no worse. After every generation the whole state
(population, scores, random generator, history) is written to
``OUT/calibration.state.json``, so an interrupted search resumes where it
stopped when the same command runs again, and ``--maxiter`` can extend a
finished one; a state of another calibration (another spec or settings but
maxiter) is replaced.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .. import outdir
from ..errors import InputError
from ..files import write_atomic
from . import targets as tg
from .population import Population, cheap_study

__all__ = ["CROSSOVER", "MUTATION", "STATE", "Scorer", "converged", "identity", "initial_population", "read_owned",
           "search", "start_value", "trials", "write_owned"]

STATE = "calibration.state.json"
MUTATION = (0.5, 1.0)
CROSSOVER = 0.7


def initial_population(rng: np.random.Generator, lo, hi, size: int, x0, seeds=()) -> np.ndarray:
    """Latin hypercube of ``size`` members; member 0 is ``x0``, then ``seeds``."""
    d = len(lo)
    cells = (np.stack([rng.permutation(size) for _ in range(d)], axis=1) + rng.random((size, d))) / size
    pop = lo + cells * (hi - lo)
    fixed = [np.asarray(x0, float)] + [np.clip(np.asarray(s, float), lo, hi) for s in seeds]
    for i, x in enumerate(fixed[:size]):
        pop[i] = x
    return pop


def trials(rng: np.random.Generator, pop: np.ndarray, scores: np.ndarray, lo, hi) -> np.ndarray:
    """One generation's trial vectors (best/1/bin; components out of bounds
    are drawn again uniformly inside them)."""
    n, d = pop.shape
    best = pop[int(np.argmin(scores))]
    f = rng.uniform(*MUTATION)
    out = np.empty_like(pop)
    for i in range(n):
        r1, r2 = rng.choice([j for j in range(n) if j != i], 2, replace=False)
        mutant = best + f * (pop[r1] - pop[r2])
        cross = rng.random(d) < CROSSOVER
        cross[rng.integers(d)] = True
        trial = np.where(cross, mutant, pop[i])
        bad = (trial < lo) | (trial > hi)
        trial[bad] = lo[bad] + rng.random(int(bad.sum())) * (hi - lo)[bad]
        out[i] = trial
    return out


def identity(study, spec) -> dict:
    """What a state or screening file must match to be resumed: the study's
    hash and the calibrate block but its ``maxiter`` (a search resumed with
    a larger one goes on, with a smaller one it stops)."""
    block = spec.model_dump(mode="json", by_alias=True)
    block.pop("maxiter")
    return {"spec_hash": study.hash, "calibrate": block}


def read_owned(out: Path, name: str, ident: dict) -> dict | None:
    """The JSON file ``name`` in OUT when the tool wrote it for ``ident``, else None."""
    path = out / name
    if not path.exists() or name not in outdir.owned(out):
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data if data.get("identity") == ident else None


def write_owned(out: Path, name: str, data: dict) -> None:
    """Write ``name`` atomically into OUT, claimed as the tool's; a file of
    that name the tool did not write is never replaced (InputError)."""
    out.mkdir(parents=True, exist_ok=True)
    if (out / name).exists() and name not in outdir.owned(out):
        raise InputError(f"{out / name} exists and bevel-taichi did not write it; move it away or choose "
                         f"another -o OUT")
    outdir.claim(out, name, by="calibrate")
    write_atomic(out / name, json.dumps(data, indent=1, allow_nan=False) + "\n")


class Scorer:
    """Candidates -> (score, per-target details), one batch per call; keeps
    every evaluation."""

    def __init__(self, study, spec):
        self.spec, self.names = spec, list(spec.free)
        self.population = Population(study, self.names, switches=spec.switches)
        omega = study.axes["omega"]
        self.penalty = float(omega.max() - omega.min())

    def __call__(self, values: np.ndarray) -> list[tuple[float, list[dict]]]:
        return [tg.score(self.spec.targets, records, points, missing_penalty=self.penalty)
                for records, points in self.population.evaluate(values)]


def _fresh(study, spec, rng, lo, hi, seeds) -> dict:
    x0 = np.clip([start_value(study, n) for n in spec.free], lo, hi)
    pop = initial_population(rng, lo, hi, spec.popsize * len(lo), x0, seeds)
    return {"generation": 0, "population": pop.tolist(), "scores": None, "details": None,
            "evaluations": 0, "seconds": 0.0, "history": [], "start": x0.tolist()}


def start_value(study, name: str) -> float:
    """The study's value of a free parameter (model parameter or physical field)."""
    from ..model import PARAM_INDEX
    return float(study.base_parameters[name] if name in PARAM_INDEX else study.spec.physical.model_dump()[name])


def search(study, spec, out: Path, *, seeds=(), progress: Callable[[str], None] | None = None) -> dict:
    """Run (or resume) the search; returns the final state mapping."""
    ident = identity(study, spec)
    lo, hi = np.array([spec.free[n] for n in spec.free], dtype=float).T
    state = read_owned(out, STATE, ident)
    rng = np.random.default_rng(spec.seed)
    if state is None:
        state = {"identity": ident, **_fresh(study, spec, rng, lo, hi, seeds)}
    else:
        rng.bit_generator.state = state["rng"]
        if progress:
            progress(f"resuming the search after generation {state['generation']} ({STATE})")
    scorer = Scorer(study if spec.search is None else cheap_study(study, spec.search, floquet=True), spec)
    t0 = time.perf_counter() - state["seconds"]
    pop = np.array(state["population"])

    def batch(values):
        got = scorer(values)
        state["evaluations"] += len(values)
        return np.array([g[0] for g in got]), [g[1] for g in got]

    if state["scores"] is None:                        # generation 0: the initial population
        scores, details = batch(pop)
        state.update(scores=scores.tolist(), details=details, start_score=float(scores[0]),
                     start_targets=details[0])
        _save(out, state, rng, t0, scorer, progress, spec)
    scores, details = np.array(state["scores"]), list(state["details"])
    while state["generation"] < spec.maxiter and not converged(scores):
        trial = trials(rng, pop, scores, lo, hi)
        t_scores, t_details = batch(trial)
        better = t_scores <= scores
        pop[better], scores[better] = trial[better], t_scores[better]
        details = [t if b else d for t, d, b in zip(t_details, details, better)]
        state.update(population=pop.tolist(), scores=scores.tolist(), details=details)
        _save(out, state, rng, t0, scorer, progress, spec)
    state["converged"] = bool(converged(scores))
    return state


def converged(scores: np.ndarray, tol: float = 0.01) -> bool:
    """scipy's criterion: the population's scores agree to ``tol`` of their mean."""
    return bool(np.std(scores) <= tol * abs(np.mean(scores)))


def _save(out, state, rng, t0, scorer, progress, spec) -> None:
    """Record the generation just measured in the state file and report it."""
    g = state["generation"] = state["generation"] + (1 if state["history"] else 0)
    best = float(min(state["scores"]))
    state["seconds"] = time.perf_counter() - t0
    state["trajectories"] = state.get("trajectories", 0) + scorer.population.trajectories
    scorer.population.measurement.trajectories = 0
    state["history"].append({"generation": g, "evaluations": state["evaluations"], "best_score": best,
                             "seconds": state["seconds"]})
    state["rng"] = rng.bit_generator.state
    write_owned(out, STATE, state)
    if progress is not None:
        per = state["seconds"] / max(g + 1, 1)
        progress(f"generation {g}/{spec.maxiter}: {state['evaluations']} candidates, best score {best:.5g}, "
                 f"{state['seconds']:.0f} s (about {per * (spec.maxiter - g):.0f} s to go)")
