"""Continuation of periodic orbits by shooting (see the modules' docs):
:mod:`.problem` (the batched stroboscopic map), :mod:`.shooting` (Newton on
``Phi - x``), :mod:`.arclength` (pseudo-arclength predictor-corrector),
:mod:`.special` (folds, period doublings, Neimark-Sacker, grazing; branch
switching) and :mod:`.gear` (the bevel-gear model through the engine)."""
