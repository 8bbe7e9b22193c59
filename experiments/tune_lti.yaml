# The weight-tuning loop (docs/tuning.md) for the LTI design, for comparison with the tuned GS designs:
# W_d1, the corner of S_d (omega) and W_z3 against the same objective as tune_gs2.yaml (the 0.5 m smooth
# and bang-bang moves at head 0.2 / 0.4 / 0.6 m and with the moving head, worst joint or tip settling time).
name: tune_lti
description: Tuning study of the LTI weights against closed-loop settling times (gantry tune).
designs:
  - id: LTI
    type: LTI
    weights: {omega: 400, zeta: 0.9, c_I: 1000, W_d1: 9.0e4, W_d2: 0.1, W_z2: 1.0e-10, W_z3: 6}
    x_H: 0.5
    discretization: {T: 1.0e-4, method: zoh}
    reading: literal
tune:
  design: LTI
  id: LTI-tuned
  parameters:
    - {path: weights.W_d1, low: 9.0e3, high: 9.0e5, log: true}
    - {path: weights.omega, low: 100.0, high: 1600.0, log: true}
    - {path: weights.W_z3, low: 1.0, high: 25.0, log: true}
  start:   # the thesis's weights first
    - {weights.W_d1: 90000.0, weights.omega: 400.0, weights.W_z3: 6.0}
  trials: 30
  startup_trials: 8
  seed: 1
