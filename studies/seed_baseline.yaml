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
sweep:
  omega: {start: 0.1, stop: 2.5, num: 481}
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
calibrate:
  # Parameters the article does not publish (docs/calibration.md), as physical
  # data: the gear masses m1, m2, the bearing stiffnesses K_b1, K_b2 and the
  # pinion radius r1 (it sets the static mesh load f_g and the equivalent
  # mass); the model's k_ij, xi_ij = zeta_b sqrt(k_ij), mu_i and f_g are
  # derived from them together. eps, the stiffness variation, is free too.
  free:
    m1: [1.0, 12.0]
    m2: [2.0, 30.0]
    K_b1: [5.0e+7, 1.0e+9]
    K_b2: [5.0e+7, 2.0e+9]
    r1: [0.02, 0.05]
    eps: [0.05, 1.0]
  targets:
    # the article's sequence at xi_p = 0.08, in order and in kind
    - sequence:
        - {kind: grazing, omega: 0.5089, from: no_impact, to: single_sided}
        - {kind: [jump, fold], omega: 0.5673}
        - {kind: period_doubling, omega: 0.8736, from: P1, to: P2}
        - {kind: chaos_onset, omega: 1.3}
        - {kind: inverse_period_doubling, omega: 1.7195, to: P1, last: true}
    # impact-free P1 below the grazing, periodic after the jump, no chaos
    # below the doubling, only P1 above the last inverse doubling
    - {kind: motion, motion: P1, omega_lo: 0.1, omega_hi: 0.5, weight: 0.2}
    - {kind: impact, impact: no_impact, omega_lo: 0.1, omega_hi: 0.5, weight: 0.2}
    - {kind: motion, motion: P1, omega_lo: 0.58, omega_hi: 0.86, weight: 0.2}
    - {kind: no_chaos, omega_lo: 0.1, omega_hi: 0.87, weight: 0.2}
    - {kind: motion, motion: P1, omega_lo: 1.73, omega_hi: 2.5, weight: 0.2}
  screen: {levels: 4, omega_num: 97, transient_periods: 150, record_periods: 32, steps_per_period: 64}
  search: {omega_num: 241, transient_periods: 200, record_periods: 32, steps_per_period: 64}
  maxiter: 12
  popsize: 5
  seed: 1
