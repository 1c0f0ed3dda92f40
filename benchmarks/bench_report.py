"""Time to render the HTML report, and its size.

    python benchmarks/bench_report.py [--study SPEC.yaml | --results DIR] [--repeats 5] [--out DIR]
                                      [--figures] [--tree DIR] [--quick] [--turns DIR ...]

Without ``--study`` it runs an omega x xi_p sweep of 800 x 3 points (rk4,
64 steps per period, 20 transient + 64 recorded periods: few periods, so the
results are made in seconds, but the data have the full size: 800 x 3 x 64
Poincaré samples per recorded variable); with ``--study`` it runs that spec
as written (e.g. studies/seed_baseline.yaml, the 481-point baseline, with
its whole analysis). Then it renders OUT/report.html ``--repeats`` times
(PNG and SVG of every figure) and prints the median time and the size of
report.html. Targets: under 5 s and under 5 MB for a 481-point study.
``--results DIR``: render the results already stored in DIR (for example
the quick start's, from ``bevel-taichi run studies/quickstart.yaml -o DIR
--no-report``) into a copy of it, without running anything.
``--figures``: also a table per figure (median over the renders): the CPU
seconds to build it (its figure function), to draw and encode it (the
render's ``FigureSet.add``: PNG, SVG, located-point links), and the bytes
of each file. ``--tree DIR``: render with DIR's package instead of this
tree's (to compare two trees on the same stored results).
``--quick``: the built-in sweep at 40 x 3 points, one render (a smoke run;
the exit status then says only that it ran).
``--turns DIR [DIR ...]`` (with ``--results``): render by turns with each
tree's package, one long-lived worker process per tree with a run's modules
loaded (Taichi, zarr, the pipeline: the heap a report is rendered in at the
end of ``bevel-taichi run``), ``--repeats`` renders each after a warm-up,
A, B, A, B, ...; the CPU and wall seconds of each render, and the median
per tree (load drifts hit the trees alike).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if "--tree" in sys.argv[1:-1]:      # that tree's package, before anything imports this one's
    sys.path.insert(0, str(Path(sys.argv[sys.argv.index("--tree") + 1]).resolve()))
else:
    sys.path.insert(0, str(ROOT))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi.report import render_report  # noqa: E402

STUDY = {
    "name": "bench_report",
    "description": "800 x 3 omega x damping sweep for the report benchmark",
    "sweep": {"omega": {"start": 0.1, "stop": 2.5, "num": 800}, "xi_p": [0.08, 1.0, 1.2]},
    "integration": {"method": "rk4", "steps_per_period": 64, "transient_periods": 20, "record_periods": 64},
    "record": ["x_n"],
}
TARGET_S = 5.0
TARGET_MB = 5.0


def measure(out: Path, repeats: int) -> tuple[list[float], float]:
    """Render times (s) of ``repeats`` renders of OUT and the report's size (MB, 10^6 bytes)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        report = render_report(out)
        times.append(time.perf_counter() - t0)
    return times, report.stat().st_size / 1e6


#: The figure functions whose time is a figure's build time: (module, name
#: in it, dotted for a class's method).
BUILDERS = [("figures", "point"), ("figures", "PointFigure.__init__"), ("figures", "PointFigure.show"),
            ("figures", "amplitudes"), ("figures", "parameter_maps"), ("diagram", "bifurcation"),
            ("spectrum", "spectrum_map"), ("impacts", "impacts"), ("branches", "diagram"), ("attractors", "strip"),
            ("attractors", "overlay"), ("attractors", "basin"), ("design_chart", "chart")]


class FigureTimes:
    """Per figure of one render, in CPU seconds of this process (drawing is
    single-threaded, so a loaded machine inflates them less than wall
    seconds): build (BUILDERS), draw and encode (``FigureSet.add``, split into its ``figures.png`` and
    ``figures.svg`` calls where the tree has them), and file bytes; by
    wrapping module attributes while the render runs."""

    def __init__(self):
        import importlib
        self.modules = {m: importlib.import_module(f"bevel_taichi.report.{m}")
                        for m in ("figures", "diagram", "spectrum", "impacts", "branches", "attractors",
                                  "design_chart", "render")}
        self.rows: dict[str, dict] = defaultdict(dict)
        self._pending = 0.0
        self._current = None
        self._depth = 0
        self._undo = []

    def _wrap(self, owner, attr: str, record) -> None:
        *path, attr = attr.split(".")
        for part in path:
            owner = getattr(owner, part, None)
        original = getattr(owner, attr, None) if owner is not None else None
        if original is None:
            return

        @functools.wraps(original)
        def timed(*args, **kwargs):
            self._depth += 1
            t0 = time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                self._depth -= 1
                if self._depth == 0:        # a wrapped function inside another counts once
                    record(time.process_time() - t0, args)

        setattr(owner, attr, timed)
        self._undo.append((owner, attr, original))

    def __enter__(self):
        def built(seconds, _):
            self._pending += seconds

        def encoded(kind):
            def record(seconds, _):
                if self._current is not None:
                    row = self.rows[self._current]
                    row[kind] = row.get(kind, 0.0) + seconds
            return record

        for module, name in BUILDERS:
            self._wrap(self.modules[module], name, built)
        for kind in ("png", "svg"):
            self._wrap(self.modules["figures"], kind, encoded(kind))
        figure_set = self.modules["render"].FigureSet
        original_add = figure_set.add

        @functools.wraps(original_add)
        def add(figs, name, *args, **kwargs):
            self._current = name
            t0 = time.process_time()
            try:
                return original_add(figs, name, *args, **kwargs)
            finally:
                row = self.rows[name]
                row["build"], self._pending = self._pending, 0.0
                row["draw"] = time.process_time() - t0
                self._current = None
                for ext in ("png", "svg"):
                    row[f"{ext} kB"] = len(figs.files.get(f"{name}.{ext}", b"")) / 1e3

        figure_set.add = add
        self._undo.append((figure_set, "add", original_add))
        return self

    def __exit__(self, *exc):
        for owner, attr, original in reversed(self._undo):
            setattr(owner, attr, original)


COLUMNS = ("build", "draw", "png", "svg", "png kB", "svg kB")


def figure_table(renders: list[dict]) -> str:
    """A markdown table of the per-figure medians over ``renders``, with a total row."""
    names = list(renders[-1])
    lines = ["| figure | build CPU s | draw + encode CPU s | of it PNG | of it SVG | PNG kB | SVG kB |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    total = dict.fromkeys(COLUMNS, 0.0)
    for name in names:
        cells = []
        for col in COLUMNS:
            value = statistics.median(r.get(name, {}).get(col, 0.0) for r in renders)
            total[col] += value
            cells.append(f"{value:.0f}" if col.endswith("kB") else f"{value:.3f}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("| all | " + " | ".join(f"{total[c]:.0f}" if c.endswith("kB") else f"{total[c]:.3f}"
                                        for c in COLUMNS) + " |")
    return "\n".join(lines)


#: The worker of ``--turns``: argv TREE RESULTS COPY; renders COPY on each line of its stdin.
WORKER = """
import json, shutil, sys, time
from pathlib import Path
sys.path.insert(0, sys.argv[1])
import taichi, zarr, bevel_taichi.pipeline
from bevel_taichi.report import render_report
out = Path(sys.argv[3])
shutil.copytree(sys.argv[2], out, ignore=shutil.ignore_patterns("report.html", "figures"))
render_report(out)
print("ready", flush=True)
for _ in sys.stdin:
    c0, w0 = time.process_time(), time.perf_counter()
    render_report(out)
    print(json.dumps([time.process_time() - c0, time.perf_counter() - w0]), flush=True)
"""


def turns(trees: list[Path], results: Path, repeats: int, tmp: Path) -> None:
    """Render ``results`` by turns with each tree's package (``--turns``) and print the medians."""
    env = {**os.environ, "ENABLE_TAICHI_HEADER_PRINT": "False"}
    env.pop("PYTHONPATH", None)
    workers = [subprocess.Popen([sys.executable, "-c", WORKER, str(tree.resolve()), str(results), str(tmp / f"w{i}")],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
               for i, tree in enumerate(trees)]
    for w in workers:
        assert w.stdout.readline().strip() == "ready"
    seconds: dict[Path, list] = {tree: [] for tree in trees}
    for _ in range(repeats):
        for tree, w in zip(trees, workers):
            w.stdin.write("render\n")
            w.stdin.flush()
            seconds[tree].append(json.loads(w.stdout.readline()))
    for w in workers:
        w.stdin.close()
        w.wait()
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    for tree, pairs in seconds.items():
        cpu, wall = [c for c, _ in pairs], [s for _, s in pairs]
        print(f"{tree}: render CPU median {statistics.median(cpu):.2f} s, wall median {statistics.median(wall):.2f} s "
              f"of {repeats} by turns (CPU {', '.join(f'{c:.2f}' for c in cpu)}; load {load})")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", help="spec to run (default: the built-in 800 x 3 sweep)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", help="results directory to use (default: a temporary one)")
    parser.add_argument("--results", type=Path, help="render these stored results (no run)")
    parser.add_argument("--figures", action="store_true", help="also a table of time and bytes per figure")
    parser.add_argument("--tree", type=Path, help="the source tree whose package renders (default: this one)")
    parser.add_argument("--quick", action="store_true", help="a smoke run: 40 x 3 points, one render")
    parser.add_argument("--turns", nargs="+", type=Path, metavar="DIR",
                        help="with --results: render by turns with these trees' packages (one worker each)")
    args = parser.parse_args(argv)
    if args.turns:
        if not args.results:
            parser.error("--turns needs --results")
        with tempfile.TemporaryDirectory() as tmp:
            turns(args.turns, args.results.resolve(), args.repeats, Path(tmp))
        return 0
    spec = STUDY
    if args.quick:
        args.repeats = 1
        spec = {**STUDY, "sweep": {**STUDY["sweep"], "omega": {"start": 0.1, "stop": 2.5, "num": 40}}}
    study = bt.load_study(args.study or spec)
    print(f"package: {Path(bt.__file__).parent}")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        if args.results:
            out = out / "results"
            shutil.copytree(args.results, out, ignore=shutil.ignore_patterns("report.html", "figures"))
        else:
            t0 = time.perf_counter()
            ds = bt.run_study(study, out, arch="cpu", report=False)
            print(f"results: {time.perf_counter() - t0:.1f} s for {int(ds['failed'].size)} trajectories "
                  f"({study.name})")
        renders = []
        if args.figures:
            for _ in range(args.repeats):
                with FigureTimes() as timed:
                    measure(out, 1)
                renders.append(timed.rows)
        times, size = measure(out, args.repeats)
        med = statistics.median(times)
        load = " ".join(f"{x:.2f}" for x in os.getloadavg())
        ok = med < TARGET_S and size < TARGET_MB
        print(f"render: median {med:.2f} s of {args.repeats} ({', '.join(f'{t:.2f}' for t in times)}, load {load}); "
              f"report.html {size:.2f} MB; targets < {TARGET_S:.0f} s, < {TARGET_MB:.0f} MB: "
              f"{'ok' if ok else 'MISSED'}")
        if renders:
            print(f"per figure, median of {len(renders)} renders (load {load}):")
            print(figure_table(renders))
    return 0 if ok or args.quick else 1


if __name__ == "__main__":
    sys.exit(main())
