# Section 5.3 / Figure 5.2: a GS2 controller per redesigned beam (Table 5.2 mass and I_z pairs),
# 0.5 m move along the beam's own time-optimal profile (Table 5.1), head moving 0.2 -> 0.6 m with
# v_max 3 m/s, a_max 30 m/s^2, t_r 0.01 s. The sweep re-designs and re-simulates each beam.
name: beam_study
description: Beam design study (Section 5.3, Figure 5.2), simulated.
designs:
  - id: GS2
    type: GS2
    weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}
scenarios:
  - controllers: [GS2]
    profiles: [{optimal_distance: 0.5, t_r: 0.01, F_max: 890}]
    heads: [moving]
    head_profile: {distance: 0.4, v_max: 3.0, a_max: 30, t_r: 0.01}
    horizon: 1.5
    table: "5.3"
sweeps:
  - name: beam_mass
    parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct]
    values: [[100, 100.0], [75, 100.0], [60, 92.8], [50, 64.5], [40, 52.3], [30, 35.6], [20, 15.8]]
    outputs: [gamma, settling]
    designs: [GS2]
    scenario_tables: ["5.3"]
tables: ["5.3"]
figures: ["5.2"]
