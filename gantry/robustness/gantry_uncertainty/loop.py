"""The gantry y-axis loop as the margins see it: the controller with named inputs, the closed-loop matrix.

A position controller reads some of {"r", "e_J", "e_T"} and commands u_K
(:func:`as_controller`); it closes :func:`gantry.blocks.loop.evaluation_loop`
with ``e_J = r - y_J`` (``e_T = r - y_T``). :func:`closed_loop_function` sets
one loop parameter and returns the closed-loop state matrix, the input of
every LFT and eigenvalue sweep in this package.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Sequence

import control
import numpy as np

from gantry.blocks.loop import LoopParameters, error_loop_matrix, evaluation_loop
from gantry.errors import ConfigError, DimensionError
from gantry.params import GantryParameters
from gantry.systems.lft import abcd

__all__ = ["DEFAULT_OMEGA", "X_H_RANGE", "as_controller", "error_controller", "stored_controller",
           "closed_loop_matrix", "closed_loop_function", "spectral_abscissa"]


DEFAULT_OMEGA = np.logspace(0, 4.5, 300)
"""Default frequency grid [rad/s] for the mu sweeps of the gantry loop."""
X_H_RANGE = (0.2, 0.6)
"""Head-position range of the design envelope (Section 2.3) [m]."""
_DEFAULT_INPUTS = {1: ("e_J",), 2: ("r", "e_J"), 3: ("r", "e_J", "e_T")}


def as_controller(obj, *, input_names: Sequence[str] | None = None) -> control.StateSpace:
    """A position controller as a ``control.StateSpace`` with named inputs.

    ``obj`` is a StateSpace or an (A, B, C, D) tuple (e.g. ``GSDesign.continuous_controller(x_H)``).
    Inputs are named ``input_names`` if given; else a StateSpace keeps names from
    {"r", "e_J", "e_T"}, and unnamed inputs are read by count: 1 -> (e_J,),
    2 -> (r, e_J), 3 -> (r, e_J, e_T) (the thesis's LTI/GS1-GS2 and GS3 controllers).
    """
    if isinstance(obj, control.StateSpace):
        A, B, C, D = abcd(obj)
        labels = list(getattr(obj, "input_labels", []))
    else:
        try:
            A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in obj)
        except (TypeError, ValueError):
            raise ConfigError(f"A controller must be a StateSpace or an (A, B, C, D) tuple; got {type(obj).__name__}.") from None
        labels = []
    m = D.shape[1]
    if input_names is not None:
        names = tuple(input_names)
    elif labels and set(labels) <= {"r", "e_J", "e_T"}:
        names = tuple(labels)
    elif m in _DEFAULT_INPUTS:
        names = _DEFAULT_INPUTS[m]
    else:
        raise ConfigError(f"Cannot name the {m} controller inputs; pass input_names from ['r', 'e_J', 'e_T'].")
    if len(names) != m:
        raise DimensionError(f"Controller has {m} inputs; got {len(names)} input names {list(names)}.")
    if A.size == 0:
        return control.ss([], [], [], D, inputs=list(names), outputs=["u_K"])
    return control.ss(A, B, C, D, inputs=list(names), outputs=["u_K"])


def error_controller(K) -> tuple[control.StateSpace, tuple[int, ...]]:
    """The error channels of a position controller and the plant outputs they read.

    ``K`` (see :func:`as_controller`) has inputs from {"r", "e_J", "e_T"} and one
    output u_K. Returns (K_e, output_indices): K_e keeps the columns of the error
    inputs, output_indices index [y_J, y_T].
    """
    K = as_controller(K)
    labels = list(K.input_labels)
    cols, outs = [], []
    for i, lab in enumerate(labels):
        if lab == "e_J":
            cols.append(i)
            outs.append(0)
        elif lab == "e_T":
            cols.append(i)
            outs.append(1)
    if not cols:
        raise ConfigError(f"The controller has no error input e_J/e_T; inputs are {labels}.")
    A, B, C, D = abcd(K)
    if C.shape[0] != 1:
        raise DimensionError(f"The position controller must have one output u_K; got {C.shape[0]}.")
    return control.ss(A, B[:, cols], C, D[:, cols]), tuple(outs)


def stored_controller(design) -> "control.StateSpace | Callable[[float], control.StateSpace]":
    """Continuous controller of a stored design (``gantry.io.controller_store.StoredDesign``).

    LTI: a StateSpace with the record's input names. GS: a callable x_H ->
    StateSpace frozen at theta = x_H, theta_dot = 0, by the two-dimensional
    interpolation (4.28) of the stored continuous grid controllers: linear in
    theta between the neighbouring grid points (4.23)-(4.25), and in theta_dot with
    eta_d = -theta_d1 / (theta_d2 - theta_d1) (the one-dimensional case after (4.28)).
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in design.matrices("cont"))
    inputs = tuple(design.record.get("inputs", ()))
    if design.kind == "LTI":
        return as_controller((A, B, C, D), input_names=inputs or None)
    grid = np.asarray(design.arrays["theta_grid"], dtype=float)
    rate = np.asarray(design.arrays["rate_pair"], dtype=float)
    eta_d = -rate[0] / (rate[1] - rate[0])

    def at(x_H: float) -> control.StateSpace:
        x = float(np.clip(x_H, grid[0], grid[-1]))
        kap = int(np.clip(np.searchsorted(grid, x, side="right") - 1, 0, grid.size - 2))
        eta = (x - grid[kap]) / (grid[kap + 1] - grid[kap])

        def mix(M: np.ndarray) -> np.ndarray:
            lo = (1 - eta_d) * M[kap, 0] + eta_d * M[kap, 1]
            hi = (1 - eta_d) * M[kap + 1, 0] + eta_d * M[kap + 1, 1]
            return (1 - eta) * lo + eta * hi

        return as_controller((mix(A), mix(B), mix(C), mix(D)), input_names=inputs or None)

    return at


def closed_loop_matrix(G: control.StateSpace, K) -> np.ndarray:
    """State matrix of the loop ``u_K = K (r - y)`` at r = 0 (states [x_G; x_K]); see
    :func:`gantry.blocks.loop.error_loop_matrix`."""
    Kc = as_controller(K)
    return error_loop_matrix(G, Kc, list(Kc.input_labels))


def closed_loop_function(name: str, lp: LoopParameters, params: GantryParameters, K
                         ) -> Callable[[float], np.ndarray]:
    """v -> closed-loop state matrix with parameter ``name`` set to v (others from ``lp``).

    ``name`` is a field of :class:`~gantry.blocks.loop.LoopParameters` ("k", "F_v", ...) or "c", the
    head-mass factor c = M_H/(1 + M_H |W(x_H)|^2). Used to extract the LFTs
    (:func:`affine_lft`) and for eigenvalue sweeps.
    """
    def f(v: float) -> np.ndarray:
        if name == "c":
            G = evaluation_loop(lp, params, head_factor=v)
        elif name == "k":
            # k may go through zero in the affine extrapolation: no validation
            G = evaluation_loop(lp, params, k=v)
        else:
            G = evaluation_loop(replace(lp, **{name: v}), params)
        return closed_loop_matrix(G, K)
    return f


def spectral_abscissa(A: np.ndarray) -> float:
    """Largest real part of the eigenvalues of A [1/s]."""
    return float(np.max(np.linalg.eigvals(A).real))
