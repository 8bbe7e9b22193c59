"""Anything that varies with the scheduling parameter, on a grid (LPVTools' ``pgrid`` + ``pss``/``pmat`` idea).

* :class:`SchedulingParameter` -- one parameter theta_i with its bounds and
  rate bounds (4.13), e.g. the head position ``x_H`` in [0.18, 0.65] m with
  |x_H_dot| <= 3.5 m/s (4.30).
* :class:`SchedulingGrid` -- a tensor grid of parameter values (the design grid
  (4.30), the dense verification grid of Section 4.2.3, the controller grid
  (4.22)); its rate vertices are the corners of the rate box. The grid with no
  parameter has one point: the LTI case.
* :class:`Gridded` -- one object per grid point (plants (4.12), controllers,
  closed loops, numbers), addressed by parameter *name*, never by position, with
  ``.at(x_H=0.3)``, ``.map(f)`` and, when an evaluator is known, ``.evaluate``
  between grid points and ``.resample`` on another grid.

The interpolation of the controller grid, (4.24)-(4.28), is written once, here:
:func:`grid_weights` and :func:`blend` (vectorized; the simulation kernel has a
compiled copy of the same arithmetic, compared with these in the tests).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, Callable, Generic, Iterator, Mapping, Sequence, TypeVar

import numpy as np

from gantry._validate import require_finite
from gantry.errors import DimensionError, ParameterError
from gantry.systems.plant import BLOCKS, GeneralizedPlant

__all__ = ["SchedulingParameter", "SchedulingGrid", "Gridded", "grid_weights", "blend"]

T = TypeVar("T")
U = TypeVar("U")


@dataclass(frozen=True)
class SchedulingParameter:
    """One scheduling parameter theta_i with bounds (4.13).

    Attributes
    ----------
    name : str
        Parameter name, e.g. ``"x_H"``.
    bounds : tuple of float
        (theta_lo, theta_hi), theta_lo < theta_hi, the range in which the LPV
        model (and any grid on it) is valid.
    rate_bounds : tuple of float
        (nu_lo, nu_hi), nu_lo <= nu_hi, bounds of d theta / dt (4.13). Use
        (0.0, 0.0) for a parameter that is frozen (slowly varying).
    unit : str
        Unit for messages (``"m"``).
    """

    name: str
    bounds: tuple[float, float]
    rate_bounds: tuple[float, float]
    unit: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"The parameter 'name' must be an identifier string. Got {self.name!r} instead.")
        lo, hi = (require_finite(f"{self.name} bound", b) for b in self.bounds)
        if not lo < hi:
            raise ParameterError(
                f"The '{self.name}' bounds must satisfy theta_lo < theta_hi (4.13). Got {self.bounds!r} instead.")
        nlo, nhi = (require_finite(f"{self.name} rate bound", b) for b in self.rate_bounds)
        if not nlo <= nhi:
            raise ParameterError(
                f"The '{self.name}' rate bounds must satisfy nu_lo <= nu_hi (4.13). Got {self.rate_bounds!r} instead.")
        object.__setattr__(self, "bounds", (lo, hi))
        object.__setattr__(self, "rate_bounds", (nlo, nhi))

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict."""
        return {"name": self.name, "bounds": list(self.bounds), "rate_bounds": list(self.rate_bounds),
                "unit": self.unit}


class SchedulingGrid(Mapping[str, np.ndarray]):
    """A tensor grid of scheduling-parameter values, with the parameters' bounds and rate bounds (4.13).

    A mapping ``name -> points`` (``grid["x_H"]``). Grid points are ordered in C
    order over the parameters (last fastest). With no parameter the grid has one
    point (the LTI case).

    Parameters
    ----------
    parameters : sequence of SchedulingParameter
    points : mapping name -> sequence of float
        Strictly increasing points of each parameter, inside its bounds.

    Raises
    ------
    DimensionError, ParameterError
        Missing or unknown names, points not increasing or outside the bounds.
    """

    def __init__(self, parameters: Sequence[SchedulingParameter], points: Mapping[str, Sequence[float]]) -> None:
        params = tuple(parameters)
        names = [p.name for p in params]
        if len(set(names)) != len(names):
            raise DimensionError(f"Scheduling parameter names must be unique; got {names}.")
        unknown = sorted(set(points) - set(names))
        missing = [n for n in names if n not in points]
        if unknown or missing:
            raise DimensionError(f"grid keys must be the parameter names {names}; unknown {unknown}, missing {missing}.")
        axes: dict[str, np.ndarray] = {}
        for p in params:
            g = np.array(points[p.name], dtype=float).ravel()
            if g.size == 0 or not np.all(np.isfinite(g)):
                raise ParameterError(f"The '{p.name}' grid must be a non-empty finite sequence. Got {g!r} instead.")
            if np.any(np.diff(g) <= 0):
                raise ParameterError(f"The '{p.name}' grid must be strictly increasing. Got {g.tolist()} instead.")
            lo, hi = p.bounds
            tol = 1e-12 * max(1.0, abs(lo), abs(hi))
            if g[0] < lo - tol or g[-1] > hi + tol:
                raise ParameterError(
                    f"The '{p.name}' grid must lie in [{lo}, {hi}] (4.13). Got [{g[0]}, {g[-1]}] instead.")
            g.setflags(write=False)
            axes[p.name] = g
        self.parameters = params
        self._axes = axes

    # mapping ---------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._axes[name]
        except KeyError:
            raise ParameterError(f"Unknown scheduling parameter {name!r}; known: {list(self.names)}.") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.parameters)

    def __repr__(self) -> str:
        inner = ", ".join(f"{n}: {a.size} points in [{a[0]:g}, {a[-1]:g}]" for n, a in self._axes.items())
        return f"SchedulingGrid({inner or 'one point (LTI)'})"

    # properties --------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Scheduling parameter names, in grid order."""
        return tuple(p.name for p in self.parameters)

    @property
    def shape(self) -> tuple[int, ...]:
        """Points per parameter."""
        return tuple(self._axes[n].size for n in self.names)

    @property
    def size(self) -> int:
        """Number of grid points G (1 for the grid without parameters)."""
        return int(np.prod(self.shape)) if self.parameters else 1

    @property
    def points(self) -> np.ndarray:
        """All grid points as an array (G, n_parameters), C order."""
        return np.array(list(itertools.product(*(self._axes[n] for n in self.names))), dtype=float).reshape(
            self.size, len(self.names))

    @property
    def rate_vertices(self) -> np.ndarray:
        """Vertices of the rate box Theta_d (4.13), array (2**n_parameters, n_parameters).

        Duplicates are removed (a parameter with nu_lo == nu_hi contributes one value).
        """
        axes = [sorted(set(p.rate_bounds)) for p in self.parameters]
        return np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, len(axes))

    def parameter(self, name: str) -> SchedulingParameter:
        """The SchedulingParameter called ``name``."""
        for p in self.parameters:
            if p.name == name:
                return p
        raise ParameterError(f"Unknown scheduling parameter {name!r}; known: {list(self.names)}.")

    def is_uniform(self, *, rtol: float = 1e-6) -> bool:
        """True for one parameter on equally spaced points (what (4.24) needs)."""
        if len(self.parameters) != 1 or self.size < 2:
            return False
        d = np.diff(self._axes[self.names[0]])
        return bool(np.allclose(d, d[0], rtol=rtol, atol=0))

    # derived grids -------------------------------------------------------------
    def resample(self, points: Mapping[str, Sequence[float]]) -> "SchedulingGrid":
        """The same parameters on other points."""
        return SchedulingGrid(self.parameters, points)

    def with_parameters(self, parameters: Sequence[SchedulingParameter]) -> "SchedulingGrid":
        """The same points with other bounds / rate bounds (names must match)."""
        return SchedulingGrid(parameters, self._axes)

    # addressing ------------------------------------------------------------------
    def check_theta(self, theta: Mapping[str, float]) -> dict[str, float]:
        """``theta`` as ``{name: float}``, exactly the grid's names."""
        unknown = sorted(set(theta) - set(self.names))
        missing = [n for n in self.names if n not in theta]
        if unknown or missing:
            raise ParameterError(f"theta must give {list(self.names)}; unknown {unknown}, missing {missing}.")
        return {n: require_finite(n, theta[n]) for n in self.names}

    def index(self, **theta: float) -> int:
        """Flat index of the grid point ``theta`` (exact match, relative tol 1e-9)."""
        th = self.check_theta(theta)
        if not self.parameters:
            return 0
        idx = []
        for n in self.names:
            g = self._axes[n]
            k = int(np.argmin(np.abs(g - th[n])))
            if abs(g[k] - th[n]) > 1e-9 * max(1.0, abs(th[n])):
                raise ParameterError(f"{n} = {th[n]} is not a grid point; grid: {g.tolist()}.")
            idx.append(k)
        return int(np.ravel_multi_index(tuple(idx), self.shape))

    def require_inside(self, theta: Mapping[str, float]) -> dict[str, float]:
        """``theta`` checked against the parameters' bounds (4.13)."""
        th = self.check_theta(theta)
        for p in self.parameters:
            lo, hi = p.bounds
            if not lo <= th[p.name] <= hi:
                raise ParameterError(f"The '{p.name}' parameter must lie in [{lo}, {hi}] (4.13). "
                                     f"Got {th[p.name]} instead.")
        return th

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict: parameters and points."""
        return {"parameters": [p.to_record() for p in self.parameters],
                "points": {n: a.tolist() for n, a in self._axes.items()}}


def grid_weights(theta_grid: np.ndarray, rate_bounds: Sequence[float], theta: float | np.ndarray,
                 theta_dot: float | np.ndarray) -> tuple[Any, Any, Any]:
    """(kappa - 1, eta, eta_d) of (4.24)-(4.26) on a uniform grid, clamped to it (vectorized).

    .. math::

        \\kappa = \\lfloor (\\theta - \\theta_1)/\\Delta\\theta \\rfloor + 1,\\quad
        \\eta = \\frac{\\theta - \\theta_\\kappa}{\\theta_{\\kappa+1} - \\theta_\\kappa},\\quad
        \\eta_d = \\frac{\\dot\\theta - \\theta_{d1}}{\\theta_{d2} - \\theta_{d1}}

    kappa is 0-based; theta outside [theta_1, theta_q] gives the border cell with
    eta in {0, 1}, and eta_d is clamped to [0, 1]. Callers decide beforehand
    whether out-of-range values are an error, a warning or (the simulator)
    counted. (The thesis's (4.26) prints theta(t) in the numerator; theta_dot is
    meant.) Scalars in, scalars out; arrays in, arrays out.
    """
    g = np.asarray(theta_grid, dtype=float)
    q = g.size
    lo, hi = rate_bounds
    dth = (g[-1] - g[0]) / (q - 1)
    th = np.asarray(theta, dtype=float)
    kappa = np.clip(np.floor((th - g[0]) / dth).astype(int), 0, q - 2)           # (4.24), 0-based
    eta = np.clip((th - g[kappa]) / (g[kappa + 1] - g[kappa]), 0.0, 1.0)          # (4.25)
    eta_d = np.clip((np.asarray(theta_dot, dtype=float) - lo) / (hi - lo), 0.0, 1.0)  # (4.26), with theta_dot
    if th.ndim == 0:
        return int(kappa), float(eta), float(eta_d)
    return kappa, eta, eta_d


def blend(M: np.ndarray, kappa: Any, eta: Any, eta_d: Any) -> np.ndarray:
    """The two-dimensional interpolation (4.28) of a grid of matrices ``M[i, j]`` (shape (q, 2, ...)).

    .. math::

        K(\\theta, \\dot\\theta) = (1-\\eta_d)((1-\\eta)K_{\\kappa,1} + \\eta K_{\\kappa+1,1})
                               + \\eta_d((1-\\eta)K_{\\kappa,2} + \\eta K_{\\kappa+1,2})

    ``kappa, eta`` (and ``eta_d``) may be arrays of G points: the result is then (G, ...).
    """
    k = np.asarray(kappa)
    if k.ndim:
        extra = (slice(None),) + (None,) * (M.ndim - 2)
        eta = np.asarray(eta)[extra]
        ed = np.asarray(eta_d)
        eta_d = ed[extra] if ed.ndim else ed
    return ((1 - eta_d) * ((1 - eta) * M[kappa, 0] + eta * M[kappa + 1, 0])
            + eta_d * ((1 - eta) * M[kappa, 1] + eta * M[kappa + 1, 1]))


class Gridded(Generic[T]):
    """One value per point of a :class:`SchedulingGrid` (plants (4.12), closed loops, numbers ...).

    Parameters
    ----------
    grid : SchedulingGrid
    values : sequence
        One value per grid point, in C order over the grid (last parameter fastest).
    evaluator : callable, optional
        ``evaluator({name: value}) -> value`` at any theta inside the bounds (used by
        :meth:`evaluate` and :meth:`resample`), e.g. the plant at a frozen x_H.

    Notes
    -----
    A gridded generalized plant (all values :class:`~gantry.systems.plant.GeneralizedPlant`)
    must have the same dimensions and signal names at every point.
    """

    def __init__(self, grid: SchedulingGrid, values: Sequence[T],
                 evaluator: Callable[[Mapping[str, float]], T] | None = None) -> None:
        if not isinstance(grid, SchedulingGrid):
            raise DimensionError(f"Gridded: grid must be a SchedulingGrid; got {type(grid).__name__}.")
        if not grid.parameters:
            raise DimensionError("A gridded (parameter-varying) object needs at least one scheduling parameter.")
        vals = tuple(values)
        if len(vals) != grid.size:
            raise DimensionError(f"Expected {grid.size} values (one per grid point); got {len(vals)}.")
        _check_plants(vals)
        self.grid = grid
        self.values = vals
        self.evaluator = evaluator

    def __repr__(self) -> str:
        kind = type(self.values[0]).__name__ if self.values else "nothing"
        return f"Gridded({kind} on {self.grid!r})"

    def __len__(self) -> int:
        return len(self.values)

    def __iter__(self) -> Iterator[T]:
        return iter(self.values)

    # construction -------------------------------------------------------------
    @classmethod
    def sample(cls, evaluator: Callable[[Mapping[str, float]], T], grid: SchedulingGrid) -> "Gridded[T]":
        """``evaluator`` at every point of ``grid`` (4.12); the evaluator is kept."""
        names = grid.names
        values = tuple(evaluator(dict(zip(names, (float(v) for v in pt)))) for pt in grid.points)
        return cls(grid, values, evaluator=evaluator)

    def resample(self, points: Mapping[str, Sequence[float]]) -> "Gridded[T]":
        """The same object on other points of the same parameters (needs ``evaluator``)."""
        if self.evaluator is None:
            raise DimensionError("This Gridded object has no evaluator; it cannot be re-sampled.")
        return Gridded.sample(self.evaluator, self.grid.resample(points))

    def with_parameters(self, parameters: Sequence[SchedulingParameter]) -> "Gridded[T]":
        """The same values with other bounds / rate bounds (names must match)."""
        return Gridded(self.grid.with_parameters(parameters), self.values, self.evaluator)

    def map(self, f: Callable[[T], U]) -> "Gridded[U]":
        """``f`` applied at every grid point (and to the evaluator's values)."""
        ev = self.evaluator
        return Gridded(self.grid, tuple(f(v) for v in self.values),
                       evaluator=None if ev is None else (lambda th: f(ev(th))))

    # properties ------------------------------------------------------------------
    @property
    def parameters(self) -> tuple[SchedulingParameter, ...]:
        return self.grid.parameters

    @property
    def names(self) -> tuple[str, ...]:
        """Scheduling parameter names, in grid order."""
        return self.grid.names

    @property
    def shape(self) -> tuple[int, ...]:
        return self.grid.shape

    @property
    def size(self) -> int:
        """Number of grid points G."""
        return self.grid.size

    @property
    def points(self) -> np.ndarray:
        """Grid points (G, n_parameters), C order."""
        return self.grid.points

    @property
    def rate_vertices(self) -> np.ndarray:
        """Vertices of the rate box (4.13), (V, n_parameters)."""
        return self.grid.rate_vertices

    @property
    def template(self) -> T:
        """The first value (dimensions and signal names of a gridded plant)."""
        return self.values[0]

    def parameter(self, name: str) -> SchedulingParameter:
        return self.grid.parameter(name)

    # evaluation ------------------------------------------------------------------
    def index(self, **theta: float) -> int:
        """Flat index of the grid point ``theta``."""
        return self.grid.index(**theta)

    def at(self, **theta: float) -> T:
        """The value at a grid point, addressed by name: ``lpv.at(x_H=0.3)``."""
        return self.values[self.grid.index(**theta)]

    def evaluate(self, **theta: float) -> T:
        """The value at any theta inside the bounds (uses ``evaluator``; a grid point without one)."""
        th = self.grid.require_inside(theta)
        if self.evaluator is None:
            return self.at(**th)
        return self.evaluator(th)

    def stacked(self) -> dict[str, np.ndarray]:
        """The matrices of a gridded plant stacked along axis 0: ``{"A": (G, n, n), "B1": ..., "D22": ...}``."""
        return {k: np.ascontiguousarray(np.stack([getattr(P, k) for P in self.values])) for k in BLOCKS}


def _check_plants(values: tuple[Any, ...]) -> None:
    if not values or not isinstance(values[0], GeneralizedPlant):
        return
    ref = values[0]
    for k, P in enumerate(values):
        if not isinstance(P, GeneralizedPlant):
            raise DimensionError(f"values[{k}] must be a GeneralizedPlant like values[0]; got {type(P).__name__}.")
        if (P.n, P.nw, P.nu, P.nz, P.ny) != (ref.n, ref.nw, ref.nu, ref.nz, ref.ny):
            raise DimensionError(
                f"values[{k}] has dimensions (n, nw, nu, nz, ny) = {(P.n, P.nw, P.nu, P.nz, P.ny)}; "
                f"values[0] has {(ref.n, ref.nw, ref.nu, ref.nz, ref.ny)}.")
        if (P.w_names, P.u_names, P.z_names, P.y_names) != (ref.w_names, ref.u_names, ref.z_names, ref.y_names):
            raise DimensionError(f"values[{k}] has different signal names than values[0].")
