"""Continuation of periodic orbits by shooting (see the modules' docs):
:mod:`.problem` (the batched stroboscopic map), :mod:`.shooting` (Newton on
``Phi - x``), :mod:`.arclength` (pseudo-arclength predictor-corrector),
:mod:`.special` (folds, period doublings, Neimark-Sacker, grazing; branch
switching) and :mod:`.gear` (the bevel-gear model through the engine,
imported on its own: ``from bevel_taichi.continuation.gear import GearProblem``).
Two parameters: :mod:`.two_parameter` (fold and period-doubling curves in
(omega, q) by minimally augmented shooting), :mod:`.codim2` (cusps,
fold-flips, resonances, grazing ends on them), :mod:`.curve` (a curve's
record) and :mod:`.curves` (``continue --two-parameter``'s results).

Typical use::

    settings = Settings(p_min=0.4, p_max=0.8, ds=0.01, ds_max=0.05, max_period=4)
    branch = start(problem, state_guess, params_row, periods=1, settings=settings)
    branches = follow(problem, [branch], settings)   # P1, then the P2... branches switched to
    [(p.kind, p.p) for b in branches for p in b.special]
"""

from .arclength import Branch, Settings, advance, start
from .problem import ODEProblem, Problem
from .shooting import ShootingResult, shoot
from .special import SpecialPoint, follow, locate, switch

__all__ = ["Branch", "ODEProblem", "Problem", "Settings", "ShootingResult", "SpecialPoint", "advance",
           "follow", "locate", "shoot", "start", "switch"]
