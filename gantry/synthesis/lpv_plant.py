"""Gridded LPV generalized plants G(theta) (4.12) with parameter and rate bounds (4.13).

One object holds a parameter-varying generalized plant sampled on a tensor grid
of scheduling-parameter values: the parameter names, their bounds
theta_i in [theta_lo, theta_hi] and rate bounds d theta_i/dt in [nu_lo, nu_hi]
(4.13), the grid points, and one :class:`~gantry.synthesis.plant.GeneralizedPlant`
per grid point (all with the same dimensions and signal names). Plants are
addressed by parameter *name*, never by position. An optional evaluator
``theta -> GeneralizedPlant`` lets the grid be re-sampled (dense-grid
verification, Section 4.2.1).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from gantry._validate import require_finite
from gantry.errors import DimensionError, ParameterError
from gantry.synthesis.plant import GeneralizedPlant

__all__ = ["SchedulingParameter", "GriddedLPVPlant", "PlantStack"]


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


@dataclass(frozen=True)
class PlantStack:
    """Matrices of a gridded plant stacked along a leading grid axis (G, ., .)."""

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray
    D12: np.ndarray
    D21: np.ndarray
    D22: np.ndarray


@dataclass(frozen=True, eq=False)
class GriddedLPVPlant:
    """A generalized plant G(theta) (4.12) on a tensor grid of theta values.

    Parameters
    ----------
    parameters : sequence of SchedulingParameter
        Names, bounds and rate bounds (4.13).
    grid : mapping name -> sequence of float
        Strictly increasing grid points of each parameter, inside its bounds.
    plants : sequence of GeneralizedPlant
        One plant per grid point, in C order over ``grid`` (last parameter
        fastest); all with equal dimensions and signal names.
    evaluator : callable, optional
        ``evaluator({name: value}) -> GeneralizedPlant`` used by
        :meth:`evaluate` and :meth:`resample`.
    """

    parameters: tuple[SchedulingParameter, ...]
    grid: Mapping[str, np.ndarray]
    plants: tuple[GeneralizedPlant, ...]
    evaluator: Callable[[Mapping[str, float]], GeneralizedPlant] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        params = tuple(self.parameters)
        if not params:
            raise DimensionError("An LPV plant needs at least one scheduling parameter; got none.")
        names = [p.name for p in params]
        if len(set(names)) != len(names):
            raise DimensionError(f"Scheduling parameter names must be unique; got {names}.")
        unknown = sorted(set(self.grid) - set(names))
        missing = [n for n in names if n not in self.grid]
        if unknown or missing:
            raise DimensionError(f"grid keys must be the parameter names {names}; unknown {unknown}, missing {missing}.")
        grid: dict[str, np.ndarray] = {}
        for p in params:
            g = np.asarray(self.grid[p.name], dtype=float).ravel()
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
            grid[p.name] = g
        plants = tuple(self.plants)
        n_expected = int(np.prod([grid[n].size for n in names]))
        if len(plants) != n_expected:
            raise DimensionError(f"Expected {n_expected} plants (one per grid point); got {len(plants)}.")
        ref = plants[0]
        for k, P in enumerate(plants):
            if not isinstance(P, GeneralizedPlant):
                raise DimensionError(f"plants[{k}] must be a GeneralizedPlant; got {type(P).__name__}.")
            if (P.n, P.nw, P.nu, P.nz, P.ny) != (ref.n, ref.nw, ref.nu, ref.nz, ref.ny):
                raise DimensionError(
                    f"plants[{k}] has dimensions (n, nw, nu, nz, ny) = {(P.n, P.nw, P.nu, P.nz, P.ny)}; "
                    f"plants[0] has {(ref.n, ref.nw, ref.nu, ref.nz, ref.ny)}.")
            if (P.w_names, P.u_names, P.z_names, P.y_names) != (ref.w_names, ref.u_names, ref.z_names, ref.y_names):
                raise DimensionError(f"plants[{k}] has different signal names than plants[0].")
        object.__setattr__(self, "parameters", params)
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "plants", plants)

    # ----------------------------------------------------------- construction
    @classmethod
    def from_function(cls, evaluator: Callable[[Mapping[str, float]], GeneralizedPlant],
                      parameters: Sequence[SchedulingParameter],
                      grid: Mapping[str, Sequence[float]]) -> "GriddedLPVPlant":
        """Sample ``evaluator`` on the tensor ``grid`` (4.12)."""
        params = tuple(parameters)
        names = [p.name for p in params]
        axes = [np.asarray(grid[n], dtype=float).ravel() for n in names] if set(names) <= set(grid) else None
        if axes is None:
            raise DimensionError(f"grid must have the keys {names}; got {sorted(grid)}.")
        plants = tuple(evaluator(dict(zip(names, pt))) for pt in itertools.product(*axes))
        return cls(parameters=params, grid={n: a for n, a in zip(names, axes)}, plants=plants, evaluator=evaluator)

    def resample(self, grid: Mapping[str, Sequence[float]]) -> "GriddedLPVPlant":
        """The same LPV plant on another grid (needs ``evaluator``)."""
        if self.evaluator is None:
            raise DimensionError("This GriddedLPVPlant has no evaluator; it cannot be re-sampled.")
        return GriddedLPVPlant.from_function(self.evaluator, self.parameters, grid)

    def with_parameters(self, parameters: Sequence[SchedulingParameter]) -> "GriddedLPVPlant":
        """The same samples with other bounds / rate bounds (names must match)."""
        return GriddedLPVPlant(parameters=tuple(parameters), grid=self.grid, plants=self.plants,
                               evaluator=self.evaluator)

    def transformed(self, scaling) -> "GriddedLPVPlant":
        """The same LPV plant in the coordinates of a :class:`~gantry.synthesis.scaling.PlantScaling`.

        Every sample (and the evaluator) is mapped by ``scaling.apply``; the
        rate bounds become per scaled time unit (``theta_dot / omega0``, since
        ``s = omega0 s_s``). One transform for all grid points keeps X(theta),
        Y(theta) and their derivatives in common coordinates.
        """
        w0 = float(scaling.omega0)
        params = tuple(replace(p, rate_bounds=tuple(float(r) / w0 for r in p.rate_bounds)) for p in self.parameters)
        ev = self.evaluator
        return GriddedLPVPlant(parameters=params, grid=self.grid, plants=tuple(scaling.apply(P) for P in self.plants),
                               evaluator=None if ev is None else (lambda th: scaling.apply(ev(th))))

    # ------------------------------------------------------------- properties
    @property
    def names(self) -> tuple[str, ...]:
        """Scheduling parameter names, in grid order."""
        return tuple(p.name for p in self.parameters)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (points per parameter)."""
        return tuple(self.grid[n].size for n in self.names)

    @property
    def size(self) -> int:
        """Number of grid points G."""
        return len(self.plants)

    @property
    def points(self) -> np.ndarray:
        """All grid points as an array (G, n_parameters), C order."""
        return np.array(list(itertools.product(*(self.grid[n] for n in self.names))), dtype=float).reshape(
            self.size, len(self.names))

    @property
    def rate_vertices(self) -> np.ndarray:
        """Vertices of the rate box Theta_d (4.13), array (2**n_parameters, n_parameters).

        Duplicates are removed (a parameter with nu_lo == nu_hi contributes one value).
        """
        axes = [sorted(set(p.rate_bounds)) for p in self.parameters]
        return np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, len(axes))

    @property
    def template(self) -> GeneralizedPlant:
        """The first plant (dimensions and signal names)."""
        return self.plants[0]

    def parameter(self, name: str) -> SchedulingParameter:
        """The SchedulingParameter called ``name``."""
        for p in self.parameters:
            if p.name == name:
                return p
        raise ParameterError(f"Unknown scheduling parameter {name!r}; known: {list(self.names)}.")

    # ------------------------------------------------------------- evaluation
    def _check_theta(self, theta: Mapping[str, float]) -> dict[str, float]:
        unknown = sorted(set(theta) - set(self.names))
        missing = [n for n in self.names if n not in theta]
        if unknown or missing:
            raise ParameterError(f"theta must give {list(self.names)}; unknown {unknown}, missing {missing}.")
        return {n: require_finite(n, theta[n]) for n in self.names}

    def index(self, **theta: float) -> int:
        """Flat index of the grid point ``theta`` (exact match, relative tol 1e-9)."""
        th = self._check_theta(theta)
        idx = []
        for n in self.names:
            g = self.grid[n]
            k = int(np.argmin(np.abs(g - th[n])))
            if abs(g[k] - th[n]) > 1e-9 * max(1.0, abs(th[n])):
                raise ParameterError(f"{n} = {th[n]} is not a grid point; grid: {g.tolist()}.")
            idx.append(k)
        return int(np.ravel_multi_index(tuple(idx), self.shape))

    def at(self, **theta: float) -> GeneralizedPlant:
        """The plant at a grid point, addressed by name: ``lpv.at(x_H=0.3)``."""
        return self.plants[self.index(**theta)]

    def evaluate(self, **theta: float) -> GeneralizedPlant:
        """The plant at any theta inside the bounds (uses ``evaluator``)."""
        th = self._check_theta(theta)
        for p in self.parameters:
            lo, hi = p.bounds
            if not lo <= th[p.name] <= hi:
                raise ParameterError(f"The '{p.name}' parameter must lie in [{lo}, {hi}] (4.13). "
                                     f"Got {th[p.name]} instead.")
        if self.evaluator is None:
            return self.at(**th)
        return self.evaluator(th)

    def stacked(self) -> PlantStack:
        """All plant matrices stacked along axis 0 (G, ., .), float64 contiguous."""
        get = lambda name: np.ascontiguousarray(np.stack([getattr(P, name) for P in self.plants]))  # noqa: E731
        return PlantStack(*(get(k) for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")))
