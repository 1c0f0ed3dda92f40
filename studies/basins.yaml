# basins: basins of attraction of the article's baseline (seed_baseline's
# parameters) at omega = 1.75, where the impact-free-side P1 coexists with a
# large double-sided P2 (studies/multistable.yaml), on the plane of the
# relative torsion th and its velocity vth (the other coordinates at the
# static state), 200 x 200 cells, 300 + 32 periods.
# `bevel-taichi basins studies/basins.yaml` writes runs/basins/basins.zarr;
# README ("Coexisting attractors") has the measured time and fractions.
name: basins
description: Basins of attraction of the baseline at omega = 1.75 over (th, vth).
model:
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
  # calibrated on seed_baseline (docs/calibration.md)
  f_g: 0.0271528
  mu1: 0.898346
  mu2: 0.339825
  k1x: 0.128333
  k2x: 0.0695384
sweep:
  omega: [1.75]
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 300
  record_periods: 32
analysis:
  floquet: false
basins:
  at: {omega: 1.75}
  plane: [th, vth]
  resolution: [200, 200]
  range: {th: [-4.0, 8.0], vth: [-3.0, 3.0]}
record: [x_n]
