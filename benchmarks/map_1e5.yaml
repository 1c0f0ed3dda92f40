# The 1e5-point omega x xi_p map of the performance targets (benchmarks/NOTES.md,
# sections 8, 10, 13 and 17):
# 1000 x 100 grid, rk4 at 256 steps per period, 400 + 64 periods, default
# analysis (Lyapunov on). Measured with
#   /usr/bin/time -v bevel-taichi run benchmarks/map_1e5.yaml -o runs/map_1e5 --quiet --no-report
name: map_1e5
description: omega x xi_p map of the default model, 1e5 points (performance benchmark).
sweep:
  omega: {start: 0.1, stop: 2.5, num: 1000}
  xi_p: {start: 0.06, stop: 0.2, num: 100}
integration:
  method: rk4
  steps_per_period: 256
  transient_periods: 400
  record_periods: 64
