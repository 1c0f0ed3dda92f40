"""``bevel-taichi run STUDY.yaml [-o OUT] [--arch ...] [--quiet] [--no-report] [--keep-previous]``."""

from __future__ import annotations

import json

from ..engine import ARCHS
from ..errors import InputError
from ..store import SUMMARY
from ..workflows.studies import run

__all__ = ["HELP", "add_arguments", "main"]

HELP = """Run a parameter study: integrate every grid point and analyse the results.

Integrates one trajectory per grid point of the spec's sweep, classifies its
motion (P1, P2, ..., QP, CH, DIV), computes Floquet multipliers and the largest
Lyapunov exponent where the spec asks, locates and refines the bifurcation
points along omega, and writes OUT/results.zarr, OUT/summary.json and the
report OUT/report.html. Finished chunks are kept in OUT/.work, so an
interrupted run resumes when the same command is run again. The tool replaces
only what it wrote: a directory holding other files is refused.
"""


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML)")
    parser.add_argument("-o", "--out", help="results directory (default: the spec's output, else runs/<name>/)")
    parser.add_argument("--arch", choices=ARCHS, help="Taichi backend (default: the spec's arch, cpu)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--no-report", dest="report", action="store_false",
                        help="do not write OUT/report.html (render it later with `bevel-taichi report OUT`)")
    parser.add_argument("--resume", action="store_true",
                        help="keep complete results of this spec in OUT (a partial run always resumes)")
    parser.add_argument("--force", action="store_true",
                        help="run a grid the size guard refuses (estimated memory or time too large)")
    parser.add_argument("--keep-previous", action="store_true",
                        help="move results of another spec in OUT to OUT.previous-<hash> instead of "
                             "replacing them")
    parser.add_argument("--executor", choices=("local", "dask"), help="where chunks run (default: the spec's)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="Dask scheduler address (needs --executor dask; default: a LocalCluster)")
    parser.add_argument("--chunk", type=int, dest="chunk_trajectories", metavar="N",
                        help="trajectories per chunk (default: automatic)")


def main(args) -> int:
    if args.chunk_trajectories is not None and args.chunk_trajectories < 1:
        raise InputError(f"--chunk must be >= 1 (got {args.chunk_trajectories})")
    out, ran = run(args.study, args.out, arch=args.arch, quiet=args.quiet, report=args.report,
                   resume=args.resume, force=args.force, keep_previous=args.keep_previous,
                   executor=args.executor, scheduler=args.scheduler,
                   chunk_trajectories=args.chunk_trajectories)
    s = json.loads((out / SUMMARY).read_text())
    if not ran:
        print(f"nothing was run: {out} already holds the complete results of this spec "
              f"(hash {s['spec_hash'][:12]})")
    rate = f"{s['steps_per_s'] / 1e6:.1f} M RK steps/s" if s["steps_per_s"] else "n/a"
    print(f"{s['study']}: {s['trajectories']} trajectories on {s['arch']} in {s['kernel_seconds']:.2f} s "
          f"kernel time ({rate}; compile {s['compile_seconds']:.1f} s), {s['failed']} failed")
    print(f"results: {out / 'results.zarr'}  summary: {out / SUMMARY}"
          + (f"  report: {out / 'report.html'}" if args.report else ""))
    return 0
