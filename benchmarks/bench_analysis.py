"""Cost of the analysis relative to a plain sweep (the records in
benchmarks/NOTES.md give the budget and each measurement).

    python benchmarks/bench_analysis.py [--num 800] [--transient 400] [--record 64] [--repeats 3]
                                        [--quick] [--modelled] [--launches] [--tails]

Runs the article's baseline sweep (omega 0.1..2.5, default parameters, rk4
at 256 steps per period) four ways, interleaved, median of ``--repeats``:
plain (no Lyapunov, no analysis), + Lyapunov exponent, + full analysis
(classification, Floquet multipliers, bifurcation detection and
refinement), and the full analysis with the extension of undecided points
switched off (``max_extra_periods: 0``: other conclusions, the reference
that says what the extension costs). Wall time of run_study, compile
excluded by a warm-up run.
``--quick``: 40 points, 40 + 16 periods, one repeat (a smoke run).

``--modelled``: the wall time a quiet machine with ``--threads`` cores
(default 2) would take, for a machine shared with other work, where wall
times scatter: the runs use one thread, and each kernel launch's CPU time
is divided by the parallelism the threads would get on it (lane groups
handed out one at a time: one thread for one lane group), the
rest of the CPU time counted as it is (in a fresh process: Taichi takes its
thread count when it starts). It leaves out what a real machine
adds (memory bandwidth shared by the threads, their start-up); how near it
comes to the wall clock: benchmarks/NOTES.md, section 32.

``--tails``: instead of timing, one full analysis with every
classification call logged (the stage that asked for it, its rows, the
rows it extended, their extra periods, its wall time): the extension's tails. A call
returns when its slowest row is decided or out of budget, and every later
stage needs its verdicts, so the sum of each call's longest extension is
a number of periods that one row, on one thread, integrates in sequence
whatever the lanes and cores (benchmarks/NOTES.md, section 54).

``--launches``: instead of timing, one full analysis with every kernel
launch logged (rows, padded to whole lane groups, its lanes, periods, plain
or tangent variant), summed as lane-group periods by variant and batch size, and as
one figure of work that does not move with the machine's load: a lane
group's period weighted 1 plain and :data:`TANGENT_WEIGHT` tangent, divided
by the threads the launch gets (as ``--modelled``), plus
:data:`LAUNCH_WEIGHT` per launch (benchmarks/NOTES.md, section 37).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
import traceback
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi.engine import runner  # noqa: E402
from bevel_taichi.model import PARAM_INDEX  # noqa: E402


#: A tangent lane-group period in plain ones (section 32: about twice).
TANGENT_WEIGHT = 2.0
#: A launch's fixed cost in plain lane-group periods (about 150 us against
#: 18 us, fitted from a launch log: section 37).
LAUNCH_WEIGHT = 8.0


class Modelled:
    """CPU time of a one-thread run, each kernel launch's divided by the
    parallelism ``threads`` threads would get on it (module docs)."""

    def __init__(self, threads: int):
        self.threads, self.saved = threads, 0.0
        self.launch = launch = runner.Runner._launch

        def timed(r, kernel, b, *args):
            t0 = time.process_time()
            launch(r, kernel, b, *args)
            spent = time.process_time() - t0
            groups = -(-b.state.shape[0] // b.lanes)     # handed out one at a time
            self.saved += spent - spent / min(self.threads, groups)
        runner.Runner._launch = timed

    def clock(self) -> float:
        return time.process_time() - self.saved

    def close(self) -> None:
        """Launches are timed no more."""
        runner.Runner._launch = self.launch


class Launches:
    """Every kernel launch's (rows, lanes, periods, tangent) while it is open."""

    def __init__(self):
        self.log: list[tuple[int, int, int, bool]] = []
        self.launch = launch = runner.Runner._launch

        def logged(r, kernel, b, period0, n_periods, *args):
            tangent = any(k[0] for k, v in r._kernels.items() if v is kernel)
            self.log.append((b.state.shape[0], b.lanes, n_periods, tangent))
            launch(r, kernel, b, period0, n_periods, *args)
        runner.Runner._launch = logged

    def close(self) -> None:
        runner.Runner._launch = self.launch

    def summary(self, threads: int) -> list[str]:
        """Lines of lane-group periods by variant and batch size, and the work figure."""
        log = np.array(self.log, dtype=float).reshape(-1, 4)
        groups, periods, tangent = np.ceil(log[:, 0] / log[:, 1]), log[:, 2], log[:, 3] > 0
        lines = []
        for variant, mask in (("plain", ~tangent), ("tangent", tangent)):
            for lo, hi in ((1, 8), (9, 16), (17, 64), (65, np.inf)):
                sel = mask & (log[:, 0] >= lo) & (log[:, 0] <= hi)
                lines.append(f"  {variant:8} {lo:>3}-{hi:<4} rows: {int(sel.sum()):5} launches, "
                             f"{int((groups[sel] * periods[sel]).sum()):7} lane-group periods")
        weight = np.where(tangent, TANGENT_WEIGHT, 1.0)
        work = (groups * periods * weight / np.minimum(threads, groups)).sum()
        lines.append(f"  work {work + LAUNCH_WEIGHT * len(log):.0f} plain lane-group periods "
                     f"({work:.0f} in {len(log)} launches + {LAUNCH_WEIGHT:g} per launch)")
        return lines


class Tails:
    """Every classification call's (stage, rows, extended rows, extra
    periods of each) while it is open (module docs, ``--tails``)."""

    STAGES = (("refine", "refinement"), ("split_switches", "switches"), ("measure_points", "representative points"),
              ("_floquet_before", "from-side multipliers"), ("measure_run", "grid"))

    def __init__(self):
        from bevel_taichi.measure import classification
        self.module, self.classify = classification, classification.classify
        self.log: list[tuple[str, int, np.ndarray, np.ndarray, float]] = []
        omega = PARAM_INDEX["omega"]

        def logged(study, params, out, *, lyapunov):
            t0 = time.perf_counter()
            got = self.classify(study, params, out, lyapunov=lyapunov)
            seconds = time.perf_counter() - t0
            names = {frame.name for frame in traceback.extract_stack()}
            stage = next((label for name, label in self.STAGES if name in names), "other")
            extended = got["extra_periods"] > 0
            self.log.append((stage, len(params), got["extra_periods"][extended], params[extended, omega], seconds))
            return got
        classification.classify = logged

    def close(self) -> None:
        self.module.classify = self.classify

    def summary(self) -> list[str]:
        """One line per call (with its wall time: the judgements and the
        extension's launches) and the serial tail: the sum of each call's
        longest extension."""
        lines, serial = [], 0
        for k, (stage, rows, extra, omegas, seconds) in enumerate(self.log, 1):
            longest = int(extra.max()) if extra.size else 0
            serial += longest
            at = f" at omega {omegas[np.argmax(extra)]:.5f}" if extra.size else ""
            lines.append(f"  {k:3} {stage:22} {rows:4} rows, {extra.size:3} extended by {int(extra.sum()):7} periods, "
                         f"the longest {longest:5}{at}; {seconds:.3f} s")
        lines.append(f"  serial tail: {serial} periods (the sum of each call's longest extension); the calls took "
                     f"{sum(entry[-1] for entry in self.log):.2f} s")
        return lines


def spec(num: int, transient: int, record: int, lyapunov: bool, extend: bool = True) -> dict:
    analysis = {"lyapunov": lyapunov} if extend else {"lyapunov": lyapunov, "max_extra_periods": 0}
    return {"name": "bench_analysis", "sweep": {"omega": {"start": 0.1, "stop": 2.5, "num": num}},
            "integration": {"steps_per_period": 256, "transient_periods": transient,
                            "record_periods": record},
            "analysis": analysis}


def _measure(args, clock) -> tuple[dict, dict]:
    """Times per case (``clock`` around each run_study, interleaved) and
    the full analysis's motion counts."""
    cases = {"plain": (False, False, True), "lyapunov": (True, False, True), "full analysis": (True, True, True),
             "extension off": (True, True, False)}
    studies = {k: bt.load_study(spec(args.num, args.transient, args.record, lyap, extend))
               for k, (lyap, _, extend) in cases.items()}
    small = {k: bt.load_study(spec(4, 2, 2, lyap, extend)) for k, (lyap, _, extend) in cases.items()}
    for k, (_, full, _) in cases.items():       # warm-up: compile every kernel variant
        bt.run_study(small[k], analysis=full)
    times = {k: [] for k in cases}
    extra = {}
    for _ in range(args.repeats):
        for k, (_, full, extend) in cases.items():
            t0 = clock()
            ds = bt.run_study(studies[k], analysis=full)
            times[k].append(clock() - t0)
            if full and extend:
                extra["motion_counts"] = {str(m): int((ds.motion == m).sum()) for m in set(ds.motion.values.ravel())}
    return times, extra


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num", type=int, default=800)
    ap.add_argument("--transient", type=int, default=400)
    ap.add_argument("--record", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    ap.add_argument("--quick", action="store_true", help="a smoke run: 40 points, 40 + 16 periods, 1 repeat")
    ap.add_argument("--modelled", action="store_true", help="model a quiet machine's wall time (module docs)")
    ap.add_argument("--threads", type=int, default=2, help="cores of the modelled machine")
    ap.add_argument("--launches", action="store_true", help="log one full analysis's launches (module docs)")
    ap.add_argument("--tails", action="store_true", help="log one full analysis's extension tails (module docs)")
    args = ap.parse_args(argv)
    if args.quick:
        args.num, args.transient, args.record, args.repeats = 40, 40, 16, 1
    if args.launches or args.tails:
        return _logged(args)
    bt.init("cpu", threads=1 if args.modelled else None)
    model = Modelled(args.threads) if args.modelled else None
    try:
        times, extra = _measure(args, model.clock if model else time.perf_counter)
    finally:
        if model is not None:
            model.close()
    med = {k: statistics.median(v) for k, v in times.items()}
    how = f"modelled on {args.threads} quiet cores" if args.modelled else "wall time"
    print(f"omega points {args.num}, {args.transient} + {args.record} periods, 256 steps/period; {how}; "
          f"load average {os.getloadavg()[0]:.2f}")
    for k in times:
        print(f"  {k:14} {med[k]:8.2f} s   x{med[k] / med['plain']:.2f} of plain"
              + ("   (other conclusions: no undecided point extended)" if k == "extension off" else ""))
    if args.json:
        Path(args.json).write_text(json.dumps({"median_s": med, "args": vars(args), **extra}, indent=2))
    return 0


def _logged(args) -> int:
    """``--launches`` and ``--tails`` (module docs)."""
    bt.init("cpu")
    bt.run_study(bt.load_study(spec(4, 2, 2, True)), analysis=True)      # compile first
    study = bt.load_study(spec(args.num, args.transient, args.record, True))
    log = Launches() if args.launches else Tails()
    try:
        bt.run_study(study, analysis=True)
    finally:
        log.close()
    what = "its kernel launches" if args.launches else "its classification calls"
    print(f"omega points {args.num}, {args.transient} + {args.record} periods, full analysis: {what}")
    print("\n".join(log.summary(args.threads) if args.launches else log.summary()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
