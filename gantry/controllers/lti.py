"""Discrete LTI controllers for the simulator (Sections 3.5 and 4.1.2).

* :func:`filter_input_channel` -- the "Controller Implementation" step of
  Section 4.1.2: the synthesized controller K (inputs [r, eps]) is multiplied
  on its error input by the integrator filter G_I (4.8), giving the final
  controller with inputs [r, e_J].
* :func:`lti_controller` -- ZOH (3.14) or Tustin discretization into a
  :class:`DiscreteController`, whose :meth:`DiscreteController.initial_state`
  implements the initial condition of Section 4.1.2.

The simulator steps ``xi_{k+1} = A xi_k + B y_k``, ``u_k = C xi_k + D y_k``
itself; the matrices are plain, C-contiguous float64 arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from gantry._validate import require_positive
from gantry.controllers.discretize import discretize
from gantry.errors import DimensionError, ParameterError

__all__ = ["DiscreteController", "lti_controller", "filter_input_channel", "InitialStateRecord"]


@dataclass(frozen=True)
class InitialStateRecord:
    """The initial controller state of Section 4.1.2 and how well it meets its two conditions.

    Attributes
    ----------
    xi0 : numpy.ndarray
        Initial state xi_0.
    u0 : numpy.ndarray
        u_K(t0) = C xi_0 + D y_0 (should be 0).
    step_residual : float
        ||xi_1 - xi_0||_2 = ||(A - I) xi_0 + B y_0||_2 (should be ~0: steady state).
    rank : int
        Rank of the stacked matrix [I - A; C]; equal to the state dimension
        when the solution is unique.
    """

    xi0: np.ndarray
    u0: np.ndarray
    step_residual: float
    rank: int


def steady_initial_state(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                         y0: np.ndarray) -> np.ndarray:
    r"""Controller initial state of Section 4.1.2 for the discrete controller (3.14).

    xi_0 solves the equality-constrained least-squares problem

    .. math::

        \min_{\xi_0} \|(\bar A - I)\xi_0 + \bar B y_0\|_2
        \quad\text{s.t.}\quad C \xi_0 + D y_0 = 0,

    i.e. u_K(t0) = 0 exactly and xi_1 = A xi_0 + B y_0 ~ xi_0 (a steady
    controller state), for the initial controller input y_0 = [r(t0), 0, ...]
    (joint at rest at y_J = r(t0)). Solved as xi = xi_p + Z v with
    C xi_p = -D y_0 (minimum norm) and Z a basis of null(C).
    """
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C, D))
    y = np.asarray(y0, dtype=float).reshape(-1)
    n = A.shape[0]
    xi_p, *_ = np.linalg.lstsq(C, -D @ y, rcond=None)
    Z = scipy.linalg.null_space(C)
    M1 = np.eye(n) - A
    v, *_ = np.linalg.lstsq(M1 @ Z, B @ y - M1 @ xi_p, rcond=None)
    return xi_p + Z @ v


@dataclass(frozen=True)
class DiscreteController:
    """A discrete LTI controller xi_{k+1} = A xi_k + B y_k, u_k = C xi_k + D y_k (3.14).

    Ports
    -----
    inputs : ``input_names`` (thesis LTI design: ``r``, ``e_J``) [m]
    outputs : ``output_names`` (``u_K``, force command) [N]

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        Discrete-time matrices (float64, C-contiguous, read-only).
    T : float
        Sampling time [s].
    input_names, output_names : tuple of str
        Signal names of y and u.
    name : str
        Controller name.
    method : str
        Discretization method ("zoh" (3.14) or "tustin").
    state_names : tuple of str
        Names of the controller states xi.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    T: float
    input_names: tuple
    output_names: tuple
    name: str
    method: str = "zoh"
    state_names: tuple = field(default=())

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        mats = {}
        for label in ("A", "B", "C", "D"):
            M = np.ascontiguousarray(np.atleast_2d(np.asarray(getattr(self, label), dtype=np.float64)))
            if not np.all(np.isfinite(M)):
                raise DimensionError(f"DiscreteController.{label} contains non-finite entries.")
            mats[label] = M
        A, B, C, D = mats["A"], mats["B"], mats["C"], mats["D"]
        n = A.shape[0]
        if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n or D.shape != (C.shape[0], B.shape[1]):
            raise DimensionError(f"DiscreteController: inconsistent shapes A {A.shape}, B {B.shape}, "
                                 f"C {C.shape}, D {D.shape}.")
        for label, M in mats.items():
            M.setflags(write=False)
            set_(self, label, M)
        set_(self, "T", require_positive("T", self.T))
        set_(self, "input_names", tuple(self.input_names))
        set_(self, "output_names", tuple(self.output_names))
        if len(self.input_names) != B.shape[1] or len(self.output_names) != C.shape[0]:
            raise DimensionError(f"DiscreteController: {len(self.input_names)} input names for {B.shape[1]} inputs, "
                                 f"{len(self.output_names)} output names for {C.shape[0]} outputs.")
        names = tuple(self.state_names) or tuple(f"xi{i + 1}" for i in range(n))
        if len(names) != n:
            raise DimensionError(f"DiscreteController: {len(names)} state names for {n} states.")
        set_(self, "state_names", names)

    @property
    def n(self) -> int:
        """Controller order."""
        return self.A.shape[0]

    def _y(self, y0: np.ndarray) -> np.ndarray:
        y = np.asarray(y0, dtype=float).reshape(-1)
        if y.shape != (self.B.shape[1],):
            raise DimensionError(f"y0 must have {self.B.shape[1]} entries {list(self.input_names)}; got shape "
                                 f"{np.shape(y0)}.")
        return y

    def initial_state_record(self, y0: np.ndarray) -> InitialStateRecord:
        """Initial state of Section 4.1.2 with its residuals.

        xi_0 solves the equality-constrained least-squares problem

        .. math::

            \\min_{\\xi_0} \\|(\\bar A - I)\\xi_0 + \\bar B y_0\\|_2
            \\quad\\text{s.t.}\\quad C \\xi_0 + D y_0 = 0,

        i.e. u_K(t0) = 0 exactly and xi_1 = A xi_0 + B y_0 ~ xi_0 (steady
        controller state, "xi_1 ~ xi_0" of the thesis), for the initial
        controller input y_0 = [r(t0), 0] (joint at rest at y_J = r(t0)).
        When a steady state with u = 0 exists (the stacked matrix
        [I - A; C] has full column rank and the equations are consistent),
        both conditions hold exactly; ``step_residual`` reports how well.

        Parameters
        ----------
        y0 : array_like
            Initial controller input, e.g. ``[r(t0), 0]``.
        """
        y = self._y(y0)
        M = np.vstack([np.eye(self.n) - self.A, self.C])
        rank = int(np.linalg.matrix_rank(M))
        xi = steady_initial_state(self.A, self.B, self.C, self.D, y)
        u0 = self.C @ xi + self.D @ y
        step = float(np.linalg.norm(self.A @ xi + self.B @ y - xi))
        return InitialStateRecord(xi0=xi, u0=u0, step_residual=step, rank=int(rank))

    def initial_state(self, y0: np.ndarray) -> np.ndarray:
        """Initial state xi_0 with u_K(t0) = 0 and xi_1 = xi_0 for y_0 (Section 4.1.2).

        See :meth:`initial_state_record` for the equations and residuals.
        """
        return self.initial_state_record(y0).xi0

    def run(self, y: np.ndarray, xi0: np.ndarray | None = None) -> np.ndarray:
        """Output sequence u_k for an input sequence y_k (k = 0..K-1), starting at xi0 (default 0).

        A plain loop for checks and tests; the simulator has its own stepping.
        """
        Y = np.asarray(y, dtype=float)
        if Y.ndim == 1:
            Y = Y[:, None]
        if Y.shape[1] != self.B.shape[1]:
            raise DimensionError(f"y must have {self.B.shape[1]} columns; got shape {Y.shape}.")
        xi = np.zeros(self.n) if xi0 is None else np.asarray(xi0, float).reshape(self.n)
        U = np.empty((Y.shape[0], self.C.shape[0]))
        for k, yk in enumerate(Y):
            U[k] = self.C @ xi + self.D @ yk
            xi = self.A @ xi + self.B @ yk
        return U

    def to_statespace(self) -> control.StateSpace:
        """The controller as a discrete ``control.StateSpace`` (dt = T)."""
        import control  # lazily: python-control costs ~1 s to import

        return control.ss(self.A, self.B, self.C, self.D, self.T, inputs=list(self.input_names),
                          outputs=list(self.output_names), states=list(self.state_names), name=self.name)

    def to_record(self) -> dict[str, Any]:
        """JSON-able description (matrices as lists)."""
        return {"name": self.name, "method": self.method, "T": self.T, "order": self.n,
                "input_names": list(self.input_names), "output_names": list(self.output_names),
                "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist()}


def filter_input_channel(K: control.StateSpace, F: control.StateSpace | control.TransferFunction, *,
                         channel: str, new_name: str, name: str | None = None) -> control.StateSpace:
    """Series connection K(s) diag(1, .., F(s), .., 1): filter one controller input (Section 4.1.2).

    For the LTI design, ``K`` has inputs [r, eps], ``F = G_I`` (4.8) and the
    result takes [r, e_J]: the final controller of order n_K + 1 (thesis: 10).

    Realization (states [x_K, x_F]): with F = (A_F, B_F, C_F, D_F) on input j,

    .. math::

        A = \\begin{bmatrix} A_K & B_{K,j} C_F \\\\ 0 & A_F \\end{bmatrix},\\;
        B = \\begin{bmatrix} B_K + B_{K,j} (D_F - 1) e_j^T \\\\ B_F e_j^T \\end{bmatrix},\\;
        C = [C_K,\\; D_{K,j} C_F],\\; D = D_K + D_{K,j}(D_F - 1) e_j^T.

    Parameters
    ----------
    K : control.StateSpace
        Continuous controller with named inputs.
    F : control.StateSpace or control.TransferFunction
        SISO filter.
    channel : str
        Name of the input of K to filter (e.g. ``"eps"``).
    new_name : str
        Name of the new (unfiltered) input (e.g. ``"e_J"``).
    name : str, optional
        Name of the result (default ``K.name + "_final"``).
    """
    import control  # lazily: python-control costs ~1 s to import

    if isinstance(F, control.TransferFunction):
        from gantry.blocks.weights import as_state_space

        F = as_state_space(F)
    if F.ninputs != 1 or F.noutputs != 1:
        raise DimensionError(f"filter_input_channel: F must be SISO; got {F.noutputs}x{F.ninputs}.")
    labels = list(K.input_labels)
    if channel not in labels:
        raise ParameterError(f"The 'channel' parameter must be one of {labels}. Got {channel!r} instead.")
    j = labels.index(channel)
    AK, BK, CK, DK = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    AF, BF, CF, DF = (np.asarray(M, float) for M in (F.A, F.B, F.C, F.D))
    nK, nF, m = AK.shape[0], AF.shape[0], BK.shape[1]
    ej = np.zeros((1, m))
    ej[0, j] = 1.0
    bj, dj = BK[:, [j]], DK[:, [j]]
    A = np.block([[AK, bj @ CF], [np.zeros((nF, nK)), AF]])
    B = np.vstack([BK + bj @ ((DF[0, 0] - 1.0) * ej), BF @ ej])
    C = np.hstack([CK, dj @ CF])
    D = DK + dj @ ((DF[0, 0] - 1.0) * ej)
    labels[j] = new_name
    states = list(K.state_labels) + [f"{F.name}_{s}" if not s.startswith(F.name) else s for s in F.state_labels]
    return control.ss(A, B, C, D, inputs=labels, outputs=list(K.output_labels), states=states,
                      name=name or f"{K.name}_final")


def _continuous_controller(obj: Any) -> control.StateSpace:
    """The continuous controller to discretize from a design, a synthesis result or a StateSpace."""
    import control  # lazily: python-control costs ~1 s to import

    if isinstance(obj, control.StateSpace):
        return obj
    for attr in ("final_controller", "controller"):
        K = getattr(obj, attr, None)
        if isinstance(K, control.StateSpace):
            return K
    raise ParameterError("The 'result_or_ss' parameter must be a control.StateSpace, an LTIDesign or an HinfResult. "
                         f"Got {type(obj).__name__} instead.")


def lti_controller(result_or_ss: Any, *, T: float = 1e-4, method: str = "zoh",
                   name: str | None = None) -> DiscreteController:
    """Discretize a continuous LTI controller for the simulator (3.14).

    Parameters
    ----------
    result_or_ss : LTIDesign, HinfResult or control.StateSpace
        An :class:`~gantry.designs.lti.LTIDesign` (its ``final_controller``,
        inputs [r, e_J], is used), an ``HinfResult`` (its raw ``controller``)
        or a continuous ``control.StateSpace``.
    T : float
        Sampling time [s] (thesis: 1e-4).
    method : {"zoh", "tustin"}
        ZOH (3.14) or trapezoidal (Section 3.5).
    name : str, optional
        Name of the controller (default: that of the continuous system).

    Returns
    -------
    DiscreteController
    """
    K = _continuous_controller(result_or_ss)
    Kd = discretize(K, T, method=method)
    return DiscreteController(A=Kd.A, B=Kd.B, C=Kd.C, D=Kd.D, T=float(T), input_names=tuple(K.input_labels),
                              output_names=tuple(K.output_labels), name=name or K.name, method=method,
                              state_names=tuple(K.state_labels))
