"""``bevel-taichi basins STUDY.yaml [-o OUT] [--arch ...] [--quiet]``: parse,
call :func:`bevel_taichi.workflows.basin_maps.basins`, print the attractors."""

from __future__ import annotations

import json
from pathlib import Path

from ..engine import ARCHS
from ..attractors.basins import BASINS
from ..spec import load_study
from ..workflows.basin_maps import basins

__all__ = ["HELP", "add_arguments", "main"]

HELP = """Basins of attraction on a plane of initial states at one parameter point.

Reads the spec's basins: block (at: omega and other parameters; plane: two
state variables, default [th, vth]; resolution, default [200, 200]; range,
default the start box around the static state; fixed: the other
coordinates, default the static state), integrates every cell of the plane
in one batch, classifies each as the sweep does and groups the cells into
attractors. Writes OUT/basins.zarr (attractor index and motion class per
cell, the attractors and their basin fractions in its attributes) and
prints the attractors. The tool replaces only what it wrote: a directory
holding other files is refused.
"""


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML) with a basins: block")
    parser.add_argument("-o", "--out", metavar="OUT",
                        help="results directory (default: the spec's output, else runs/<name>/)")
    parser.add_argument("--arch", choices=ARCHS, help="Taichi backend (default: the spec's arch, cpu)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args) -> int:
    study = load_study(args.study)
    out = Path(args.out) if args.out is not None else study.results_dir
    ds = basins(study, out, quiet=args.quiet, arch=args.arch)
    first, second = json.loads(ds.attrs["plane"])
    print(f"{study.name}: {ds.sizes[second]} x {ds.sizes[first]} cells ({second} x {first}) in "
          f"{ds.attrs['kernel_seconds']:.2f} s kernel time, {ds.attrs['seconds']:.1f} s in all")
    for k, att in enumerate(json.loads(ds.attrs["attractors"])):
        print(f"  attractor {k}: {att['motion']}, basin {100 * att['fraction']:.1f} %, "
              f"x_n {att['x_n_min']:.4g} .. {att['x_n_max']:.4g}, {att['impact']}")
    if ds.attrs["failed_fraction"] > 0:
        print(f"  diverged or failed: {100 * ds.attrs['failed_fraction']:.1f} %")
    print(f"basins: {out / BASINS}")
    return 0
