# The tuned designs: the weights chosen by `gantry tune` (docs/tuning.md) against closed-loop simulations,
# as the thesis chose its own against the prototype (Section 4.1.2, after (4.11)). Each entry is the
# snippet its study wrote (results/<study>/tune/tuned.yaml): the study file, sampler, seed and budget are
# in the comment above it, so that it reruns. Every other setting is the base design's of the study.
# thesis.yaml shows these rows beside the thesis-weight rows; this file alone runs the tuned designs.
# The designs are in tuned_fast.yaml (which CI regresses); this file adds the scenarios of Tables 4.1-4.4.
name: tuned
description: The tuned designs (gantry tune) on Tables 4.1-4.4, and the Section 4.3 conclusions for them.
include: [tuned_fast.yaml]
scenarios:
  - controllers: [LTI-tuned, GS1-tuned, GS2-tuned, GS3-tuned]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.1"
  - controllers: [LTI-tuned, GS1-tuned, GS2-tuned, GS3-tuned]
    profiles: [{distance_mm: 500, type: bang-bang}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.2"
  - controllers: [LTI-tuned, LTI-small-tuned, GS2-tuned]
    profiles: [{distance_mm: 10, type: smooth}, {distance_mm: 25, type: smooth}, {distance_mm: 50, type: smooth},
               {distance_mm: 100, type: smooth}, {distance_mm: 250, type: smooth}, {distance_mm: 500, type: smooth}]
    heads: [moving]
    horizon: 1.5
    table: "4.3"
  - controllers: [LTI-tuned, LTI-small-tuned, GS2-tuned]
    profiles: [{distance_mm: 10, type: bang-bang}, {distance_mm: 25, type: bang-bang},
               {distance_mm: 50, type: bang-bang}, {distance_mm: 100, type: bang-bang},
               {distance_mm: 250, type: bang-bang}, {distance_mm: 500, type: bang-bang}]
    heads: [moving]
    horizon: 1.5
    table: "4.4"
tables: ["gamma", "tuned_weights", "4.1", "4.2", "4.3", "4.4", "section_4_3", "gs_vs_lti"]
