"""Response figures in the style of the thesis's Figures 4.3 and 4.4.

* :func:`overview_figure` (Figure 4.3 style): joint position with reference,
  joint velocity (true and Backward-Euler estimate (3.11)), motor current
  command (2.26), and the joint and tip position errors.
* :func:`error_zoom_figure` (Figure 4.4 style): joint and tip position errors
  zoomed to a few tens of micrometers around the +-10 um corridor, one panel
  per run (e.g. head fixed at 0.2 / 0.4 / 0.6 m and moving), with the
  settling instants marked.

Figures are returned (matplotlib ``Figure``); :func:`save_figure` writes one
atomically. Nothing here prints.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Sequence

import numpy as np

from gantry.io.results import atomic_write_bytes

TOL_UM = 10.0


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def overview_figure(result, *, title: str | None = None):
    """Figure 4.3-style overview of one run.

    Parameters
    ----------
    result : gantry.simulation.SimulationResult
        The run.
    title : str, keyword-only
        Figure title; default the scenario and controller names.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    t = result.t
    fig, ax = plt.subplots(4, 1, figsize=(7.5, 9.0), sharex=True)
    ax[0].plot(t, result["r"] * 1e3, "k--", lw=1, label="reference r")
    ax[0].plot(t, result["y_J"] * 1e3, lw=1.2, label="joint y_J")
    ax[0].set_ylabel("position [mm]")
    ax[0].legend(loc="lower right", fontsize=8)
    ax[1].plot(t, result["v_J_est"], lw=0.6, color="0.6", label="estimate (3.11)")
    ax[1].plot(t, result["v_J"], lw=1.2, label="true v_J")
    ax[1].plot(t, result["r_dot"], "k--", lw=1, label="reference")
    ax[1].set_ylabel("velocity [m/s]")
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, result["i_q"] if np.any(result["i_q"]) else result["u_K"], lw=0.8)
    ax[2].set_ylabel("current i_q [A]" if np.any(result["i_q"]) else "u_K [N]")
    ax[3].plot(t, result["e_J"] * 1e3, lw=1.2, label="joint")
    ax[3].plot(t, result["e_T"] * 1e3, lw=1.0, ls="--", label="tip")
    ax[3].set_ylabel("position error [mm]")
    ax[3].set_xlabel("time [s]")
    ax[3].legend(loc="upper right", fontsize=8)
    for a in ax:
        a.grid(True, lw=0.3)
    fig.suptitle(title or f"{result.name} ({result.controller_id})", fontsize=10)
    fig.tight_layout()
    return fig


def error_zoom_figure(results: Sequence, *, labels: Sequence[str] | None = None, span_um: float = 40.0,
                      t_range: tuple[float, float] | None = None, title: str | None = None):
    """Figure 4.4-style zoom of joint and tip errors around the +-10 um corridor.

    Parameters
    ----------
    results : sequence of SimulationResult
        One panel per run.
    labels : sequence of str, keyword-only
        Panel titles; default the scenario names.
    span_um : float, keyword-only
        Half-height of the error axis [um].
    t_range : (float, float), keyword-only
        Time axis limits [s]; default from the end of the motion minus 0.1 s
        to the end of the horizon.
    title : str, keyword-only
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _plt()
    results = list(results)
    labels = list(labels) if labels is not None else [r.name for r in results]
    fig, axes = plt.subplots(len(results), 1, figsize=(7.5, 2.3 * len(results) + 0.6), squeeze=False)
    for ax, res, lab in zip(axes[:, 0], results, labels):
        t = res.t
        ax.plot(t, res["e_J"] * 1e6, lw=1.2, label="joint")
        ax.plot(t, res["e_T"] * 1e6, lw=1.0, ls="--", label="tip")
        ax.axhline(TOL_UM, color="k", lw=0.6)
        ax.axhline(-TOL_UM, color="k", lw=0.6)
        m = res.metrics
        for st, color in ((m.joint, "C0"), (m.tip, "C1")):
            if st.settled and st.time_ms is not None:
                ax.axvline(st.time_ms / 1e3, color=color, lw=0.6, ls=":")
        js = "-" if m.joint.time_ms is None else f"{m.joint.time_ms:.0f}"
        ts = "-" if m.tip.time_ms is None else f"{m.tip.time_ms:.0f}"
        ax.set_title(f"{lab}: settling joint {js} ms, tip {ts} ms", fontsize=9)
        ax.set_ylim(-span_um, span_um)
        t_end = float(res.info.get("motion_duration", 0.0))
        ax.set_xlim(*(t_range or (max(0.0, t_end - 0.1), float(t[-1]))))
        ax.set_ylabel("error [um]")
        ax.grid(True, lw=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def save_figure(fig, path: str | os.PathLike[str], *, dpi: int = 120) -> Path:
    """Save a figure atomically (format from the file suffix) and close it."""
    plt = _plt()
    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=path.suffix.lstrip(".") or "png", dpi=dpi)
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())
