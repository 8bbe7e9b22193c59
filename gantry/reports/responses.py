"""Response figures in the style of the thesis's Figures 4.3 and 4.4.

* :func:`overview_figure` (Figure 4.3 style): joint position with reference,
  joint velocity (true and Backward-Euler estimate (3.11)), motor current
  command (2.26), and the joint and tip position errors.
* :func:`error_zoom_figure` (Figure 4.4 style): joint and tip position errors
  zoomed to a few tens of micrometers around the +-10 um corridor, one panel
  per run (e.g. head fixed at 0.2 / 0.4 / 0.6 m and moving), with the
  settling instants marked.

Figures are returned (matplotlib ``Figure``); :func:`gantry.reports.canvas.save_figure` writes one
atomically. Nothing here prints.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from gantry.reports.canvas import UM, new_figure

TOL_UM = 10.0


def _settled_text(ms: float | None) -> str:
    return "not settled" if ms is None else f"{ms:.0f} ms"


def error_panel(ax: Any, t_ms: np.ndarray, e_J_um: np.ndarray, e_T_um: np.ndarray, *, tip_offset_um: float,
                t_motion_ms: float, settling: Mapping[str, float | None], e_H_um: np.ndarray | None = None,
                head_offset_um: float = 0.0, span_um: float = 50.0, label: str = "") -> None:
    """One panel of position errors around the ±10 µm corridor (Figures 4.4/4.5 style).

    Draws the joint error, the tip error as measured ("raw") and with the steady tip-joint offset removed
    (the thesis's tip data, Section 4.1.3: e_T + offset), optionally the head's y error, the corridor, the
    end of the motion and a marker at each settling instant; the panel title gives the settling times of
    exactly the curves drawn.

    Parameters
    ----------
    ax : matplotlib Axes
    t_ms : ndarray
        Time from the start of the motion [ms].
    e_J_um, e_T_um : ndarray
        Joint and raw tip errors r - y [µm].
    tip_offset_um : float, keyword-only
        The removed offset: mean of y_T - y_J over the last 50 ms [µm].
    t_motion_ms : float, keyword-only
        End of the beam motion [ms].
    settling : mapping, keyword-only
        Settling instants [ms] by curve: ``joint``, ``tip`` (offset removed), ``tip_raw``, ``head_y`` (offset
        removed, as the tables' head_y column), ``head_y_raw``; None = not settled, a missing key = not
        computed (no marker, not in the title). Each marker sits on the curve its time was measured on.
    e_H_um : ndarray, keyword-only
        Head y error as measured [µm], drawn if given, raw and with the steady offset removed.
    head_offset_um : float, keyword-only
        The removed head offset: mean of y_H - y_J over the last 50 ms [µm].
    span_um : float, keyword-only
        Half-height of the error axis [µm].
    label : str, keyword-only
        Start of the panel title (the scenario).
    """
    # key: (error, color, line style, curve label, name in the title and the marker label, marker)
    curves = {"joint": (e_J_um, "C0", "-", "joint e_J", "joint", "o"),
              "tip": (e_T_um + tip_offset_um, "C1", "-", f"tip e_T, offset y_T - y_J = {tip_offset_um:+.1f} {UM} "
                      "removed", "tip (offset removed)", "D"),
              "tip_raw": (e_T_um, "C1", ":", "tip e_T, raw", "tip raw", "s")}
    if e_H_um is not None:
        curves["head_y"] = (e_H_um + head_offset_um, "C2", "-", f"head e_H (y), offset y_H - y_J = "
                            f"{head_offset_um:+.1f} {UM} removed", "head y (offset removed)", "^")
        curves["head_y_raw"] = (e_H_um, "C2", ":", "head e_H (y), raw", "head y raw", "v")
    ax.axhspan(-TOL_UM, TOL_UM, color="0.88", lw=0, zorder=0, label=f"±{TOL_UM:g} {UM} corridor")
    for key, (e, color, ls, lab, _name, _m) in curves.items():
        ax.plot(t_ms, e, color=color, ls=ls, lw=0.8 if key.startswith("head_y") else 1.1, label=lab)
    if t_motion_ms > 0:
        ax.axvline(t_motion_ms, color="k", ls="-.", lw=0.8, label=f"end of motion, {t_motion_ms:.0f} ms")
    parts = []
    for key, (e, color, _ls, _lab, name, marker) in curves.items():
        if key not in settling:
            continue
        ms = settling[key]
        parts.append(f"{name} {_settled_text(ms)}")
        if ms is not None:
            ax.plot([ms], [float(np.interp(ms, t_ms, e))], marker=marker, color=color, ms=6, ls="none",
                    mfc="none" if key.endswith("_raw") else color, label=f"{name} settled, {ms:.0f} ms")
    ax.set_title((f"{label}: " if label else "") + "settling " + ", ".join(parts), fontsize=8)
    ax.set_ylim(-span_um, span_um)
    ax.set_ylabel(f"position error [{UM}]")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.01, 0.5))


def result_settling(result: Any) -> dict[str, float | None]:
    """The settling instants of a run for :func:`error_panel` (None = not settled)."""
    return {k: (st.time_ms if st.settled else None) for k, st in result.metrics.by_signal().items()
            if st is not None and k != "head_x"}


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
    t = result.t
    fig = new_figure(figsize=(7.5, 9.0))
    ax = fig.subplots(4, 1, sharex=True)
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
    """Figure 4.4-style zoom of joint and tip errors around the ±10 µm corridor (:func:`error_panel`).

    Parameters
    ----------
    results : sequence of SimulationResult
        One panel per run.
    labels : sequence of str, keyword-only
        Panel titles; default the scenario names.
    span_um : float, keyword-only
        Half-height of the error axis [µm].
    t_range : (float, float), keyword-only
        Time axis limits [s]; default from the end of the motion minus 0.1 s
        to the end of the horizon.
    title : str, keyword-only
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    results = list(results)
    labels = list(labels) if labels is not None else [r.name for r in results]
    fig = new_figure(figsize=(9.0, 2.3 * len(results) + 0.6))
    axes = fig.subplots(len(results), 1, squeeze=False)
    for ax, res, lab in zip(axes[:, 0], results, labels):
        t_ms = np.asarray(res.t) * 1e3
        t_end = float(res.info.get("motion_duration", 0.0))
        error_panel(ax, t_ms, res["e_J"] * 1e6, res["e_T"] * 1e6, tip_offset_um=1e6 * res.metrics.tip_offset,
                    t_motion_ms=1e3 * t_end, settling=result_settling(res), e_H_um=res["e_H"] * 1e6,
                    head_offset_um=1e6 * res.metrics.head_y_offset, span_um=span_um, label=lab)
        lo, hi = t_range or (max(0.0, t_end - 0.1), float(res.t[-1]))
        ax.set_xlim(1e3 * lo, 1e3 * hi)
    axes[-1, 0].set_xlabel("time from start of motion [ms]")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


