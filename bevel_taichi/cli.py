"""``bevel-taichi``: a thin argparse layer over :mod:`bevel_taichi.commands`.

Each command module's ``HELP`` text is its ``--help`` description (the first
line the one-line summary of ``bevel-taichi --help``); the module docstrings
are for developers. Exit codes: 0 ok, 1 run failure, 2 invalid input (spec
or command line), 130 interrupted. Errors are printed as one message per
line, no traceback.
"""

from __future__ import annotations

import argparse
import atexit
import gc
import importlib
import os
import re
import sys

from ._version import __version__
from .commands import COMMANDS
from .errors import BevelError, SpecError

__all__ = ["HELP", "build_parser", "console", "main"]


HELP = """\
Find and explain the nonlinear dynamics of bevel-gear transmissions.

Describe a parameter study in YAML (a grid over mesh frequency omega and any
other model parameter); every grid point is integrated in float64, its motion
classified (P1, P2, ..., QP, CH) and the bifurcation points located along
omega, into a results directory with a summary and an HTML report. Run
'bevel-taichi COMMAND --help' for a command's options.

Exit status: 0 ok, 1 run failure, 2 invalid input, 130 interrupted.
"""


def _plain(doc: str) -> str:
    """A docstring without reStructuredText markup, for a command module
    that has no HELP text."""
    doc = re.sub(r":\w+:`~?([^`]+)`", lambda m: m.group(1).rsplit(".", 1)[-1], doc)
    return doc.replace("``", "")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The command line's parser: every command, or only the command
    ``only`` when it names one (its module alone is imported: a command's
    module imports the workflow it calls, and a run needs none of the
    others)."""
    parser = argparse.ArgumentParser(prog="bevel-taichi", description=HELP,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"bevel-taichi {__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in [only] if only in COMMANDS else COMMANDS:
        module = importlib.import_module(f".commands.{name}", __package__)
        text = getattr(module, "HELP", None) or _plain(module.__doc__)
        p = sub.add_parser(name, help=text.strip().splitlines()[0].rstrip("."), description=text,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(_main=module.main)
    return parser


def _command(argv: list[str]) -> str | None:
    """The command ``argv`` names, when its first word is one (top-level
    options such as --help or --version come before it: then None)."""
    return argv[0] if argv and argv[0] in COMMANDS else None


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_command(argv))
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: 2 for usage errors, 0 for --help
        return int(exc.code or 0)
    try:
        return args._main(args)
    except SpecError as exc:  # one "FILE:LINE:COL: key.path: message" line per problem
        print(exc, file=sys.stderr)
        return exc.exit_code
    except BevelError as exc:
        print(f"bevel-taichi {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt as exc:   # a run's interrupt says what it kept
        print(f"bevel-taichi {args.command}: {getattr(exc, 'message', None) or 'interrupted'}",
              file=sys.stderr)
        return 130


def console() -> None:
    """The ``bevel-taichi`` console script: :func:`main`, then a quick exit.

    What the imports made before the command starts (the package, numpy,
    xarray) lives until the process ends, so it is frozen out of the
    cyclic garbage collector's walks (``gc.freeze``) instead of being walked
    by every full collection of the command.

    When the command returns, everything it writes is written and closed.
    Tearing down the interpreter would then spend about a second unloading
    xarray, zarr (and its I/O threads), matplotlib and Taichi's compiled
    kernels, which the process no longer needs. So the console script
    flushes its output, lets Taichi write the kernels this process compiled
    to its offline cache (``ti.reset``), runs the ``atexit`` handlers, and
    ends the process with the command's exit code.
    """
    gc.freeze()
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    if "taichi" in sys.modules:
        from .engine import backend

        backend.release()
    atexit._run_exitfuncs()
    os._exit(int(code or 0))


if __name__ == "__main__":
    console()
