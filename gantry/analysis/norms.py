"""H-infinity norm by Hamiltonian bisection, independent of SLICOT.

The H-inf norm of a stable ``G(s) = C (sI - A)^-1 B + D`` is computed with the
quadratically convergent two-step algorithm of Bruinsma and Steinbuch (1990),
a refinement of the bisection of Boyd, Balakrishnan and Kabamba (1989):
``gamma > sigma_max(D)`` is a singular value of ``G(j omega)`` if and only if
``j omega`` is an eigenvalue of the Hamiltonian

.. math::

    H_\\gamma = \\begin{bmatrix} A - B R^{-1} D^T C & -\\gamma B R^{-1} B^T \\\\
                \\gamma C^T S^{-1} C & -A^T + C^T D R^{-1} B^T \\end{bmatrix},
    \\quad R = D^T D - \\gamma^2 I, \\; S = D D^T - \\gamma^2 I .

The lower bound is raised to the largest ``sigma_max(G(j omega))`` at the
midpoints of the imaginary-axis crossings until ``H_gamma`` has none at
``gamma = (1 + 2 rtol) gamma_low``. The states are first balanced (a
diagonal similarity, which leaves G unchanged). As a guard against crossings
missed by the (tolerance-based) imaginary-axis test, a 400-point log sweep
over the pole frequencies with a golden-section refinement of its maximum
follows; if it finds a larger value the iteration restarts from there.

This is the norm used to verify every synthesized controller (thesis
(4.4): the L2 gain of a stable LTI closed loop equals its H-inf norm).

References
----------
N. A. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H-inf norm of a
transfer function matrix", Systems & Control Letters 14 (1990) 287-293.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gantry._validate import require_positive
from gantry.errors import ConfigError, DimensionError
from gantry.systems.balance import balance_states


def _abcd(sys: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    if isinstance(sys, (tuple, list)) and len(sys) == 4:
        A, B, C, D = sys
    else:
        dt = getattr(sys, "dt", 0)
        if dt not in (0, None):
            raise ConfigError(f"hinf_norm: only continuous-time systems are supported; got dt={dt!r}.")
        try:
            A, B, C, D = sys.A, sys.B, sys.C, sys.D
        except AttributeError:
            raise DimensionError("hinf_norm: expected a state-space system or an (A, B, C, D) tuple; "
                                 f"got {type(sys).__name__}.") from None
    A = np.atleast_2d(np.asarray(A, dtype=float))
    D = np.atleast_2d(np.asarray(D, dtype=float))
    n = A.shape[0] if A.size else 0
    p, m = D.shape
    A = A.reshape(n, n)
    B = np.asarray(B, dtype=float).reshape(n, m)
    C = np.asarray(C, dtype=float).reshape(p, n)
    for name, M in (("A", A), ("B", B), ("C", C), ("D", D)):
        if not np.all(np.isfinite(M)):
            raise DimensionError(f"hinf_norm: {name} contains non-finite entries.")
    return A, B, C, D


def _balance(A, B, C):
    if A.shape[0] == 0:
        return A, B, C
    t = balance_states(A, B, C)
    ti = 1.0 / t
    return ti[:, None] * A * t[None, :], ti[:, None] * B, C * t[None, :]


def _sigma_at(A, B, C, D, omegas: np.ndarray) -> np.ndarray:
    """sigma_max(G(j w)) for each w (batched solves)."""
    omegas = np.atleast_1d(np.asarray(omegas, dtype=float))
    n = A.shape[0]
    out = np.empty(omegas.size)
    if n == 0:
        out[:] = np.linalg.norm(D, 2) if D.size else 0.0
        return out
    eye = np.eye(n)
    chunk = 512
    for k in range(0, omegas.size, chunk):
        w = omegas[k:k + chunk]
        M = 1j * w[:, None, None] * eye[None] - A[None]
        X = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (w.size,) + B.shape))
        G = C[None] @ X + D[None]
        out[k:k + chunk] = np.linalg.norm(G, ord=2, axis=(1, 2)) if G.size else 0.0
    return out


def sigma_max_sweep(sys: Any, omega: np.ndarray) -> np.ndarray:
    """Largest singular value of ``G(j omega)`` on a frequency grid.

    Parameters
    ----------
    sys : control.StateSpace or tuple
        Continuous-time system ``(A, B, C, D)``.
    omega : array_like
        Frequencies in rad/s.

    Returns
    -------
    ndarray
        ``sigma_max(C (j omega I - A)^-1 B + D)`` for each frequency.
    """
    A, B, C, D = _abcd(sys)
    A, B, C = _balance(A, B, C)
    return _sigma_at(A, B, C, D, np.asarray(omega, dtype=float))


def _hamiltonian(A, B, C, D, gamma):
    m = D.shape[1]
    p = D.shape[0]
    R = D.T @ D - gamma ** 2 * np.eye(m)
    S = D @ D.T - gamma ** 2 * np.eye(p)
    RiDtC = np.linalg.solve(R, D.T @ C)
    RiBt = np.linalg.solve(R, B.T)
    H11 = A - B @ RiDtC
    H12 = -gamma * B @ RiBt
    H21 = gamma * C.T @ np.linalg.solve(S, C)
    H22 = -A.T + C.T @ D @ RiBt
    return np.block([[H11, H12], [H21, H22]])


def hinf_norm(sys: Any, *, rtol: float = 1e-8, max_iter: int = 100,
              imag_tol: float = 1e-6) -> tuple[float, float]:
    """H-inf norm and peak frequency of a stable continuous-time system.

    .. math::

        \\|G\\|_{H_\\infty} = \\sup_{\\omega} \\bar\\sigma(G(j\\omega))

    (the thesis's definition after (4.4)), by the Hamiltonian two-step
    algorithm of Bruinsma and Steinbuch (module docstring).

    Parameters
    ----------
    sys : control.StateSpace or tuple
        ``(A, B, C, D)`` of a continuous-time system.
    rtol : float
        Relative accuracy: the true norm lies in ``[gamma_low, (1 + 2 rtol) gamma_low]``.
    max_iter : int
        Iteration limit of the two-step loop.
    imag_tol : float
        An eigenvalue ``lam`` of the Hamiltonian counts as imaginary if
        ``|Re lam| <= imag_tol * max(|lam|, 1e-6 ||H||)``.

    Returns
    -------
    norm : float
        The H-inf norm (``inf`` if A has an eigenvalue with Re >= 0).
    omega_peak : float
        A frequency (rad/s, >= 0) where it is attained (``inf`` if the
        peak is at infinite frequency, i.e. ``sigma_max(D)``).
    """
    require_positive("rtol", rtol)
    A, B, C, D = _abcd(sys)
    n = A.shape[0]
    if D.size == 0:
        return 0.0, 0.0
    d_norm = float(np.linalg.norm(D, 2))
    if n == 0:
        return d_norm, math.inf
    A, B, C = _balance(A, B, C)
    poles = np.linalg.eigvals(A)
    if np.any(poles.real >= 0.0):
        k = int(np.argmax(poles.real))
        return math.inf, float(abs(poles[k].imag))
    # candidate frequencies for the initial lower bound (Bruinsma-Steinbuch step 1)
    cand = [0.0]
    for lam in poles:
        cand.append(abs(lam.imag))
        cand.append(abs(lam))
    cand = np.unique(np.asarray(cand))
    sig = _sigma_at(A, B, C, D, cand)
    k = int(np.argmax(sig))
    if sig[k] >= d_norm:
        g_low, w_peak = float(sig[k]), float(cand[k])
    else:
        g_low, w_peak = d_norm, math.inf
    if g_low == 0.0:
        return 0.0, 0.0
    # guard grid: a log sweep over the pole frequencies, to catch crossings that the
    # imaginary-axis test misses at flat or very sharp peaks
    mags = np.abs(poles)
    lo_w = max(float(np.min(mags)), 1e-12) / 10.0
    hi_w = float(np.max(mags)) * 10.0
    guard = np.concatenate([np.logspace(math.log10(lo_w), math.log10(hi_w), 400), np.abs(poles.imag)])
    guard = guard[guard > 0.0]
    for _restart in range(4):
        for _ in range(max_iter):
            gamma = (1.0 + 2.0 * rtol) * g_low
            H = _hamiltonian(A, B, C, D, gamma)
            ev = np.linalg.eigvals(H)
            hn = float(np.linalg.norm(H, 1))
            scale = np.maximum(np.abs(ev), 1e-6 * hn)
            on_axis = ev[(np.abs(ev.real) <= imag_tol * scale) & (ev.imag >= 0.0)]
            if on_axis.size == 0:
                break
            w = np.unique(np.concatenate([[0.0], np.sort(on_axis.imag)]))
            if w.size < 2:
                mids = np.array([0.0, float(w[0])])
            else:
                lo, hi = w[:-1], w[1:]
                mids = np.concatenate([(lo + hi) / 2.0, np.sqrt(np.maximum(lo, 0.0) * hi), hi])
            sig = _sigma_at(A, B, C, D, mids)
            k = int(np.argmax(sig))
            if sig[k] <= g_low * (1.0 + rtol):
                break  # no progress: the crossings were spurious (rounding)
            g_low, w_peak = float(sig[k]), float(mids[k])
        # refine around the best guard-grid points (golden-section on log omega)
        sig = _sigma_at(A, B, C, D, guard)
        k = int(np.argmax(sig))
        w_best, s_best = float(guard[k]), float(sig[k])
        a, b = math.log(w_best / 1.05), math.log(w_best * 1.05)
        gr = (math.sqrt(5.0) - 1.0) / 2.0
        for _ in range(40):
            c1, c2 = b - gr * (b - a), a + gr * (b - a)
            s1, s2 = _sigma_at(A, B, C, D, np.exp([c1, c2]))
            if s1 >= s2:
                b = c2
            else:
                a = c1
            if max(s1, s2) > s_best:
                s_best, w_best = float(max(s1, s2)), float(math.exp(c1 if s1 >= s2 else c2))
        if s_best <= g_low * (1.0 + rtol):
            break
        g_low, w_peak = s_best, w_best
    return (1.0 + rtol) * g_low, w_peak


def bilinear_to_continuous(sys: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The continuous system G_c(s) = G_d((1 + s)/(1 - s)) of a discrete G_d (the bilinear map).

    .. math::

        A_c = (A + I)^{-1}(A - I),\\; B_c = \\sqrt 2 (A + I)^{-1} B,\\;
        C_c = \\sqrt 2\\, C (A + I)^{-1},\\; D_c = D - C (A + I)^{-1} B .

    The map takes the unit circle onto the imaginary axis (z = e^{j theta} <->
    s = j tan(theta/2)) and the unit disc onto the left half plane, so it keeps
    stability and the H-inf norm.

    Raises
    ------
    DimensionError
        If A has an eigenvalue at -1 (then G_d has a pole on the unit circle).
    """
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in sys)
    n = A.shape[0] if A.size else 0
    if n == 0:
        return A.reshape(0, 0), B.reshape(0, D.shape[1]), C.reshape(D.shape[0], 0), D
    Ap = A + np.eye(n)
    if float(np.min(np.abs(np.linalg.eigvals(A) + 1.0))) < 1e-12:
        raise DimensionError("bilinear_to_continuous: A has an eigenvalue at -1 (a pole on the unit circle).")
    AiB = np.linalg.solve(Ap, B)
    CAi = np.linalg.solve(Ap.T, C.T).T
    return np.linalg.solve(Ap, A - np.eye(n)), math.sqrt(2.0) * AiB, math.sqrt(2.0) * CAi, D - C @ AiB


def hinf_norm_discrete(sys: Any, *, rtol: float = 1e-8) -> tuple[float, float]:
    """H-inf norm of a stable discrete-time system, sup over theta of sigma_max(G(e^{j theta})).

    Computed as the continuous norm (:func:`hinf_norm`) of the bilinear image
    (:func:`bilinear_to_continuous`), which has the same norm.

    Parameters
    ----------
    sys : tuple
        ``(A, B, C, D)`` of the difference equations x_{k+1} = A x_k + B u_k, y_k = C x_k + D u_k.
    rtol : float
        Relative accuracy (as :func:`hinf_norm`).

    Returns
    -------
    norm : float
        The H-inf norm (``inf`` if the spectral radius of A is >= 1).
    theta_peak : float
        The normalized frequency omega T in [0, pi] where it is attained.
    """
    A = np.atleast_2d(np.asarray(sys[0], dtype=float))
    if A.size and float(np.max(np.abs(np.linalg.eigvals(A)))) >= 1.0:
        return math.inf, math.nan
    norm, w = hinf_norm(bilinear_to_continuous(sys), rtol=rtol)
    return norm, (math.pi if math.isinf(w) else 2.0 * math.atan(w))
