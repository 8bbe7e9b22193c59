"""Benchmark of the gain-scheduled designs (thesis Section 4.2.3) against the previous implementation.

For each design it prints, measured in one run (interleaved, previous then current):

* the wall time of the whole design (frozen lower bound, synthesis with the certified bisection,
  the 82 interpolated controllers, all checks) and of each stage, against the target of 20 s;
* the batched dense-grid verification of (4.15) (401 points x 2 rates), against the target of 1 s;
* the same design by the previous implementation (a git worktree of ``--previous``, run in a
  subprocess with this interpreter), and the ratio previous / current;
* gamma (certified) beside the previous value, the thesis's value and the frozen lower bound.

``--remedies`` adds the measurement behind the choice of the 10 kHz remedy (docs/gs_design.md,
section 2): GS2 without z2 with no remedy, with the pole region (two radii) and with LMI Lab's
feasibility radius on all decision variables (two radii), each with the 10 kHz acceptance test.

Run::

    python benchmarks/bench_gs_design.py                          # GS1, GS2, GS3 vs the previous implementation
    python benchmarks/bench_gs_design.py --designs GS2 --remedies
    python benchmarks/bench_gs_design.py --previous none          # no comparison

Results are also written to ``benchmarks/results/gs_design.json``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

#: The implementation before the certified-bisection rework (main after issues 12 and 15).
PREVIOUS_REF = "df06683"
TARGET_DESIGN_S = 20.0
TARGET_VERIFY_S = 1.0
ROOT = Path(__file__).resolve().parents[1]

_PREVIOUS_SCRIPT = """
import json, sys, time, warnings
warnings.simplefilter("ignore")
sys.path.insert(0, {root!r})
from gantry.designs.gs import design_gs
t0 = time.perf_counter()
d = design_gs({kind!r})
print("RESULT " + json.dumps({{"seconds": time.perf_counter() - t0, "gamma": float(d.gamma)}}))
"""


def _previous(kind: str, tree: Path) -> dict:
    """Time ``design_gs(kind)`` of the previous implementation in a fresh interpreter."""
    code = _PREVIOUS_SCRIPT.format(root=str(tree), kind=kind)
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tree)
    line = next((x for x in p.stdout.splitlines() if x.startswith("RESULT ")), None)
    if p.returncode != 0 or line is None:
        return {"seconds": time.perf_counter() - t0, "gamma": None, "error": (p.stderr or p.stdout)[-300:]}
    return json.loads(line[len("RESULT "):])


def _current(kind: str, **opts) -> dict:
    from gantry.designs.gs import VERIFY_GRID, default_gs_options, design_gs
    from gantry.synthesis.lpv import verify_lpv

    t0 = time.perf_counter()
    try:
        d = design_gs(kind, options=default_gs_options(**opts) if opts else None)
    except Exception as exc:  # noqa: BLE001 - a failed design is a result of the benchmark, reported
        return {"seconds": time.perf_counter() - t0, "gamma": None, "error": f"{type(exc).__name__}: {exc}"[:300]}
    seconds = time.perf_counter() - t0
    t1 = time.perf_counter()
    dense = d.synthesis.plant.resample({"x_H": VERIFY_GRID})
    ver = verify_lpv(d.synthesis.solution, dense)
    rec = d.record()
    return {"seconds": seconds, "stages": {k: round(v, 2) for k, v in d.timings.items()},
            "verify_s": time.perf_counter() - t1, "verify_eig_s": ver.elapsed, "gamma": d.gamma,
            "bracket": rec["gamma_bracket"], "gamma_opt": rec["gamma_opt"], "gamma_thesis": d.thesis_gamma,
            "lower_bound": (rec["frozen_lower_bound"] or {}).get("lower_bound"),
            "frozen_norm_max": rec["frozen_norm"]["max_norm"],
            "sampled_rho": max(c["worst_spectral_radius"] for c in rec["sampled_checks"]),
            "max_pole_modulus": (rec["pole_region"] or {}).get("max_pole_modulus"),
            "design_points": len(rec["design_points"]), "solves": len(rec["solves"]), "error": None}


def _fmt(x, f=".3f") -> str:
    return "-" if x is None else format(x, f)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--designs", nargs="*", default=["GS2", "GS3", "GS1"])
    ap.add_argument("--previous", default=PREVIOUS_REF, help="git ref of the previous implementation, or 'none'")
    ap.add_argument("--remedies", action="store_true", help="also measure the 10 kHz remedies on GS2")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "gs_design.json"))
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    out: dict = {"previous_ref": args.previous, "designs": [], "remedies": []}
    tmp = None
    if args.previous != "none":
        tmp = Path(tempfile.mkdtemp(prefix="gantry-prev-"))
        subprocess.run(["git", "worktree", "add", "--detach", str(tmp / "tree"), args.previous], cwd=ROOT,
                       check=True, capture_output=True)
    try:
        print(f"{'design':6} {'gamma':>7} {'bracket low':>11} {'lower bnd':>9} {'thesis':>6} {'time [s]':>9} "
              f"{'target':>6} {'verify [s]':>10} {'prev gamma':>10} {'prev [s]':>9} {'prev/cur':>8}")
        for kind in args.designs:
            prev = _previous(kind, tmp / "tree") if tmp is not None else None
            cur = _current(kind)
            ratio = (prev["seconds"] / cur["seconds"]) if prev and cur.get("gamma") is not None else None
            out["designs"].append({"kind": kind, "current": cur, "previous": prev, "ratio_previous_current": ratio})
            if cur["error"]:
                print(f"{kind:6} FAILED {cur['error']}")
                continue
            print(f"{kind:6} {cur['gamma']:7.3f} {cur['bracket'][0]:11.3f} {_fmt(cur['lower_bound']):>9} "
                  f"{cur['gamma_thesis']:6.2f} {cur['seconds']:9.1f} {TARGET_DESIGN_S:6.0f} {cur['verify_s']:10.2f} "
                  f"{_fmt(prev and prev['gamma']):>10} {_fmt(prev and prev['seconds'], '.1f'):>9} "
                  f"{_fmt(ratio, '.2f'):>8}")
            print(f"       stages {cur['stages']}; dense verification eigvalsh {cur['verify_eig_s']:.3f} s; "
                  f"frozen norm max {cur['frozen_norm_max']:.3f}; 10 kHz rho {cur['sampled_rho']:.6f}; "
                  f"fastest pole {_fmt(cur['max_pole_modulus'], '.0f')} rad/s; {cur['design_points']} design points, "
                  f"{cur['solves']} solves")
        if args.remedies:
            from gantry.synthesis.pole_region import PoleRegion

            print("\nGS2 without z2: the 10 kHz remedies (each with the 10 kHz acceptance test)")
            cases = (("none (A_hat eliminated)", dict(pole_region=None)),
                     ("pole region |s| < 1e4 rad/s (default)", {}),
                     ("pole region |s| < 5e3 rad/s", dict(pole_region=PoleRegion(max_modulus=5e3))),
                     ("feasibility radius 2e6, A_hat in basis", dict(pole_region=None, ahat="basis",
                                                                     feasibility_radius=2e6)),
                     ("feasibility radius 1e7, A_hat in basis", dict(pole_region=None, ahat="basis",
                                                                     feasibility_radius=1e7)))
            for label, opts in cases:
                r = _current("GS2", special_cases=False, **opts)
                out["remedies"].append({"case": label, **r})
                print(f"  {label:40}: gamma {_fmt(r['gamma'])} ({r['seconds']:.0f} s) "
                      f"{'' if r['error'] else 'fastest pole %s rad/s, rho %.6f' % (_fmt(r['max_pole_modulus'], '.0f'), r['sampled_rho'])}"
                      f"{r['error'] or ''}")
    finally:
        if tmp is not None:
            subprocess.run(["git", "worktree", "remove", "--force", str(tmp / "tree")], cwd=ROOT, capture_output=True)
    from gantry.io.results import write_json

    write_json(args.out, out)
    print(f"\nwritten {args.out}")


if __name__ == "__main__":
    main()
