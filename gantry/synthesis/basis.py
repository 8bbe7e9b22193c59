"""Basis functions for the parameter-dependent LMI variables of Theorem 4.3.

A matrix variable is written X(theta) = sum_k f_k(theta) X_k. The thesis
uses the affine basis (4.29), X(theta) = X_0 + theta X_1, for X, Y, A_hat,
B_hat and C_hat. Each basis function carries its gradient, so the rate term
of (4.15) is

.. math::

    \\dot X(\\theta) = \\sum_k \\sum_i \\frac{\\partial f_k}{\\partial \\theta_i}
    \\dot\\theta_i \\, X_k .

Internally a normalized coordinate p = (theta - c) / s is used (same function
space as (4.29), better conditioned); the derivatives account for it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from gantry._validate import require_finite, require_int_at_least, require_positive
from gantry.errors import DimensionError, ParameterError

__all__ = ["BasisFunction", "Basis", "constant_basis", "affine_basis", "polynomial_basis"]


@dataclass(frozen=True)
class BasisFunction:
    """A scalar function f(theta) with its gradient.

    Attributes
    ----------
    name : str
        Label, e.g. ``"1"`` or ``"(x_H-0.415)/0.235"``.
    f : callable
        ``f(points) -> (G,)`` for points of shape (G, n_parameters).
    grad : callable
        ``grad(points) -> (G, n_parameters)``, partial derivatives of f.
    is_constant : bool
        True when grad is identically zero.
    """

    name: str
    f: Callable[[np.ndarray], np.ndarray]
    grad: Callable[[np.ndarray], np.ndarray]
    is_constant: bool = False


@dataclass(frozen=True)
class Basis:
    """An ordered set of basis functions over named parameters.

    Attributes
    ----------
    parameter_names : tuple of str
        Parameters the functions act on (the columns of ``points``).
    functions : tuple of BasisFunction
        f_1, ..., f_K.
    label : str
        Short description (``"affine"``, ``"constant"``, ``"quadratic"``).
    """

    parameter_names: tuple[str, ...]
    functions: tuple[BasisFunction, ...]
    label: str = "custom"

    def __post_init__(self) -> None:
        if not self.functions:
            raise DimensionError("A basis needs at least one function; got none.")
        object.__setattr__(self, "parameter_names", tuple(self.parameter_names))
        object.__setattr__(self, "functions", tuple(self.functions))

    def __len__(self) -> int:
        return len(self.functions)

    @property
    def is_constant(self) -> bool:
        """True if every function is constant (X(theta) = X)."""
        return all(fn.is_constant for fn in self.functions)

    def _points(self, points: np.ndarray | Mapping[str, float]) -> np.ndarray:
        if isinstance(points, Mapping):
            missing = [n for n in self.parameter_names if n not in points]
            if missing:
                raise ParameterError(f"Missing basis parameters {missing}; need {list(self.parameter_names)}.")
            points = np.array([[float(points[n]) for n in self.parameter_names]])
        P = np.atleast_2d(np.asarray(points, dtype=float))
        if P.shape[1] != len(self.parameter_names):
            raise DimensionError(
                f"points must have {len(self.parameter_names)} columns {list(self.parameter_names)}; got shape {P.shape}.")
        return P

    def values(self, points: np.ndarray | Mapping[str, float]) -> np.ndarray:
        """f_k at each point: array (G, K)."""
        P = self._points(points)
        return np.column_stack([np.broadcast_to(fn.f(P), (P.shape[0],)) for fn in self.functions])

    def gradients(self, points: np.ndarray | Mapping[str, float]) -> np.ndarray:
        """Partial derivatives d f_k / d theta_i: array (G, K, n_parameters)."""
        P = self._points(points)
        return np.stack([np.broadcast_to(fn.grad(P), P.shape) for fn in self.functions], axis=1)

    def rate_values(self, points: np.ndarray, rates: np.ndarray) -> np.ndarray:
        """d f_k/dt = grad f_k . theta_dot at paired points and rates: (G, K)."""
        P = self._points(points)
        R = np.atleast_2d(np.asarray(rates, dtype=float))
        if R.shape != P.shape:
            raise DimensionError(f"rates must have the shape of points {P.shape}; got {R.shape}.")
        return np.einsum("gkp,gp->gk", self.gradients(P), R)


def _const(G_: np.ndarray) -> np.ndarray:
    return np.ones(G_.shape[0])


def constant_basis(parameter_names: Sequence[str]) -> Basis:
    """The one-function basis f = 1: a parameter-independent variable."""
    names = tuple(parameter_names)
    one = BasisFunction("1", _const, lambda P: np.zeros_like(P), is_constant=True)
    return Basis(names, (one,), label="constant")


def _normalization(names: Sequence[str], center: Mapping[str, float] | None,
                   scale: Mapping[str, float] | None) -> tuple[np.ndarray, np.ndarray]:
    c = np.array([require_finite(f"center[{n}]", (center or {}).get(n, 0.0)) for n in names])
    s = np.array([require_positive(f"scale[{n}]", (scale or {}).get(n, 1.0)) for n in names])
    return c, s


def polynomial_basis(parameter_names: Sequence[str], degree: int, *,
                     center: Mapping[str, float] | None = None,
                     scale: Mapping[str, float] | None = None) -> Basis:
    """Monomials p_i^j, j = 0..degree, of p = (theta - center)/scale (no cross terms).

    ``degree = 1`` is the affine basis (4.29); ``degree = 2`` the quadratic one.
    """
    require_int_at_least("degree", degree, 0)
    names = tuple(parameter_names)
    c, s = _normalization(names, center, scale)
    funcs = [constant_basis(names).functions[0]]
    for i, n in enumerate(names):
        for j in range(1, degree + 1):
            def f(P: np.ndarray, i: int = i, j: int = j) -> np.ndarray:
                return ((P[:, i] - c[i]) / s[i]) ** j

            def g(P: np.ndarray, i: int = i, j: int = j) -> np.ndarray:
                out = np.zeros_like(P)
                out[:, i] = j * ((P[:, i] - c[i]) / s[i]) ** (j - 1) / s[i]
                return out

            label = f"(({n}-{c[i]:g})/{s[i]:g})" + (f"^{j}" if j > 1 else "")
            funcs.append(BasisFunction(label, f, g))
    return Basis(names, tuple(funcs), label={0: "constant", 1: "affine", 2: "quadratic"}.get(degree, f"poly{degree}"))


def affine_basis(parameter_names: Sequence[str], *, center: Mapping[str, float] | None = None,
                 scale: Mapping[str, float] | None = None) -> Basis:
    """Affine basis (4.29): X(theta) = X_0 + sum_i p_i X_i, p = (theta - c)/s."""
    return polynomial_basis(parameter_names, 1, center=center, scale=scale)
