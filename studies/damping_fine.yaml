# damping_fine: where in mesh damping xi_p the chaos of omega in [1.35, 1.6] disappears.
# Shows, with the shipped parameters: the chaotic share of [1.35, 1.6] falls
# from 88 % at xi_p = 0.06 to 20 % at 0.08 and 2 % at 0.095, and is zero from
# xi_p = 0.100 on; the P2 band that remains shrinks from its upper end (1.71
# at 0.06, 1.62 at 0.10, 1.42 at 0.15), the window is all P1 from 0.160 and
# [1.2, 1.8] from 0.170. So xi_p of about 0.1, not the article's 1.0, suffices.
# `bevel-taichi validate studies/damping_fine.yaml` prints its size and an estimate of its run time.
name: damping_fine
description: Dense mesh-damping axis (xi_p 0.06-0.2) over omega 1.2-1.8, calibrated parameters.
model:
  b: 1.0
  b_j: 1.0
  # calibrated on seed_baseline (docs/calibration.md)
  f_g: 0.0271528
  mu1: 0.898346
  mu2: 0.339825
  k1x: 0.128333
  k2x: 0.0695384
sweep:
  omega: {start: 1.2, stop: 1.8, num: 121}
  xi_p: {start: 0.06, stop: 0.2, num: 29}
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400   # several hundred: slow bearing drifts must decay (docs/analysis.md)
  record_periods: 64
  mode: independent
  initial_state: static
analysis:
  floquet: false
record: [x_n]
