# ci_check: the regression check CI runs after the test suite
# (bevel-taichi check studies/ci_check.yaml). A coarse version of seed_baseline
# (241 omega points instead of 481, 200 + 32 periods instead of 400 + 64, the
# same calibrated parameters); the expected points are those it located when
# the calibration was shipped. Only points away from the chaotic bands are checked (their
# positions do not depend on round-off): every grazing and inverse period
# doubling, and the first period doubling (P1 -> P2).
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
  transient_periods: 200
  record_periods: 32
  mode: independent
  initial_state: static
analysis:
  floquet: false
  refine_points: 3     # fixed, so that the located points do not depend on the core count
record: [x_n]
expect:
  tolerance: 2.0e-3
  kinds: [grazing, inverse_period_doubling]   # a new point of these kinds fails too
  points:
    - {kind: grazing, omega: 0.11061}                   # contact loss begins (superharmonic)
    - {kind: period_doubling, omega: 0.36209}           # P1 -> P2
    - {kind: inverse_period_doubling, omega: 0.39580}   # P2 -> P1
    - {kind: grazing, omega: 0.54260}                   # impacts end
    - {kind: grazing, omega: 0.64146}                   # impacts begin again
    - {kind: inverse_period_doubling, omega: 1.67736}   # P2 -> P1, the article's 1.7195
