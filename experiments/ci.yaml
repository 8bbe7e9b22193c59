# CI regression subset (`gantry check experiments/ci.yaml`, run by .ci/run): designs are redone
# from scratch and the settling times / gammas compared with results/baseline/ci.json
# (settling times to 1 ms, gammas to 1 %, final joint errors to 1 um). With every tuned design
# (tuned_fast.yaml): the result of the tuning studies is regressed too.
name: ci
description: Regression subset for CI.
include: [lti.yaml, gs2.yaml, tuned_fast.yaml]
scenarios:
  - controllers: [LTI, LTI-1.67]
    profiles: [{distance_mm: 500, type: smooth}, {distance_mm: 10, type: smooth}]
    heads: [moving]
    horizon: 0.8
    table: "4.3"
  - controllers: [GS2, LTI-tuned, GS2-tuned, GS3-tuned, GS1-tuned]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: [moving]
    horizon: 1.5
    table: "4.3"
# Every run also as a 16-member ensemble (docs/uncertainty.md): with a controller designed elsewhere (its
# content hash differs from the baseline's) a run's nominal settling times are judged by the ensemble's
# median and settled share, to tolerances from the baseline's spread; with the baseline's own controllers
# the nominal runs are compared to 1 ms as before.
simulation:
  ensemble: {members: 16, seed: 0}
check: {settling_tol_ms: 1.0, gamma_rtol: 0.01}
tables: ["gamma", "4.3"]
