"""Calibration: choose free parameters so that the located bifurcation points
fall where the targets say, in order and in kind (``bevel-taichi calibrate``).

* :mod:`.targets` -- the score of one candidate's measurement (pure);
* :mod:`.population` -- candidates (model parameters or physical data)
  measured as runs of the study would be, a population per batch;
* :mod:`.screening` -- a coarse grid of candidates on a cheap integration:
  where can the targets be met at all;
* :mod:`.search` -- differential evolution, one generation per batch,
  resumable from its state file.

:func:`run` checks the calibrate block against the study, screens or
searches, and returns the calibration.json mapping; :func:`table` renders it.
Measured cost and the article's targets: docs/calibration.md.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from .. import model
from ..errors import SpecError
from ..grid import Grid
from ..spec.source import located
from .population import Population, governed
from .screening import SCREENING, screen, seeds
from .search import STATE
from .search import search as run_search
from .targets import CLAIM_PENALTY, ONSET_PENALTY, score, target_line, target_problems

__all__ = ["CLAIM_PENALTY", "ONSET_PENALTY", "Population", "SCREENING", "STATE", "check_spec", "run",
           "run_points", "score", "score_run", "table", "target_line"]


def _free_problems(study, spec) -> list[tuple[str, str]]:
    out = []
    physical = [n for n in spec.free if n not in model.PARAM_INDEX]
    for name, (lo, hi) in spec.free.items():
        at = f"calibrate.free.{name}"
        if name in study.axes:
            out.append((at, f"'{name}' is a sweep axis; a free parameter must not be"))
        if not lo < hi:
            out.append((at, f"bounds must be [low, high] with low < high (got {lo}, {hi})"))
        elif name in physical and lo <= 0:
            out.append((at, f"a physical field must stay > 0 (got low {lo})"))
    if physical and not any(p[0].startswith("calibrate.free") for p in out):
        ruled = governed(study, physical, spec.free)
        clash = [k for k in ruled if k in spec.free]
        out += [(f"calibrate.free.{k}", f"'{k}' is derived from the free physical field(s) "
                                        f"{', '.join(physical)}; free one or the other") for k in clash]
        out += [(f"model.{k}", f"'{k}' is derived from the free physical field(s) {', '.join(physical)}, so "
                               f"it cannot be fixed here") for k in ruled if k in study.spec.model]
        out += [(f"sweep.{k}", f"'{k}' is derived from the free physical field(s) {', '.join(physical)}, so "
                               f"it cannot be a sweep axis") for k in ruled if k in study.axes]
    return out


def check_spec(study, spec) -> None:
    """SpecError listing every way ``spec`` does not fit ``study``, each at
    its file, line and key."""
    problems = _free_problems(study, spec)
    omega = study.axes.get("omega")
    if omega is None or len(omega) < 2:
        problems.append(("sweep", "calibrate needs an omega axis of at least 2 values"))
    grid = Grid.from_study(study)
    for i, t in enumerate(spec.targets):
        at = f"calibrate.targets.{i}"
        problems += [(f"{at}.{k}", why) for k in target_line(t) if (why := grid.line_key_problem(k))]
        problems += [(f"{at}.reference.{k}", why) for k in (t.reference or {})
                     if (why := grid.line_key_problem(k))]
        problems += target_problems(t, at, omega)
    if problems:
        raise SpecError(located(study.source, problems))


def run(study, spec, out: Path, *, screening: bool = False,
        progress: Callable[[str], None] | None = None) -> dict:
    """Screen (``screening``) or search; returns the calibration.json mapping
    (or, screening, the screening.json mapping)."""
    check_spec(study, spec)
    if screening:
        return screen(study, spec, out, progress=progress)
    names = list(spec.free)
    state = run_search(study, spec, out, seeds=seeds(study, spec, out), progress=progress)
    scores = np.array(state["scores"])
    best = int(np.argmin(scores))
    return {
        "study": study.name,
        "spec_hash": study.hash,
        "free": {n: list(map(float, spec.free[n])) for n in names},
        "start": dict(zip(names, state["start"])),
        "start_score": state["start_score"],
        "start_targets": state["start_targets"],
        "best": dict(zip(names, state["population"][best])),
        "model_values": Population(study, names).model_values(state["population"][best]),
        "score": float(scores[best]),
        "targets": state["details"][best],
        "evaluations": state["evaluations"],
        "generations": state["generation"],
        "seconds": state["seconds"],
        "seconds_per_candidate": state["seconds"] / max(state["evaluations"], 1),
        "trajectories": state["trajectories"],
        "converged": state["converged"],
        "settings": {"maxiter": spec.maxiter, "popsize": spec.popsize, "seed": spec.seed,
                     "missing_penalty": float(np.ptp(study.axes["omega"])), "claim_penalty": CLAIM_PENALTY},
        "history": state["history"],
    }


def run_points(ds) -> list[dict]:
    """The grid points of a run's results (an xarray Dataset as in
    results.zarr) as the targets read them: omega, motion, impact, amplitude
    (peak-to-peak x_n over the recorded window) and the line keys (other
    axes' values, and direction for a sweep both ways)."""
    flat = ds[["motion", "impact", "x_n_min", "x_n_max"]].to_dataframe().reset_index()
    keys = [d for d in ds["motion"].dims if d != "omega"]
    out = []
    for row in flat.itertuples(index=False):
        r = row._asdict()
        out.append({"omega": float(r["omega"]), "motion": str(r["motion"]), "impact": str(r["impact"]),
                    "amplitude": float(r["x_n_max"] - r["x_n_min"]),
                    **{k: (str(r[k]) if k == "direction" else float(r[k])) for k in keys}})
    return out


def score_run(targets, summary: Mapping, ds, *, switches: bool = False) -> tuple[float, list[dict]]:
    """(score, per-target details) of a finished run: its summary.json
    ``bifurcations`` (with ``switches``, its ``attractor_switches`` too) and
    the grid points of its results, scored as a calibration candidate would
    be (the missing penalty: the omega axis's span)."""
    omega = np.asarray(ds["omega"].values, dtype=float)
    records = list(summary["bifurcations"])
    if switches:
        records += [{**r, "switch": True} for r in summary.get("attractor_switches", [])]
    return score(targets, records, run_points(ds), missing_penalty=float(np.ptp(omega)))


def _wanted_got(t: Mapping) -> list[tuple[str, str, str, str]]:
    """(kind, wanted, measured, distance) rows of one target's details."""
    m = t["measured"]
    if t["kind"] == "sequence":
        return [("  " + "|".join(e["kind"]) + (f" {e['from']}->{e['to']}" if e["from"] or e["to"] else ""),
                 f"{e['omega']:.5f}", "none" if e["measured"]["omega"] is None else
                 f"{e['measured']['omega']:.5f} ({e['measured']['kind']})", f"{e['distance']:.4g}")
                for e in m["events"]]
    span = f"[{t['omega_lo']:g}, {t['omega_hi']:g}]" if "omega_lo" in t else ""
    if t["kind"] == "no_chaos":
        return [(t["kind"], span, f"CH {m['chaos_fraction']:.0%}, {m['chaos_onsets']} onsets",
                 f"{t['distance']:.4g}")]
    if t["kind"] in ("motion", "impact"):
        return [(f"{t['kind']} {t.get('motion') or t.get('impact')}", span,
                 f"{m['fraction_off']:.0%} off, {m['breaks']} breaks", f"{t['distance']:.4g}")]
    if t["kind"] == "shift":
        got = "missing" if m["shift"] is None else \
            f"{m['omega']:.5f} vs {m['reference_omega']:.5f} ({m['shift']:+.4f})"
        return [(f"shift {t['event']}", f"{span} {t['shift']}", got, f"{t['distance']:.4g}")]
    if t["kind"] == "amplitude":
        got = "none" if m["largest"] is None else f"{m['largest']:.1%} at {m['at']:.4f}"
        return [("amplitude drop", f"{span} {t['reduction']:.0%}", got, f"{t['distance']:.4g}")]
    if t["kind"] == "present":
        return [(f"present {t['event']}", span, ", ".join(f"{w:.4f}" for w in m["found"]) or "none",
                 f"{t['distance']:.4g}")]
    return [(t["kind"], f"{t['omega']:.5f}", "none" if m["omega"] is None else f"{m['omega']:.5f}",
             f"{t['distance']:.4g}")]


def target_rows(details) -> list[tuple[str, ...]]:
    """Aligned-table rows of per-target details (kind, line, wanted, measured, distance, weight)."""
    from ..regression import line_label
    body = []
    for t in details:
        if t["kind"] == "sequence":
            body.append(("sequence", line_label(t["line"]), "", "", f"{t['distance']:.4g}", f"{t['weight']:g}"))
            body += [(k, "", w, g, d, "") for k, w, g, d in _wanted_got(t)]
        else:
            (k, w, g, d), = _wanted_got(t)
            body.append((k, line_label(t["line"]), w, g, d, f"{t['weight']:g}"))
    return body


def table(result: Mapping) -> str:
    """Best parameters and the per-target outcome, as aligned text (no line
    column when no target names a line)."""
    from ..textable import aligned

    lines = [f"score {result['score']:.5g} (start {result['start_score']:.5g})"
             if result.get("start_score") is not None else f"score {result['score']:.5g}"]
    lines += [f"  {n} = {v:.6g}  (start {result['start'][n]:.6g}, bounds {result['free'][n]})"
              for n, v in result["best"].items()]
    head = ("target", "line", "wanted", "measured", "distance", "weight")
    lines += aligned(head, target_rows(result["targets"]),
                     drop=() if any(t["line"] for t in result["targets"]) else ("line",))
    lines.append(f"{result['evaluations']} candidates in {result['seconds']:.1f} s "
                 f"({result['seconds_per_candidate']:.2f} s each), {result['generations']} generations")
    return "\n".join(lines)


def screening_table(data: Mapping, top: int = 5) -> str:
    """The best screened candidates, each with its score and values."""
    lines = [f"screened {len(data['candidates'])} of {data['size']} candidates in {data['seconds']:.0f} s"]
    for c in data["candidates"][:top]:
        values = ", ".join(f"{n} = {v:.4g}" for n, v in zip(data["free"], c["values"]))
        lines.append(f"  score {c['score']:.4g}: {values}")
    return "\n".join(lines)


