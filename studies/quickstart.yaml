# quickstart: the README's first command. A coarse omega sweep of the
# article's baseline (xi_p = 0.08, b = b_j = 1) at the shipped default
# parameters: 120 points from 0.1 to 2.5, 150 transient + 32 recorded
# periods, rk4 at 128 steps per period. Shows the period-1 branch at low
# omega and the impact / chaotic band near omega ~ 0.8-1.0.
# Takes about 5 s here (2 cores), Taichi compile included.
name: quickstart
description: Coarse omega sweep of the baseline bevel pair (quick start).
model:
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
  mode: independent
  initial_state: static
record: [x_n]
