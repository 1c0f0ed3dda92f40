"""``bevel-taichi validate STUDY.yaml``: check a spec, print grid size and work."""

from __future__ import annotations

from ..spec import Study, load_study

#: Nominal rk4 rate on one core (trajectory-steps per second), used only for
#: the estimate `validate` prints: the 1e5-point map ran at 54 M per core with
#: its Lyapunov periods (benchmarks/NOTES.md, section 17).
NOMINAL_STEPS_PER_S_PER_CORE = 5.4e7
#: An rk45 period (rtol 1e-9) costs about this many rk4 periods at 256 steps
#: (measured 2.60x, NOTES.md section 17).
RK45_STEP_COST = 2.6


def estimate(study: Study, cores: int = 1) -> dict:
    """Grid size, RK steps, memory and a rough time for ``study``."""
    integ = study.integration
    n = study.n_points * (2 if integ.mode == "continuation" and integ.direction == "both" else 1)
    periods = integ.transient_periods + integ.record_periods
    steps = float(n) * periods * integ.steps_per_period
    cost = steps * (RK45_STEP_COST if integ.method == "rk45" else 1.0)
    per_point = 8 * (14 * 3 + 29 + 8 + len(study.record) * integ.record_periods)
    return {
        "trajectories": n,
        "periods": periods,
        "rk_steps": steps,
        "memory_bytes": n * per_point,
        "seconds_estimate": cost / (NOMINAL_STEPS_PER_S_PER_CORE * max(cores, 1)),
    }


def validate(path) -> tuple[Study, dict]:
    """Load and validate ``path``; return the study and its work estimate."""
    import os

    study = load_study(path)
    return study, estimate(study, os.cpu_count() or 1)


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML)")


def main(args) -> int:
    study, est = validate(args.study)
    shape = " x ".join(str(s) for s in study.grid_shape)
    print(f"{args.study}: valid study '{study.name}'")
    print(f"  grid     {shape} ({', '.join(study.axes)}) = {est['trajectories']} trajectories")
    integ = study.integration
    print(f"  method   {integ.method}, {integ.mode}, {integ.steps_per_period} steps/period, "
          f"{integ.transient_periods} + {integ.record_periods} periods")
    print(f"  work     {est['rk_steps']:.3g} RK steps, ~{est['memory_bytes'] / 2**20:.1f} MiB, "
          f"~{est['seconds_estimate']:.0f} s here (rough estimate)")
    print(f"  hash     {study.hash[:16]}")
    return 0
