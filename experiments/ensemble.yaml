# Settling times as distributions (issue 27, docs/uncertainty.md): the 0.5 m moves of Tables 4.1 and 4.2
# for the LTI and GS2 designs with the thesis's weights and tuned, each run on a 32-member ensemble over the
# model's uncertainty (friction, friction split, damping, belt stiffness, head mass) and the numerical
# nuisance (encoder phase, motion start within a sample). Member 0 is the nominal run of the other experiments.
name: ensemble
description: Tables 4.1 and 4.2 as distributions over the model's uncertainty (32 members per cell).
include: [lti.yaml, gs2.yaml, tuned_fast.yaml]
scenarios:
  - controllers: [LTI, GS2, LTI-tuned, GS2-tuned]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.1"
  - controllers: [LTI, GS2, LTI-tuned, GS2-tuned]
    profiles: [{distance_mm: 500, type: bang-bang}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.2"
simulation:
  mcap: false
  ensemble: {members: 32, seed: 0}
tables: ["gamma", "4.1", "4.2", "ensemble_sensitivity"]
figures: ["ensembles", "tornado"]
