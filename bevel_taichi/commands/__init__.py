"""CLI subcommands: one module each, every command also a plain function.

Each module has ``HELP`` (the user-facing ``--help`` text: plain prose, no
markup), ``add_arguments(parser)`` and ``main(args) -> int``. ``main`` parses
nothing itself: it calls one plain function (``validate``, ``run``,
``point``, ``report``, ``calibrate`` beside it, ``continue_study``
of :mod:`bevel_taichi.continuation.run`, ``basins`` of
:mod:`bevel_taichi.attractors.basins`, ``article`` beside it over
:mod:`bevel_taichi.article`, or
:func:`bevel_taichi.regression.check`), which is also what Python users and
tests call in-process, and prints. Nothing below the CLI imports this
package.
"""

COMMANDS = ("validate", "run", "point", "report", "check", "calibrate", "continue", "diff", "basins", "article",
            "export")
