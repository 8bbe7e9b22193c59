"""Build a generalized plant (4.1) from named blocks, like a block diagram.

Figure 4.1 of the thesis reads as blocks and signals::

    P = build_generalized_plant(
        blocks=[beam, actuator, integrator, W_z1, W_z2, W_z3, W_d1, W_d2,
                sum_block(["r", "-y_J"], "e_J"), ...],
        w=["r", "d1", "d2"], u=["u_K"], z=["z1", "z2", "z3"], y=["r", "eps"])

Blocks are python-control systems with named inputs and outputs; signals
with the same name are connected (python-control's ``interconnect`` with
implicit connections, or explicit ``connections``). A name in ``z`` or ``y``
that is an external input (such as the measured reference ``r`` of (4.11))
is passed through by an automatically inserted unity block.
"""

from __future__ import annotations

import warnings
from typing import Any, Sequence

import numpy as np

from gantry.errors import DimensionError
from gantry.synthesis.plant import GeneralizedPlant


def tf_block(num: Sequence[float] | float, den: Sequence[float] | float = 1.0, *, input: str, output: str,
             name: str | None = None):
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
    import control

    sys = control.ss(control.tf(np.atleast_1d(num).astype(float), np.atleast_1d(den).astype(float)))
    return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=[input], outputs=[output],
                      name=name or f"{output}_blk")


def gain_block(k: float | np.ndarray, *, inputs: Sequence[str] | str, outputs: Sequence[str] | str,
               name: str | None = None):
    """A static gain ``y = k u`` with named signals (e.g. the constant weights W_d1, W_z2, W_z3)."""
    import control

    ins = [inputs] if isinstance(inputs, str) else list(inputs)
    outs = [outputs] if isinstance(outputs, str) else list(outputs)
    K = np.atleast_2d(np.asarray(k, dtype=float))
    if K.shape == (1, 1) and (len(ins), len(outs)) != (1, 1):
        K = K[0, 0] * np.eye(len(outs), len(ins))
    if K.shape != (len(outs), len(ins)):
        raise DimensionError(f"gain_block: gain of shape {K.shape} does not map {len(ins)} inputs "
                             f"to {len(outs)} outputs.")
    return control.ss(np.zeros((0, 0)), np.zeros((0, len(ins))), np.zeros((len(outs), 0)), K,
                      inputs=ins, outputs=outs, name=name or f"{outs[0]}_gain")


def sum_block(inputs: Sequence[str], output: str, *, name: str | None = None):
    """A summing junction: ``output = sum(+-inputs)``; a leading ``-`` subtracts (e.g. ``["r", "-y_J"]``)."""
    import control

    return control.summing_junction(inputs=list(inputs), output=output, name=name or f"{output}_sum")


def build_generalized_plant(blocks: Sequence[Any], *, w: Sequence[str], u: Sequence[str],
                            z: Sequence[str], y: Sequence[str],
                            connections: Sequence[Any] | None = None, name: str = "P",
                            check_unused: bool = True) -> GeneralizedPlant:
    """Wire named blocks into a generalized plant (4.1).

    Parameters
    ----------
    blocks : sequence of control.StateSpace / TransferFunction / summing junctions
        Blocks with named inputs and outputs. Transfer functions are
        converted to state space.
    w, u : sequence of str
        External inputs: exogenous w (references, disturbances) and control
        inputs u; each must be an input signal name of some block.
    z, y : sequence of str
        External outputs: performance outputs z and measurements y; each must
        be an output signal name of some block, or an external input name
        (passed through).
    connections : sequence, optional
        Explicit ``control.interconnect`` connections; default: connect
        signals with the same name.
    name : str
        Name of the plant.
    check_unused : bool
        Raise DimensionError if some block input is left unconnected
        (python-control would only warn). Unused block outputs are allowed.

    Returns
    -------
    GeneralizedPlant
        With ``w_names = w``, ``u_names = u``, ``z_names = z``, ``y_names = y``.

    Raises
    ------
    DimensionError
        Unknown, duplicated or unconnected signals.
    """
    import control

    w, u, z, y = list(w), list(u), list(z), list(y)
    for label, names in (("w + u", w + u), ("z + y", z + y)):
        dup = sorted({s for s in names if names.count(s) > 1})
        if dup:
            raise DimensionError(f"build_generalized_plant: signals {dup} appear more than once in {label}.")
    syslist = []
    for b in blocks:
        if isinstance(b, control.TransferFunction):
            b = control.ss(b)
        syslist.append(b)
    in_names = {s for b in syslist for s in b.input_labels}
    out_names = {s for b in syslist for s in b.output_labels}
    missing_in = [s for s in w + u if s not in in_names]
    if missing_in:
        raise DimensionError(f"build_generalized_plant: external inputs {missing_in} are not inputs of any "
                             f"block; block inputs: {sorted(in_names)}.")
    outlist = []
    for s in z + y:
        if s in out_names:
            outlist.append(s)
        elif s in w + u:
            alias = f"_pass_{s}"
            syslist.append(gain_block(1.0, inputs=s, outputs=alias, name=f"_pass_{s}_blk"))
            outlist.append(alias)
        else:
            raise DimensionError(f"build_generalized_plant: output {s!r} is not an output of any block "
                                 f"nor an external input; block outputs: {sorted(out_names)}.")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        kw: dict[str, Any] = dict(inplist=w + u, outlist=outlist, inputs=w + u, outputs=z + y, name=name)
        if connections is not None:
            kw["connections"] = list(connections)
        sys = control.interconnect(syslist, **kw)
    # unconnected block *inputs* are errors (a signal was forgotten); unused block outputs
    # (diagnostic signals not needed in w, u, z, y) are harmless and ignored
    msgs = [str(c.message) for c in caught if "unused input" in str(c.message).lower()]
    if check_unused and msgs:
        raise DimensionError("build_generalized_plant: " + " ".join(msgs)
                             + " (connect these signals or list them in w / u).")
    for c in caught:
        text = str(c.message).lower()
        if "unused output" not in text and "unused input" not in text:
            warnings.warn(c.message, c.category, stacklevel=2)
    ss = control.ss(sys)
    states = list(getattr(ss, "state_labels", []))
    if len(states) != ss.nstates or len(set(states)) != len(states):
        states = None
    return GeneralizedPlant.from_statespace(ss, w=w, u=u, z=z, y=y, name=name, states=states)
