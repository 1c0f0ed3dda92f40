# multistable: the article's baseline sweep (seed_baseline's parameters and
# window) from 16 starts per grid point: start 0 the static state (so every
# grid-level result, located point and band is seed_baseline's on this grid),
# the others seeded draws in the static state +- the default start box
# (3 length units for displacements, 1 for velocities).
# Shows where attractors coexist: summary.json `attractors` and `multistable`,
# and the report's "Coexisting attractors" section. Measured figures are in
# README ("Coexisting attractors").
# `bevel-taichi validate studies/multistable.yaml` prints its size and an estimate of its run time.
name: multistable
description: The article's omega sweep at xi_p = 0.08 from 16 starts per point (calibrated parameters).
physical:   # calibrated on seed_baseline (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
  m1: 16.2549
  m2: 27.2417
  K_b1: 1.78187e+09
  K_b2: 2.06948e+09
  r1: 0.0242818
  zeta_b: 0.077294
model:
  eps: 0.283774   # calibrated with the physical block
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
sweep:
  omega: {start: 0.1, stop: 2.5, num: 97}
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400   # several hundred: slow bearing drifts must decay (docs/analysis.md)
  record_periods: 64
  mode: independent
  initial_state: static
analysis:
  floquet: false
  starts: 16
  start_seed: 0
record: [x_n]
