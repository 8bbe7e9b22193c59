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
    "A dash means the signal had not settled by the end of the horizon.\n\n"
    "**Why simulation and experiment differ.** (i) *Friction held tip.* With the thesis's friction model "
    "(sgn replaced by a saturation of slope 1e4 s/m) a beam end that has stopped behaves like a damper of "
    "F_c * 1e4 N s/m instead of sticking: the tip, bent by up to F_c,tip / k_tip ~ 50 um while the joint "
    "decelerates, creeps back over 0.3-0.8 s. On the prototype such a bend stays as a constant offset (the "
    "thesis's 20 um, which it attributes to joint clearance and removes), so the simulated tip is slower than "
    "the measured one wherever `tip_offset_um` is large; the joint is not affected. (ii) *Drive limit.* The "
    "0.5 m smooth profile needs 984 N by (3.15) plus the motor inertia, more than the ~900 N the drive "
    "delivers, so the simulated drive saturates for about 40 ms of each 0.5 m move; the prototype's real "
    "limit and motor dynamics are unknown. (iii) *Unmodeled prototype effects*: time-varying belt tension, "
    "motor and current-loop dynamics, joint clearance and friction beyond (2.16) are not in the model, and "
    "the x-axis controller is gantry's own (the thesis's is unpublished). (iv) *The controllers are "
    "reconstructions*: Figures 4.1/4.7/4.8 are lost. `LTI` is the literal reading of Figure 4.1 (gamma 2.97, "
    "robustly stable with the 12th-order beam, slower); `LTI-1.67` is the reading whose gamma reproduces the "
    "thesis's 1.67 (q_flex penalized as c_14 q_1) and whose joint settling times come within a few percent of "
    "the measurements, but which destabilizes the second bending mode of the 12th-order beam unless "
    "friction damps it (docs/lti_design.md). (v) *The GS controllers do not reach the thesis's gammas*: "
    "GS1/GS2/GS3 come out at gamma 11.5/22.0/17.0 against 5.48/9.52/6.12 (singular problems whose gamma "
    "depends on the variable bound, scaling and the solver's stopping point, docs/gs_design.md); with a "
    "performance bound 2-3 times looser they track the reference slowly (peak errors of 0.1 m during a "
    "0.5 m move instead of the thesis's ~2 cm) and mostly do not settle within the 1.5 s horizon. These "
    "cells are reported as not settled, with the reason, rather than as numbers."
)

TABLE_NOTES: dict[str, str] = {
    "4.1": _COMMON,
    "4.2": _COMMON + (
        "\n\nBang-bang profiles (t_r = 1e-7 s) excite the bending modes much more; in the simulation the "
        "excitation is limited by the drive limit and the inner loop's 2000 rad/s bandwidth."),
    "4.3": _COMMON + (
        "\n\nShort moves: the head moves the same distance as the beam from x_H = 0.2 m with the Section 3.6 "
        "head profile parameters (the thesis does not give them for the short moves). For the smallest moves "
        "the +-10 um corridor is reached while friction dominates, so the friction model (creep instead of "
        "stiction) matters most there."),
    "4.4": _COMMON + (
        "\n\nThe thesis reports very jerky, noisy joint motion for short bang-bang moves on the prototype "
        "(Section 4.3), an effect the simulation (no noise, ideal encoders apart from quantization) does not "
        "reproduce."),
}
