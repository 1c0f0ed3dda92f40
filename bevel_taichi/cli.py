"""``bevel-taichi``: a thin argparse layer over :mod:`bevel_taichi.commands`.

Exit codes: 0 ok, 1 run failure, 2 invalid input (spec or command line),
130 interrupted. Errors are printed as one message per line, no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__
from .commands import COMMANDS
from .errors import BevelError, SpecError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bevel-taichi", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"bevel-taichi {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f".commands.{name}", __package__)
        p = sub.add_parser(name, help=module.__doc__.splitlines()[0], description=module.__doc__)
        module.add_arguments(p)
        p.set_defaults(_main=module.main)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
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


if __name__ == "__main__":
    sys.exit(main())
