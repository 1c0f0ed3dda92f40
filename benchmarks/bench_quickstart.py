"""Wall time of the quick start, ``bevel-taichi run studies/quickstart.yaml``,
with a warm kernel cache, and where it goes.

    python benchmarks/bench_quickstart.py [--repeats 3] [--tree DIR ...] [--own-study] [--stages [--stages-tree DIR]]
                                          [--quick]

Wall: the command run as a fresh process (``--quiet --force``, report
included) ``--repeats`` times after one warm-up run, the trees of
``--tree`` (default: this one) by turns, so that load drifts hit them
alike; the median per tree and the load average beside it. Target:
under 6 s on 2 quiet cores. Every tree runs this tree's study, so that
only the code differs; with ``--own-study`` each runs its own
``studies/quickstart.yaml``, the command a user of that tree runs.

``--stages``: one more run in this process with a timer around each stage
(imports, Taichi start, the sweep, the analysis, the dense windows, the
Dataset, the store, the report and its figures), wall and CPU seconds; the sum of the stages falls
short of the wall time by process start and exit. Of the sweep and the
analysis, Taichi's Python AST transform of the kernels they load is timed
too (``transform_tree``, part of ``compile_seconds``). ``--stages-tree DIR``
times DIR's package instead (``--repeats 0``: the stages alone).

``--quick``: a smoke run (the quick start's sweep cut to 8 points of 40 +
16 periods, no warm-up, one run, stages included; its figures say only
that it ran).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import functools
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

STUDY = ROOT / "studies" / "quickstart.yaml"
TARGET_S = 6.0


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def wall(tree: Path, spec: Path, out: Path) -> float:
    """Seconds of one ``bevel-taichi run`` of ``spec`` by ``tree``'s package, in a fresh process."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bevel_taichi", "run", str(spec), "-o", str(out), "--quiet", "--force"],
                   check=True, env=env, cwd=tree, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _cpu() -> float:
    """CPU seconds of this process and of its reaped children."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class Stages:
    """(wall, CPU) seconds per stage, by wrapping module attributes for one
    run; an attribute a tree lacks is skipped. A call inside a call of the
    same stage (recursion) is not counted twice."""

    def __init__(self):
        self.seconds: dict[str, tuple[float, float]] = {}
        self._undo = []
        self._open: set[str] = set()

    def wrap(self, owner, attr: str, label: str, then=None) -> None:
        """Time ``owner.attr`` as ``label``; ``then()`` runs once, after its
        first call returns (to wrap what that call imported)."""
        original = getattr(owner, attr, None)
        if original is None:
            return

        @functools.wraps(original)
        def timed(*args, **kwargs):
            nonlocal then
            if label in self._open:
                return original(*args, **kwargs)
            self._open.add(label)
            t0, c0 = time.perf_counter(), _cpu()
            try:
                return original(*args, **kwargs)
            finally:
                self._open.discard(label)
                wall, cpu = self.seconds.get(label, (0.0, 0.0))
                self.seconds[label] = (wall + time.perf_counter() - t0, cpu + _cpu() - c0)
                if then is not None:
                    then, after = None, then
                    after()

        setattr(owner, attr, timed)
        self._undo.append((owner, attr, original))

    def restore(self) -> None:
        for owner, attr, original in reversed(self._undo):
            setattr(owner, attr, original)


def stages(spec: Path, out: Path) -> dict[str, float]:
    """One run in this process, timed per stage (this tree's package)."""
    t0, c0 = time.perf_counter(), _cpu()
    from bevel_taichi import cli, executors, pipeline, store
    from bevel_taichi.report import figures
    from bevel_taichi.workflows import studies
    seconds = {"imports (command line and report)": (time.perf_counter() - t0, _cpu() - c0)}
    s = Stages()
    def wrap_transform():          # once Taichi is imported: its Python AST transform of each kernel
        from taichi.lang import kernel_impl
        s.wrap(kernel_impl, "transform_tree", "of the sweep and analysis: Taichi's AST transform of the kernels")
    s.wrap(pipeline.engine, "init", "Taichi import and init", then=wrap_transform)
    s.wrap(executors, "run_chunk", "sweep (kernel loading included)")
    s.wrap(pipeline, "measure_run", "analysis")
    s.wrap(pipeline, "_dense_windows", "spectrum map and representative points")
    s.wrap(store, "to_dataset", "Dataset")
    s.wrap(store, "write", "store write")
    s.wrap(studies, "render_report", "report")
    s.wrap(store, "read", "report: reading the store")
    s.wrap(figures, "png", "report: PNG draws (in this process)")
    s.wrap(figures, "svg", "report: SVG draws (in this process)")
    t1, c1 = time.perf_counter(), _cpu()
    try:
        with contextlib.redirect_stdout(open(os.devnull, "w")):
            cli.main(["run", str(spec), "-o", str(out), "--quiet", "--force"])
    finally:
        s.restore()
    seconds.update(s.seconds)
    seconds["the run in this process"] = (time.perf_counter() - t1, _cpu() - c1)
    import json
    summary = json.loads((out / "summary.json").read_text())
    seconds["of the sweep: loading cached kernels (compile_seconds)"] = (summary["compile_seconds"], float("nan"))
    seconds["of the sweep: kernel time"] = (summary["kernel_seconds"], float("nan"))
    return seconds


def _quick_spec(tmp: Path) -> Path:
    import yaml

    spec = yaml.safe_load(STUDY.read_text())
    spec = copy.deepcopy(spec)
    spec["sweep"]["omega"]["num"] = 8
    spec["integration"].update(transient_periods=40, record_periods=16)
    path = tmp / "quickstart_small.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tree", action="append", type=Path,
                        help="a source tree whose package runs the command (repeatable; default: this one)")
    parser.add_argument("--stages", action="store_true", help="also one in-process run timed per stage")
    parser.add_argument("--stages-tree", type=Path,
                        help="the source tree whose package the stages run (default: this one)")
    parser.add_argument("--own-study", action="store_true",
                        help="each tree runs its own studies/quickstart.yaml instead of this tree's")
    parser.add_argument("--quick", action="store_true", help="a smoke run: 8 points, 40 + 16 periods, one run, stages")
    args = parser.parse_args(argv)
    if args.stages_tree:
        sys.path.insert(0, str(args.stages_tree.resolve()))
    trees = args.tree or [ROOT]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        spec = _quick_spec(tmp) if args.quick else STUDY
        repeats = 1 if args.quick else args.repeats
        times: dict[Path, list[float]] = {tree: [] for tree in trees}
        specs = {tree: tree / "studies" / "quickstart.yaml" if args.own_study and not args.quick else spec
                 for tree in trees}
        for tree in trees if not args.quick else []:     # warm-up: the kernel cache and the page cache
            wall(tree, specs[tree], tmp / "warm")
        for _ in range(repeats):
            for tree in trees:
                times[tree].append(wall(tree, specs[tree], tmp / "out"))
                print(f"  {tree}: {times[tree][-1]:.2f} s (load {_load()})")
        for tree in trees if repeats else []:
            med = statistics.median(times[tree])
            print(f"quickstart wall: median {med:.2f} s of {repeats} ({', '.join(f'{t:.2f}' for t in times[tree])})"
                  f" by {tree}; target < {TARGET_S:.0f} s: {'ok' if med < TARGET_S else 'MISSED'}")
        if args.stages or args.quick:
            print(f"  {'stage (this process: ' + str(args.stages_tree or ROOT) + ')':55s}   wall     CPU")
            for label, (sec, cpu) in stages(spec, tmp / "stages").items():
                print(f"  {label:55s} {sec:6.2f} s {cpu:6.2f} s")
            print(f"stages done (load {_load()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
