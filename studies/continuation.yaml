# continuation: the seed baseline's periodic orbits continued in omega over
# [0.70, 1.20] (bevel-taichi continue studies/continuation.yaml): the P1 branch
# from omega = 0.70 through its two folds, its Neimark-Sacker point and its period
# doubling near 0.884, and the P2 branch switched onto there. The model block is
# seed_baseline's. The sweep (bevel-taichi run) gives the Poincare cloud the
# report draws beneath the branches.
name: continuation
description: Periodic-orbit continuation of the seed baseline in omega over [0.70, 1.20].
model:
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
  # calibrated (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
  f_g: 0.0271528
  mu1: 0.898346
  mu2: 0.339825
  k1x: 0.128333
  k2x: 0.0695384
sweep:
  omega: {start: 0.70, stop: 1.20, num: 101}
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 300
  record_periods: 32
analysis:
  floquet: false
record: [x_n]
continuation:
  parameter: omega          # range: the sweep's span, [0.70, 1.20]
  transient_periods: 300    # periods integrated at each probe before shooting
  probes: 6                 # probe values along the range, the first one included
  ds: 0.02
  ds_max: 0.05
  tol: 1.0e-9
  max_period: 4
