"""Analyses of the LTI H-infinity design (Section 4.1.2).

* :func:`sensitivity` -- S, T and the reference-to-output map of the loop
  with the design model, beside the desired S_d, T_d of (4.7) (the Figure 4.2
  analogue); :func:`gantry.reports.figure_hooks.plot_sensitivity` draws it.
* :func:`singular_value_spread` -- the model-mismatch measure of Section
  4.1.2 that motivates x_H = 0.5 m:

  .. math::

      m(\\chi) = \\sup_{\\xi \\in [0.2, 0.6]} \\sup_\\omega
      \\bar\\sigma\\big(G_{\\chi}(j\\omega) - G_{\\xi}(j\\omega)\\big),\\quad
      G_x = C_B (sI - A_B(x))^{-1} B_B(x)

  (a scalar version of the thesis's "singular value plots ... minimal for
  chi ~ 0.5"); evaluated on grids, see the function.
* :func:`robust_stability` -- the final controller with the
  inner-loop-compensated transmission and the 12th-order (N = 5) beam at
  every frozen x_H in 0.2:0.01:0.6 (continuous and sampled-data loop).

Frequency responses are computed by direct linear solves
``C (j omega I - A)^{-1} B + D`` (``control.StateSpace.__call__`` was seen to
be inaccurate for the badly scaled generalized plant).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from gantry.params import PROTOTYPE, GantryParameters
from gantry.blocks.loop import error_loop_matrix, loop_model
from gantry.systems.freqresp import freqresp

__all__ = ["SensitivityResponse", "sensitivity", "SpreadResult", "gamma_table",
           "singular_value_spread", "RobustStabilityRecord", "robust_stability"]


@dataclass(frozen=True)
class SensitivityResponse:
    """Closed-loop frequency responses of the design loop (Figure 4.2 analogue).

    Attributes
    ----------
    omega : ndarray
        Frequencies [rad/s].
    S, T : ndarray
        Sensitivity 1/(1 + G K_e) and complementary sensitivity G K_e/(1 + G K_e)
        of the error-feedback loop (complex).
    T_ry : ndarray
        Reference to joint position, G (K_r + K_e)/(1 + G K_e) (with feedforward).
    E_ry : ndarray
        Reference to error e_J = 1 - T_ry.
    S_d, T_d : ndarray
        Desired S_d and T_d of (4.7).
    """

    omega: np.ndarray
    S: np.ndarray
    T: np.ndarray
    T_ry: np.ndarray
    E_ry: np.ndarray
    S_d: np.ndarray
    T_d: np.ndarray

    def to_record(self) -> dict:
        """Magnitudes (JSON-able)."""
        return {k: (np.abs(getattr(self, k)).tolist() if k != "omega" else self.omega.tolist())
                for k in ("omega", "S", "T", "T_ry", "E_ry", "S_d", "T_d")}


def sensitivity(design: Any, *, omega: np.ndarray | None = None, N: int = 1,
                x_H: float | None = None, actuator: str = "ideal") -> SensitivityResponse:
    """S, T and T_ry of the final controller with the design model, beside S_d, T_d (4.7).

    Parameters
    ----------
    design : LTIDesign
        From :func:`gantry.designs.lti.design_lti`.
    omega : array_like, optional
        Frequencies [rad/s]; default logspace(0, 5, 400).
    N : int
        Flexible modes of the beam in the loop (default 1: the design model).
    x_H : float, optional
        Head position; default the design's x_H.
    actuator : {"ideal", "compensated"}
        Actuator model in the loop.
    """
    from gantry.blocks.weights import S_d, T_d

    w = np.logspace(0, 5, 400) if omega is None else np.asarray(omega, float).reshape(-1)
    p = design.parameters
    xh = p["x_H"] if x_H is None else x_H
    G = freqresp(loop_model(design.params, x_H=xh, N=N, actuator=actuator), w)[:, 0, 0]
    K = freqresp(design.final_controller, w)  # (.., 1, 2): inputs [r, e_J]
    labels = list(design.final_controller.input_labels)
    K_r, K_e = K[:, 0, labels.index("r")], K[:, 0, labels.index("e_J")]
    L = G * K_e
    S = 1.0 / (1.0 + L)
    T = L * S
    T_ry = G * (K_r + K_e) * S
    s = 1j * w
    Sd = np.asarray(S_d(omega=p["omega"], zeta=p["zeta"])(s)).reshape(-1)
    Td = np.asarray(T_d(omega=p["omega"], zeta=p["zeta"])(s)).reshape(-1)
    return SensitivityResponse(omega=w, S=S, T=T, T_ry=T_ry, E_ry=1.0 - T_ry, S_d=Sd, T_d=Td)


@dataclass(frozen=True)
class SpreadResult:
    """Model-spread measure m(chi) of Section 4.1.2 on a grid.

    Attributes
    ----------
    chi : ndarray
        Candidate design positions [m].
    xi : ndarray
        Positions the candidate is compared with [m].
    omega : ndarray
        Frequency grid [rad/s].
    measure : ndarray
        m(chi) = max over xi and omega of |G_chi - G_xi| [m/N].
    measure_relative : ndarray
        max over xi and omega of |G_chi - G_xi| / |G_chi| (relative mismatch) [-].
    argmin_chi : float
        The chi minimizing ``measure`` [m].
    argmin_chi_relative : float
        The chi minimizing ``measure_relative`` [m].
    """

    chi: np.ndarray
    xi: np.ndarray
    omega: np.ndarray
    measure: np.ndarray
    measure_relative: np.ndarray
    argmin_chi: float
    argmin_chi_relative: float

    def to_record(self) -> dict:
        """JSON-able dict (without the frequency grid)."""
        return {"chi": self.chi.tolist(), "measure": self.measure.tolist(),
                "measure_relative": self.measure_relative.tolist(),
                "argmin_chi": self.argmin_chi, "argmin_chi_relative": self.argmin_chi_relative,
                "xi_range": [float(self.xi.min()), float(self.xi.max())], "n_omega": int(self.omega.size)}


def singular_value_spread(params: GantryParameters = PROTOTYPE, *, chi: np.ndarray | None = None,
                          xi: np.ndarray | None = None, omega: np.ndarray | None = None,
                          N: int = 1) -> SpreadResult:
    """Spread of the beam model over x_H that motivates x_H = 0.5 m (Section 4.1.2).

    G_x = C_B (sI - A_B(x))^{-1} B_B(x) of (2.22), joint force to joint
    position (SISO, so sigma_max = |.|). The thesis's continuous sup over xi
    in [0.2, 0.6] and over frequency is replaced by grids: the frequency grid
    is logspace(0, 4, 1500) plus the bending frequencies of every model on the
    xi grid (so the resonance peaks are not missed).

    Parameters
    ----------
    params : GantryParameters
    chi : array_like, optional
        Candidates (default 0.2:0.02:0.6).
    xi : array_like, optional
        Comparison positions (default 0.2:0.01:0.6).
    omega : array_like, optional
        Frequency grid (default above).
    N : int
        Flexible modes (default 1, the design beam).
    """
    from gantry.model.beam import lpv_beam

    beam = lpv_beam(params, N)
    chi = np.round(np.arange(0.2, 0.6 + 1e-9, 0.02), 10) if chi is None else np.asarray(chi, float)
    xi = np.round(np.arange(0.2, 0.6 + 1e-9, 0.01), 10) if xi is None else np.asarray(xi, float)
    if omega is None:
        res = np.concatenate([beam.bending_frequencies(x) for x in np.union1d(chi, xi)])
        omega = np.union1d(np.logspace(0, 4, 1500), res)
    omega = np.asarray(omega, float)
    allx = np.union1d(chi, xi)
    G = {float(x): freqresp(beam.state_space(float(x), inputs=("joint",), outputs=("joint",)), omega)[:, 0, 0]
         for x in allx}
    m = np.empty(chi.size)
    mr = np.empty(chi.size)
    for i, c in enumerate(chi):
        Gc = G[float(c)]
        diffs = np.array([np.abs(Gc - G[float(x)]) for x in xi])
        m[i] = float(np.max(diffs))
        mr[i] = float(np.max(diffs / np.abs(Gc)[None, :]))
    return SpreadResult(chi=chi, xi=xi, omega=omega, measure=m, measure_relative=mr,
                        argmin_chi=float(chi[int(np.argmin(m))]),
                        argmin_chi_relative=float(chi[int(np.argmin(mr))]))


@dataclass(frozen=True)
class RobustStabilityRecord:
    """Frozen-x_H stability of the LTI controller with the simulation model.

    Attributes
    ----------
    x_H : ndarray
        Head positions [m].
    max_real_part : ndarray
        Largest real part of the continuous closed-loop poles at each x_H [1/s].
    min_damping : ndarray
        Smallest damping ratio -Re(lambda)/|lambda| of the continuous loop.
    sampled_spectral_radius : ndarray
        Largest |z| of the sampled-data loop (ZOH plant, discrete controller).
    sampled_min_damping : ndarray
        Smallest damping of the sampled-data poles mapped by s = ln(z)/T.
    stable : ndarray of bool
        Continuous and sampled-data loops both stable.
    worst_x_H : float
        x_H with the smallest continuous damping.
    worst_damping : float
        That damping ratio.
    all_stable : bool
    N : int
        Flexible modes of the beam (12th-order model: N = 5).
    actuator : str
        "compensated" or "ideal".
    T : float
        Sampling time of the sampled-data check [s].
    joint_damping : float
        Viscous joint friction of the check [N s/m].
    """

    x_H: np.ndarray
    max_real_part: np.ndarray
    min_damping: np.ndarray
    sampled_spectral_radius: np.ndarray
    sampled_min_damping: np.ndarray
    stable: np.ndarray
    worst_x_H: float
    worst_damping: float
    all_stable: bool
    N: int
    actuator: str
    T: float
    joint_damping: float = 0.0

    def to_record(self) -> dict:
        """JSON-able dict."""
        return {"x_H": self.x_H.tolist(), "max_real_part": self.max_real_part.tolist(),
                "min_damping": self.min_damping.tolist(),
                "sampled_spectral_radius": self.sampled_spectral_radius.tolist(),
                "sampled_min_damping": self.sampled_min_damping.tolist(),
                "stable": [bool(s) for s in self.stable], "worst_x_H": self.worst_x_H,
                "worst_damping": self.worst_damping, "all_stable": bool(self.all_stable),
                "N": self.N, "actuator": self.actuator, "T": self.T, "joint_damping": self.joint_damping}


def _damping(poles: np.ndarray) -> float:
    mag = np.abs(poles)
    z = np.where(mag > 0, -poles.real / np.where(mag > 0, mag, 1.0), 1.0)
    return float(np.min(z))


def robust_stability(design: Any, *, x_H: np.ndarray | None = None, N: int = 5,
                     actuator: str = "compensated", T: float | None = None,
                     joint_damping: float = 0.0) -> RobustStabilityRecord:
    """Stability of the LTI controller for every frozen head position (Section 4.1.2).

    The final controller (inputs [r, e_J]) closes the loop e_J = r - y_J
    around the actuator in series with the N-mode beam (:func:`gantry.blocks.loop.loop_model`);
    r does not affect stability. Checked: the continuous loop (continuous
    controller) and the sampled-data loop (plant discretized by ZOH at T, the
    ZOH controller of the design), i.e. what the simulator runs.

    Parameters
    ----------
    design : LTIDesign
    x_H : array_like, optional
        Head positions (default 0.2:0.01:0.6).
    N : int
        Flexible modes (default 5: the 12th-order simulation beam of Section 3.3).
    actuator : {"compensated", "ideal"}
        Transmission model (default: inner-loop compensator (3.5) on the belt drive).
    T : float, optional
        Sampling time; default that of ``design.zoh``.
    joint_damping : float
        Viscous friction at the joint [N s/m] (see :func:`gantry.blocks.loop.loop_model`; default 0:
        friction excluded, as in the design model of Section 3.3).

    Returns
    -------
    RobustStabilityRecord
    """
    from gantry.controllers.discretize import zoh

    xs = np.round(np.arange(0.2, 0.6 + 1e-9, 0.01), 10) if x_H is None else np.asarray(x_H, float).reshape(-1)
    Ts = design.zoh.T if T is None else float(T)
    Kc = design.final_controller
    labels = list(Kc.input_labels)
    Kc_m = tuple(np.asarray(M, float) for M in (Kc.A, Kc.B, Kc.C, Kc.D))
    Kd = design.zoh if abs(design.zoh.T - Ts) < 1e-15 else None
    if Kd is None:
        from gantry.controllers.lti import lti_controller

        Kd = lti_controller(Kc, T=Ts, method="zoh")
    Kd_m = (Kd.A, Kd.B, Kd.C, Kd.D)
    mr, md, sr, sd, st = [], [], [], [], []
    for x in xs:
        Gp = loop_model(design.params, x_H=float(x), N=N, actuator=actuator, joint_damping=joint_damping)
        poles = np.linalg.eigvals(error_loop_matrix(Gp, Kc_m, labels))
        mr.append(float(np.max(poles.real)))
        md.append(_damping(poles))
        Gd = zoh(Gp, Ts)
        zp = np.linalg.eigvals(error_loop_matrix(Gd, Kd_m, labels))
        rho = float(np.max(np.abs(zp)))
        sr.append(rho)
        with np.errstate(divide="ignore"):
            sp = np.log(zp.astype(complex)) / Ts
        sd.append(_damping(sp[np.isfinite(sp)]))
        st.append(bool(mr[-1] < 0 and rho < 1.0))
    md_a = np.array(md)
    k = int(np.argmin(md_a))
    return RobustStabilityRecord(x_H=xs, max_real_part=np.array(mr), min_damping=md_a,
                                 sampled_spectral_radius=np.array(sr), sampled_min_damping=np.array(sd),
                                 stable=np.array(st), worst_x_H=float(xs[k]), worst_damping=float(md_a[k]),
                                 all_stable=bool(all(st)), N=int(N), actuator=actuator, T=Ts,
                                 joint_damping=float(joint_damping))


def gamma_table(readings: dict | None = None, *, riccati_W_z2: tuple[float, ...] = (1e-6, 1e-8, 1e-10),
                lmi_bounds: tuple[float, ...] = (1e2, 1e3, 1e4), lmi_W_z2: float = 1e-10,
                robust: bool = True, params: GantryParameters = PROTOTYPE) -> list[dict]:
    """Gamma of the LTI design for several readings of Figure 4.1 (the table of docs/lti_design.md).

    For each reading: the Riccati optimum gamma_opt for each W_z2 in
    ``riccati_W_z2``, the LMI gamma_opt at W_z2 = ``lmi_W_z2`` for each
    variable bound in ``lmi_bounds`` (design coordinates), and (``robust``)
    the worst damping over x_H in 0.2:0.01:0.6 of the LMI design with the
    first bound (N = 5 beam, compensated transmission). Failures are recorded
    as the exception class name.

    Returns
    -------
    list of dict
        One row per reading (JSON-able).
    """
    import warnings

    from gantry.designs.figure_4_1 import READINGS
    from gantry.designs.lti import design_lti
    from gantry.errors import GantryError
    from gantry.synthesis.options import SynthesisOptions

    readings = READINGS if readings is None else readings
    rows = []
    for name, rd in readings.items():
        row: dict[str, Any] = {"reading": name, **rd.to_record()}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for wz2 in riccati_W_z2:
                try:
                    d = design_lti(params, W_z2=wz2, reading=rd, method="riccati")
                    row[f"riccati_W_z2={wz2:g}"] = d.gamma_opt
                except (GantryError, ArithmeticError, ValueError) as exc:
                    row[f"riccati_W_z2={wz2:g}"] = type(exc).__name__
            first = None
            for b in lmi_bounds:
                try:
                    d = design_lti(params, W_z2=lmi_W_z2, reading=rd,
                                   options=SynthesisOptions(scale=False, variable_bound=b))
                    row[f"lmi_bound={b:g}"] = d.gamma_opt
                    first = d if first is None else first
                except (GantryError, ArithmeticError, ValueError) as exc:
                    row[f"lmi_bound={b:g}"] = type(exc).__name__
            if robust:
                if first is not None:
                    rs = robust_stability(first)
                    row["robust_worst_damping"] = rs.worst_damping
                    row["robust_all_stable"] = rs.all_stable
                else:
                    row["robust_worst_damping"] = None
                    row["robust_all_stable"] = None
        rows.append(row)
    return rows
