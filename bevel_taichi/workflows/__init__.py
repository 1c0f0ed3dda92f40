"""The questions a user asks, one module each, each answered by plain
functions that the command line and Python callers share.

=================  =========================================================
``studies``        run a study: integrate and analyse its grid, write the
                   results and the report (``bevel-taichi run``)
``validation``     is the spec valid, and how long will it take (``validate``)
``deep_point``     one point in depth, written with its page (``point``)
``report_pages``   re-render a results folder's report (``report``)
``checks``         do the located points still stand (``check``)
``continuations``  the periodic branches over a range (``continue``)
``basin_maps``     the basins of attraction on a plane of starts (``basins``)
``calibrations``   which parameters put the points on their targets
                   (``calibrate``)
``comparisons``    what changed between two runs (``diff``)
``exports``        the results as flat tables (``export``)
``article_page``   the article's claims beside the measured values
                   (``article``)
=================  =========================================================

This is the only layer that calls the report (:mod:`bevel_taichi.report`):
below it the run, the continuation and the measurement write results and
know nothing of pages, and a workflow that renders passes the renderer in
where it must run inside the folder's lock (``render=``). Commands
(:mod:`bevel_taichi.commands`) parse, call one function here, print and
choose the exit code. The modules load lazily (matplotlib and the engine
only when a question needs them), so ``import bevel_taichi.workflows``
is cheap.
"""

MODULES = ("studies", "validation", "deep_point", "report_pages", "checks", "continuations", "basin_maps",
           "calibrations", "comparisons", "exports", "article_page")

__all__ = ["MODULES"]
