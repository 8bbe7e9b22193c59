"""Weighting functions and filters of the thesis's H-infinity designs (4.7)-(4.9), (4.31).

All functions return :class:`control.TransferFunction` objects (SISO, named
input ``u`` / output ``y`` unless given); :func:`as_state_space` turns one into
a named :class:`control.StateSpace` block for a block diagram.

==================  ==========================================  ==========
function            transfer function                           thesis
==================  ==========================================  ==========
:func:`T_d`         w^2 / (s^2 + 2 zeta w s + w^2)              (4.7)
:func:`S_d`         1 - T_d = (s^2 + 2 zeta w s)/(s^2 + ...)    after (4.7)
:func:`G_I`         (s + c_I) / s                               (4.8)
:func:`W_z1`        1 / (G_I S_d)                               (4.9)
:func:`S_d_first_order`  (s + 0.997475e-7 w)/(s + 0.997475 w)   (4.31)
:func:`W_z1_first_order` 1 / S_d of (4.31)                      GS 2, 3
==================  ==========================================  ==========
"""

from __future__ import annotations

import numpy as np

from gantry._validate import require_positive

__all__ = ["T_d", "S_d", "G_I", "W_z1", "S_d_first_order", "W_z1_first_order", "as_state_space",
           "FIRST_ORDER_POLE_RATIO", "FIRST_ORDER_ZERO_RATIO"]

#: Pole of (4.31) relative to omega: S_d has its pole at -0.997475 omega.
FIRST_ORDER_POLE_RATIO = 0.997475
#: Zero of (4.31) relative to omega: S_d has its zero at -0.997475e-7 omega, S_d(0) = 1e-7.
FIRST_ORDER_ZERO_RATIO = 0.997475e-7


def _tf(num, den, name: str, inputs: str, outputs: str) -> control.TransferFunction:
    import control  # lazily: python-control costs ~1 s to import

    return control.tf(np.asarray(num, float), np.asarray(den, float), name=name,
                      inputs=[inputs], outputs=[outputs])


def T_d(*, omega: float = 400.0, zeta: float = 0.9, name: str = "T_d",
        inputs: str = "u", outputs: str = "y") -> control.TransferFunction:
    """Desired complementary sensitivity (4.7).

    .. math:: T_d(s) = \\frac{\\omega^2}{s^2 + 2\\zeta\\omega s + \\omega^2}

    Parameters
    ----------
    omega : float
        Natural frequency omega > 0 [rad/s] (LTI design: 400).
    zeta : float
        Damping ratio zeta > 0 [-] (LTI design: 0.9).
    name, inputs, outputs : str
        Block and signal names.

    Returns
    -------
    control.TransferFunction
    """
    w = require_positive("omega", omega)
    z = require_positive("zeta", zeta)
    return _tf([w * w], [1.0, 2.0 * z * w, w * w], name, inputs, outputs)


def S_d(*, omega: float = 400.0, zeta: float = 0.9, name: str = "S_d",
        inputs: str = "u", outputs: str = "y") -> control.TransferFunction:
    """Desired sensitivity S_d = 1 - T_d (text after (4.7)).

    .. math:: S_d(s) = \\frac{s^2 + 2\\zeta\\omega s}{s^2 + 2\\zeta\\omega s + \\omega^2}

    Parameters are those of :func:`T_d`.
    """
    w = require_positive("omega", omega)
    z = require_positive("zeta", zeta)
    return _tf([1.0, 2.0 * z * w, 0.0], [1.0, 2.0 * z * w, w * w], name, inputs, outputs)


def G_I(*, c_I: float = 1000.0, name: str = "G_I", inputs: str = "u",
        outputs: str = "y") -> control.TransferFunction:
    """Integrator filter (4.8).

    .. math:: G_I(s) = \\frac{s + c_I}{s}

    Parameters
    ----------
    c_I : float
        Zero of the filter c_I > 0 [rad/s] (LTI design: 1000).
    name, inputs, outputs : str
        Block and signal names.
    """
    c = require_positive("c_I", c_I)
    return _tf([1.0, c], [1.0, 0.0], name, inputs, outputs)


def W_z1(*, omega: float = 400.0, zeta: float = 0.9, c_I: float = 1000.0, name: str = "W_z1",
         inputs: str = "u", outputs: str = "y") -> control.TransferFunction:
    """Loop-shaping weight on the filtered error (4.9).

    .. math::

        W_{z1}(s) = \\frac{1}{G_I(s) S_d(s)}
                  = \\frac{s^2 + 2\\zeta\\omega s + \\omega^2}{(s + c_I)(s + 2\\zeta\\omega)}

    Stable and biproper (W_z1(inf) = 1): the integrator of 1/S_d is carried by
    G_I, so no weight has a pole on the imaginary axis (Section 4.1.2).

    Parameters
    ----------
    omega, zeta : float
        Parameters of S_d (4.7).
    c_I : float
        Parameter of G_I (4.8).
    name, inputs, outputs : str
        Block and signal names.
    """
    w = require_positive("omega", omega)
    z = require_positive("zeta", zeta)
    c = require_positive("c_I", c_I)
    return _tf([1.0, 2.0 * z * w, w * w], np.polymul([1.0, c], [1.0, 2.0 * z * w]), name, inputs, outputs)


def S_d_first_order(*, omega: float = 400.0, name: str = "S_d", inputs: str = "u",
                    outputs: str = "y") -> control.TransferFunction:
    """First-order desired sensitivity of GS designs 2 and 3 (4.31).

    .. math:: S_d(s) = \\frac{s + 0.997475\\cdot 10^{-7}\\,\\omega}{s + 0.997475\\,\\omega}

    Bandwidth about omega, S_d(0) = 1e-7, S_d(inf) = 1.

    Parameters
    ----------
    omega : float
        Bandwidth parameter omega > 0 [rad/s] (GS2: 400, GS3: 450).
    name, inputs, outputs : str
        Block and signal names.
    """
    w = require_positive("omega", omega)
    return _tf([1.0, FIRST_ORDER_ZERO_RATIO * w], [1.0, FIRST_ORDER_POLE_RATIO * w], name, inputs, outputs)


def W_z1_first_order(*, omega: float = 400.0, name: str = "W_z1", inputs: str = "u",
                     outputs: str = "y") -> control.TransferFunction:
    """Weight W_z1 = S_d^{-1} of GS designs 2 and 3, with S_d of (4.31), see (4.32), (4.34).

    .. math:: W_{z1}(s) = \\frac{s + 0.997475\\,\\omega}{s + 0.997475\\cdot 10^{-7}\\,\\omega}

    Parameters are those of :func:`S_d_first_order`.
    """
    w = require_positive("omega", omega)
    return _tf([1.0, FIRST_ORDER_POLE_RATIO * w], [1.0, FIRST_ORDER_ZERO_RATIO * w], name, inputs, outputs)


def as_state_space(tf: control.TransferFunction, *, name: str | None = None,
                   inputs: str | None = None, outputs: str | None = None,
                   states: str | None = None) -> control.StateSpace:
    """Controllable-canonical state-space realization of a SISO weight, with names.

    Parameters
    ----------
    tf : control.TransferFunction
        A proper SISO transfer function (e.g. from :func:`W_z1`).
    name, inputs, outputs : str, optional
        Block and signal names; default those of ``tf``.
    states : str, optional
        Prefix of the state names (default: the block name), e.g. ``x_Wz1`` ->
        ``x_Wz1_1``, ``x_Wz1_2``.

    Returns
    -------
    control.StateSpace
        Controllable canonical form: for ``tf = (b_0 s^n + ... + b_n)/(s^n + a_1 s^{n-1} + ... + a_n)``,
        ``A`` is the companion matrix with last row ``[-a_n, ..., -a_1]``,
        ``B = e_n``, ``C = [b_n - b_0 a_n, ..., b_1 - b_0 a_1]``, ``D = b_0``.
        Minimal when numerator and denominator are coprime.
    """
    import control  # lazily: python-control costs ~1 s to import

    from gantry.errors import DimensionError

    if tf.ninputs != 1 or tf.noutputs != 1:
        raise DimensionError(f"as_state_space expects a SISO transfer function; got {tf.noutputs}x{tf.ninputs}.")
    name = name or tf.name
    inputs = inputs or tf.input_labels[0]
    outputs = outputs or tf.output_labels[0]
    num = np.atleast_1d(np.asarray(tf.num[0][0], float))
    den = np.atleast_1d(np.asarray(tf.den[0][0], float))
    num = np.trim_zeros(num, "f") if np.any(num) else np.zeros(1)
    den = np.trim_zeros(den, "f")
    n = den.size - 1
    if num.size - 1 > n:
        raise DimensionError(f"as_state_space expects a proper transfer function; got numerator degree "
                             f"{num.size - 1} > denominator degree {n}.")
    num, den = num / den[0], den / den[0]
    b = np.concatenate([np.zeros(n + 1 - num.size), num])
    b0 = b[0]
    A = np.zeros((n, n))
    if n:
        A[:-1, 1:] = np.eye(n - 1)
        A[-1, :] = -den[1:][::-1]
    B = np.zeros((n, 1))
    if n:
        B[-1, 0] = 1.0
    C = (b[1:] - b0 * den[1:])[::-1].reshape(1, n)
    D = np.array([[b0]])
    prefix = states or f"x_{name}"
    return control.ss(A, B, C, D, name=name, inputs=[inputs], outputs=[outputs],
                      states=[f"{prefix}_{i + 1}" for i in range(n)])
