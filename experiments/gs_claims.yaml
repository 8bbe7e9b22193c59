# The thesis's statements on its GS synthesis (Section 4.2), each checked with a variant of GS2 (GS3 for the
# noise reading) that differs in one choice only; the table "gs_claims" of report.md compares them
# (docs/gs_design.md, "Thesis claims"). All variants: thesis weights, grid (4.30), pole region, certified bisection.
# The variants that are not simulated are optional: if one has no certified gamma, the table says so.
name: gs_claims
description: The thesis's statements on the GS synthesis (Section 4.2), each checked with a design variant.
include: [gs2.yaml, gs3.yaml]
designs:
  - {id: GS2-Yconst, type: GS2, optional: true, weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}, parameter_dependence: Y_const}
  - {id: GS2-Xconst, type: GS2, optional: true, weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}, parameter_dependence: X_const}
  - {id: GS2-affine, type: GS2, optional: true, weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}, synthesis: {basis: affine}}
  - {id: GS2-z2, type: GS2, weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5, W_z2: 1.0e-5}}
  - {id: GS2-Dfree, type: GS2, weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}, synthesis: {dhat_free: true}}
  - {id: GS2-q1k, type: GS2, optional: true, weights: {omega: 400, W_d1: 2000, W_d2: 0.5, W_z3: 5}, reading: q1_k_normalized}
scenarios:
  - controllers: [GS2, GS2-z2, GS2-Dfree]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: [moving]
    horizon: 1.5
    table: "4.1"
tables: ["gamma", "gs_claims"]
