# seed_baseline: the bifurcation sweep of the article "Nonlinear Dynamic Analysis
# of Bevel Gear Transmission Systems": an up-sweep of the dimensionless mesh
# frequency omega from 0.1 to 2.5, mesh damping xi_p = 0.08, backlash b = 1 and
# bearing clearance b_j = 1, the output x_n. The unpublished data (masses,
# bearings, pinion radius, bearing damping, stiffness variation eps) are the
# calibrated ones below; everything else is the default of docs/model.md.
# Shows the article's sequence in order and in kind: impact-free P1 up to the
# grazing at 0.5211 (no_impact -> single_sided; article 0.5089), a jump at
# 0.6473 with the motion staying P1 (article 0.5673), P1 -> P2 at 0.8758
# (0.8736), P2 -> P4 -> P8 into chaos at 1.2994 (1.3), inverse doublings back
# to P1 at 1.7214 (1.7195) and only P1 above. README, "The article's baseline
# sweep", and docs/calibration.md have the details.
# `bevel-taichi validate studies/seed_baseline.yaml` prints its size and an estimate of its run time.
name: seed_baseline
description: The article's omega sweep at xi_p = 0.08 (b = b_j = 1), with calibrated unpublished parameters.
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
  max_extra_periods: 640   # the flips' slow transients: decided rather than left unresolved
  refine_points: 3         # fixed, so that the points tried do not change with the number of brackets found
record: [x_n]
calibrate:
  # Parameters the article does not publish (docs/calibration.md), as physical
  # data: the gear masses m1, m2, the bearing stiffnesses K_b1, K_b2 and the
  # pinion radius r1 (it sets the static mesh load f_g and the equivalent
  # mass) and the bearing damping ratio zeta_b; the model's k_ij,
  # xi_ij = zeta_b sqrt(k_ij), mu_i and f_g are derived from them together.
  # eps, the stiffness variation, is free too.
  free:
    m1: [12.0, 24.0]
    m2: [16.0, 32.0]
    K_b1: [1.1e+9, 2.3e+9]
    K_b2: [1.4e+9, 2.9e+9]
    r1: [0.021, 0.028]
    zeta_b: [0.05, 0.09]
    eps: [0.22, 0.4]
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
  screen: {levels: 3, omega_num: 97, transient_periods: 150, record_periods: 32, steps_per_period: 64}
  maxiter: 24
  popsize: 3
  seed: 1
