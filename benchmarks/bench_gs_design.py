"""Benchmark and tables of the gain-scheduled designs (thesis Section 4.2.3).

Prints, for each design, the wall time of the whole design (synthesis,
refinement, dense-grid verification, 82 ZOH controllers, frozen checks)
against the target of 60 s, the dense-grid verification time against 30 s,
and gamma beside the thesis's value; then the tables of docs/gs_design.md:

* gamma against the variable bound (1e6, 1e8, 1e10) - GS2 by default,
* parameter-dependent X, Y against constant X or constant Y (GS2),
* interpolation error of (4.28) against q (5, 11, 21, 41, 81).

Run::

    python benchmarks/bench_gs_design.py                 # designs + GS2 tables
    python benchmarks/bench_gs_design.py --designs GS2 --no-tables
    python benchmarks/bench_gs_design.py --bound-designs GS1 GS2 GS3

Results are also written to ``benchmarks/results/gs_design.json``.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

TARGET_DESIGN_S = 60.0
TARGET_VERIFY_S = 30.0


def _design_row(kind: str) -> dict:
    from gantry.designs.gs import VERIFY_GRID, design_gs
    from gantry.synthesis.lpv import verify_lpv

    t0 = time.perf_counter()
    d = design_gs(kind)
    t_design = time.perf_counter() - t0
    # dense-grid verification alone, including the evaluation of the 401 plants
    t1 = time.perf_counter()
    dense = d.synthesis.plant.resample({"x_H": VERIFY_GRID})
    ver = verify_lpv(d.synthesis.solution, dense)
    t_verify = time.perf_counter() - t1
    rec = d.record()
    return {"kind": kind, "gamma": d.gamma, "gamma_opt": d.synthesis.gamma_opt, "gamma_thesis": d.thesis_gamma,
            "design_s": t_design, "verify_s": t_verify, "verify_eig_s": ver.elapsed,
            "dense_max_eig": ver.worst_lmi, "dense_min_coupling": ver.worst_coupling, "verified": ver.passed,
            "refinement_rounds": d.synthesis.refinement_rounds, "n_design_points": int(d.synthesis.design_points.shape[0]),
            "frozen_checks": rec["frozen_checks"], "solves": rec["solves"], "design": d}


def _gamma_only(kind: str, **opt_changes) -> dict:
    from gantry.designs.gs import default_gs_options, design_gs

    t0 = time.perf_counter()
    try:
        d = design_gs(kind, options=default_gs_options(**opt_changes), controllers=False, checks=False)
        return {"gamma": d.gamma, "gamma_opt": d.synthesis.gamma_opt, "verified": d.synthesis.verification.passed,
                "seconds": time.perf_counter() - t0, "error": None}
    except Exception as exc:  # report, do not hide
        return {"gamma": None, "gamma_opt": None, "verified": False, "seconds": time.perf_counter() - t0,
                "error": f"{type(exc).__name__}: {exc}"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--designs", nargs="*", default=["GS1", "GS2", "GS3"])
    ap.add_argument("--bound-designs", nargs="*", default=["GS2"])
    ap.add_argument("--no-tables", action="store_true")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "gs_design.json"))
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    out: dict = {"designs": [], "bound_table": [], "xy_table": [], "interpolation_table": []}

    print(f"{'design':6} {'gamma':>8} {'thesis':>7} {'design [s]':>11} {'target':>7} {'verify [s]':>11} "
          f"{'target':>7} {'dense max eig':>14} {'rounds':>6}")
    gs2 = None
    for kind in args.designs:
        r = _design_row(kind)
        if kind == "GS2":
            gs2 = r["design"]
        d = r.pop("design")
        out["designs"].append(r)
        print(f"{kind:6} {r['gamma']:8.3f} {r['gamma_thesis']:7.2f} {r['design_s']:11.1f} {TARGET_DESIGN_S:7.0f} "
              f"{r['verify_s']:11.3f} {TARGET_VERIFY_S:7.0f} {r['dense_max_eig']:14.3e} {r['refinement_rounds']:6d}")
        for c in r["frozen_checks"]:
            print(f"       frozen: {c['label']}: stable={c['stable']} (worst max Re pole {c['worst_max_real_pole']:.3g}"
                  f" at x_H={c['worst_x_H']})")
        del d

    if not args.no_tables:
        print("\ngamma vs variable bound R (bound in scaled coordinates)")
        for kind in args.bound_designs:
            for R in (1e6, 1e8, 1e10):
                row = {"kind": kind, "variable_bound": R, **_gamma_only(kind, variable_bound=R)}
                out["bound_table"].append(row)
                print(f"  {kind} R={R:.0e}: gamma={row['gamma']} verified={row['verified']} "
                      f"({row['seconds']:.0f} s) {row['error'] or ''}")
        print("\nparameter-dependent X, Y vs constant X or Y (GS2)")
        for label, ch in (("X(theta), Y(theta)", {}), ("X constant", {"x_constant": True}),
                          ("Y constant", {"y_constant": True}), ("affine basis (4.29)", {"basis": "affine"})):
            row = {"case": label, **_gamma_only("GS2", **ch)}
            out["xy_table"].append(row)
            print(f"  {label:22}: gamma={row['gamma']} verified={row['verified']} ({row['seconds']:.0f} s) "
                  f"{row['error'] or ''}")
        if gs2 is not None:
            from gantry.controllers.interpolation import interpolation_error

            print("\ninterpolation error (4.28) vs q (GS2, continuous matrices, max entry error / max entry)")
            for q in (5, 11, 21, 41, 81):
                for method in ("continuous", "zoh"):
                    e = interpolation_error(gs2.continuous_controller, q=q, theta_range=(0.2, 0.6),
                                            rate_bounds=(-3.5, 3.5), method=method, n_test=1)
                    out["interpolation_table"].append(e.__dict__)
                    print(f"  q={q:3d} {method:10}: {100 * e.relative_error:.4f} %  (target at q=41: < 1 %)")

    from gantry.io.results import write_json

    write_json(args.out, out)
    print(f"\nwritten {args.out}")


if __name__ == "__main__":
    main()
