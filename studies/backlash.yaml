# backlash: the baseline sweep (xi_p = 0.08, b_j = 1, calibrated parameters) for
# half backlash b from 0.1 to 2.0.
# Shows: for b >= 0.5 the teeth never touch on the back side, and then b only
# shifts the static deflection (x_n = b + f_g/k_m): the motion classes are the
# same but for a point or two among the unresolved ones. Smaller backlash
# brings back-side (double-sided) impacts: at b = 0.3 in 1.22-1.33 (nothing
# else changes), at b = 0.2 in 0.76-0.86 and 0.91-1.53, with P4 and P8 points
# and the only resolved chaos of the study (20 CH points); at b = 0.1 in
# 0.20-0.24, 0.30-0.32 and 0.76-1.66, and only P1 and P2.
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
