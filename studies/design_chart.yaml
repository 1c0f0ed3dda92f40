# design_chart: the calibrated seed baseline's folds and period doublings
# continued in (omega, xi_p) (bevel-taichi continue studies/design_chart.yaml
# --two-parameter). The physical block and eps are seed_baseline's; omega over
# [0.55, 1.4] holds the up sweep's jump (the P1 folds near 0.571 and 0.647),
# the P1 -> P2 doubling near 0.886 and the P2 -> P4 doubling of the cascade
# into chaos. Each is continued in the mesh damping xi_p over [0.04, 0.2]:
# where the jump's fold curves meet at a cusp the loop closes; the doubling
# curves show how the P1 -> P2 doubling and the cascade move with xi_p between
# the article's 0.08, 0.10 and 0.12 (docs/analysis.md, "Design charts").
# Measured (2026-12-24, 2-core AMD EPYC, this command): the jump's loop
# closes at a cusp at xi_p 0.170, omega 0.659; the P1 -> P2 doubling lies at
# omega 0.886, 0.923, 0.968 and the P2 -> P4 doubling at 1.263, 1.309, 1.362
# for xi_p 0.08, 0.10, 0.12.
# `bevel-taichi validate studies/design_chart.yaml` prints its size and an estimate of its run time.
name: design_chart
description: Fold and period-doubling curves of the calibrated seed baseline in (omega, xi_p).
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
  omega: {start: 0.55, stop: 1.4, num: 171}
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400
  record_periods: 32
  mode: continuation       # an up-sweep, each omega starting from the last one's state
  direction: up
  initial_state: static
analysis:
  floquet: false
record: [x_n]
continuation:
  parameter: omega          # range: the sweep's span, [0.55, 1.4]
  transient_periods: 300
  probes: 8
  ds: 0.02
  ds_max: 0.04
  tol: 1.0e-9
  max_period: 4
  two_parameter:
    parameter: xi_p
    range: [0.04, 0.2]
    ds: 0.01
    ds_max: 0.04
    max_points: 150
    at: [0.08, 0.10, 0.12]   # the article's damping values: the report tabulates each curve's omega there
