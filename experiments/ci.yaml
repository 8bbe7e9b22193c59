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
check: {settling_tol_ms: 1.0, gamma_rtol: 0.01}
tables: ["gamma", "4.3"]
