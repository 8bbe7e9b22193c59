"""Mode shapes and natural frequencies of the beam with a joint mass (thesis 2.2.1).

The free vibration problem (2.4)-(2.6) of the Euler-Bernoulli beam that is
guided (zero slope) at the joint x = 0, carries the joint mass M_J there and is
free at the tip x = l has the eigenfunctions (2.7)-(2.8)

.. math::

    W_i(x) = c_{i,1}\\sin(\\alpha_i x) + c_{i,2}\\cos(\\alpha_i x)
           + c_{i,3}\\sinh(\\alpha_i x) + c_{i,4}\\cosh(\\alpha_i x),
    \\qquad \\omega_i = \\sqrt{E I_z / \\varrho A}\\,\\alpha_i^2,

where the alpha_i l are the roots of the frequency equation printed after
(2.7), and the c_{i,4} are fixed by the orthogonality/normalization (2.9).

Numerical choices (the thesis does not state them):

* Roots are bracketed by sign changes of the frequency equation divided by
  cosh(alpha l) (same roots, no overflow) on a grid of alpha l with step 0.02,
  then refined with :func:`scipy.optimize.brentq` (xtol 1e-14).
* The mode shape is computed in the numerically stable basis
  {sin(alpha x), cos(alpha x), exp(-alpha x), exp(alpha (x - l))} as the null
  vector of the 4 x 4 boundary-condition matrix (2.6); the thesis's
  coefficients c_{i,1..4} of (2.7) are derived from it (``BeamModes.c``).
  Direct evaluation of (2.7) would cancel sinh against cosh and lose about
  alpha l / ln(10) digits for high modes.
* Sign: each flexible mode is signed so that c_{i,4} > 0; this reproduces
  the signs printed in Table 2.2. The rigid mode is W_0 = 1/sqrt(M_J + rho_A l)
  (text after (2.9)), split as c_{0,2} = c_{0,4} = W_0 / 2 (Table 2.2).
* Normalization (2.9) uses composite Gauss-Legendre quadrature, 32 nodes per
  panel and max(2, ceil(alpha_N l / 4)) panels (exact to machine precision for
  these smooth functions).
* Note: (2.6) prints the second boundary condition with W''(0); the boundary
  condition (2.2) and the k-matrix after (2.8) both use W'''(0), which is
  what is implemented (EI W'''(0) - M_J omega^2 W(0) = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from gantry._validate import require_int_at_least, require_nonnegative
from gantry.errors import ParameterError, SolverError
from gantry.params import BeamParameters

__all__ = ["frequency_equation", "BeamModes", "beam_modes", "frequency_roots"]

_GRID_STEP = 0.02


def frequency_equation(alpha_l: float, mass_ratio: float) -> float:
    """Evaluate the frequency equation of the beam with joint mass (after (2.7)).

    .. math::

        f(\\alpha l) = \\sin(\\alpha l)\\cosh(\\alpha l) + \\cos(\\alpha l)\\sinh(\\alpha l)
          + \\alpha l \\frac{M_J}{\\varrho A l}\\,(1 + \\cos(\\alpha l)\\cosh(\\alpha l))

    Parameters
    ----------
    alpha_l : float
        Dimensionless wave number alpha * l [-].
    mass_ratio : float
        M_J / (rho_A l), joint mass over beam mass [-], >= 0.

    Returns
    -------
    float
        f(alpha l); zero at the eigenvalues alpha_i l.
    """
    z = float(alpha_l)
    mu = require_nonnegative("mass_ratio", mass_ratio)
    return (math.sin(z) * math.cosh(z) + math.cos(z) * math.sinh(z)
            + z * mu * (1.0 + math.cos(z) * math.cosh(z)))


def _scaled_frequency_equation(z: float, mu: float) -> float:
    """f(z) / cosh(z): same roots as :func:`frequency_equation`, bounded growth."""
    e = math.exp(-z)
    sech = 2.0 * e / (1.0 + e * e)
    return math.sin(z) + math.cos(z) * math.tanh(z) + z * mu * (sech + math.cos(z))


def _as_int(N: object) -> object:
    """Accept numpy integers as int (booleans stay rejected by require_int_at_least)."""
    return int(N) if isinstance(N, np.integer) else N


def frequency_roots(mass_ratio: float, N: int) -> np.ndarray:
    """Return the first N positive roots alpha_i l of the frequency equation (after (2.7)).

    Parameters
    ----------
    mass_ratio : float
        M_J / (rho_A l) [-], >= 0.
    N : int
        Number of roots (flexible modes), >= 0.

    Returns
    -------
    numpy.ndarray
        Shape (N,), ascending alpha_i l, i = 1..N [-].
    """
    mu = require_nonnegative("mass_ratio", mass_ratio)
    N = require_int_at_least("N", _as_int(N), 0)
    roots: list[float] = []
    if N == 0:
        return np.zeros(0)
    # the i-th root lies below i*pi + pi/2 for every mu >= 0 (it moves from the
    # guided-free root (i - 1/4) pi at mu = 0 to the clamped-free one near
    # (i - 1/2) pi as mu -> inf), so scan up to (N + 1) pi.
    z_max = (N + 1.0) * math.pi
    grid = np.arange(1e-3, z_max + _GRID_STEP, _GRID_STEP)
    e = np.exp(-grid)
    vals = np.sin(grid) + np.cos(grid) * np.tanh(grid) + grid * mu * (2.0 * e / (1.0 + e * e) + np.cos(grid))
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa == 0.0:
            roots.append(float(a))
        elif fa * fb < 0.0:
            roots.append(brentq(_scaled_frequency_equation, a, b, args=(mu,), xtol=1e-14, rtol=4 * np.finfo(float).eps))
        if len(roots) == N:
            break
    if len(roots) < N:
        raise SolverError(f"frequency_roots found only {len(roots)} of N = {N} roots below alpha*l = {z_max:.3f} "
                          f"(mass_ratio = {mu}).")
    return np.asarray(roots)


def _stable_bc_matrix(z: float, beta: float) -> np.ndarray:
    """Boundary conditions (2.6) in the basis [sin, cos, e^{-a x}, e^{a (x - l)}], z = alpha l.

    beta = alpha M_J / rho_A. Rows: W'(0) = 0, W'''(0) - beta W(0) = 0 (scaled by
    alpha^3), W''(l) = 0, W'''(l) = 0.
    """
    s, c, E = math.sin(z), math.cos(z), math.exp(-z)
    return np.array([
        [1.0, 0.0, -1.0, E],
        [-1.0, -beta, -1.0 - beta, E * (1.0 - beta)],
        [-s, -c, E, 1.0],
        [-c, s, -E, 1.0],
    ])


@dataclass(frozen=True, eq=False)
class BeamModes:
    """Rigid mode and N flexible modes of the beam (2.7)-(2.9), Table 2.2.

    Attributes
    ----------
    beam : BeamParameters
        The beam the modes belong to.
    alpha : numpy.ndarray
        (N+1,) wave numbers alpha_i, alpha_0 = 0 [1/m].
    omega : numpy.ndarray
        (N+1,) natural frequencies omega_i = sqrt(E I_z / rho_A) alpha_i^2 [rad/s].
    c : numpy.ndarray
        (N+1, 4) coefficients c_{i,1..4} of (2.7)/(2.8), normalized by (2.9),
        signed with c_{i,4} > 0 [1/sqrt(kg)].
    zeta : numpy.ndarray
        (N+1,) modal damping ratios, zeta_0 = 0 [-].
    stable_coefficients : numpy.ndarray
        (N+1, 4) the same mode shapes in the basis
        [sin(alpha x), cos(alpha x), exp(-alpha x), exp(alpha (x - l))], used for
        evaluation (row 0: [0, W_0, 0, 0]).

    Notes
    -----
    Compared and hashed by identity (``eq=False``): it holds arrays, and
    :func:`beam_modes` returns the same cached object for the same (beam, N).
    """

    beam: BeamParameters
    alpha: np.ndarray
    omega: np.ndarray
    c: np.ndarray
    zeta: np.ndarray
    stable_coefficients: np.ndarray

    @property
    def N(self) -> int:
        """Number of flexible modes."""
        return int(self.alpha.shape[0] - 1)

    def _check_x(self, x: object) -> np.ndarray:
        xa = np.asarray(x, dtype=float)
        if not np.all(np.isfinite(xa)):
            raise ParameterError(f"The 'x' parameter must be finite. Got {x!r} instead.")
        l = self.beam.l
        tol = 1e-12 * l
        if np.any(xa < -tol) or np.any(xa > l + tol):
            bad = xa[(xa < -tol) | (xa > l + tol)].ravel()[0]
            raise ParameterError(f"The 'x' parameter must lie in [0, {l}] (beam length l). Got {bad!r} instead.")
        return np.clip(xa, 0.0, l)

    def W_derivative(self, x: float | np.ndarray, order: int = 0) -> np.ndarray:
        """Return the ``order``-th x-derivative of the mode shapes W_i(x) (2.8).

        Parameters
        ----------
        x : float or array_like
            Positions along the beam, 0 <= x <= l [m].
        order : int
            Derivative order 0..4.

        Returns
        -------
        numpy.ndarray
            Shape (N+1,) for scalar x, (len(x), N+1) for a 1-D array x.
        """
        order = require_int_at_least("order", _as_int(order), 0)
        if order > 4:
            raise ParameterError(f"The 'order' parameter must be <= 4. Got {order} instead.")
        xa = self._check_x(x)
        scalar = xa.ndim == 0
        xv = np.atleast_1d(xa).ravel()
        a = self.alpha[None, :]
        ax = xv[:, None] * a
        axl = (xv[:, None] - self.beam.l) * a
        # derivatives of sin, cos (cycle of 4) and of the exponentials
        sin_d = [np.sin, np.cos, lambda t: -np.sin(t), lambda t: -np.cos(t)][order % 4](ax)
        cos_d = [np.cos, lambda t: -np.sin(t), lambda t: -np.cos(t), np.sin][order % 4](ax)
        em = (-1.0) ** order * np.exp(-ax)
        ep = np.exp(axl)
        S = self.stable_coefficients
        out = (S[:, 0] * sin_d + S[:, 1] * cos_d + S[:, 2] * em + S[:, 3] * ep) * a ** order
        if order == 0:
            out[:, 0] = S[0, 1]
        else:
            out[:, 0] = 0.0
        return out[0] if scalar else out

    def W(self, x: float | np.ndarray) -> np.ndarray:
        """Return the mode shapes W(x) = [W_0(x), ..., W_N(x)] (2.8), (2.11).

        Parameters
        ----------
        x : float or array_like
            Positions along the beam, 0 <= x <= l [m].

        Returns
        -------
        numpy.ndarray
            Shape (N+1,) for scalar x, (len(x), N+1) for a 1-D array x [1/sqrt(kg)].
        """
        return self.W_derivative(x, 0)

    def W_direct(self, x: float | np.ndarray) -> np.ndarray:
        """Evaluate (2.7) literally from ``c`` (for checks; loses digits for high modes)."""
        xa = self._check_x(x)
        scalar = xa.ndim == 0
        xv = np.atleast_1d(xa).ravel()
        ax = xv[:, None] * self.alpha[None, :]
        c = self.c
        out = c[:, 0] * np.sin(ax) + c[:, 1] * np.cos(ax) + c[:, 2] * np.sinh(ax) + c[:, 3] * np.cosh(ax)
        return out[0] if scalar else out

    def modal_mass(self, i: int, j: int) -> float:
        """Left-hand side of (2.9), M_J W_i(0) W_j(0) + int_0^l rho_A W_i W_j dx (Gauss-Legendre)."""
        xg, wg = _gauss_nodes(self.beam.l, self.alpha[-1] * self.beam.l)
        Wg = self.W(xg)
        W0 = self.W(0.0)
        return float(self.beam.M_J * W0[i] * W0[j] + self.beam.rho_A * np.sum(wg * Wg[:, i] * Wg[:, j]))


def _gauss_nodes(l: float, z_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre on [0, l]: 32 nodes per panel, one panel per 4 units of alpha l."""
    panels = max(2, int(math.ceil(z_max / 4.0)))
    t, w = np.polynomial.legendre.leggauss(32)
    h = l / panels
    left = h * np.arange(panels)[:, None]
    x = (left + 0.5 * h * (t[None, :] + 1.0)).ravel()
    wx = np.tile(0.5 * h * w, panels)
    return x, wx


def beam_modes(beam: BeamParameters | None = None, N: int = 5) -> BeamModes:
    """Compute the rigid mode and the first N flexible modes of the beam (2.7)-(2.9).

    Parameters
    ----------
    beam : BeamParameters, optional
        Beam data (Table 2.1); default the prototype beam.
    N : int
        Number of flexible modes, >= 0 (the thesis simulates with N = 5,
        designs with N = 1; Section 3.3).

    Returns
    -------
    BeamModes
        alpha_i, omega_i, c_{i,j}, zeta_i of Table 2.2 (i = 0..N). Results are
        cached per (beam, N); the arrays are read-only.

    Raises
    ------
    ParameterError
        If N is not an integer >= 0.
    """
    if beam is None:
        beam = BeamParameters()
    if not isinstance(beam, BeamParameters):
        raise ParameterError(f"The 'beam' parameter must be a BeamParameters. Got {type(beam).__name__} instead.")
    N = require_int_at_least("N", _as_int(N), 0)
    return _beam_modes_cached(beam, N)


@lru_cache(maxsize=64)
def _beam_modes_cached(beam: BeamParameters, N: int) -> BeamModes:
    l, rho_A, M_J = beam.l, beam.rho_A, beam.M_J
    mu = M_J / (rho_A * l)
    z = frequency_roots(mu, N)
    alpha = np.concatenate([[0.0], z / l])
    omega = math.sqrt(beam.E * beam.I_z / rho_A) * alpha ** 2
    W0 = 1.0 / math.sqrt(M_J + rho_A * l)
    S = np.zeros((N + 1, 4))
    c = np.zeros((N + 1, 4))
    S[0, 1] = W0
    c[0] = [0.0, 0.5 * W0, 0.0, 0.5 * W0]
    xg, wg = _gauss_nodes(l, z[-1] if N else 1.0)
    for i in range(1, N + 1):
        a, zi = alpha[i], z[i - 1]
        beta = a * M_J / rho_A
        _, sv, vt = np.linalg.svd(_stable_bc_matrix(zi, beta))
        v = vt[-1]
        if sv[-1] > 1e-8 * sv[0]:
            raise SolverError(f"mode {i}: boundary-condition matrix not singular at alpha*l = {zi!r} "
                              f"(singular values {sv}).")
        E = math.exp(-zi)
        # stable -> (2.7): c3 = Q e^{-z} - P, c4 = P + Q e^{-z}
        ci = np.array([v[0], v[1], v[3] * E - v[2], v[2] + v[3] * E])
        ax = a * xg
        Wg = v[0] * np.sin(ax) + v[1] * np.cos(ax) + v[2] * np.exp(-ax) + v[3] * np.exp(ax - zi)
        W_0 = v[1] + v[2] + v[3] * E
        m = M_J * W_0 ** 2 + rho_A * float(np.sum(wg * Wg ** 2))
        scale = 1.0 / math.sqrt(m)
        if ci[3] < 0:
            scale = -scale
        S[i] = v * scale
        c[i] = ci * scale
    zeta = np.full(N + 1, beam.zeta)
    zeta[0] = 0.0
    for arr in (alpha, omega, c, zeta, S):
        arr.setflags(write=False)
    return BeamModes(beam=beam, alpha=alpha, omega=omega, c=c, zeta=zeta, stable_coefficients=S)
