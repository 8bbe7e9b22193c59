# GS design 2 with a 10x larger force-disturbance weight W_d1 = 2e4 (thesis: 2000), a variant that is
# not in the thesis: it shows what costs the thesis-weight GS rows their settling time (report notes,
# docs/gs_design.md "Settling"): the low-frequency stiffness |K(jw)| >~ 8e5/(gamma w) N/m that
# W_d1 = 2000 asks for is too small to break the joint free of static friction quickly.
name: gs2_stiff
description: GS2 with W_d1 = 2e4 (variant, not the thesis's weights) and the 0.5 m smooth move, moving head.
designs:
  - id: GS2-Wd1-2e4
    type: GS2
    weights: {omega: 400, W_d1: 2.0e4, W_d2: 0.5, W_z3: 5}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    rate_bounds: [-3.5, 3.5]
    controller_grid: {start: 0.2, stop: 0.6, q: 41}
scenarios:
  - controllers: [GS2-Wd1-2e4]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.4", moving]
    horizon: 1.5
    table: "4.1"
tables: ["gamma", "4.1"]
