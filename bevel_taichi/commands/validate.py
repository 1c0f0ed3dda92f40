"""``bevel-taichi validate``: load a spec, refuse it as run would (invalid,
or too large), print its grid, method, work and the time range of
:func:`bevel_taichi.estimate.estimate`."""

from __future__ import annotations

from ..estimate import cores
from ..grid import Grid
from ..kernels.tableaus import METHODS
from ..spec import Study
from ..workflows.validation import validate

__all__ = ["HELP", "add_arguments", "main"]

HELP = """\
Check a study spec without running it.

Prints every problem of an invalid spec (one FILE:LINE:COL: key: message line
each) and exits 2, as run would. A valid spec's grid size, integration
method, work (RK steps, memory of the results) and the wall time a run on
this machine is expected to take are printed: a range from the start of the
command to the written report, first with Taichi compiling the kernels the
study needs, then once Taichi has cached them, and the range of each stage
(kernels, compilation, analysis, report, start-up). A grid so large that run
would refuse it is reported as such and exits 2.
"""


def _method(study: Study) -> str:
    integ = study.integration
    steps = (f"adaptive, rtol {integ.rtol:g}, atol {integ.atol:g}" if METHODS[integ.method].adaptive
             else f"{integ.steps_per_period} steps/period")
    return f"{integ.method}, {integ.mode}, {steps}, {integ.transient_periods} + {integ.record_periods} periods"


def _range(pair) -> str:
    low, high = pair
    return f"{low:.2g}-{high:.2g}" if high < 10 else f"{low:.0f}-{high:.0f}"


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML) to check")


def main(args) -> int:
    study, est = validate(args.study)
    grid = Grid.from_study(study)
    shape = " x ".join(str(s) for s in grid.shape)
    print(f"{args.study}: valid study '{study.name}'")
    starts = f" x {study.analysis.starts} starts" if study.analysis.starts > 1 else ""
    print(f"  grid     {shape} ({', '.join(grid.dims)}){starts} = {est['trajectories']} trajectories")
    print(f"  method   {_method(study)}")
    steps = (f"{est['trajectories'] * est['periods']:.3g} trajectory periods"
             if METHODS[study.integration.method].adaptive else f"{est['rk_steps']:.3g} RK steps")
    print(f"  work     {steps}, ~{est['memory_bytes'] / 2**20:.1f} MiB of results")
    stages, n = est["stages"], cores()
    print(f"  time     ~{_range((est['seconds_low'], est['seconds_high']))} s here on {n} "
          f"core{'s' if n != 1 else ''} (~{_range((est['cached_low'], est['cached_high']))} s once "
          f"Taichi has cached the kernels)")
    print(f"           kernels {_range(stages['kernel'])} s, compiling {_range(stages['compile'])} s, "
          f"analysis {_range(stages['analysis'])} s, report {_range(stages['report'])} s, "
          f"start-up {_range(stages['startup'])} s")
    print(f"  hash     {study.hash[:16]}")
    return 0
