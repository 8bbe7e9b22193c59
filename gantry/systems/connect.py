"""Build a generalized plant (4.1) from named blocks, like a block diagram.

Figure 4.1 of the thesis reads as blocks and signals::

    P = build_generalized_plant(
        blocks=[beam, actuator, integrator, W_z1, W_z2, W_z3, W_d1, W_d2,
                sum_block(["r", "-y_J"], "e_J"), ...],
        w=["r", "d1", "d2"], u=["u_K"], z=["z1", "z2", "z3"], y=["r", "eps"])

Blocks are python-control systems with named inputs and outputs (the thesis's
blocks are in :mod:`gantry.blocks`); a block input is connected to the block
output or external input of the same name (python-control's implicit
``interconnect``). A name in ``z`` or ``y`` that is an external input (such as
the measured reference ``r`` of (4.11)) is passed through.

Two algebras give the same plant (a test compares them entry by entry):

* ``algebra="exact"`` (default): every signal is written as a row over the
  states and the external inputs, resolved block by block in signal-flow order
  (no matrix inversion, no numerical differentiation): each entry is the sum of
  products a hand-written assembly of the same diagram would compute.
* ``algebra="python-control"``: ``control.interconnect``, which linearizes the
  interconnection numerically (finite differences with step 1e-6), so a few
  entries differ from the exact ones in the last bit. The LTI design of
  Figure 4.1 is built this way: its LMI solution is so sensitive to the data
  that a one-ulp change of one plant entry moves the controller by 0.8 % and the
  settling times by milliseconds (docs/lti_design.md, "Sensitivity"), and the
  published numbers are those of this algebra.
"""

from __future__ import annotations

import warnings
from typing import Any, Sequence

import control
import numpy as np

from gantry.errors import DimensionError
from gantry.systems.plant import GeneralizedPlant

__all__ = ["tf_block", "gain_block", "sum_block", "ss_block", "build_generalized_plant", "ALGEBRAS"]

#: The interconnection algebras of :func:`build_generalized_plant` (module docstring).
ALGEBRAS = ("exact", "python-control")


def _names(s: Sequence[str] | str) -> list[str]:
    return [s] if isinstance(s, str) else list(s)


def ss_block(A: Any, B: Any, C: Any, D: Any, *, inputs: Sequence[str] | str, outputs: Sequence[str] | str,
             states: Sequence[str] | str | None = None, name: str) -> control.StateSpace:
    """A state-space block with named signals (``states``: names, or a prefix for ``prefix_1, prefix_2, ...``)."""
    A = np.atleast_2d(np.asarray(A, dtype=float)) if np.size(A) else np.zeros((0, 0))
    n = A.shape[0]
    if isinstance(states, str):
        states = [f"{states}_{i + 1}" for i in range(n)]
    kw: dict[str, Any] = {"inputs": _names(inputs), "outputs": _names(outputs), "name": name}
    if states is not None:
        kw["states"] = list(states)
    if n == 0:
        D = np.atleast_2d(np.asarray(D, dtype=float))
        return control.ss(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D, **kw)
    return control.ss(A, B, C, D, **kw)


def tf_block(num: Sequence[float] | float, den: Sequence[float] | float = 1.0, *, input: str, output: str,
             name: str | None = None) -> control.StateSpace:
    """A SISO transfer function ``num(s)/den(s)`` as a named state-space block.

    Parameters
    ----------
    num, den : sequence of float
        Polynomial coefficients, highest power first.
    input, output : str
        Signal names.
    name : str, optional
        Block name (default ``"<output>_blk"``).
    """
    sys = control.ss(control.tf(np.atleast_1d(num).astype(float), np.atleast_1d(den).astype(float)))
    return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=[input], outputs=[output], name=name or f"{output}_blk")


def gain_block(k: float | np.ndarray, *, inputs: Sequence[str] | str, outputs: Sequence[str] | str,
               name: str | None = None) -> control.StateSpace:
    """A static gain ``y = k u`` with named signals (e.g. the constant weights W_d1, W_z2, W_z3)."""
    ins, outs = _names(inputs), _names(outputs)
    K = np.atleast_2d(np.asarray(k, dtype=float))
    if K.shape == (1, 1) and (len(ins), len(outs)) != (1, 1):
        K = K[0, 0] * np.eye(len(outs), len(ins))
    if K.shape != (len(outs), len(ins)):
        raise DimensionError(f"gain_block: gain of shape {K.shape} does not map {len(ins)} inputs "
                             f"to {len(outs)} outputs.")
    return control.ss(np.zeros((0, 0)), np.zeros((0, len(ins))), np.zeros((len(outs), 0)), K,
                      inputs=ins, outputs=outs, name=name or f"{outs[0]}_gain")


def sum_block(inputs: Sequence[str], output: str, *, name: str | None = None) -> control.StateSpace:
    """A summing junction: ``output = sum(+-inputs)``; a leading ``-`` subtracts (e.g. ``["r", "-y_J"]``)."""
    return control.summing_junction(inputs=list(inputs), output=output, name=name or f"{output}_sum")


def _as_ss(b: Any) -> control.StateSpace:
    if isinstance(b, control.TransferFunction):
        return control.ss(b)
    if not isinstance(b, control.StateSpace):
        raise DimensionError(f"build_generalized_plant: a block must be a control.StateSpace or TransferFunction; "
                             f"got {type(b).__name__}.")
    return b


def build_generalized_plant(blocks: Sequence[Any], *, w: Sequence[str], u: Sequence[str], z: Sequence[str],
                            y: Sequence[str], name: str = "P", check_unused: bool = True,
                            algebra: str = "exact") -> GeneralizedPlant:
    """Wire named blocks into a generalized plant (4.1).

    Parameters
    ----------
    blocks : sequence of control.StateSpace / TransferFunction / summing junctions
        Blocks with named inputs and outputs. Transfer functions are
        converted to state space. The plant's states are the blocks' states,
        in the order of ``blocks``, named ``<block>_<state>``.
    w, u : sequence of str
        External inputs: exogenous w (references, disturbances) and control
        inputs u; each must be an input signal name of some block.
    z, y : sequence of str
        External outputs: performance outputs z and measurements y; each must
        be an output signal name of some block, or an external input name
        (passed through).
    name : str
        Name of the plant.
    check_unused : bool
        Raise DimensionError if some block input is left unconnected. Unused
        block outputs are allowed.
    algebra : {"exact", "python-control"}
        How the interconnection is computed (module docstring).

    Returns
    -------
    GeneralizedPlant
        With ``w_names = w``, ``u_names = u``, ``z_names = z``, ``y_names = y``.

    Raises
    ------
    DimensionError
        Unknown, duplicated or unconnected signals, an algebraic loop (exact algebra).
    """
    if algebra not in ALGEBRAS:
        raise DimensionError(f"build_generalized_plant: algebra {algebra!r}; allowed: {list(ALGEBRAS)}.")
    w, u, z, y = list(w), list(u), list(z), list(y)
    for label, names in (("w + u", w + u), ("z + y", z + y)):
        dup = sorted({s for s in names if names.count(s) > 1})
        if dup:
            raise DimensionError(f"build_generalized_plant: signals {dup} appear more than once in {label}.")
    syslist = [_as_ss(b) for b in blocks]
    in_names = {s for b in syslist for s in b.input_labels}
    out_names = {s for b in syslist for s in b.output_labels}
    missing_in = [s for s in w + u if s not in in_names]
    if missing_in:
        raise DimensionError(f"build_generalized_plant: external inputs {missing_in} are not inputs of any "
                             f"block; block inputs: {sorted(in_names)}.")
    bad_out = [s for s in z + y if s not in out_names and s not in w + u]
    if bad_out:
        raise DimensionError(f"build_generalized_plant: outputs {bad_out} are not outputs of any block nor "
                             f"external inputs; block outputs: {sorted(out_names)}.")
    if algebra == "python-control":
        return _interconnect(syslist, w=w, u=u, z=z, y=y, name=name, check_unused=check_unused)
    return _exact(syslist, w=w, u=u, z=z, y=y, name=name, check_unused=check_unused)


def _combine(start: np.ndarray, coeffs: np.ndarray, rows: list[np.ndarray]) -> np.ndarray:
    """``start + sum_k coeffs[k] * rows[k]``, term by term in input order, exact zeros skipped."""
    out = start
    for c, r in zip(coeffs, rows):
        if c != 0.0:
            out = out + c * r
    return out


def _exact(syslist: list[control.StateSpace], *, w: list[str], u: list[str], z: list[str], y: list[str],
           name: str, check_unused: bool) -> GeneralizedPlant:
    """The exact signal-flow algebra (module docstring)."""
    ext = w + u
    m = len(ext)
    mats = [tuple(np.asarray(M, dtype=float) for M in (b.A, b.B, b.C, b.D)) for b in syslist]
    sizes = [M[0].shape[0] if M[0].size else 0 for M in mats]
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    n = int(offsets[-1])
    producer: dict[str, tuple[int, int]] = {}
    for k, b in enumerate(syslist):
        for j, s in enumerate(b.output_labels):
            if s in producer or s in ext:
                raise DimensionError(f"build_generalized_plant: signal {s!r} is produced more than once "
                                     f"(block outputs and external inputs must have distinct names).")
            producer[s] = (k, j)
    unconnected = sorted({s for b in syslist for s in b.input_labels if s not in producer and s not in ext})
    if unconnected and check_unused:
        raise DimensionError(f"build_generalized_plant: block inputs {unconnected} are not connected "
                             "(connect these signals or list them in w / u).")
    zero_x, zero_w = np.zeros(n), np.zeros(m)
    value: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for i, s in enumerate(ext):
        e = np.zeros(m)
        e[i] = 1.0
        value[s] = (zero_x, e)
    for s in unconnected:
        value[s] = (zero_x, zero_w)

    def rows_of(k: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
        ins = syslist[k].input_labels
        return [value[s][0] for s in ins], [value[s][1] for s in ins]

    pending = list(range(len(syslist)))
    while pending:
        done = []
        for k in pending:
            A, B, C, D = mats[k]
            ins = syslist[k].input_labels
            needed = [s for i, s in enumerate(ins) if np.any(D[:, i] != 0.0)]
            if not all(s in value for s in needed):
                continue
            rx = [value.get(s, (zero_x, zero_w))[0] for s in ins]
            rw = [value.get(s, (zero_x, zero_w))[1] for s in ins]
            o, nb = offsets[k], sizes[k]
            for j, s in enumerate(syslist[k].output_labels):
                cx = np.zeros(n)
                if nb:
                    cx[o:o + nb] = C[j]
                value[s] = (_combine(cx, D[j], rx), _combine(np.zeros(m), D[j], rw))
            done.append(k)
        if not done:
            raise DimensionError("build_generalized_plant: algebraic loop among the blocks "
                                 f"{[syslist[k].name for k in pending]} (a cycle of direct feedthroughs).")
        pending = [k for k in pending if k not in done]
    Ax, Bx = np.zeros((n, n)), np.zeros((n, m))
    for k, (A, B, C, D) in enumerate(mats):
        o, nb = offsets[k], sizes[k]
        if not nb:
            continue
        rx, rw = rows_of(k)
        Ax[o:o + nb] = _combine(np.zeros((nb, n)), np.ones(len(rx)), [np.outer(B[:, i], r) for i, r in enumerate(rx)])
        Ax[o:o + nb, o:o + nb] = Ax[o:o + nb, o:o + nb] + A
        Bx[o:o + nb] = _combine(np.zeros((nb, m)), np.ones(len(rw)), [np.outer(B[:, i], r) for i, r in enumerate(rw)])
    outs = [value[s] for s in z + y]
    Cx = np.array([r[0] for r in outs]).reshape(len(outs), n)
    Dx = np.array([r[1] for r in outs]).reshape(len(outs), m)
    nw, nz = len(w), len(z)
    states = [f"{b.name}_{s}" for b in syslist for s in (b.state_labels if b.nstates else [])]
    if len(set(states)) != len(states):
        states = None
    return GeneralizedPlant.from_matrices(Ax, Bx[:, :nw], Bx[:, nw:], Cx[:nz], Cx[nz:], Dx[:nz, :nw], Dx[:nz, nw:],
                                          Dx[nz:, :nw], Dx[nz:, nw:], w=w, u=u, z=z, y=y, states=states, name=name)


def _interconnect(syslist: list[control.StateSpace], *, w: list[str], u: list[str], z: list[str], y: list[str],
                  name: str, check_unused: bool) -> GeneralizedPlant:
    """``control.interconnect`` with implicit connections (module docstring)."""
    outlist = []
    out_names = {s for b in syslist for s in b.output_labels}
    for s in z + y:
        if s in out_names:
            outlist.append(s)
        else:
            alias = f"_pass_{s}"
            syslist.append(gain_block(1.0, inputs=s, outputs=alias, name=f"_pass_{s}_blk"))
            outlist.append(alias)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sys = control.interconnect(syslist, inplist=w + u, outlist=outlist, inputs=w + u, outputs=z + y, name=name)
    # unconnected block *inputs* are errors (a signal was forgotten); unused block outputs
    # (diagnostic signals not needed in w, u, z, y) are harmless and ignored
    msgs = [str(c.message) for c in caught if "unused input" in str(c.message).lower()]
    if check_unused and msgs:
        raise DimensionError("build_generalized_plant: " + " ".join(msgs)
                             + " (connect these signals or list them in w / u).")
    for c in caught:
        text = str(c.message).lower()
        if "unused output" not in text and "unused input" not in text:
            warnings.warn(c.message, c.category, stacklevel=3)
    ss = control.ss(sys)
    states = list(getattr(ss, "state_labels", []))
    if len(states) != ss.nstates or len(set(states)) != len(states):
        ss = control.ss(ss.A, ss.B, ss.C, ss.D, inputs=w + u, outputs=z + y, name=name)
    return GeneralizedPlant(ss, w=w, u=u, z=z, y=y, name=name)
