# quickstart: the README's first command. A coarse omega sweep of the
# article's baseline (xi_p = 0.08, b = b_j = 1) at the shipped default
# parameters (not the calibrated ones): 240 points from 0.1 to 2.5, 300
# transient + 48 recorded periods, rk4 at 256 steps per period. Shows
# single-sided impacts over most of the sweep, impact-free P1 between the
# grazings at 0.595 and 0.711, a chaotic band at 0.75-1.0 with P3 and QP
# windows, P2 from 1.02 to 1.51 and P1 above.
# `bevel-taichi validate studies/quickstart.yaml` prints its size and an estimate of its run time.
name: quickstart
description: Coarse omega sweep of the baseline bevel pair (quick start).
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
  b: 1.0
  b_j: 1.0
sweep:
  omega: {start: 0.1, stop: 2.5, num: 240}
integration:
  method: rk4
  steps_per_period: 256
  transient_periods: 300
  record_periods: 48
  mode: continuation       # an up-sweep, each omega starting from the last one's state
  direction: up
  initial_state: static
record: [x_n]
