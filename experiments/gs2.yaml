# GS design 2 (Section 4.2.3): no integrator filter, first-order S_d (4.31), y = [r, e_J].
# The thesis's structure: no z2 (W_z2 omitted). The 10 kHz loop is kept stable by the pole region
# |s| < 3e3 rad/s on the frozen closed loops at the design points (the default of GS designs) and
# the search accepts only gammas whose interpolated 10 kHz controller is stable (docs/gs_design.md).
name: gs2
description: Gain-scheduled design 2 (Section 4.2.3) and the 0.5 m smooth move with moving head.
designs:
  - id: GS2
    type: GS2
    weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    rate_bounds: [-3.5, 3.5]
    controller_grid: {start: 0.2, stop: 0.6, q: 41}
scenarios:
  - controllers: [GS2]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: [moving]
    table: "4.1"
# each scenario also as a 16-member ensemble over the model's uncertainty (docs/uncertainty.md): the 4.1 cells
# show median [p10-p90] and the settled share beside the nominal run, and `gantry check` judges a controller
# designed on another machine by them (results/baseline/gs2.json)
simulation:
  ensemble: {members: 16, seed: 0}
tables: ["gamma", "4.1"]
figures: ["sensitivity", "responses"]
