# continuation: the calibrated seed baseline's periodic orbits continued in
# omega over [0.55, 1.05] (bevel-taichi continue studies/continuation.yaml).
# The physical block and eps are seed_baseline's. The P1 branch starts on the
# small impacting orbit at 0.55, turns at the fold 0.647279 (the up sweep's
# jump at 0.6473), runs back unstable to three folds at 0.5709-0.5710 (the
# large orbit's end) and goes on along the large orbit to the period doubling
# at 0.876276 (the sweep's P1 -> P2 at 0.8758); the P2 branch switched onto
# there turns in a hairpin at 0.8874-0.8878 and folds at 1.03883 (the sweep's
# P2 -> P2 jump) and 0.996761. Every fold is non-smooth (docs/analysis.md,
# "Which folds are smooth"). The sweep (bevel-taichi run), an up-sweep as
# seed_baseline's, gives the Poincare cloud the report draws beneath the branches.
# `bevel-taichi validate studies/continuation.yaml` prints its size and an estimate of its run time.
name: continuation
description: Periodic-orbit continuation of the calibrated seed baseline in omega over [0.55, 1.05].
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
  omega: {start: 0.55, stop: 1.05, num: 101}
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
  parameter: omega          # range: the sweep's span, [0.55, 1.05]
  transient_periods: 300    # periods integrated at each probe before shooting
  probes: 6                 # probe values along the range, the first one included
  ds: 0.02
  ds_max: 0.04
  tol: 1.0e-9
  max_period: 4
