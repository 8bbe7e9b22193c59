# The thesis's LTI H-infinity design (Section 4.1.2) and its flagship scenario:
# 0.5 m smooth beam move with the head moving 0.2 -> 0.6 m (Table 4.1, last column).
name: lti
description: LTI H-inf design (Section 4.1.2) and the 0.5 m smooth move with moving head.
designs:
  - id: LTI
    type: LTI
    weights: {omega: 400, zeta: 0.9, c_I: 1000, W_d1: 9.0e4, W_d2: 0.1, W_z2: 1.0e-10, W_z3: 6}
    x_H: 0.5
    discretization: {T: 1.0e-4, method: zoh}
    reading: literal
  # The reading of the lost Figure 4.1 whose gamma reproduces the thesis's 1.67: q_flex penalized
  # in the un-normalized form c_{1,4} q_1 of (2.8). It is not robustly stable against the second
  # bending mode of the 12th-order beam (docs/lti_design.md); shown beside the literal reading.
  - id: LTI-1.67
    type: LTI
    weights: {omega: 400, zeta: 0.9, c_I: 1000, W_d1: 9.0e4, W_d2: 0.1, W_z2: 1.0e-10, W_z3: 6}
    x_H: 0.5
    discretization: {T: 1.0e-4, method: zoh}
    reading: q1_k_normalized
scenarios:
  - controllers: [LTI, LTI-1.67]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: [moving]
    horizon: 0.8
    table: "4.1"
# each scenario also as a 16-member ensemble over the model's uncertainty (docs/uncertainty.md): the 4.1 cells
# show median [p10-p90] and the settled share beside the nominal run, and `gantry check` judges a controller
# designed on another machine by them (results/baseline/lti.json)
simulation:
  ensemble: {members: 16, seed: 0}
tables: ["gamma", "4.1", "head"]
figures: ["sensitivity", "responses", "ensembles"]
