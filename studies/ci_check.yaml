# ci_check: the regression check CI runs after the test suite
# (bevel-taichi check studies/ci_check.yaml). A coarse version of seed_baseline
# (241 omega points instead of 481, the same 400 + 64 periods and calibrated
# parameters). The expected points are the grid-robust ones: on the omega grid
# shifted by half a step each is located again, at the same omega to 1e-15
# with this spec's refine_points (python benchmarks/grid_shift.py
# studies/ci_check.yaml: the two grids' refinement lattices coincide), and with
# the brackets refined by thirds, so that the two grids try different omegas,
# the inverse doubling near 0.396 moves by 1.0e-4 and the grazings by 2e-5
# (tests/measure/test_grid_independence.py). Tolerance 5e-4: five refine_tol, five
# times the largest move. Not checked: the P2 -> P1 at the line's first point
# (where the grid starts), the P2 -> P1 near 1.677 (the article's 1.7195:
# refined by thirds, one of the two grids leaves it unresolved, the P1 side's
# flip transient decaying too slowly for 64 recorded periods), the P1 -> P2
# near 0.362 (an attractor switch: the P1 stays stable past it) and the
# region 0.76-1.56, where points stay UN: no chaos is resolved there against
# the exponent's error.
# `bevel-taichi validate studies/ci_check.yaml` prints its size and an estimate of its run time.
name: ci_check
description: Coarse baseline sweep with the bifurcation points CI expects.
model:
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
  # calibrated on seed_baseline (docs/calibration.md)
  f_g: 0.0271528
  mu1: 0.898346
  mu2: 0.339825
  k1x: 0.128333
  k2x: 0.0695384
sweep:
  omega: {start: 0.1, stop: 2.5, num: 241}
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400
  record_periods: 64
  mode: independent
  initial_state: static
analysis:
  floquet: false
  refine_points: 3     # fixed, so that the points tried do not change with the number of brackets found
record: [x_n]
expect:
  tolerance: 5.0e-4
  kinds: [grazing]   # a new grazing fails too
  points:
    - {kind: grazing, omega: 0.11061}                   # contact loss begins (superharmonic)
    - {kind: inverse_period_doubling, omega: 0.39584}   # P2 -> P1, a smooth flip
    - {kind: grazing, omega: 0.54260}                   # impacts end
    - {kind: grazing, omega: 0.64146}                   # impacts begin again
