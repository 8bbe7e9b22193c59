# Everything the thesis reports: foundation tables, the four designs, Tables 4.1-4.4, the beam study,
# and the sampling study of its discretization remarks (sampling.yaml, docs/sampling.md). Beside the
# thesis-weight designs, the designs tuned by `gantry tune` (tuned.yaml, docs/tuning.md), and the thesis's
# Section 4.3 conclusions checked on both (tables section_4_3, gs_vs_lti).
name: thesis
description: Reproduction of the whole thesis (Chapters 2-5), computed.
include: [lti.yaml, gs1.yaml, gs2.yaml, gs3.yaml, sampling.yaml, tuned.yaml, beam_tuned.yaml]
scenarios:
  - controllers: [LTI, LTI-1.67, GS1, GS2, GS3, LTI-tuned, GS1-tuned, GS2-tuned, GS3-tuned]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.1"
  - controllers: [LTI, LTI-1.67, GS1, GS2, GS3, LTI-tuned, GS1-tuned, GS2-tuned, GS3-tuned]
    profiles: [{distance_mm: 500, type: bang-bang}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.2"
  - controllers: [LTI, LTI-1.67, GS2, LTI-tuned, LTI-small-tuned, GS2-tuned]
    profiles: [{distance_mm: 10, type: smooth}, {distance_mm: 25, type: smooth}, {distance_mm: 50, type: smooth},
               {distance_mm: 100, type: smooth}, {distance_mm: 250, type: smooth}, {distance_mm: 500, type: smooth}]
    heads: [moving]
    horizon: 1.5
    table: "4.3"
  - controllers: [LTI, LTI-1.67, GS2, LTI-tuned, LTI-small-tuned, GS2-tuned]
    profiles: [{distance_mm: 10, type: bang-bang}, {distance_mm: 25, type: bang-bang},
               {distance_mm: 50, type: bang-bang}, {distance_mm: 100, type: bang-bang},
               {distance_mm: 250, type: bang-bang}, {distance_mm: 500, type: bang-bang}]
    heads: [moving]
    horizon: 1.5
    table: "4.4"
  # Section 5.3 beam study: the moving-head 0.5 m move on each beam's time-optimal profile (Table 5.1)
  - controllers: [GS2, GS2-beam-tuned]
    profiles: [{optimal_distance: 0.5, t_r: 0.01, F_max: 890}]
    heads: [moving]
    head_profile: {distance: 0.4, v_max: 3.0, a_max: 30, t_r: 0.01}
    horizon: 1.5
    table: "5.3"
sweeps:
  # one GS2 design and simulation per redesigned beam of Table 5.2 (10 % violates the yield limit)
  - name: beam_mass
    parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct]
    values: [[100, 100.0], [75, 100.0], [60, 92.8], [50, 64.5], [40, 52.3], [30, 35.6], [20, 15.8]]
    outputs: [gamma, settling]
    designs: [GS2]
    scenario_tables: ["5.3"]
  # the same beams with each beam's tuned GS2 weights (beam_tuned.yaml, the thesis's method; the values must
  # stay those of beam_tuned.yaml's sweep, tests/test_beam_table.py)
  - name: beam_mass_tuned
    parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct, designs.0.weights.W_d1, designs.0.weights.omega,
                designs.0.weights.W_z3, designs.0.weights.W_z2]
    values:
      - [100, 100.0, 107000.0, 806.0, 13.4, 1e-06]
      - [75, 100.0, 107000.0, 806.0, 13.4, 1e-06]
      - [60, 92.8, 107000.0, 806.0, 13.4, 1e-06]
      - [50, 64.5, 107000.0, 806.0, 13.4, 1e-06]
      - [40, 52.3, 107000.0, 806.0, 13.4, 1e-06]
      - [30, 35.6, 169000.0, 1030.0, 9.9, 7.35e-05]
      - [20, 15.8, 128000.0, 737.0, 2.57, 0.0003]
    outputs: [gamma, settling]
    designs: [GS2-beam-tuned]
    scenario_tables: ["5.3"]
# every scenario also as a 32-member ensemble over the model's uncertainty (docs/uncertainty.md): the
# tables show median [p10-p90], the settled share and where the thesis's measurement lies (Table 5.3: the
# distribution of each beam's worst of joint, tip and head y; Figure 5.2 has no thesis values)
simulation:
  ensemble: {members: 32, seed: 0}
tables: ["2.2", "eig", "3.1", "5.1", "5.2", "A.1", "gamma", "tuned_weights", "4.1", "4.2", "4.3", "4.4",
         "section_4_3", "gs_vs_lti", "head", "5.3", "ensemble_sensitivity",
         "sampling_summary", "sampling_limit", "sampling_designs", "sampling"]
figures: ["4.19", "4.20", "5.2", "sensitivity", "responses", "sampling", "ensembles", "tornado"]
