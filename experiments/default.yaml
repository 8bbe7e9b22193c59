# The default experiment (`gantry run` with no argument): the foundation tables,
# the thesis's LTI H-inf design, and its flagship scenario, the 0.5 m smooth
# beam move with the head moving 0.2 -> 0.6 m, each run also as a 16-member ensemble. Runs in about
# 13 s (6 s with cached designs; the first run in a fresh environment adds ~13 s of numba compilation).
name: default
description: >-
  Foundation tables (Chapters 2, 3, 5, Appendix A), the LTI H-inf design (Section 4.1.2) and the
  0.5 m smooth move with moving head (Table 4.1, last column), computed.
include: [lti.yaml]
scenarios:
  - controllers: [LTI, LTI-1.67]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: [moving]
    horizon: 0.8
    table: "4.1"
# each scenario also as a 16-member ensemble over the model's uncertainty (docs/uncertainty.md): the 4.1 cells
# show median [p10-p90] and the settled share beside the nominal run, and `gantry check` judges a controller
# designed on another machine by them (results/baseline/default.json)
simulation:
  ensemble: {members: 16, seed: 0}
tables: ["2.2", "eig", "3.1", "5.1", "5.2", "A.1", "gamma", "4.1", "head"]
figures: ["sensitivity", "responses", "ensembles"]
