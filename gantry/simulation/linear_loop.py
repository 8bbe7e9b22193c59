"""The linear part of the simulated loop at a frozen head position: its transition matrix (Sections 3.5, 4.1.2).

The simulator (:mod:`gantry.simulation.simulator`) runs, at every sampling
instant t_k = k T, the discrete position controller (3.14) or (4.28), the
discretized inner loop (3.5) and the drive, and holds the actuator command
constant (ZOH) while the continuous plant -- belt drive (2.23)-(2.24) coupled to
the beam (2.17) with M(x_H) -- is integrated. Without friction, quantization and
drive limit, and with the head at rest at x_H, that loop is linear and
time-invariant; :func:`sampled_loop_matrix` builds its transition matrix
s_{k+1} = Phi s_k over the state

.. math::

    s = [q,\\ \\dot q,\\ z,\\ \\xi,\\ \\tilde x_K,\\ u_{held}],

with q, q' the N + 1 beam coordinates, z = (phi_1, phi_1') of the pulley
(compensated drive) or the state of the ideal actuator (3.6), xi the position
controller, x~_K the inner-loop state (compensated drive only) and u_held the
command computed one sample earlier (``delay_samples = 1`` only):

* plant: (A_c, B_c) of the equations above (friction excluded, as in the
  design model of Section 3.3), ZOH-discretized at T: (A_d, B_d) = (3.14);
* measurements at t_k, unquantized: y_J = W(0)^T q, y_T = W(l)^T q, phi_1; the
  controller inputs e_J = r - y_J, e_T = r - y_T with r = 0;
* position controller xi+ = A_K xi + B_K y, u_K = C_K xi + D_K y;
* compensated drive: the discrete inner loop (3.5) on r~ = u_K / k and
  r~ - y~, y~ = r_1 phi_1 - y_J, and T_1 = g u~ (inverse of (3.3)); ideal
  actuator: u_K drives (3.6) directly;
* delay: the command applied over [t_k, t_k+1) is that of t_k (no delay) or of
  t_k-1 (one sample).

The spectral radius rho(Phi) < 1 is the sampled-data stability of the loop the
simulator runs; ``tests/test_linear_loop.py`` checks Phi against the
simulator itself (friction off, exact encoders, no limit). Used by the sampling
study (:mod:`gantry.runner.sampling`, docs/sampling.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Sequence

import numpy as np

from gantry._validate import require_one_of
from gantry.controllers.discretize import Discretization, zoh_matrices
from gantry.errors import ConfigError, DimensionError
from gantry.params import GantryParameters, PROTOTYPE
from gantry.simulation.scenario import DELAYS

__all__ = ["LoopStability", "sampled_loop_matrix", "loop_stability"]

ControllerMatrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _plant(params: GantryParameters, x_H: float, N: int, actuator: str) -> tuple[np.ndarray, ...]:
    """Continuous (A_c, B_c) and the measurement rows (y_J, y_T, phi_1) of the frozen plant, friction excluded."""
    from gantry.simulation.plant import plant_arrays

    p = plant_arrays(params, N=N)
    n = p.n_modes
    w = np.asarray(p.W(float(x_H)), dtype=float).reshape(n)
    Minv = np.linalg.inv(np.eye(n) + p.M_H * np.outer(w, w))   # M(x_H) of (2.17)
    W0, Wl = p.W0, p.Wl
    A = np.zeros((2 * n + 2, 2 * n + 2))
    B = np.zeros((2 * n + 2, 1))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -Minv @ np.diag(p.omega ** 2)
    A[n:2 * n, n:2 * n] = -Minv @ np.diag(2.0 * p.zeta * p.omega)
    iz = 2 * n
    A[iz, iz + 1] = 1.0
    if actuator == "compensated":
        # F_ty = k (r_1 phi_1 - y_J) on the joint (2.23); J_1 phi_1'' = -r_1 F_ty + T_1 (2.24)
        Fty = np.zeros(2 * n + 2)
        Fty[:n] = -p.k * W0
        Fty[iz] = p.k * p.r_1
        A[iz + 1] = -p.r_1 * Fty / p.J_1
        B[iz + 1, 0] = 1.0 / p.J_1
    else:
        # ideal actuator (3.6): F_ty = x_T1, x_T1'' = w~^2 (u - x_T1) - 2 zeta~ w~ x_T1'
        wt, zt = params.inner_loop.omega_t, params.inner_loop.zeta_t
        Fty = np.zeros(2 * n + 2)
        Fty[iz] = 1.0
        A[iz + 1, iz] = -wt * wt
        A[iz + 1, iz + 1] = -2.0 * zt * wt
        B[iz + 1, 0] = wt * wt
    A[n:2 * n] += (Minv @ W0)[:, None] * Fty[None, :]
    meas = np.zeros((3, 2 * n + 2))
    meas[0, :n] = W0
    meas[1, :n] = Wl
    meas[2, iz] = 1.0
    return A, B, meas, Fty


@lru_cache(maxsize=512)
def _sampled_plant(params: GantryParameters, x_H: float, T: float, N: int,
                   actuator: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A_d, B_d) = ZOH (3.14) of the frozen plant at T, and its measurement rows (cached: shared by every
    controller, method and delay of a study)."""
    Ac, Bc, meas, _ = _plant(params, x_H, N, actuator)
    Ad, Bd = zoh_matrices(Ac, Bc, T)
    for M in (Ad, Bd, meas):
        M.setflags(write=False)
    return Ad, Bd, meas


def sampled_loop_matrix(controller: ControllerMatrices, inputs: Sequence[str], *, x_H: float, T: float,
                        params: GantryParameters = PROTOTYPE, N: int = 5, actuator: str = "compensated",
                        inner_loop: Discretization = Discretization(), delay_samples: int = 0) -> np.ndarray:
    """Transition matrix Phi of the simulated loop, linear part, at a frozen head position (module docstring).

    Parameters
    ----------
    controller : (A_K, B_K, C_K, D_K)
        Discrete position controller at sampling time T (one output u_K).
    inputs : sequence of str
        Its input names, from ``("r", "e_J", "e_T")``.
    x_H : float, keyword-only
        Frozen head position [m].
    T : float, keyword-only
        Sampling time [s].
    params : GantryParameters, keyword-only
    N : int, keyword-only
        Flexible modes of the beam (simulation model: 5).
    actuator : {"compensated", "ideal"}, keyword-only
    inner_loop : Discretization, keyword-only
        Discretization of the inner loop (3.5) (compensated drive).
    delay_samples : {0, 1}, keyword-only

    Returns
    -------
    ndarray
        Phi, square, of order 2 (N + 1) + 2 + n_K (+ 1 inner loop) (+ 1 delay).
    """
    from gantry.simulation.kernel_setup import inner_loop_coefficients

    require_one_of("actuator", actuator, ("compensated", "ideal"))
    if delay_samples not in DELAYS:
        raise ConfigError(f"The 'delay_samples' parameter must be one of {list(DELAYS)}. Got {delay_samples!r} instead.")
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(M, dtype=float)) for M in controller)
    nk, ny = Bk.shape
    if Ak.shape != (nk, nk) or Ck.shape != (1, nk) or Dk.shape != (1, ny) or len(inputs) != ny:
        raise DimensionError(f"sampled_loop_matrix: controller of shapes A {Ak.shape}, B {Bk.shape}, C {Ck.shape}, "
                             f"D {Dk.shape} with inputs {list(inputs)} (one output u_K expected).")
    sel = {"e_J": 0, "e_T": 1}
    for name in inputs:
        if name not in ("r",) + tuple(sel):
            raise ConfigError(f"sampled_loop_matrix: controller input {name!r} is not one of ['r', 'e_J', 'e_T'].")
    Ad, Bd, meas = _sampled_plant(params, float(x_H), float(T), int(N), actuator)
    npl = Ad.shape[0]
    comp = actuator == "compensated"
    ni = 1 if comp else 0
    nd = 1 if delay_samples else 0
    ns = npl + nk + ni + nd
    ixi, ixt, iu = npl, npl + nk, npl + nk + ni
    # controller inputs as rows over s (r = 0: e = -y)
    E = np.zeros((ny, ns))
    for j, name in enumerate(inputs):
        if name != "r":
            E[j, :npl] = -meas[sel[name]]
    uK = np.zeros(ns)
    uK[ixi:ixi + nk] = Ck[0]
    uK += Dk[0] @ E
    Phi = np.zeros((ns, ns))
    Phi[ixi:ixi + nk] = Bk @ E
    Phi[ixi:ixi + nk, ixi:ixi + nk] += Ak
    if comp:
        scaled = params.sensors.T != T
        p = params if not scaled else _with_T(params, T)
        ad, bd0, bd1, ct, dt0, dt1, g = inner_loop_coefficients(p, inner_loop)
        from gantry.simulation.plant import plant_arrays

        pa = plant_arrays(params, N=N)
        e1 = uK / pa.k
        y_tilde = pa.r_1 * meas[2] - meas[0]
        e2 = e1.copy()
        e2[:npl] -= y_tilde
        xt = np.zeros(ns)
        xt[ixt] = 1.0
        u_cmd = g * (ct * xt + dt0 * e1 + dt1 * e2)           # T_1 = g u~
        Phi[ixt] = ad * xt + bd0 * e1 + bd1 * e2
    else:
        u_cmd = uK
    if nd:
        Phi[iu] = u_cmd                                         # u_held(k+1) = command of t_k
        u_applied = np.zeros(ns)
        u_applied[iu] = 1.0
    else:
        u_applied = u_cmd
    Phi[:npl] = Bd @ u_applied[None, :]
    Phi[:npl, :npl] += Ad
    return Phi


def _with_T(params: GantryParameters, T: float) -> GantryParameters:
    from dataclasses import replace

    return replace(params, sensors=replace(params.sensors, T=float(T)))


@dataclass(frozen=True)
class LoopStability:
    """Spectral radius of the simulated loop's linear part over frozen head positions.

    Attributes
    ----------
    x_H : ndarray
        Frozen head positions [m].
    spectral_radius : ndarray
        rho(Phi) at each x_H (< 1: stable).
    worst_x_H : float
        x_H of the largest rho.
    max_spectral_radius : float
        The largest rho.
    stable : bool
        max rho < 1.
    """

    x_H: np.ndarray
    spectral_radius: np.ndarray
    worst_x_H: float
    max_spectral_radius: float
    stable: bool

    def to_record(self) -> dict:
        """JSON-able summary."""
        return {"x_H": self.x_H.tolist(), "spectral_radius": self.spectral_radius.tolist(),
                "worst_x_H": self.worst_x_H, "max_spectral_radius": self.max_spectral_radius,
                "stable": self.stable}


def loop_stability(controller_at, inputs: Sequence[str], *, x_H: Sequence[float], T: float,
                   params: GantryParameters = PROTOTYPE, N: int = 5, actuator: str = "compensated",
                   inner_loop: Discretization = Discretization(), delay_samples: int = 0) -> LoopStability:
    """rho(Phi) of :func:`sampled_loop_matrix` at every x_H of ``x_H``.

    Parameters
    ----------
    controller_at : callable
        ``controller_at(x_H) -> (A_K, B_K, C_K, D_K)``: the discrete controller frozen at x_H
        (an LTI controller ignores x_H; a GS controller is (4.28) at (x_H, 0)).
    inputs, T, params, N, actuator, inner_loop, delay_samples
        As in :func:`sampled_loop_matrix`.
    """
    xs = np.asarray(x_H, dtype=float).reshape(-1)
    rho = np.array([float(np.max(np.abs(np.linalg.eigvals(
        sampled_loop_matrix(controller_at(float(x)), inputs, x_H=float(x), T=T, params=params, N=N,
                            actuator=actuator, inner_loop=inner_loop, delay_samples=delay_samples)))))
        for x in xs])
    k = int(np.argmax(rho))
    return LoopStability(x_H=xs, spectral_radius=rho, worst_x_H=float(xs[k]), max_spectral_radius=float(rho[k]),
                         stable=bool(rho[k] < 1.0))
