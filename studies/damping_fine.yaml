# damping_fine: where in mesh damping xi_p the chaos of omega in [1.35, 1.6]
# disappears (an up-sweep from omega = 1.2, calibrated parameters).
# Shows, in [1.35, 1.6]: chaos at xi_p = 0.060 (47 of 51 points CH), fewer CH
# points as xi_p grows (34 at 0.080, 22 at 0.090), none from 0.095 on (P2 and
# long periods), P1 spreading from 0.140 (3 of 51) to all P1 from 0.180. So
# xi_p of about 0.1, not the article's 1.0, suffices to end the chaos there.
# `bevel-taichi validate studies/damping_fine.yaml` prints its size and an estimate of its run time.
name: damping_fine
description: Dense mesh-damping axis (xi_p 0.06-0.2) over omega 1.2-1.8, calibrated parameters.
physical:   # calibrated (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
  m1: 16.2549
  m2: 27.2417
  K_b1: 1.78187e+09
  K_b2: 2.06948e+09
  r1: 0.0242818
  zeta_b: 0.077294
model:
  eps: 0.283774   # calibrated with the physical block
  b: 1.0
  b_j: 1.0
sweep:
  omega: {start: 1.2, stop: 1.8, num: 121}
  xi_p: {start: 0.06, stop: 0.2, num: 29}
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
