"""Coexisting attractors: several starts per grid point, grouped into
attractors, and basins of attraction on a plane of initial states.
Where the starts begin (seeded offsets from the static state,
``analysis.start_box``) is :mod:`bevel_taichi.starts`, below the engine
that integrates them.

* :mod:`.grouping` -- pure numpy: which starts of a point share an
  attractor, canonical numbering;
* :mod:`.merging` -- pure numpy: the second pass, groups that are one set
  merged (one orbit, a neutral family, one chaotic set), rare basins named;
* :mod:`.multistart` -- the analysis of a multi-start run (per-start
  variables, ``attractors`` and ``multistable`` in the summary, attractor
  switches seen by the starts);
* :mod:`.basins` -- ``bevel-taichi basins``: a grid of initial states at
  one parameter point, each cell's attractor.
"""

__all__: list[str] = []
