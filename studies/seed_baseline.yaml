# seed_baseline: the bifurcation sweep of the article "Nonlinear Dynamic Analysis
# of Bevel Gear Transmission Systems":
# dimensionless mesh frequency omega from 0.1 to 2.5, mesh damping xi_p = 0.08,
# backlash b = 1 and bearing clearance b_j = 1, the output x_n. Every other
# parameter is the default of docs/model.md except the calibrated ones below.
# Shows: impacts from omega = 0.11 with a P2 window at 0.36-0.40 (entered by an
# attractor switch), impact-free P1 between the grazings at 0.543 and 0.641,
# P2 from 0.885 (the article's doubling is at 0.8736; the points before it are
# unresolved), no resolved chaos in 1.27-1.52 (the exponent is zero within its
# error there; the article reports chaos from about 1.3) and P2 -> P1 at 1.677
# (article: 1.7195). README, "The article's baseline sweep", has the details.
# `bevel-taichi validate studies/seed_baseline.yaml` prints its size and an estimate of its run time.
# The calibration below was searched with 200 + 32 periods; its cost is in
# docs/calibration.md.
name: seed_baseline
description: The article's omega sweep at xi_p = 0.08 (b = b_j = 1), with calibrated unpublished parameters.
model:
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
  # calibrated (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
  f_g: 0.0271528
  mu1: 0.898346
  mu2: 0.339825
  k1x: 0.128333
  k2x: 0.0695384
sweep:
  omega: {start: 0.1, stop: 2.5, num: 481}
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
calibrate:
  # Parameters the article does not publish (docs/calibration.md): the static
  # mesh load f_g (it depends on the assumed pinion radius), the mass ratios
  # mu1, mu2 (masses unpublished) and the tangential bearing stiffnesses
  # k1x, k2x (the mesh normal is mostly tangential: a1 = 0.94).
  free:
    f_g: [0.02, 0.15]
    mu1: [0.2, 1.0]
    mu2: [0.05, 0.5]
    k1x: [0.05, 0.5]
    k2x: [0.02, 0.3]
  targets:   # the article's bifurcation points at xi_p = 0.08
    - {kind: grazing, omega: 0.5089}
    - {kind: jump, omega: 0.5673}
    - {kind: period_doubling, omega: 0.8736}
    - {kind: chaos_onset, omega: 1.3}
    - {kind: inverse_period_doubling, omega: 1.7195}
  maxiter: 12
  popsize: 6
  seed: 1
