"""Cross-checks of the margins by simulation: linear (scipy) and the project's own simulator.

An exact k margin is confirmed by simulating just inside and just outside it:
the response decays inside and grows outside.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import control
import numpy as np

from gantry._validate import require_positive
from gantry.blocks.loop import LoopParameters, evaluation_loop
from gantry.params import PROTOTYPE, GantryParameters
from gantry.robustness.gantry_uncertainty.loop import (as_controller, closed_loop_function, closed_loop_matrix,
                                                       error_controller)
from gantry.robustness.gantry_uncertainty.parameter_margins import affine_lft, eigen_sweep_margin

__all__ = ["SimulationCheck", "simulate_margin", "exact_k_margin", "ProjectSimulationCheck",
           "simulate_margin_project"]


@dataclass(frozen=True)
class SimulationCheck:
    """Linear closed-loop simulations just inside and just outside an exact k margin.

    Attributes
    ----------
    delta_inside, delta_outside : float
        Relative k variations simulated.
    growth_inside, growth_outside : float
        max|y_J| over the last quarter / max|y_J| over the first quarter of the
        initial-condition response (< 1 decays, > 1 grows).
    t_end : float
        Simulated time [s].
    """

    delta_inside: float
    delta_outside: float
    growth_inside: float
    growth_outside: float
    t_end: float


def simulate_margin(K: control.StateSpace, delta_star: float, *, name: Literal["k", "F_v"] = "k",
                    side: float = 1.0, lp: LoopParameters = LoopParameters(), params: GantryParameters = PROTOTYPE,
                    factor: float = 0.05, seed: int = 0) -> SimulationCheck:
    """Confirm an exact margin by linear closed-loop simulation (scipy) at (1 -+ factor) delta_star.

    The closed loop ``x' = A(delta) x`` is simulated from a random initial
    state with ``scipy.signal.lsim`` (exact discretization); y_J is the output.
    """
    import scipy.signal as ss_

    require_positive("delta_star", delta_star)
    lft = affine_lft(name, closed_loop_function(name, lp, params, K), getattr(lp, name), getattr(lp, name))
    d_in, d_out = side * delta_star * (1 - factor), side * delta_star * (1 + factor)
    A_in, A_out = lft.A(d_in), lft.A(d_out)
    ev_out = np.linalg.eigvals(A_out)
    sigma = float(np.max(ev_out.real))
    ev_in = np.linalg.eigvals(A_in)
    sigma_in = float(np.max(ev_in.real))
    rate = max(abs(sigma), abs(sigma_in), 1e-3)
    t_end = float(np.clip(12.0 / rate, 0.05, 200.0))
    n = A_in.shape[0]
    nG = A_in.shape[0] - error_controller(K)[0].nstates
    C = np.zeros((1, n))
    Gs = evaluation_loop(lp, params)
    C[0, :nG] = np.asarray(Gs.C)[0]
    x0 = np.random.default_rng(seed).standard_normal(n) * 1e-6
    t = np.linspace(0.0, t_end, 20001)

    def growth(A: np.ndarray) -> float:
        sys = ss_.StateSpace(A, np.zeros((n, 1)), C, np.zeros((1, 1)))
        _, y, _ = ss_.lsim(sys, np.zeros_like(t), t, X0=x0)
        y = np.abs(np.asarray(y).ravel())
        q = t.size // 4
        return float(np.max(y[-q:]) / max(np.max(y[:q]), 1e-300))

    return SimulationCheck(delta_inside=d_in, delta_outside=d_out, growth_inside=growth(A_in),
                           growth_outside=growth(A_out), t_end=t_end)


def exact_k_margin(K, *, lp: LoopParameters = LoopParameters(), params: GantryParameters = PROTOTYPE,
                   delta_max: float = 20.0) -> tuple[float, float]:
    """Exact (minus, plus) relative k margins by rebuilding the loop at each k (any compensator option).

    Unlike :func:`parameter_margin` this needs no affine LFT, so it also works with
    ``lp.compensator_tracks_k = True``.
    """
    Kc = as_controller(K)

    def A_of(rel: float) -> np.ndarray:
        return closed_loop_matrix(evaluation_loop(replace(lp, k=lp.k * (1 + rel)), params), Kc)

    return (eigen_sweep_margin(lambda d: A_of(-d), delta_max=0.999999),
            eigen_sweep_margin(A_of, delta_max=delta_max))


@dataclass(frozen=True)
class ProjectSimulationCheck:
    """The project simulator (:func:`gantry.simulation.simulate`) run just inside / outside a k margin.

    Attributes
    ----------
    k_inside, k_outside : float
        Belt stiffness of the two runs [N/m].
    growth_inside, growth_outside : float
        max|y_J - mean| over the last quarter / over the first quarter after a tip impulse.
    horizon : float
        Simulated time [s].
    """

    k_inside: float
    k_outside: float
    growth_inside: float
    growth_outside: float
    horizon: float


def simulate_margin_project(discrete_controller, delta_star: float, *, side: float = -1.0, x_H: float = 0.5,
                            factor: float = 0.05, horizon: float = 1.5, impulse: float = 1e-2,
                            params: GantryParameters = PROTOTYPE) -> ProjectSimulationCheck:
    """Confirm a k margin with the project's (nonlinear, sampled) simulator, friction off, no quantization.

    The simulator redesigns the inner loop (3.5) for the k in ``params``, so
    ``delta_star`` must come from :func:`exact_k_margin` with
    ``compensator_tracks_k=True``. ``discrete_controller`` is a simulator
    controller (e.g. ``DiscreteLTI.from_object(design.zoh)``).
    """
    from gantry.simulation import simulate
    from gantry.simulation.scenario import FrictionSplit, Scenario

    require_positive("delta_star", delta_star)
    k0 = params.transmission.k
    out = []
    ks = (k0 * (1 + side * delta_star * (1 - factor)), k0 * (1 + side * delta_star * (1 + factor)))
    for k in ks:
        p = replace(params, transmission=replace(params.transmission, k=k))
        sc = Scenario(name="k_margin", beam_profile=None, horizon=horizon, controller=discrete_controller,
                      head_fixed=x_H, friction=FrictionSplit.off(), quantize=False, force_limit=False,
                      initial_tip_impulse=impulse)
        y = np.asarray(simulate(sc, params=p).signals["y_J"], dtype=float)
        q = y.size // 4
        a = np.abs(y[-q:] - np.mean(y[-q:]))
        b = np.abs(y[:q] - np.mean(y[:q]))
        out.append(float(np.max(a) / max(np.max(b), 1e-300)) if np.all(np.isfinite(y)) else float("inf"))
    return ProjectSimulationCheck(k_inside=ks[0], k_outside=ks[1], growth_inside=out[0], growth_outside=out[1],
                                  horizon=horizon)
