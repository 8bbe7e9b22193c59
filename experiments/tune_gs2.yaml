# The thesis's weight-tuning loop for GS design 2 (Section 4.1.2 after (4.11); docs/tuning.md): W_d1, the
# corner of S_d (omega, (4.31)) and W_z3 are chosen by an Optuna TPE study against the 0.5 m smooth and
# bang-bang moves at head 0.2 / 0.4 / 0.6 m and with the moving head (worst joint or tip settling time).
# Each trial is a full GS2 design with every check of `gantry design` (the default back-off search, about
# 15 s); the tuned design (experiments/tuned.yaml) keeps the same synthesis settings, so it is exactly the
# best trial's design.
name: tune_gs2
description: Tuning study of the GS2 weights against closed-loop settling times (gantry tune).
designs:
  - id: GS2
    type: GS2
    weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    rate_bounds: [-3.5, 3.5]
    controller_grid: {start: 0.2, stop: 0.6, q: 41}
tune:
  design: GS2
  id: GS2-tuned
  parameters:
    - {path: weights.W_d1, low: 2.0e3, high: 2.0e5, log: true}
    - {path: weights.omega, low: 200.0, high: 1200.0, log: true}
    - {path: weights.W_z3, low: 2.0, high: 15.0, log: true}
  # first the thesis's weights, then the lead of docs/gs_design.md "Settling" (W_d1 = 2e4)
  start:
    - {weights.W_d1: 2000.0, weights.omega: 400.0, weights.W_z3: 5.0}
    - {weights.W_d1: 20000.0, weights.omega: 400.0, weights.W_z3: 5.0}
  trials: 20
  startup_trials: 6
  seed: 1
