"""Position controllers as the simulator sees them (Sections 3.5, 4.1.2, 4.2.2).

The simulator takes any discrete-time position controller through one small
protocol, :class:`PositionController`. Two concrete types cover the thesis:

* :class:`DiscreteLTI` -- constant matrices (A, B, C, D) already discretized
  with sampling time T (ZOH (3.14), or Tustin), e.g. the LTI H-inf controller
  of Section 4.1.2 after absorbing the integrator filter (4.8);
* :class:`ScheduledGrid` -- the interpolated GS controller of Section 4.2.2:
  2q discrete LTI controllers K_{i,j} on the grid theta_1 < ... < theta_q
  (uniform) x {theta_d1, theta_d2} (4.23), combined online by (4.24)-(4.28).

Both hand the simulator a grid of arrays (an LTI controller is a grid with
q = 1), so the numba kernel has one code path.

Ports (signals by name)
-----------------------
inputs : ("r", "e_J") for LTI / GS1 / GS2 ((4.11), (4.33)); ("r", "e_J", "e_T")
    for GS3 (Section 4.2.3). r is the beam reference [m], e_J = r - y_J and
    e_T = r - y_T the measured joint and tip errors [m].
output : u_K, the force command to the compensated actuator [N].
scheduling : theta = measured head position x_H [m], rate = estimated head
    velocity v_H (3.12) [m/s].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from gantry._validate import require_positive
from gantry.errors import ConfigError, DimensionError

ALLOWED_INPUTS = ("r", "e_J", "e_T")


@runtime_checkable
class PositionController(Protocol):
    """What the simulator needs from a discrete position controller."""

    name: str
    inputs: tuple[str, ...]
    T: float

    @property
    def n_states(self) -> int: ...

    @property
    def scheduled(self) -> bool: ...

    def grid_arrays(self) -> "GridArrays": ...


@dataclass(frozen=True)
class GridArrays:
    """Controller matrices on the (theta, rate) grid, as consumed by the kernel.

    Shapes: ``A (q, 2, n, n)``, ``B (q, 2, n, ny)``, ``C (q, 2, 1, n)``,
    ``D (q, 2, 1, ny)``; ``theta (q,)`` uniform; ``rate (2,)``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    theta: np.ndarray
    rate: np.ndarray


def _check_inputs(inputs: tuple[str, ...], ny: int) -> tuple[str, ...]:
    inputs = tuple(inputs)
    if len(inputs) != ny:
        raise DimensionError(f"controller: {len(inputs)} input names {inputs} for a B matrix with {ny} columns.")
    for name in inputs:
        if name not in ALLOWED_INPUTS:
            raise ConfigError(f"controller: input '{name}' is not one of {list(ALLOWED_INPUTS)}.")
    if len(set(inputs)) != len(inputs):
        raise ConfigError(f"controller: duplicate input names {inputs}.")
    return inputs


# One implementation each, shared with the controller package: the initial state of
# Section 4.1.2, the ZOH discretization (3.14) and the interpolation (4.24)-(4.28).
from gantry.controllers.discretize import zoh_matrices as zoh  # noqa: E402
from gantry.controllers.interpolation import grid_array_shapes  # noqa: E402
from gantry.systems.grid import blend, grid_weights  # noqa: E402
from gantry.controllers.lti import steady_initial_state  # noqa: E402


@dataclass(frozen=True)
class DiscreteLTI:
    """A discrete LTI position controller (3.14) with constant matrices.

    Attributes
    ----------
    A, B, C, D : ndarray
        Discrete matrices, shapes (n, n), (n, ny), (1, n), (1, ny).
    T : float
        Sampling time [s].
    inputs : tuple of str
        Names of the input channels, e.g. ("r", "e_J").
    name : str
        Controller id used in logs and result records.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    T: float
    inputs: tuple[str, ...] = ("r", "e_J")
    name: str = "LTI"

    def __post_init__(self) -> None:
        A = np.atleast_2d(np.asarray(self.A, dtype=float))
        B = np.atleast_2d(np.asarray(self.B, dtype=float))
        C = np.atleast_2d(np.asarray(self.C, dtype=float))
        D = np.atleast_2d(np.asarray(self.D, dtype=float))
        n = A.shape[0]
        if A.shape != (n, n) or B.shape[0] != n or C.shape != (1, n) or D.shape != (1, B.shape[1]):
            raise DimensionError(
                f"DiscreteLTI: inconsistent shapes A {A.shape}, B {B.shape}, C {C.shape}, D {D.shape} "
                "(expected (n,n), (n,ny), (1,n), (1,ny)).")
        require_positive("T", self.T)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)
        object.__setattr__(self, "C", C)
        object.__setattr__(self, "D", D)
        object.__setattr__(self, "inputs", _check_inputs(self.inputs, B.shape[1]))

    @classmethod
    def from_continuous(cls, A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, *,
                        T: float, inputs: tuple[str, ...] = ("r", "e_J"), name: str = "LTI") -> "DiscreteLTI":
        """ZOH-discretize (3.14) a continuous controller and wrap it."""
        A = np.atleast_2d(np.asarray(A, dtype=float))
        B = np.atleast_2d(np.asarray(B, dtype=float))
        Ad, Bd = zoh(A, B, T)
        return cls(Ad, Bd, np.atleast_2d(C), np.atleast_2d(D), T, tuple(inputs), name)

    @classmethod
    def from_object(cls, obj: object, *, inputs: tuple[str, ...] = ("r", "e_J"),
                    name: str | None = None) -> "DiscreteLTI":
        """Wrap any object with discrete ``A, B, C, D, T`` attributes.

        E.g. :class:`gantry.controllers.lti.DiscreteController`; its ``inputs``
        and ``name`` attributes are used when present.
        """
        missing = [a for a in ("A", "B", "C", "D", "T") if not hasattr(obj, a)]
        if missing:
            raise ConfigError(f"DiscreteLTI.from_object: object of type {type(obj).__name__} lacks {missing}.")
        names = getattr(obj, "inputs", None) or getattr(obj, "input_names", None)
        inputs = tuple(names) if names else tuple(inputs)
        name = name or str(getattr(obj, "name", None) or getattr(obj, "controller_id", None) or "LTI")
        return cls(np.asarray(obj.A), np.asarray(obj.B), np.asarray(obj.C), np.asarray(obj.D),
                   float(obj.T), inputs, name)

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def scheduled(self) -> bool:
        return False

    def grid_arrays(self) -> GridArrays:
        rep = lambda M: np.broadcast_to(M, (1, 2) + M.shape).copy()  # noqa: E731
        return GridArrays(rep(self.A), rep(self.B), rep(self.C), rep(self.D),
                          np.array([0.0]), np.array([-1.0, 1.0]))

    def initial_state(self, y0: np.ndarray) -> np.ndarray:
        """Initial state per Section 4.1.2 (see :func:`steady_initial_state`)."""
        return steady_initial_state(self.A, self.B, self.C, self.D, np.asarray(y0, float))


@dataclass(frozen=True)
class ScheduledGrid:
    """Interpolated gain-scheduled controller, (4.22)-(4.28).

    Attributes
    ----------
    theta_grid : ndarray, shape (q,)
        Uniform grid of head positions theta_1 < ... < theta_q (4.22) [m];
        thesis: 0.2, 0.21, ..., 0.6 (q = 41).
    rate_pair : ndarray, shape (2,)
        (theta_d1, theta_d2), the rate bounds [m/s]; thesis: (-3.5, 3.5).
    A, B, C, D : ndarray
        Discrete (3.14) matrices K_{i,j} (4.23), shapes (q, 2, n, n),
        (q, 2, n, ny), (q, 2, 1, n), (q, 2, 1, ny).
    T : float
        Sampling time [s].
    inputs : tuple of str
        Input channel names, ("r", "e_J") or ("r", "e_J", "e_T").
    name : str
        Controller id.

    Notes
    -----
    Online, the matrices follow (4.24)-(4.28): kappa is the grid cell of the
    measured theta, eta = (theta - theta_kappa)/Delta theta, and
    eta_d = (theta_dot - theta_d1)/(theta_d2 - theta_d1). (The thesis's (4.26)
    prints theta(t) in the numerator; theta_dot is meant.) Values outside the
    grid are clamped to its border by the simulator, which counts and reports
    every such sample -- they are never extrapolated.
    """

    theta_grid: np.ndarray
    rate_pair: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    T: float
    inputs: tuple[str, ...] = ("r", "e_J")
    name: str = "GS"

    def __post_init__(self) -> None:
        th = np.asarray(self.theta_grid, dtype=float).ravel()
        rt = np.asarray(self.rate_pair, dtype=float).ravel()
        A = np.asarray(self.A, dtype=float)
        B = np.asarray(self.B, dtype=float)
        C = np.asarray(self.C, dtype=float)
        D = np.asarray(self.D, dtype=float)
        q = th.size
        if q < 2:
            raise DimensionError(f"ScheduledGrid: need at least 2 grid points; got {q}.")
        d = np.diff(th)
        if not np.all(d > 0) or not np.allclose(d, d[0], rtol=1e-6, atol=0):
            raise ConfigError("ScheduledGrid: theta_grid must be uniform and increasing ((4.22)).")
        if rt.shape != (2,) or not rt[1] > rt[0]:
            raise ConfigError(f"ScheduledGrid: rate_pair must be (theta_d1, theta_d2) with theta_d2 > theta_d1; got {rt}.")
        _, ny, _ = grid_array_shapes(A, B, C, D, q, nu=1, owner="ScheduledGrid")
        require_positive("T", self.T)
        for k, v in (("theta_grid", th), ("rate_pair", rt), ("A", A), ("B", B), ("C", C), ("D", D)):
            object.__setattr__(self, k, v)
        object.__setattr__(self, "inputs", _check_inputs(self.inputs, ny))

    @classmethod
    def from_object(cls, obj: object, *, inputs: tuple[str, ...] | None = None,
                    name: str | None = None) -> "ScheduledGrid":
        """Wrap an interpolated-controller object holding the grid arrays.

        Needs ``theta_grid``, discrete ``A, B, C, D`` of shape (q, 2, ...) and
        ``T``; the rate pair is read from ``rate_pair``, ``rate_bounds`` or
        ``theta_d``; input names from ``inputs`` or ``input_names``.
        """
        rate = None
        for attr in ("rate_pair", "rate_bounds", "theta_d", "rate_grid"):
            if getattr(obj, attr, None) is not None:
                rate = np.asarray(getattr(obj, attr), dtype=float)
                break
        if rate is None:
            raise ConfigError(f"ScheduledGrid.from_object: {type(obj).__name__} has no rate pair "
                              "(rate_pair / rate_bounds / theta_d).")
        names = inputs or getattr(obj, "inputs", None) or getattr(obj, "input_names", None) or ("r", "e_J")
        nm = name or str(getattr(obj, "name", None) or "GS")
        A = np.asarray(obj.A, dtype=float)
        B = np.asarray(obj.B, dtype=float)
        C = np.asarray(obj.C, dtype=float)
        D = np.asarray(obj.D, dtype=float)
        if C.ndim == 3:
            C = C[:, :, None, :]
        if D.ndim == 3:
            D = D[:, :, None, :]
        return cls(np.asarray(obj.theta_grid, dtype=float), rate, A, B, C, D, float(obj.T), tuple(names), nm)

    @property
    def n_states(self) -> int:
        return self.A.shape[2]

    @property
    def scheduled(self) -> bool:
        return True

    @property
    def theta_range(self) -> tuple[float, float]:
        """Scheduling range [theta_1, theta_q] [m]."""
        return float(self.theta_grid[0]), float(self.theta_grid[-1])

    def grid_arrays(self) -> GridArrays:
        return GridArrays(self.A, self.B, self.C, self.D, self.theta_grid, self.rate_pair)

    def matrices(self, theta: float, rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Interpolated (A, B, C, D) at (theta, rate) by (4.24)-(4.28) (clamped to the grid)."""
        i, eta, eta_d = grid_weights(self.theta_grid, self.rate_pair, theta, rate)
        return tuple(blend(M, i, eta, eta_d) for M in (self.A, self.B, self.C, self.D))  # type: ignore[return-value]

    def initial_state(self, y0: np.ndarray, *, theta: float, rate: float = 0.0) -> np.ndarray:
        """Initial state per Section 4.1.2 with the matrices at (theta, rate)."""
        A, B, C, D = self.matrices(theta, rate)
        return steady_initial_state(A, B, C, D, np.asarray(y0, float))


def as_position_controller(obj: object, *, inputs: tuple[str, ...] | None = None) -> PositionController:
    """Return ``obj`` if it implements :class:`PositionController`, else wrap it.

    Objects with discrete ``A, B, C, D, T`` are wrapped in :class:`DiscreteLTI`; an object with a
    ``position_controller()`` method (a stored design, :class:`gantry.io.controller_store.StoredDesign`)
    gives its own.
    """
    if isinstance(obj, (DiscreteLTI, ScheduledGrid)):
        return obj
    if isinstance(obj, PositionController):
        return obj
    if callable(getattr(obj, "position_controller", None)):
        return as_position_controller(obj.position_controller(), inputs=inputs)
    if all(hasattr(obj, a) for a in ("A", "B", "C", "D", "T")):
        A = np.asarray(getattr(obj, "A"))
        if A.ndim == 2:
            return DiscreteLTI.from_object(obj, inputs=inputs or ("r", "e_J"))
        if A.ndim == 4 and hasattr(obj, "theta_grid"):
            return ScheduledGrid.from_object(obj, inputs=inputs)
    raise ConfigError(
        f"controller: an object of type {type(obj).__name__} is not a position controller; "
        "pass a DiscreteLTI, a ScheduledGrid, or an object with discrete A, B, C, D, T.")
