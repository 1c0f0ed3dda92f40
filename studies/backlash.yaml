# backlash: the baseline up-sweep (xi_p = 0.08, b_j = 1, calibrated
# parameters) for half backlash b from 0.1 to 2.0.
# Shows: for b >= 0.5 the teeth never touch on the back side and the motion
# classes barely change with b (17 of the 26 points of [1.35, 1.6] CH at
# b = 0.5, 1.0 and 2.0). Smaller backlash brings back-side (double-sided)
# impacts: 49 points at b = 0.3, 92 at 0.2 (with chaos moved below 1.35),
# 140 at 0.1, where the whole sweep is P1.
# `bevel-taichi validate studies/backlash.yaml` prints its size and an estimate of its run time.
name: backlash
description: omega x backlash grid at the article's baseline damping (calibrated parameters).
physical:   # calibrated (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
  m1: 16.2549
  m2: 27.2417
  K_b1: 1.78187e+09
  K_b2: 2.06948e+09
  r1: 0.0242818
  zeta_b: 0.077294
model:
  eps: 0.283774   # calibrated with the physical block
  xi_p: 0.08
  b_j: 1.0
sweep:
  omega: {start: 0.1, stop: 2.5, num: 241}
  b: [0.1, 0.2, 0.3, 0.5, 1.0, 2.0]
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400   # several hundred: slow bearing drifts must decay (docs/analysis.md)
  record_periods: 64
  mode: continuation       # an up-sweep, each omega starting from the last one's state
  direction: up
  initial_state: static
analysis:
  floquet: false
record: [x_n]
