# GS design 3 (Section 4.2.3): joint and tip errors fed back, W_z1 = S_d^-1 [0.75, 0.25] (4.34).
# Deviation (docs/gs_design.md): z2 = 1e-5 u_K and one noise per sensor. With the thesis's structure (no z2,
# one d2 on both sensors) no gamma up to 8.8 gives a 10 kHz loop that is stable with the 12th-order beam.
# Pole region |s| < 3e3 rad/s and the 10 kHz acceptance test as GS1/GS2.
name: gs3
description: Gain-scheduled design 3 (Section 4.2.3) and the 0.5 m smooth move with moving head.
designs:
  - id: GS3
    type: GS3
    weights: {omega: 450, W_d1: 2000, W_d2: 0.1, W_z3: 4, W_z1_mix: [0.75, 0.25], W_z2: 1.0e-5}
    d2: per_sensor
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    rate_bounds: [-3.5, 3.5]
    controller_grid: {start: 0.2, stop: 0.6, q: 41}
scenarios:
  - controllers: [GS3]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: [moving]
    table: "4.1"
# each scenario also as a 16-member ensemble over the model's uncertainty (docs/uncertainty.md): the 4.1 cells
# show median [p10-p90] and the settled share beside the nominal run, and `gantry check` judges a controller
# designed on another machine by them (results/baseline/gs3.json)
simulation:
  ensemble: {members: 16, seed: 0}
tables: ["gamma", "4.1"]
figures: ["sensitivity", "responses"]
