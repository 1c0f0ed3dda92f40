"""What a study will cost before it runs: grid size, RK steps, memory and
the wall time a user waits for ``bevel-taichi run`` (a low-high range).

The time is the sum of ranges for each stage of a run on a cold kernel cache:

* start-up (``STARTUP_SECONDS``): importing Taichi, xarray and the package,
  initialising Taichi, writing results.zarr;
* compilation (``COMPILE_SECONDS``): each kernel variant the run needs, the
  plain one always and its tangent variant when ``analysis.lyapunov`` is on
  (Taichi caches them, so a later run loads them in ``CACHED_COMPILE_SECONDS``);
* the sweep's kernel time: RK steps over ``STEPS_PER_S_PER_CORE`` times the
  cores, an rk45 period costing ``RK45_STEP_COST`` rk4 periods at the same
  steps per period and the tangent vector ``LYAPUNOV_COST`` times. A
  continuation sweep instead launches once per omega step (every line
  together, :func:`bevel_taichi.engine.runner.run_continuation`): its time
  is the number of launches (:func:`launches_per_step`) times a launch's
  fixed cost ``LAUNCH_SECONDS``, plus each step's groups of ``LANES``
  trajectories (a group runs on one thread, full or not) at
  ``LANE_GROUP_STEPS_PER_S``, the groups shared among the cores
  (:func:`continuation_kernel`);
* the analysis: ``ANALYSIS_SHARE`` of the kernel time the points would take
  side by side (the batch estimate: refinement and Floquet multipliers run
  their trajectories in batches, whatever the sweep's mode) when either is
  on, else ``CLASSIFY_SHARE``, plus ``ANALYSIS_SECONDS`` of fixed work;
* the report (``REPORT_SECONDS``).

:func:`size_problem` is the test behind the size guard of ``run`` (and the
refusal of ``validate``): a grid whose results would take more than
``MAX_MEMORY_SHARE`` of physical memory, or whose estimate exceeds
``MAX_SECONDS``.
"""

from __future__ import annotations

import os

from . import model
from .grid import Grid
from .kernels.tableaus import METHODS
from .layout import STATS_FIELDS, lyap_block_periods

__all__ = ["ANALYSIS_SECONDS", "ANALYSIS_SHARE", "CACHED_COMPILE_SECONDS", "CLASSIFY_SHARE", "COMPILE_SECONDS",
           "LYAPUNOV_COST", "MAX_MEMORY_SHARE", "MAX_SECONDS", "REPORT_SECONDS", "RK45_STEP_COST", "STARTUP_SECONDS",
           "STEPS_PER_S_PER_CORE", "VALUES_PER_POINT", "cores", "estimate", "physical_memory", "size_problem", "stages",
           "trajectories", "LANE_GROUP_STEPS_PER_S", "LANES", "LAUNCH_SECONDS", "STEPS_PER_LAUNCH", "batch_kernel",
           "continuation_kernel", "launches_per_step", "COMPILED_VALUES_KERNEL_SECONDS", "compiles_values",
           "SMALL_LANES", "run_lanes", "sweep_rows"]

#: Trajectory RK4 steps per second and core (low, high) of the sweep kernel:
#: 22-32 M per core for the 240-1443-point shipped studies with the tangent
#: vector on 2 shared cores, up to 76 M without it for 10,000 trajectories
#: (benchmarks/NOTES.md).
STEPS_PER_S_PER_CORE = (2.0e7, 7.6e7)
#: Continuation sweeps (benchmarks/NOTES.md): the fixed cost of one kernel
#: launch (copying the batch in and out), and the RK steps per second of one
#: group of LANES trajectories on one core (the plain kernel; the tangent
#: vector costs LYAPUNOV_COST more), fitted to 60-point sweeps of 7k-178k
#: steps per point on 2 shared cores.
LAUNCH_SECONDS = (0.08e-3, 0.35e-3)
LANE_GROUP_STEPS_PER_S = (9.0e6, 2.0e7)
#: Trajectories a CPU kernel thread integrates together (engine.backend.LANES["cpu"]).
LANES = 8
#: Trajectory-steps the runner aims for in one launch (engine.runner): a
#: stage of more periods than that allows is split into several launches.
STEPS_PER_LAUNCH = 1.0e7
#: A period of the adaptive method (rk45 at rtol 1e-9) costs about this many
#: periods of rk4 at 256 steps (benchmarks/NOTES.md).
RK45_STEP_COST = 2.6
#: Cost of a sweep with the tangent vector (Lyapunov exponent) against a plain one.
LYAPUNOV_COST = (1.05, 1.3)
#: Compile seconds per kernel variant on a cold cache: (plain, tangent).
COMPILE_SECONDS = {"fixed": ((1.5, 2.0), (2.5, 3.0)), "adaptive": ((4.0, 5.0), (7.0, 8.0))}
#: Seconds to load the kernels from Taichi's cache instead (1.0-2.2 s measured
#: for both rk4 variants of the shipped studies on 2 shared cores).
CACHED_COMPILE_SECONDS = (0.5, 2.0)
#: Analysis time as a share of the sweep's kernel time, with refinement or
#: Floquet multipliers on, and with classification alone.
ANALYSIS_SHARE = (0.8, 0.95)
CLASSIFY_SHARE = (0.0, 0.1)
ANALYSIS_SECONDS = (0.2, 0.6)
#: Start-up (imports, Taichi initialisation, writing the store) and report
#: seconds (the seed baseline's report, six representative points among its
#: figures, rendered in 3.2-3.3 s on 2 cores at load 2.5-3: benchmarks/NOTES.md).
STARTUP_SECONDS = (2.0, 4.0)
REPORT_SECONDS = (1.5, 4.0)

#: Grids whose estimated memory exceeds this share of physical memory, or
#: whose estimated run time exceeds MAX_SECONDS, are refused unless forced.
MAX_MEMORY_SHARE = 0.5
MAX_SECONDS = 7 * 24 * 3600.0

#: Numbers (8 bytes each) held per trajectory besides its Poincaré samples:
#: initial, final and tangent state, the parameter row, the window
#: statistics, and the status, failure time and Lyapunov exponent.
VALUES_PER_POINT = 3 * model.N_STATE + len(model.PARAM_NAMES) + len(STATS_FIELDS) + 3


def _scale(pair, factor):
    return (pair[0] * factor, pair[1] * factor)


def _add(*pairs):
    return (sum(p[0] for p in pairs), sum(p[1] for p in pairs))


def trajectories(study) -> int:
    """Trajectories of a run: the grid points (twice for a continuation both
    ways), times ``analysis.starts`` (each start is a trajectory)."""
    return Grid.from_study(study).size * study.analysis.starts


def _with_tangent(study, kernel):
    if not study.analysis.lyapunov:
        return kernel
    return (kernel[0] * LYAPUNOV_COST[0], kernel[1] * LYAPUNOV_COST[1])


def _steps_per_trajectory(study) -> float:
    """RK steps of one trajectory (rk4-equivalent for rk45)."""
    integ = study.integration
    steps = float(integ.transient_periods + integ.record_periods) * integ.steps_per_period
    return steps * (RK45_STEP_COST if METHODS[integ.method].adaptive else 1.0)


def batch_kernel(study, cores: int = 1) -> tuple[float, float]:
    """(low, high) kernel seconds of the study's trajectories run side by
    side (independent points): their RK steps over the cores' rate."""
    cost = trajectories(study) * _steps_per_trajectory(study)
    rate = _scale(STEPS_PER_S_PER_CORE, max(cores, 1))
    return _with_tangent(study, (cost / rate[1], cost / rate[0]))


def _launches(periods: int, chunk: int) -> int:
    return -(-periods // chunk) if periods > 0 else 0


def launches_per_step(study, rows: int) -> int:
    """Kernel launches of one continuation step of ``rows`` trajectories
    (padded to full lane groups), as the runner makes them
    (``Runner.run_window``): the transient and window in launches of at
    most STEPS_PER_LAUNCH trajectory-steps (or
    ``integration.periods_per_launch`` periods); with the Lyapunov exponent,
    the transient before the tangent's alignment, then the alignment (at
    most the window's length) and the window in one run of the tangent
    kernel, or for an adaptive method the alignment and each of the
    window's blocks launched apart."""
    integ = study.integration
    padded = -(-max(rows, 1) // LANES) * LANES
    work = padded * integ.steps_per_period * (3 if METHODS[integ.method].adaptive else 1)
    chunk = integ.periods_per_launch or max(1, int(STEPS_PER_LAUNCH / work))
    transient, record = integ.transient_periods, integ.record_periods
    if not study.analysis.lyapunov:
        return _launches(transient + record, chunk)
    align = min(transient, record)
    if not METHODS[integ.method].adaptive:
        return _launches(transient - align, chunk) + _launches(align + record, chunk)
    return (_launches(transient - align, chunk) + _launches(align, chunk)
            + sum(_launches(int(m), chunk) for m in lyap_block_periods(record)))


def continuation_kernel(study, cores: int = 1) -> tuple[float, float]:
    """(low, high) kernel seconds of a continuation sweep (module docs): per
    omega step, its launches at LAUNCH_SECONDS each, plus its lane groups'
    steps at LANE_GROUP_STEPS_PER_S, min(groups, cores) groups at a time."""
    grid = Grid.from_study(study)
    n_omega = grid.line_order().shape[0]
    lines = grid.size // n_omega
    groups = -(-lines // LANES)
    launches = n_omega * launches_per_step(study, lines)
    work = n_omega * groups * _steps_per_trajectory(study) / min(groups, max(cores, 1))
    steps = _with_tangent(study, (work / LANE_GROUP_STEPS_PER_S[1], work / LANE_GROUP_STEPS_PER_S[0]))
    return (launches * LAUNCH_SECONDS[0] + steps[0], launches * LAUNCH_SECONDS[1] + steps[1])


#: A sweep whose kernel time is estimated (the range's low end) at this many
#: seconds or more compiles the values its study fixes into the kernels;
#: below it they are run-time values, so an edited rerun reuses the compiled
#: kernels. Compiled in, the rk4 kernels ran 4-12 % faster (the recorded
#: window most), the tangent and rk45 ones 0-9 %; the results are the same
#: bits either way (IEEE arithmetic). A new set of values costs one cold
#: compile of the sweep's kernel families, 2-6 s on 2 cores, so the gain
#: pays for it from about 60 s of kernel time (benchmarks/NOTES.md section 47).
COMPILED_VALUES_KERNEL_SECONDS = 60.0


def compiles_values(study, cores: int = 1) -> bool:
    """Whether a run of ``study`` compiles its fixed values into the sweep's
    kernels (:data:`COMPILED_VALUES_KERNEL_SECONDS`)."""
    kernel = continuation_kernel if study.integration.mode == "continuation" else batch_kernel
    return kernel(study, cores)[0] >= COMPILED_VALUES_KERNEL_SECONDS


#: Lanes of a CPU run whose sweep launches hold at most this many
#: trajectories each (a continuation of one to four lines): such a sweep runs
#: one lane group per omega step whatever the lanes, a lane group's period
#: costs no more at 4 lanes than at 8, and a 4-lane kernel family loads from
#: Taichi's cache in about half the time (its AST transform scales with the
#: lanes). Measured on the shipped continuation studies, the analysis's
#: batches included: benchmarks/NOTES.md, section 52.
SMALL_LANES = 4


def sweep_rows(study) -> int:
    """Trajectories in one launch of the sweep: a continuation's lines (a
    direction of a sweep both ways is a line of its own), else every point
    and start of the grid."""
    grid = Grid.from_study(study)
    if study.integration.mode == "continuation":
        return grid.size // grid.line_order().shape[0]
    return grid.size * study.analysis.starts


def run_lanes(study, arch_lanes: int) -> int:
    """The lanes of every kernel of a run of ``study`` on an arch of
    ``arch_lanes``: :data:`SMALL_LANES` for a continuation whose launches
    fit one such lane group (the case measured), else the arch's. The
    results are the same bits at any lanes."""
    small = study.integration.mode == "continuation" and sweep_rows(study) <= SMALL_LANES
    return SMALL_LANES if small and SMALL_LANES < arch_lanes else arch_lanes


def stages(study, cores: int = 1) -> dict:
    """(low, high) seconds of each stage of a run of ``study`` (see module docs)."""
    integ, analysis = study.integration, study.analysis
    adaptive = METHODS[integ.method].adaptive
    side_by_side = batch_kernel(study, cores)
    kernel = continuation_kernel(study, cores) if integ.mode == "continuation" else side_by_side
    plain, tangent = COMPILE_SECONDS["adaptive" if adaptive else "fixed"]
    share = ANALYSIS_SHARE if analysis.refine or analysis.floquet else CLASSIFY_SHARE
    return {
        "startup": STARTUP_SECONDS,
        "compile": _add(plain, tangent) if analysis.lyapunov else plain,
        "kernel": kernel,
        "analysis": _add((side_by_side[0] * share[0], side_by_side[1] * share[1]), ANALYSIS_SECONDS),
        "report": REPORT_SECONDS,
    }


def estimate(study, cores: int = 1) -> dict:
    """Grid size, RK steps (nominal for rk45), memory and the wall-time range
    of a run of ``study`` on ``cores`` cores: ``seconds_low``/``seconds_high``
    on a cold kernel cache, ``cached_low``/``cached_high`` once Taichi has
    cached the kernels; ``stages`` holds each stage's range."""
    integ = study.integration
    n = trajectories(study)
    periods = integ.transient_periods + integ.record_periods
    parts = stages(study, cores)
    low, high = _add(*parts.values())
    cached = _add(*(v for k, v in parts.items() if k != "compile"), CACHED_COMPILE_SECONDS)
    return {
        "trajectories": n,
        "periods": periods,
        "rk_steps": float(n) * periods * integ.steps_per_period,
        "memory_bytes": n * 8 * (VALUES_PER_POINT + len(study.record) * integ.record_periods),
        "seconds_low": low,
        "seconds_high": high,
        "cached_low": cached[0],
        "cached_high": cached[1],
        "stages": parts,
    }


def cores() -> int:
    """Threads a run uses: ``BEVEL_TAICHI_THREADS``, else the machine's cores."""
    try:
        return max(int(os.environ.get("BEVEL_TAICHI_THREADS", 0)), 0) or os.cpu_count() or 1
    except ValueError:
        return os.cpu_count() or 1


def physical_memory() -> int:
    """Bytes of physical memory (16 GiB when the system does not say)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 16 * 2**30


def size_problem(study, cores: int = 1) -> str | None:
    """Why ``run`` refuses ``study`` as too large (None: it does not): its
    results would exceed MAX_MEMORY_SHARE of physical memory, or its estimated
    time MAX_SECONDS."""
    est = estimate(study, cores)
    physical = physical_memory()
    if est["memory_bytes"] <= MAX_MEMORY_SHARE * physical and est["seconds_low"] <= MAX_SECONDS:
        return None
    return (f"study '{study.name}' is too large: {est['trajectories']:.3g} trajectories, "
            f"~{est['memory_bytes'] / 2**30:.1f} GiB of results (this machine has "
            f"{physical / 2**30:.0f} GiB), ~{est['seconds_low'] / 3600:.1f}-"
            f"{est['seconds_high'] / 3600:.1f} h here")
