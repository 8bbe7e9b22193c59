# The sampling study (docs/sampling.md): the thesis's remark "the trapezoidal approximation yielded the
# same performance as ZOH at T = 1e-4 s, and better performance at lower sampling rates" (Section 4.2.3),
# measured. Every controller is rediscretized from its stored continuous matrices at each T (GS: each of
# the 82 controllers (4.23)); the inner loop (3.5) is discretized at T by the same method and the head
# velocity filter (3.12) runs at T. 0.5 m smooth move, head moving 0.2 -> 0.6 m, per T x method x
# computation delay x actuator model (compensated: the digital inner loop on the belt drive; ideal: the
# compensated actuator (3.6), i.e. an inner loop fast enough to be ideal). The LTI designs are also
# synthesized in discrete time at the larger T (discrete bounded-real LMI) and compared.
name: sampling
description: >-
  Sampling time, discretization method and computation delay (Sections 3.5, 4.1.2, 4.2.3): settling of
  the 0.5 m smooth move with moving head for T = 0.1 ... 2 ms, ZOH / Tustin / prewarped Tustin, delay 0 or
  1 sample; discrete-time synthesis of the LTI designs beside their discretized continuous designs.
include: [lti.yaml, gs1.yaml, gs2.yaml, gs3.yaml]
sampling:
  controllers: [LTI, LTI-1.67, GS1, GS2, GS3]
  T: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3]
  methods: [zoh, tustin, tustin_prewarp]
  delay_samples: [0, 1]
  actuators: [compensated, ideal]
  prewarp_x_H: 0.4
  profile: {distance_mm: 500, type: smooth}
  head: moving
  horizon: 1.5
  discrete_design: {designs: [LTI, LTI-1.67], T: [5.0e-4, 1.0e-3, 2.0e-3]}
tables: ["gamma", "sampling_summary", "sampling_limit", "sampling_designs", "sampling"]
figures: ["sampling"]
