"""Figures that need stored designs or simulation traces.

* ``sensitivity`` -- Figure 4.2 analogue for every stored LTI design: S, T of
  the loop with the design model beside the desired S_d, T_d (4.7)
  (:func:`plot_sensitivity`, also for a live design), and Figure 4.9 analogues
  of the GS designs.
* ``responses`` -- Figures 4.4/4.5 style: joint, tip (raw and with the steady
  offset removed) and head position errors zoomed to ±50 µm around the ±10 µm
  corridor, with the end of the motion and the settling instants marked, one
  panel per simulated scenario (from the decimated traces
  ``scenarios/<id>.traces.npz``).
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from gantry.errors import ConfigError
from gantry.reports.figure_job import FigureJob

KNOWN = ("4.19", "4.20", "5.2", "sensitivity", "responses", "sampling", "ensembles", "tornado")


def _design_rows(out: Path) -> list[dict]:
    idx = out / "designs" / "index.json"
    return json.loads(idx.read_text()) if idx.exists() else []


def _design_inputs(design_dir: Path) -> tuple[str, ...]:
    return (str(design_dir / "record.json"), str(design_dir / "controller.npz"))


def plot_sensitivity(design: Any, path: str | Path, *, omega: np.ndarray | None = None) -> Path:
    """Bode magnitude plot of S, T, 1 - T_ry of the design beside S_d, T_d (Figure 4.2 analogue).

    Parameters
    ----------
    design : LTIDesign
        Or any object with its ``parameters``, ``params``, ``final_controller`` and ``gamma``.
    path : str or Path
        Output file (format from the suffix, e.g. ``.png``, ``.pdf``); written atomically.
    omega : array_like, optional
        Frequencies [rad/s].

    Returns
    -------
    Path
    """
    from gantry.designs.lti import thesis_lti_values
    from gantry.designs.lti_analysis import sensitivity
    from gantry.reports.canvas import new_figure, save_figure

    r = sensitivity(design, omega=omega)
    db = lambda x: 20 * np.log10(np.maximum(np.abs(x), 1e-300))  # noqa: E731
    fig = new_figure(figsize=(7, 4.5))
    ax = fig.subplots()
    ax.semilogx(r.omega, db(r.S_d), "k-", lw=1, label="S_d (4.7)")
    ax.semilogx(r.omega, db(r.T_d), "k--", lw=1, label="T_d (4.7)")
    ax.semilogx(r.omega, db(r.S), "C0-", label="S = 1/(1 + G K_e)")
    ax.semilogx(r.omega, db(r.T), "C1--", label="T = G K_e/(1 + G K_e)")
    ax.semilogx(r.omega, db(r.E_ry), "C2:", label="e_J / r = 1 - T_ry")
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("magnitude [dB]")
    ax.set_ylim(-100, 20)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"LTI design, x_H = {design.parameters['x_H']} m, gamma = {design.gamma:.3g} "
                 f"(thesis {thesis_lti_values()['gamma']})")
    ax.legend(loc="lower right", fontsize=8)
    return save_figure(fig, path)


def lti_sensitivity_files(design_dir: str, params, png: Path, svg: Path) -> None:
    """Figure 4.2 analogue of a stored LTI design: S, T of the loop with the design model beside S_d, T_d (4.7)."""
    import control

    from gantry.io.controller_store import load_design

    d = load_design(design_dir)
    A, B, C, D = d.matrices("cont")
    K = control.ss(A, B, C, D, inputs=d.record["inputs"], outputs=d.record["outputs"])
    design = SimpleNamespace(parameters=d.record["parameters"], params=params, final_controller=K,
                             gamma=d.record["gamma"], verified_norm=d.record.get("verified_norm"))
    for path in (png, svg):
        plot_sensitivity(design, path)


def gs_sensitivity_figure(design_dir: str, params, design_id: str):
    """Figure 4.9 analogue: S and T of a stored GS design, frozen at x_H = 0.2, 0.4, 0.6 (theta_dot = 0),
    with the design model (N = 1, ideal actuator), beside the desired first-order S_d (4.31) (GS2/GS3) or
    the second-order S_d, T_d (4.7) (GS1)."""
    from gantry.blocks.loop import loop_model
    from gantry.reports.canvas import new_figure
    from gantry.systems.freqresp import freqresp
    from gantry.blocks.weights import S_d, S_d_first_order, T_d
    from gantry.io.controller_store import load_design
    from gantry.robustness.gantry_uncertainty import stored_controller

    d = load_design(design_dir)
    w = np.logspace(0, 5, 300)
    s = 1j * w
    K_at = stored_controller(d)
    wt = d.record.get("weights", {})
    omega = float(wt.get("omega", 400.0))
    fig = new_figure(figsize=(7, 3.6))
    ax = fig.subplots()
    for x_H in (0.2, 0.4, 0.6):
        G = freqresp(loop_model(params, x_H=x_H, N=1, actuator="ideal"), w)[:, 0, 0]
        Kf = freqresp(K_at(x_H), w)
        labels = list(d.record["inputs"])
        K_e = Kf[:, 0, labels.index("e_J")]
        if "e_T" in labels:  # GS3: the tip error sees the same plant in this rigid view of the loop
            K_e = K_e + Kf[:, 0, labels.index("e_T")]
        L = G * K_e
        S = 1.0 / (1.0 + L)
        ax.loglog(w, np.abs(S), lw=1, label=f"S, x_H = {x_H}")
        ax.loglog(w, np.abs(L * S), lw=1, ls="--", label=f"T, x_H = {x_H}")
    if d.record.get("type") == "GS1":
        ax.loglog(w, np.abs(np.asarray(S_d(omega=omega, zeta=float(wt.get("zeta", 0.9)))(s)).ravel()), "k", lw=1.5,
                  label="S_d (4.7)")
        ax.loglog(w, np.abs(np.asarray(T_d(omega=omega, zeta=float(wt.get("zeta", 0.9)))(s)).ravel()), "k--",
                  lw=1.5, label="T_d (4.7)")
    else:
        ax.loglog(w, np.abs(np.asarray(S_d_first_order(omega=omega)(s)).ravel()), "k", lw=1.5, label="S_d (4.31)")
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("magnitude")
    ax.set_ylim(1e-8, 10)
    ax.set_title(f"{design_id}: frozen S, T (theta_dot = 0), design model, gamma = {d.record.get('gamma', float('nan')):.3g}",
                 fontsize=9)
    ax.legend(fontsize=6, ncols=2)
    return fig


def sensitivity_jobs(out: Path, experiment) -> list:
    """Figure 4.2 analogues of the stored LTI designs, then Figure 4.9 analogues of the GS designs."""
    params = experiment.model.parameters()
    rows = _design_rows(out)
    lti, gs = [], []
    for row in rows:
        ddir = out / "designs" / row["id"]
        kind = json.loads((ddir / "record.json").read_text()).get("kind")
        if kind == "LTI":
            lti.append(FigureJob(f"fig_4_2_{row['id']}",
                                 f"Figure 4.2 analogue: S and T of {row['id']} with the design model",
                                 lti_sensitivity_files, (str(ddir), params), _design_inputs(ddir), writes_files=True))
        elif kind == "GS":
            gs.append(FigureJob(f"fig_4_9_{row['id']}",
                                f"Figure 4.9 analogue: frozen S and T of {row['id']} beside the desired sensitivity",
                                gs_sensitivity_figure, (str(ddir), params, row["id"]), _design_inputs(ddir)))
    return lti + gs


def response_page_figure(rows: list[dict], traces: list[str]):
    """Figures 4.4/4.5 style: joint error, tip error raw and with the steady offset removed, head error, zoomed
    to ±50 µm around the ±10 µm corridor, with the end of the motion and the settling instants; one panel per
    scenario (:func:`gantry.reports.responses.error_panel`)."""
    from gantry.reports.canvas import new_figure
    from gantry.reports.responses import error_panel

    fig = new_figure(figsize=(9.5, 2.4 * len(rows) + 0.3))
    axes = fig.subplots(len(rows), 1, squeeze=False, sharex=True)
    for ax, row, path in zip(axes[:, 0], rows, traces):
        with np.load(path) as tr:
            t = tr["t"] * 1e3
            e_H = tr["e_H"] * 1e6 if "e_H" in tr.files else None
            error_panel(ax, t, tr["e_J"] * 1e6, tr["e_T"] * 1e6, tip_offset_um=row["tip_offset_um"],
                        t_motion_ms=row["t_motion_ms"], settling=row["settling"], e_H_um=e_H,
                        head_offset_um=row["head_y_offset_um"], label=row["id"])
    axes[-1, 0].set_xlabel("time from start of motion [ms]")
    fig.tight_layout()
    return fig


def _settling_ms(st: dict | None) -> float | None:
    return None if st is None or not st["settled"] else st["time_ms"]


def response_jobs(out: Path) -> list:
    """One page of four scenarios each (from the decimated traces ``scenarios/<id>.traces.npz``)."""
    idx = out / "scenarios" / "index.json"
    if not idx.exists():
        return []
    rows = []
    for r in json.loads(idx.read_text()):
        st = r["settling"]
        rows.append({"id": r["id"], "tip_offset_um": float(r.get("metrics", {}).get("tip_offset_um") or 0.0),
                     "head_y_offset_um": float(r.get("metrics", {}).get("head_y_offset_um") or 0.0),
                     "t_motion_ms": 1e3 * float(r.get("info", {}).get("motion_duration") or 0.0),
                     # "tip", "head_y": offset removed (the thesis's method, the tables' columns); "_raw": measured
                     "settling": {k: _settling_ms(st.get(k)) for k in ("joint", "tip", "tip_raw", "head_y",
                                                                       "head_y_raw") if k in st}})
    per_fig = 4
    jobs = []
    for start in range(0, len(rows), per_fig):
        chunk = rows[start:start + per_fig]
        traces = tuple(str(out / "scenarios" / f"{r['id']}.traces.npz") for r in chunk)
        jobs.append(FigureJob(f"fig_responses_{start // per_fig + 1}",
                              f"Figures 4.4/4.5 style: position errors around the ±10 µm corridor, raw and "
                              f"offset-removed tip (scenarios {start + 1}-{start + len(chunk)})",
                              response_page_figure, (chunk, list(traces)), traces))
    return jobs


def jobs(name: str, *, out: Path, experiment) -> list:
    """The figure jobs of the named figure (see the module docstring)."""
    if name == "sensitivity":
        return sensitivity_jobs(out, experiment)
    if name == "responses":
        return response_jobs(out)
    raise ConfigError(f"Unknown figure {name!r} in 'figures'; allowed: {list(KNOWN)}.")
