"""``bevel-taichi export RUN [--format csv|parquet] [-o FILE] [--force]``: the results as flat tables."""

from __future__ import annotations

from ..export import FORMATS
from ..workflows.exports import export

__all__ = ["HELP", "add_arguments", "main"]

HELP = """\
Write a results directory as two flat tables, CSV or Parquet.

FILE (default RUN/<study>.<format>) gets one row per grid point (and start,
and direction): the swept axes, motion class, impact regime, lle and lle_se,
the amplitudes of x_n and F, and their physical values (pinion_rpm, mesh_hz,
x_n_pp_um, F_max_N, load_factor = F_max / f_g). The located bifurcation
points go beside it, with .bifurcations before the suffix. An existing file
is not replaced without --force. Parquet needs pyarrow
(pip install 'bevel-taichi[export]'). Exit 2 on invalid input.
"""


def add_arguments(parser) -> None:
    parser.add_argument("run", metavar="RUN", help="results directory of a run (holding results.zarr and summary.json)")
    parser.add_argument("--format", choices=FORMATS, default="csv", help="table format (default csv)")
    parser.add_argument("-o", "--output", metavar="FILE",
                        help="the points file (default RUN/<study>.<format>); the located points go to "
                             "FILE with .bifurcations before its suffix")
    parser.add_argument("--force", action="store_true", help="replace the files when they exist")


def main(args) -> int:
    points, located = export(args.run, args.format, args.output, force=args.force)
    print(f"points: {points}\nlocated points: {located}")
    return 0
