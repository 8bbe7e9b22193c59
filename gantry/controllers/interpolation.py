"""Online interpolation of gain-scheduled controllers, thesis Section 4.2.2, (4.22)-(4.28).

Offline, the LPV controller (4.14) is evaluated by (4.17)-(4.21) on a uniform
grid theta_1 < ... < theta_q (4.22) at the two rate bounds theta_d1 = nu_lo,
theta_d2 = nu_hi, and each of the 2q LTI controllers K_ij (4.23) is
discretized (ZOH (3.14) or Tustin). Online, with

.. math::

    \\kappa = \\lfloor (\\theta - \\theta_1)/\\Delta\\theta \\rfloor + 1,\\quad
    \\eta = \\frac{\\theta - \\theta_\\kappa}{\\theta_{\\kappa+1} - \\theta_\\kappa},\\quad
    \\eta_d = \\frac{\\dot\\theta - \\theta_{d1}}{\\theta_{d2} - \\theta_{d1}}

(4.24)-(4.26; the thesis prints theta(t) in the numerator of (4.26), a typo
for theta_dot(t)), the matrices are

.. math::

    K(\\theta, \\dot\\theta) = (1-\\eta_d)((1-\\eta)K_{\\kappa,1} + \\eta K_{\\kappa+1,1})
                           + \\eta_d((1-\\eta)K_{\\kappa,2} + \\eta K_{\\kappa+1,2}) . \\qquad (4.28)

At theta = theta_q the last interval is used with eta = 1. Outside
[theta_1, theta_q] or beyond the rate bounds the controller either raises
:class:`~gantry.errors.ParameterError` or clamps with a
:class:`~gantry.errors.GantryWarning` (``out_of_range``); it never
extrapolates silently.

The arrays are plain float64 C-contiguous, for numba kernels:
``A[i, j]`` is A_K(theta_i, theta_dj) (discrete), i = 0..q-1, j = 0 (nu_lo), 1 (nu_hi).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from gantry._validate import require_finite, require_int_at_least, require_one_of, require_positive
from gantry.errors import DimensionError, GantryWarning, ParameterError
from gantry.systems.grid import blend, grid_weights  # (4.24)-(4.28): the one implementation

__all__ = ["InterpolatedController", "build_interpolated_controller", "interpolation_error", "grid_array_shapes",
           "InterpolationErrorRecord"]

MatrixFn = Callable[[float, float], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


def _c(a: np.ndarray) -> np.ndarray:
    out = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
    out.setflags(write=False)
    return out


def grid_array_shapes(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, q: int, *,
                      nu: int | None = None, owner: str = "") -> tuple[int, int, int]:
    """Check the shapes of the 2q controller matrices (4.23), stacked as (q, 2, ...); return (n_K, n_y, n_u).

    ``A`` (q, 2, n_K, n_K), ``B`` (q, 2, n_K, n_y), ``C`` (q, 2, n_u, n_K),
    ``D`` (q, 2, n_u, n_y); ``nu`` fixes n_u. Raises DimensionError naming
    ``owner`` and the offending array.
    """
    pre = f"{owner}: " if owner else ""
    if A.ndim != 4 or A.shape[:2] != (q, 2) or A.shape[2] != A.shape[3]:
        raise DimensionError(f"{pre}A must have shape (q, 2, nk, nk) = ({q}, 2, nk, nk); got {A.shape}.")
    nk = A.shape[2]
    if B.ndim != 4 or B.shape[:3] != (q, 2, nk):
        raise DimensionError(f"{pre}B must have shape ({q}, 2, {nk}, ny); got {B.shape}.")
    ny = B.shape[3]
    if C.ndim != 4 or C.shape[:2] != (q, 2) or C.shape[3] != nk or (nu is not None and C.shape[2] != nu):
        raise DimensionError(f"{pre}C must have shape ({q}, 2, {'nu' if nu is None else nu}, {nk}); got {C.shape}.")
    nu = C.shape[2]
    if D.shape != (q, 2, nu, ny):
        raise DimensionError(f"{pre}D must have shape ({q}, 2, {nu}, {ny}); got {D.shape}.")
    return nk, ny, nu


@dataclass(frozen=True, eq=False)
class InterpolatedController:
    """The 2q pre-computed discrete controllers (4.23) and the interpolation (4.24)-(4.28).

    Attributes
    ----------
    theta_grid : (q,) array
        Uniform grid theta_1 < ... < theta_q (4.22).
    rate_bounds : (float, float)
        (theta_d1, theta_d2) = (nu_lo, nu_hi), nu_lo < nu_hi.
    A, B, C, D : arrays (q, 2, nk, nk), (q, 2, nk, ny), (q, 2, nu, nk), (q, 2, nu, ny)
        Discrete controller matrices K_ij (4.23).
    T : float
        Sampling time [s].
    input_names, output_names : tuple of str
        Controller inputs y (e.g. ("r", "e_J")) and outputs u (("u_K",)).
    method : str
        Discretization used ("zoh" (3.14), "tustin", or "continuous").
    out_of_range : {"raise", "clamp"}
        Behaviour outside the grid / rate bounds.
    theta_name : str
        Name of the scheduling parameter (``"x_H"``).
    """

    theta_grid: np.ndarray
    rate_bounds: tuple[float, float]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    T: float
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    method: str = "zoh"
    out_of_range: str = "raise"
    theta_name: str = "x_H"

    def __post_init__(self) -> None:
        g = np.asarray(self.theta_grid, dtype=float).ravel()
        q = g.size
        if q < 2:
            raise DimensionError(f"theta_grid needs at least 2 points (4.22); got {q}.")
        d = np.diff(g)
        if np.any(d <= 0):
            raise ParameterError(f"The 'theta_grid' parameter must be strictly increasing. Got {g.tolist()} instead.")
        if np.max(np.abs(d - d.mean())) > 1e-9 * max(1.0, abs(d.mean())) * 1e3:
            raise ParameterError("The 'theta_grid' parameter must be uniform (4.22) for the index formula (4.24). "
                                 f"Got spacings from {d.min()} to {d.max()} instead.")
        lo, hi = (require_finite("rate bound", v) for v in self.rate_bounds)
        if not lo < hi:
            raise ParameterError(f"The 'rate_bounds' parameter must satisfy nu_lo < nu_hi. Got {self.rate_bounds!r} instead.")
        A, B, C, D = (np.asarray(M, dtype=float) for M in (self.A, self.B, self.C, self.D))
        nk, ny, nu = grid_array_shapes(A, B, C, D, q)
        for name, M in (("A", A), ("B", B), ("C", C), ("D", D)):
            if not np.all(np.isfinite(M)):
                raise DimensionError(f"{name} contains non-finite entries.")
        if len(self.input_names) != ny or len(self.output_names) != nu:
            raise DimensionError(f"input_names must have {ny} and output_names {nu} entries; got "
                                 f"{list(self.input_names)}, {list(self.output_names)}.")
        require_one_of("out_of_range", self.out_of_range, ["raise", "clamp"])
        require_positive("T", self.T)
        set_ = object.__setattr__
        set_(self, "theta_grid", _c(g))
        set_(self, "rate_bounds", (lo, hi))
        for name, M in (("A", A), ("B", B), ("C", C), ("D", D)):
            set_(self, name, _c(M))
        set_(self, "input_names", tuple(self.input_names))
        set_(self, "output_names", tuple(self.output_names))

    # ------------------------------------------------------------ sizes
    @property
    def q(self) -> int:
        """Number of grid points q (4.22)."""
        return int(self.theta_grid.size)

    @property
    def n(self) -> int:
        """Controller order nk."""
        return int(self.A.shape[2])

    # --------------------------------------------------------- weights
    def weights(self, theta: float, theta_dot: float) -> tuple[int, float, float]:
        """(kappa, eta, eta_d) of (4.24)-(4.26); kappa is 0-based here (theta_kappa = theta_grid[kappa]).

        Raises ParameterError (or clamps with a GantryWarning, ``out_of_range="clamp"``)
        when theta is outside [theta_1, theta_q] or theta_dot outside the rate bounds.
        """
        th = require_finite(self.theta_name, theta)
        thd = require_finite(f"{self.theta_name}_dot", theta_dot)
        g = self.theta_grid
        lo, hi = self.rate_bounds
        tol = 1e-12 * max(1.0, abs(g[-1]))
        problems = []
        if th < g[0] - tol or th > g[-1] + tol:
            problems.append(f"{self.theta_name} = {th} outside [{g[0]}, {g[-1]}]")
        if thd < lo - 1e-12 * max(1.0, abs(lo)) or thd > hi + 1e-12 * max(1.0, abs(hi)):
            problems.append(f"{self.theta_name}_dot = {thd} outside [{lo}, {hi}]")
        if problems:
            msg = "; ".join(problems)
            if self.out_of_range == "raise":
                raise ParameterError(f"Interpolated controller (4.24)-(4.26): {msg}. Extrapolation is not allowed.")
            warnings.warn(f"Interpolated controller: {msg}; clamped to the grid.", GantryWarning, stacklevel=3)
            th = min(max(th, g[0]), g[-1])
            thd = min(max(thd, lo), hi)
        return grid_weights(g, (lo, hi), th, thd)

    def matrices(self, theta: float, theta_dot: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Discrete (A_K, B_K, C_K, D_K) at (theta, theta_dot) by (4.28).

        Parameters
        ----------
        theta : float
            Scheduling parameter (head position x_H [m]).
        theta_dot : float
            Its rate [m/s]; 0 gives the frozen-parameter controller, i.e.
            eta_d = -theta_d1 / (theta_d2 - theta_d1) (end of Section 4.2.2).
        """
        k, eta, ed = self.weights(theta, theta_dot)
        return tuple(blend(M, k, eta, ed) for M in (self.A, self.B, self.C, self.D))  # type: ignore[return-value]

    def initial_state(self, y0: Sequence[float] | np.ndarray, theta: float) -> np.ndarray:
        """Initial controller state xi_0 by the rule of Section 4.1.2 (frozen theta, theta_dot = 0).

        xi_0 is the least-squares solution of [I - A; C] xi = [B y0; -D y0]:
        u_K(t0) = 0 and xi_1 = xi_0 for the initial controller input y0
        (e.g. [r(t0), 0] with the joint at rest at y_J = r(t0)).
        """
        y = np.asarray(y0, dtype=float).reshape(-1)
        if y.size != len(self.input_names):
            raise DimensionError(f"y0 must have {len(self.input_names)} entries {list(self.input_names)}; "
                                 f"got {y.size}.")
        A, B, C, D = self.matrices(theta, 0.0)
        n = self.n
        if self.method == "continuous":
            M = np.vstack([A, C])
            rhs = np.concatenate([-B @ y, -D @ y])
        else:
            M = np.vstack([np.eye(n) - A, C])
            rhs = np.concatenate([B @ y, -D @ y])
        s = np.linalg.norm(M, axis=1)
        s[s == 0] = 1.0
        xi, *_ = np.linalg.lstsq(M / s[:, None], rhs / s, rcond=None)
        return xi

    def to_record(self) -> dict[str, Any]:
        """JSON-able description (no matrices)."""
        return {"q": self.q, "theta_name": self.theta_name, "theta_range": [float(self.theta_grid[0]),
                float(self.theta_grid[-1])], "rate_bounds": list(self.rate_bounds), "order": self.n,
                "T": self.T, "method": self.method, "inputs": list(self.input_names),
                "outputs": list(self.output_names)}


def _discretize(A, B, C, D, T: float, method: str):
    import control

    if method == "continuous":
        return A, B, C, D
    from gantry.controllers.discretize import discretize

    Kd = discretize(control.ss(A, B, C, D), T, method=method)
    return (np.asarray(Kd.A, float), np.asarray(Kd.B, float), np.asarray(Kd.C, float), np.asarray(Kd.D, float))


def build_interpolated_controller(fn: MatrixFn, *, theta_grid: Sequence[float],
                                  rate_bounds: tuple[float, float], T: float = 1e-4, method: str = "zoh",
                                  input_names: Sequence[str], output_names: Sequence[str] = ("u_K",),
                                  out_of_range: str = "raise", theta_name: str = "x_H") -> InterpolatedController:
    """Evaluate and discretize the 2q controllers (4.23).

    Parameters
    ----------
    fn : callable
        ``fn(theta, theta_dot) -> (A_K, B_K, C_K, D_K)`` continuous, by (4.17)-(4.21).
    theta_grid : sequence of float
        Uniform grid (4.22), e.g. 0.2:0.01:0.6 (q = 41).
    rate_bounds : (float, float)
        (theta_d1, theta_d2), e.g. (-3.5, 3.5) m/s.
    T : float
        Sampling time [s] (thesis: 1e-4).
    method : {"zoh", "tustin", "continuous"}
        ZOH (3.14), trapezoidal (Tustin), or no discretization.
    input_names, output_names : sequence of str
    out_of_range : {"raise", "clamp"}
    theta_name : str
    """
    require_one_of("method", method, ["zoh", "tustin", "continuous"])
    require_positive("T", T)
    g = np.asarray(theta_grid, dtype=float).ravel()
    require_int_at_least("q", int(g.size), 2)
    mats: list[list[tuple[np.ndarray, ...]]] = []
    for th in g:
        row = []
        for thd in rate_bounds:
            row.append(_discretize(*fn(float(th), float(thd)), T, method))
        mats.append(row)
    stack = [np.array([[m[k] for m in row] for row in mats]) for k in range(4)]
    return InterpolatedController(theta_grid=g, rate_bounds=tuple(rate_bounds), A=stack[0], B=stack[1],
                                  C=stack[2], D=stack[3], T=float(T), input_names=tuple(input_names),
                                  output_names=tuple(output_names), method=method, out_of_range=out_of_range,
                                  theta_name=theta_name)


@dataclass(frozen=True)
class InterpolationErrorRecord:
    """Interpolation error (4.28) against the exact controller (4.18)-(4.21).

    ``relative_error`` = max entry error over all test points and all of
    A, B, C, D, divided by the largest entry of the exact matrices.
    """

    q: int
    method: str
    relative_error: float
    max_abs_error: float
    max_entry: float
    n_test_points: int


def interpolation_error(fn: MatrixFn, *, q: int, theta_range: tuple[float, float],
                        rate_bounds: tuple[float, float], T: float = 1e-4, method: str = "continuous",
                        n_test: int = 3) -> InterpolationErrorRecord:
    """Max error of (4.28) between the grid points, relative to the largest exact entry.

    Test points: ``n_test`` interior points of each of the q - 1 intervals
    (midpoint included for odd n_test), at theta_dot = nu_lo, 0 and nu_hi.
    """
    require_int_at_least("q", q, 2)
    require_int_at_least("n_test", n_test, 1)
    g = np.linspace(theta_range[0], theta_range[1], q)
    ctrl = build_interpolated_controller(fn, theta_grid=g, rate_bounds=rate_bounds, T=T, method=method,
                                         input_names=[f"y{i}" for i in range(fn(g[0], 0.0)[1].shape[1])],
                                         output_names=[f"u{i}" for i in range(fn(g[0], 0.0)[2].shape[0])])
    fr = (np.arange(1, n_test + 1) / (n_test + 1))
    err = 0.0
    big = 0.0
    npts = 0
    for i in range(q - 1):
        for f in fr:
            th = g[i] + f * (g[i + 1] - g[i])
            for thd in (rate_bounds[0], 0.0, rate_bounds[1]):
                exact = _discretize(*fn(float(th), float(thd)), T, method)
                approx = ctrl.matrices(th, thd)
                err = max(err, max(float(np.max(np.abs(a - e))) for a, e in zip(approx, exact)))
                big = max(big, max(float(np.max(np.abs(e))) for e in exact))
                npts += 1
    return InterpolationErrorRecord(q=q, method=method, relative_error=err / big if big > 0 else 0.0,
                                    max_abs_error=err, max_entry=big, n_test_points=npts)
