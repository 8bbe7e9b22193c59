# Everything the thesis reports: foundation tables, the four designs, Tables 4.1-4.4, the beam study.
name: thesis
description: Reproduction of the whole thesis (Chapters 2-5), computed.
include: [lti.yaml, gs1.yaml, gs2.yaml, gs3.yaml]
scenarios:
  - controllers: [LTI, LTI-1.67, GS1, GS2, GS3]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.2", "0.4", "0.6", moving]
    table: "4.1"
  - controllers: [LTI, LTI-1.67, GS1, GS2, GS3]
    profiles: [{distance_mm: 500, type: bang-bang}]
    heads: ["0.2", "0.4", "0.6", moving]
    table: "4.2"
  - controllers: [LTI, LTI-1.67, GS2]
    profiles: [{distance_mm: 10, type: smooth}, {distance_mm: 25, type: smooth}, {distance_mm: 50, type: smooth},
               {distance_mm: 100, type: smooth}, {distance_mm: 250, type: smooth}, {distance_mm: 500, type: smooth}]
    heads: [moving]
    table: "4.3"
  - controllers: [LTI, LTI-1.67, GS2]
    profiles: [{distance_mm: 10, type: bang-bang}, {distance_mm: 25, type: bang-bang},
               {distance_mm: 50, type: bang-bang}, {distance_mm: 100, type: bang-bang},
               {distance_mm: 250, type: bang-bang}, {distance_mm: 500, type: bang-bang}]
    heads: [moving]
    table: "4.4"
tables: ["2.2", "eig", "3.1", "5.1", "5.2", "A.1", "gamma", "4.1", "4.2", "4.3", "4.4", "head"]
figures: ["4.19", "4.20", "sensitivity", "responses"]
