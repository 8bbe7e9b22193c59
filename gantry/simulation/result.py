"""What a simulation returns: the named traces with units, and the metrics record (Tables 4.1-4.4).

:func:`named_signals` names the kernel's output channels, :func:`scenario_metrics`
measures the +-10 um settling (Section 4.3) and the peaks, :func:`clamp_notes`
reports scheduling samples clamped to the GS grid border.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from gantry.analysis.settling import SettlingResult, settling_time
from gantry.simulation import _kernel as K
from gantry.simulation.deflection import BeamDeflection
from gantry.simulation.scenario import Scenario
from gantry.simulation.xaxis import HeadTrajectory

__all__ = ["SETTLING_TOL", "UNITS", "DESCRIPTIONS", "ScenarioMetrics", "SimulationResult", "named_signals",
           "scenario_metrics", "clamp_notes"]


#: settling corridor of the thesis (Section 4.3)
SETTLING_TOL = 10e-6
UNITS: dict[str, str] = {
    "t": "s", "r": "m", "y_J": "m", "y_T": "m", "y_H": "m", "y_J_meas": "m", "y_T_meas": "m",
    "e_J": "m", "e_T": "m", "e_H": "m", "v_J": "m/s", "v_T": "m/s", "v_J_est": "m/s",
    "u_K": "N", "u_tilde": "N", "T_1": "N m", "i_q": "A", "F_ty": "N", "F_f0": "N", "F_fl": "N",
    "theta": "m", "theta_rate": "m/s", "phi_1": "rad", "x_T1": "N", "limit_active": "1",
    "x_H": "m", "x_H_ref": "m", "x_H_meas": "m", "v_H": "m/s", "v_H_est": "m/s",
    "e_x": "m", "F_tx": "N", "F_fx": "N", "r_dot": "m/s", "schedule_clamped": "1", "rate_clamped": "1",
}
"""Units of the named traces of :class:`SimulationResult`."""
DESCRIPTIONS: dict[str, str] = {
    "r": "beam reference position r(t)", "y_J": "joint position W(0)^T q (2.19)",
    "y_T": "tip position W(l)^T q (2.21)", "y_H": "head y-position W(x_H)^T q (2.20)",
    "e_J": "joint error r - y_J", "e_T": "tip error r - y_T", "e_H": "head y error r - y_H",
    "v_J_est": "joint velocity, Backward Euler (3.11) of measured y_J",
    "v_H_est": "head velocity, FIR (3.12) of measured x_H", "u_K": "position controller output",
    "u_tilde": "inner-loop output u~ (3.5)", "T_1": "motor torque", "i_q": "current command (2.26)",
    "F_ty": "belt force on the joint k(r_1 phi_1 - y_J)", "F_f0": "friction at the joint",
    "F_fl": "friction at the tip", "theta": "scheduling parameter (measured x_H)",
    "theta_rate": "scheduling rate (estimated v_H)", "e_x": "head x error x_H,ref - x_H",
    "limit_active": "1 while the drive force limit clamps the command",
    "schedule_clamped": "1 while the measured x_H is clamped to the GS grid border",
    "rate_clamped": "1 while the estimated v_H is clamped to the rate bounds",
}


@dataclass(frozen=True)
class ScenarioMetrics:
    """Result record of one scenario (Tables 4.1-4.4 quantities).

    Attributes
    ----------
    joint, tip, head_y : SettlingResult
        +-10 um settling of y_J, y_T and y_H = W(x_H)^T q (2.20) onto the
        destination r_end, counted from the start of the motion (Section 4.3).
    head_x : SettlingResult or None
        +-10 um settling of the head along the beam onto its destination
        (None for a fixed head).
    peak_error_motion : float
        max |e_J| while the reference moves [m].
    peak_force : float
        max |F_ty|, the belt force on the joint [N].
    peak_command : float
        max |u_K| [N].
    limit_hit : bool
        The drive limit was active at least once.
    limit_samples : int
        Number of samples with the limit active.
    schedule_clamped_samples, rate_clamped_samples : int
        Samples where the measured x_H or estimated v_H lay outside the GS grid
        and were clamped to its border (never extrapolated).
    tip_offset : float
        Mean tip-joint offset y_T - y_J over the last 50 ms of the horizon [m].
    tip_offset_removed : SettlingResult
        Tip settling after subtracting ``tip_offset`` -- the thesis's data
        processing ("tip position usually deviated from joint position by about
        20 um in average ... this offset ... was removed in all position error
        plots", Section 4.1.3). With friction at the tip the model holds such an
        offset (the beam stays bent by up to F_c,tip / k_tip).
    final_error : float
        Mean joint distance to the destination r_end - y_J over the last 50 ms of
        the horizon [m]: where a loop does not settle, whether it is left stuck
        by friction (a steady offset above the +-10 um band) or still moving.
    head_y_offset, head_y_offset_removed : float, SettlingResult
        The same for the head's y position y_H: the mean y_H - y_J over the last
        50 ms, and the head's settling with it subtracted (the beam's static bend
        under friction at the tip, which a joint-measuring loop cannot see).
        Figure 5.2's head settling times use it, as the tables' tip times use
        ``tip_offset_removed`` (docs/tuning.md, "Per-beam tuning").
    """

    joint: SettlingResult
    tip: SettlingResult
    head_y: SettlingResult
    head_x: SettlingResult | None
    peak_error_motion: float
    peak_force: float
    peak_command: float
    limit_hit: bool
    limit_samples: int
    schedule_clamped_samples: int
    rate_clamped_samples: int
    tip_offset: float = 0.0
    tip_offset_removed: SettlingResult | None = None
    final_error: float = 0.0
    head_y_offset: float = 0.0
    head_y_offset_removed: SettlingResult | None = None

    def by_signal(self) -> dict[str, SettlingResult | None]:
        """The settling result of each reported signal, by the name the tables, logs and figures use.

        ``tip`` and ``head_y`` are the offset-removed ones (the thesis's tables, Section 4.1.3), ``tip_raw``
        and ``head_y_raw`` the measured ones; ``head_x`` is None for a fixed head.
        """
        return {"joint": self.joint, "tip": self.tip_offset_removed, "tip_raw": self.tip,
                "head_y": self.head_y_offset_removed, "head_y_raw": self.head_y, "head_x": self.head_x}

    def as_dict(self) -> dict:
        """Flat dict (ms / um / N) for tables and JSON."""
        def st(s: SettlingResult | None) -> float | None:
            return None if s is None else s.time_ms
        return {
            "joint_settling_ms": st(self.joint), "tip_settling_ms": st(self.tip),
            "head_y_settling_ms": st(self.head_y), "head_x_settling_ms": st(self.head_x),
            "joint_settled": self.joint.settled, "tip_settled": self.tip.settled,
            "peak_error_motion_mm": 1e3 * self.peak_error_motion, "peak_force_N": self.peak_force,
            "peak_command_N": self.peak_command, "limit_hit": self.limit_hit,
            "limit_samples": self.limit_samples, "schedule_clamped_samples": self.schedule_clamped_samples,
            "rate_clamped_samples": self.rate_clamped_samples,
            "tip_offset_um": 1e6 * self.tip_offset,
            "tip_offset_removed_settling_ms": st(self.tip_offset_removed),
            "final_error_um": 1e6 * self.final_error,
            "head_y_offset_um": 1e6 * self.head_y_offset,
            "head_y_offset_removed_settling_ms": st(self.head_y_offset_removed),
        }


@dataclass(frozen=True)
class SimulationResult:
    """Traces and metrics of one simulated scenario.

    Attributes
    ----------
    name : str
        Scenario name.
    controller_id : str
        Controller name ("open-loop" without controller).
    t : ndarray
        Sample times k T [s].
    signals : dict of str -> ndarray
        Named traces at the control rate (see :data:`UNITS`).
    units : dict of str -> str
        Unit of each trace.
    metrics : ScenarioMetrics
        Settling times, peaks, limits.
    warnings : tuple of str
        Warnings raised during the run (also issued as GantryWarning).
    info : dict
        Integration and configuration details (T, n_sub, actuator, friction
        split, wall time, start time ``started_utc_ns``, ...).
    scenario : Scenario
        The scenario that was run.
    deflection : BeamDeflection
        The modal coordinates q(t_k) and the mode shapes along the beam: the
        deflection line W(x)^T q(t_k) (2.8) of every sample.
    """

    name: str
    controller_id: str
    t: np.ndarray
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    metrics: ScenarioMetrics
    warnings: tuple[str, ...]
    info: dict
    scenario: Scenario = field(repr=False)
    deflection: BeamDeflection | None = field(default=None, repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no trace '{name}'; available: {sorted(self.signals)}") from None


def named_signals(out: np.ndarray, head: HeadTrajectory, rdot: np.ndarray, mode: int) -> dict[str, np.ndarray]:
    """Named traces from the kernel's output ``out`` (N_CH, n_steps)."""
    c = lambda i: np.ascontiguousarray(out[i])  # noqa: E731
    r = c(K.CH_R)
    s = {
        "t": c(K.CH_T), "r": r, "r_dot": rdot,
        "y_J": c(K.CH_YJ), "y_T": c(K.CH_YT), "y_H": c(K.CH_YH),
        "y_J_meas": c(K.CH_YJM), "y_T_meas": c(K.CH_YTM),
        "e_J": r - out[K.CH_YJ], "e_T": r - out[K.CH_YT], "e_H": r - out[K.CH_YH],
        "v_J": c(K.CH_VJ), "v_T": c(K.CH_VT), "v_J_est": c(K.CH_VJE),
        "u_K": c(K.CH_UK), "u_tilde": c(K.CH_UT), "T_1": c(K.CH_T1), "i_q": c(K.CH_IQ),
        "F_ty": c(K.CH_FTY), "F_f0": c(K.CH_FF0), "F_fl": c(K.CH_FFL),
        "theta": c(K.CH_TH), "theta_rate": c(K.CH_RATE),
        "limit_active": c(K.CH_SAT),
        "x_H": head.x, "x_H_ref": head.x_ref, "x_H_meas": head.x_meas, "v_H": head.v, "v_H_est": head.v_est,
        "e_x": head.x_ref - head.x, "F_tx": head.F_tx, "F_fx": head.F_fx,
    }
    s["phi_1" if mode == 0 else "x_T1"] = c(K.CH_PHI)
    s["schedule_clamped"] = c(K.CH_SCH)
    s["rate_clamped"] = c(K.CH_RCL)
    return s


def scenario_metrics(sig: dict[str, np.ndarray], t: np.ndarray, t_motion: float, head: HeadTrajectory, *,
                     t_start: float = 0.0) -> ScenarioMetrics:
    """The metrics record of one run (Section 4.3 settling, peaks, limits); pops the clamp channels from ``sig``.

    Settling times count from the start of the beam motion, ``t_start`` (0 but in ensemble members whose
    motion starts within a sample, :attr:`gantry.simulation.scenario.Scenario.start_delay`)."""
    sch = int(np.sum(sig["schedule_clamped"] > 0.5))
    rcl = int(np.sum(sig["rate_clamped"] > 0.5))
    # settling is measured on the distance to the destination (the final
    # reference), from the start of the motion; after the motion this equals
    # the tracking error r(t) - y(t) shown in the thesis's error plots.
    st = lambda e: settling_time(t, e, tol=SETTLING_TOL, t0=t_start)  # noqa: E731
    r_end = sig["r"][-1]
    moving = t <= t_motion + 1e-12
    peak_err = float(np.max(np.abs(sig["e_J"][moving]))) if moving.any() else 0.0
    lim = int(np.sum(sig["limit_active"] > 0.5))
    last = t >= t[-1] - 0.05
    tip_offset = float(np.mean(sig["y_T"][last] - sig["y_J"][last]))
    head_offset = float(np.mean(sig["y_H"][last] - sig["y_J"][last]))
    return ScenarioMetrics(
        joint=st(r_end - sig["y_J"]), tip=st(r_end - sig["y_T"]), head_y=st(r_end - sig["y_H"]),
        head_x=None if head.fixed else settling_time(t, head.x_ref[-1] - head.x, tol=SETTLING_TOL, t0=0.0),
        peak_error_motion=peak_err, peak_force=float(np.max(np.abs(sig["F_ty"]))),
        peak_command=float(np.max(np.abs(sig["u_K"]))), limit_hit=lim > 0, limit_samples=lim,
        schedule_clamped_samples=sch, rate_clamped_samples=rcl,
        tip_offset=tip_offset, tip_offset_removed=st(r_end - sig["y_T"] + tip_offset),
        final_error=float(np.mean(r_end - sig["y_J"][last])),
        head_y_offset=head_offset, head_y_offset_removed=st(r_end - sig["y_H"] + head_offset))


def clamp_notes(ctrl, sig: dict[str, np.ndarray], metrics: ScenarioMetrics) -> list[str]:
    """Warnings for scheduling samples clamped to the GS grid border."""
    notes: list[str] = []
    if ctrl is None or not ctrl.scheduled:
        return notes
    ga = ctrl.grid_arrays()
    lo_t, hi_t = float(ga.theta[0]), float(ga.theta[-1])
    lo_r, hi_r = float(ga.rate[0]), float(ga.rate[1])
    th_exc = max(0.0, float(np.max(sig["theta"])) - hi_t, lo_t - float(np.min(sig["theta"])))
    r_exc = max(0.0, float(np.max(sig["theta_rate"])) - hi_r, lo_r - float(np.min(sig["theta_rate"])))
    for nm, cnt, exc, unit in (
            (f"measured x_H outside the scheduling grid [{lo_t}, {hi_t}] m", metrics.schedule_clamped_samples,
             th_exc * 1e6, "um"),
            (f"estimated v_H outside the rate bounds [{lo_r}, {hi_r}] m/s", metrics.rate_clamped_samples,
             r_exc, "m/s")):
        if cnt:
            notes.append(f"{nm} at {cnt} samples (by up to {exc:.3g} {unit}); clamped to the grid border "
                         "(not extrapolated).")
    return notes
