# The weight-tuning loop (docs/tuning.md) for GS design 3: W_d1, omega, W_z3 and the tip's share in W_z1 (4.34)
# against the objective of
# tune_gs2.yaml. GS3's structure as experiments/gs3.yaml (z2 = 1e-5 u_K, one noise per sensor).
name: tune_gs3
description: Tuning study of the GS3 weights against closed-loop settling times (gantry tune).
designs:
  - id: GS3
    type: GS3
    weights: {omega: 450, W_d1: 2000, W_d2: 0.1, W_z3: 4, W_z1_mix: [0.75, 0.25], W_z2: 1.0e-5}
    d2: per_sensor
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    rate_bounds: [-3.5, 3.5]
    controller_grid: {start: 0.2, stop: 0.6, q: 41}
tune:
  design: GS3
  id: GS3-tuned
  parameters:
    - {path: weights.W_d1, low: 2.0e3, high: 2.0e5, log: true}
    - {path: weights.omega, low: 200.0, high: 1200.0, log: true}
    - {path: weights.W_z3, low: 2.0, high: 15.0, log: true}
    # the tip's share in the performance error e_mix = 0.75 e_J + W_z1_mix.1 e_T (4.34), thesis 0.25: the loop
    # drives e_mix to zero, so a static beam deflection d (friction at the tip) leaves the joint
    # W_z1_mix.1 / 0.75 d off the target (the joint of the first 12-trial study stopped 6-13 um off)
    - {path: weights.W_z1_mix.1, low: 0.02, high: 0.5, log: true}
  # first the best trial of the first study (W_z1_mix.1 = 0.25, the thesis's) and the same with a smaller tip
  # share; the thesis's W_d1 = 2000 leaves the joint stuck (Tables 4.1/4.2)
  start:
    - {weights.W_d1: 171000.0, weights.omega: 289.0, weights.W_z3: 9.2, weights.W_z1_mix.1: 0.25}
    - {weights.W_d1: 171000.0, weights.omega: 289.0, weights.W_z3: 9.2, weights.W_z1_mix.1: 0.08}
  trials: 16
  startup_trials: 5
  seed: 1
