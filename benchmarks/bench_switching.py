"""Stepped against located switching: accuracy of the period map against
DOP853 and the cost in kernel time.

    python benchmarks/bench_switching.py [--repeats 5] [--trajectories 800] [--quick]

Accuracy: impacting orbits of the calibrated baseline (studies/continuation.yaml's
parameters) at a few omega, each started from its state after a 300-period
transient; the period map from that state by fixed-step RK4 at 128, 256 and
512 steps per period, stepped (``integration.switching: stepped``) and
located, against scipy's DOP853 at rtol 1e-12, atol 1e-14 on the model
written out again in tests/reference.py. Reported: the max-norm error of
the state after one period and the ratio of consecutive errors (16 for a
fourth-order map), and which surfaces each orbit crosses (from DOP853's
dense output).

Cost: the sweep kernel (observers on, as in a recorded window) and its
tangent variant (one tangent vector, as for the Lyapunov exponent) on
``--trajectories`` impacting orbits (omega over [0.55, 1.05], from their
states after the transient), stepped and located timed alternately in each
of ``--repeats`` rounds at 128 steps per period; median kernel seconds and
trajectory steps per second (a located step counts as one step however it
is split), and the ratio located / stepped. Floquet: the monodromy runs of
the Floquet multipliers (``engine.monodromy``, 14 tangent copies per orbit
over one and four periods) on the same orbits, stepped against located,
wall time.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import engine, model  # noqa: E402

STUDY = ROOT / "studies" / "continuation.yaml"
OMEGAS = (0.6, 0.75, 0.9, 1.0)
TRANSIENT = 300


def study(switching: str, steps: int, periods: int):
    """The calibrated baseline integrating ``periods`` periods from given states."""
    spec = bt.load_study(STUDY).to_dict()
    spec["integration"].update(switching=switching, steps_per_period=steps, transient_periods=0,
                               record_periods=periods, mode="independent")
    spec["sweep"] = {"omega": [OMEGAS[0]]}
    for key in ("expect", "calibrate", "output", "continuation"):
        spec.pop(key, None)
    return bt.load_study(spec)


def orbits(omegas) -> tuple[np.ndarray, np.ndarray]:
    """(parameter rows, states after the transient) at ``omegas``."""
    base = study("stepped", 256, TRANSIENT)
    params = np.tile([base.base_parameters[name] for name in model.PARAM_NAMES], (len(omegas), 1))
    params[:, model.PARAM_INDEX["omega"]] = omegas
    return params, engine.integrate_rows(base, params)["final_state"]


def crossings(params_row, state) -> tuple[np.ndarray, str]:
    """DOP853's state after one period and the surfaces the orbit crosses."""
    from scipy.integrate import solve_ivp

    from tests import reference as ref

    p = dict(zip(model.PARAM_NAMES, params_row))
    period = 2 * np.pi / p["omega"]
    sol = solve_ivp(ref.model_rhs, (0.0, period), state, method="DOP853", rtol=1e-12, atol=1e-14,
                    args=(p,), dense_output=True)
    t = np.linspace(0.0, period, 4001)
    x_n = np.array([ref.x_n_of(ti, sol.sol(ti), p) for ti in t])
    q = np.abs(sol.sol(t)[:6])
    names = []
    if x_n.max() > p["b"] > x_n.min():
        names.append("front flanks")
    if x_n.min() < -p["b"]:
        names.append("back flanks")
    names += [f"{n} clearance" for n, row in zip(model.STATE_NAMES[:6], q)
              if row.max() > p["b_j"] > row.min()]
    return sol.y[:, -1], ", ".join(names) or "none"


def accuracy(omegas, steps_list) -> list[dict]:
    params, states = orbits(np.asarray(omegas))
    rows = []
    for i, omega in enumerate(omegas):
        exact, crossed = crossings(params[i], states[i])
        row = {"omega": omega, "crosses": crossed}
        for switching in ("stepped", "located"):
            errors = []
            for steps in steps_list:
                end = engine.integrate_rows(study(switching, steps, 1), params[i:i + 1], states[i:i + 1])
                errors.append(float(np.abs(end["final_state"][0] - exact).max()))
            row[switching] = errors
        rows.append(row)
    return rows


def cost(n: int, repeats: int, steps: int, periods: int) -> list[dict]:
    params, states = orbits(np.linspace(0.55, 1.05, n))
    runners = {s: engine.Runner(study(s, steps, periods)) for s in ("stepped", "located")}
    out = []
    for tangent in (False, True):
        times = {s: [] for s in runners}
        for r in runners.values():                 # compile outside the timing
            r.advance(r.batch(params, states), 0, 1, 0, tangent=tangent)
        for k in range(repeats):
            for s in (list(runners) if k % 2 == 0 else list(runners)[::-1]):
                r = runners[s]
                r.kernel_seconds = 0.0
                r.advance(r.batch(params, states), 0, periods, 0, tangent=tangent)
                times[s].append(r.kernel_seconds)
        med = {s: statistics.median(v) for s, v in times.items()}
        out += [{"kernel": "tangent" if tangent else "sweep", "switching": s, "seconds": med[s],
                 "steps_per_s": n * periods * steps / med[s], "ratio": med[s] / med["stepped"]}
                for s in runners]
    return out


def floquet_cost(n: int, repeats: int, steps: int, periods: int = 1) -> list[dict]:
    """Wall seconds of the Floquet multipliers' monodromy runs (14 tangent
    copies of each orbit over ``periods`` periods, as the analysis makes
    them for orbits of that period) on ``n`` impacting orbits, stepped and
    located alternately, median of ``repeats`` (compile in a warm-up call)."""
    params, states = orbits(np.linspace(0.55, 1.05, n))
    base = study("stepped", steps, 1)
    times = {s: [] for s in ("stepped", "located")}
    for s in times:
        engine.monodromy(base, params[:2], states[:2], 1, switching=s)
    for k in range(repeats):
        for s in (list(times) if k % 2 == 0 else list(times)[::-1]):
            t0 = time.perf_counter()
            engine.monodromy(base, params, states, periods, switching=s)
            times[s].append(time.perf_counter() - t0)
    med = {s: statistics.median(v) for s, v in times.items()}
    return [{"switching": s, "seconds": med[s], "ratio": med[s] / med["stepped"]} for s in times]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--trajectories", type=int, default=800)
    ap.add_argument("--periods", type=int, default=64)
    ap.add_argument("--quick", action="store_true", help="smoke run: two orbits, a small sweep")
    args = ap.parse_args(argv)
    bt.init("cpu")
    omegas = OMEGAS[:2] if args.quick else OMEGAS
    steps_list = (128, 256) if args.quick else (128, 256, 512)
    n, repeats, periods = (32, 1, 2) if args.quick else (args.trajectories, args.repeats, args.periods)

    t0 = time.perf_counter()
    print(f"== Period map against DOP853 (rtol 1e-12): max-norm error after one period, "
          f"steps per period {', '.join(map(str, steps_list))}")
    for row in accuracy(omegas, steps_list):
        print(f"omega {row['omega']:.3f} (crosses: {row['crosses']})")
        for s in ("stepped", "located"):
            e = row[s]
            ratios = ", ".join(f"{a / b:.1f}" for a, b in zip(e, e[1:]))
            print(f"  {s:8s} errors {', '.join(f'{x:.2e}' for x in e)}; ratios {ratios}")
    print(f"== Cost: {n} impacting orbits, {periods} periods at 128 steps, median of {repeats}")
    for row in cost(n, repeats, 128, periods):
        print(f"{row['kernel']:8s} {row['switching']:8s} {row['seconds']:.3f} s  "
              f"{row['steps_per_s'] / 1e6:.2f} M steps/s  x{row['ratio']:.2f}")
    for p in (1, 4):
        print(f"== Floquet: monodromy of {n} impacting orbits (14 tangent copies, {p} period(s) at 128 steps), "
              f"wall seconds, median of {repeats}")
        for row in floquet_cost(n, repeats, 128, p):
            print(f"monodromy {row['switching']:8s} {row['seconds']:.3f} s  x{row['ratio']:.2f}")
    print(f"switching benchmark done in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
