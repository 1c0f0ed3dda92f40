"""CLI subcommands: one module each, every command also a plain function.

Each module has ``HELP`` (the user-facing ``--help`` text: plain prose, no
markup), ``add_arguments(parser)`` and ``main(args) -> int``. ``main``
parses nothing itself: it calls one plain function of
:mod:`bevel_taichi.workflows` (the module named after the question the
command asks), which is also what Python users and tests call in-process,
prints, and chooses the exit code. Nothing below the CLI imports this
package.
"""

__all__ = ["COMMANDS"]

COMMANDS = ("validate", "run", "point", "report", "check", "calibrate", "continue", "diff", "basins", "article",
            "export")
