# hysteresis: the seed baseline's hysteresis loop near omega 0.72-0.77, swept
# both ways (mode: continuation, direction: both) and continued
# (bevel-taichi continue studies/hysteresis.yaml). The model block is an
# earlier independent-point calibration of the seed baseline (eps = 1). The up sweep stays on the small-amplitude P1 orbit up to
# its fold near 0.772 and jumps; the down sweep stays on the large-amplitude
# orbit (P1 to 0.742, above it unresolved but for a few P4 points) down to its
# fold near 0.721 and jumps: summary.json "hysteresis" holds the loop, the
# continuation both folds, smooth saddle-nodes of the located map (a real
# multiplier at +1, the square-root law; docs/analysis.md, "Hysteresis loops"
# and "Which folds are smooth").
# `bevel-taichi validate studies/hysteresis.yaml` prints its size and an estimate of its run time.
name: hysteresis
description: The seed baseline's hysteresis loop near omega 0.72-0.77, swept up and down and continued.
model:
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
  # an earlier calibration of seed_baseline (independent points, eps = 1)
  f_g: 0.0271528
  mu1: 0.898346
  mu2: 0.339825
  k1x: 0.128333
  k2x: 0.0695384
sweep:
  omega: {start: 0.70, stop: 0.79, num: 46}
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 150   # per point, each started from its neighbour's final state
  record_periods: 32
  mode: continuation
  direction: both
analysis:
  floquet: true
  lyapunov: false
record: [x_n]
continuation:
  parameter: omega          # range: the sweep's span, [0.70, 0.79]
  transient_periods: 200
  probes: 3
  ds: 0.02
  ds_max: 0.04
  max_period: 2
