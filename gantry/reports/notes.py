"""Explanations printed under the simulated settling-time tables in report.md.

The thesis's Tables 4.1-4.4 are measurements on the prototype robot; gantry's
values come from simulation of the thesis's own model (Chapter 2, Section
3.3). The notes say which modelled and unmodelled effects explain the
differences; the evidence is in docs/simulation.md and docs/lti_design.md.
"""

_COMMON = (
    "**How to read this table.** `joint_ms`/`tip_ms`: +-10 um settling times from the start of the motion, "
    "simulated (12th-order LPV beam following the actual head position, belt drive with the discrete inner "
    "loop (3.5), friction (2.16) split half/half between joint and tip, 1 um encoders, 10 kHz controller); "
    "`_thesis`: the prototype measurement. `tip_ms` follows the thesis's method: its tables are read from "
    "plots in which the steady tip-joint offset (about 20 um, Section 4.1.3) was removed; gantry removes the "
    "mean tip-joint offset of the last 50 ms (`tip_offset_um`) and reports the uncorrected tip as `tip_raw_ms`. "
    "`head_y_ms` likewise with the steady head-joint offset removed (the runs' logs and the response figures "
    "use the same definition and draw both curves). *not settled*: the signal had not entered the +-10 um band "
    "for good by the end of the horizon.\n\n"
    "**Why simulation and experiment differ.** (i) *Friction.* The runner simulates friction (2.16) with "
    "stiction (`simulation.friction_model: stiction`, saturation slope 1e8 s/m instead of the thesis's "
    "1e4 s/m, docs/simulation.md): a beam end at rest sticks, as on the prototype. With the thesis's slope "
    "a stopped beam creeps at about 80 um/s under a 40 N holding force and many loops never stay inside "
    "+-10 um. Under stiction the tip often stops with the beam slightly bent (10-20 um), the offset the "
    "thesis removes (Section 4.1.3); hence `tip_ms` is the offset-removed time. (ii) *Drive limit.* The "
    "0.5 m smooth profile needs 984 N by (3.15) plus the motor inertia, more than the ~900 N the drive "
    "delivers, so the simulated drive saturates for about 40 ms of each 0.5 m move; the prototype's real "
    "limit and motor dynamics are unknown. (iii) *Unmodeled prototype effects*: time-varying belt tension, "
    "motor and current-loop dynamics, joint clearance and friction beyond (2.16) are not in the model, and "
    "the x-axis controller is gantry's own (the thesis's is unpublished). (iv) *The controllers are "
    "reconstructions*: Figures 4.1/4.7/4.8 are lost. `LTI` is the literal reading of Figure 4.1 (robustly "
    "stable with the 12th-order beam); `LTI-1.67` is the reading whose gamma reproduces the thesis's 1.67 "
    "(q_flex penalized as c_14 q_1), which destabilizes the second bending mode of the 12th-order beam "
    "unless friction damps it (docs/lti_design.md)."
)
#: The paragraph on the GS designs: part of the settling tables' notes only where a GS design is in the table.
GS_NOTE = (
    " (v) *What costs the GS controllers time.* GS1 and GS2 are solved as the thesis did (no z2), with the "
    "pole region |s| < 3e3 rad/s that keeps the 10 kHz loop stable and the controller gain bounded, and a "
    "certified gamma below the thesis's (gamma table; docs/gs_design.md); GS3 keeps z2 = 1e-5 u_K and one noise "
    "per sensor (documented deviation). They track the 0.5 m move with peak errors of about 3 cm (thesis "
    "~2 cm) and then stick: the joint only moves again when the controller force exceeds the static "
    "friction, and the GS controllers' low-frequency stiffness is small, because with the thesis's "
    "W_d1 = 2000 the force-disturbance channel d1 -> z1 only asks for |K(jw)| >~ 8e5 / (gamma w) N/m "
    "(against W_d1 = 9e4 in the LTI design): GS2 stops 26 um from the destination (`final_error_um`, "
    "the mean joint error of the last 50 ms), outside the +-10 um band. Choosing weights that settle "
    "like the thesis's experiments is the tuning loop's job (the previous engine's GS2 with W_d1 = 2e4 "
    "settled this case in 457 ms). GS3's error mix 0.75 e_J + 0.25 e_T (4.34) can come to rest with e_J "
    "and e_T of opposite sign and |e_J| > 10 um, as the thesis warns; such cells are reported as not settled."
)
_COMMON += GS_NOTE

TABLE_NOTES: dict[str, str] = {
    "4.1": _COMMON,
    "4.2": _COMMON + (
        "\n\nBang-bang profiles (t_r = 1e-7 s) excite the bending modes much more; in the simulation the "
        "excitation is limited by the drive limit and the inner loop's 2000 rad/s bandwidth."),
    "4.3": _COMMON + (
        "\n\nShort moves: the head moves the same distance as the beam from x_H = 0.2 m with the Section 3.6 "
        "head profile parameters (the thesis does not give them for the short moves). For the smallest moves "
        "the +-10 um corridor is reached while friction dominates, so the friction model (stiction against the "
        "thesis's creeping saturation) matters most there."),
    "4.4": _COMMON + (
        "\n\nThe thesis reports very jerky, noisy joint motion for short bang-bang moves on the prototype "
        "(Section 4.3), an effect the simulation (no noise, ideal encoders apart from quantization) does not "
        "reproduce."),
}
