"""CLI subcommands: one module each, every command also a plain function.

Each module has ``add_arguments(parser)`` and ``main(args) -> int``; the
plain function beside them (``validate``, ``run``, ``point``, ``report``) is what ``main`` calls and
what Python users and tests call in-process.
"""

COMMANDS = ("validate", "run", "point", "report", "check", "calibrate")
