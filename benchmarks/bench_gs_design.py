"""Benchmark of the gain-scheduled designs (thesis Section 4.2.3) against the previous implementation.

For each design (GS1, GS2, GS3 with the thesis's weights and the three tuned ones of
experiments/tuned.yaml / tuned_fast.yaml) it prints, measured in one run:

* the cold design time: ``design_gs`` in a fresh interpreter (one process, ``--jobs 1``: the designs run
  one after the other), the median of ``--repeats`` runs (default 3), against the target of 20 s;
* the split of the design: frozen lower bound, and inside the synthesis the conic solver, the
  construction of the conic data, the dense-grid check, the acceptance test (frozen + 10 kHz checks of
  each candidate), the reconstruction check; then the final checks;
* the certified gamma, gamma_min, the number of solves, the thesis's value;
* the same design by the previous implementation (a git worktree of ``--previous``, same interpreter,
  ``--previous-repeats`` runs, default 1: its GS1 takes 25 min), and the ratio previous / current.

Run::

    python benchmarks/bench_gs_design.py                          # all six, 3 repeats, vs 7b9a464 (1 repeat)
    python benchmarks/bench_gs_design.py --designs GS2 --previous none
    python benchmarks/bench_gs_design.py --previous-designs GS2 GS3 GS3-tuned   # skip the previous GS1s

Results are also written to ``benchmarks/results/gs_design.json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The implementation before the back-off search and the CVXOPT engine (landed main, issue 24).
PREVIOUS_REF = "7b9a464"
TARGET_DESIGN_S = 20.0
ROOT = Path(__file__).resolve().parents[1]

_SCRIPT = """
import json, sys, time, warnings
warnings.simplefilter("ignore")
sys.path.insert(0, {root!r})
from gantry.designs.gs import design_gs
spec = {spec!r}
t0 = time.perf_counter()
d = design_gs(spec["type"], **spec.get("weights", {{}}))
sec = time.perf_counter() - t0
rec = d.record()
print("RESULT " + json.dumps({{"seconds": sec, "gamma": float(d.gamma), "gamma_opt": rec.get("gamma_opt"),
                               "stages": rec.get("stage_seconds"), "split": rec.get("time_split_seconds"),
                               "solves": len(rec.get("solves", [])), "thesis": d.thesis_gamma}}))
"""


def _specs() -> dict[str, dict]:
    """The six designs: the thesis's weights, and the tuned ones as the experiments give them."""
    import yaml

    specs = {k: {"type": k} for k in ("GS1", "GS2", "GS3")}
    for f in ("tuned.yaml", "tuned_fast.yaml"):
        for d in yaml.safe_load((ROOT / "experiments" / f).read_text()).get("designs", []):
            if d["id"] in ("GS1-tuned", "GS2-tuned", "GS3-tuned"):
                specs[d["id"]] = {"type": d["type"], "weights": d["weights"]}
    return specs


def _run(spec: dict, tree: Path) -> dict:
    """``design_gs`` of ``spec`` by the implementation in ``tree``, in a fresh interpreter."""
    code = _SCRIPT.format(root=str(tree), spec=spec)
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tree)
    line = next((x for x in p.stdout.splitlines() if x.startswith("RESULT ")), None)
    if p.returncode != 0 or line is None:
        return {"seconds": time.perf_counter() - t0, "gamma": None, "error": (p.stderr or p.stdout)[-300:]}
    return {**json.loads(line[len("RESULT "):]), "error": None}


def _median(runs: list[dict]) -> dict:
    ok = [r for r in runs if r.get("gamma") is not None]
    if not ok:
        return runs[-1]
    med = statistics.median(r["seconds"] for r in ok)
    best = min(ok, key=lambda r: abs(r["seconds"] - med))
    return {**best, "seconds": med, "all_seconds": [round(r["seconds"], 2) for r in runs],
            "gammas": sorted({round(r["gamma"], 6) for r in ok})}


def _fmt(x, f=".3f") -> str:
    return "-" if x is None else format(x, f)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--designs", nargs="*", default=["GS1", "GS2", "GS3", "GS1-tuned", "GS2-tuned", "GS3-tuned"])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--previous", default=PREVIOUS_REF, help="git ref of the previous implementation, or 'none'")
    ap.add_argument("--previous-repeats", type=int, default=1)
    ap.add_argument("--previous-designs", nargs="*", default=None,
                    help="designs to time with the previous implementation (default: all; its GS1 and GS1-tuned take "
                         "25-30 min each)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "gs_design.json"))
    args = ap.parse_args()
    specs = _specs()
    out: dict = {"previous_ref": args.previous, "repeats": args.repeats, "designs": []}
    tmp = None
    if args.previous != "none":
        tmp = Path(tempfile.mkdtemp(prefix="gantry-prev-"))
        subprocess.run(["git", "worktree", "add", "--detach", str(tmp / "tree"), args.previous], cwd=ROOT,
                       check=True, capture_output=True)
    try:
        print(f"{'design':10} {'gamma':>8} {'g_min':>7} {'thesis':>6} {'time [s]':>9} {'target':>6} "
              f"{'solves':>6} {'prev gamma':>10} {'prev [s]':>9} {'prev/cur':>8}", flush=True)
        for name in args.designs:
            spec = specs[name]
            cur = _median([_run(spec, ROOT) for _ in range(args.repeats)])
            timed = args.previous_designs is None or name in args.previous_designs
            prev = (_median([_run(spec, tmp / "tree") for _ in range(args.previous_repeats)])
                    if tmp is not None and timed else None)
            ok = prev is not None and prev.get("gamma") is not None and cur.get("gamma") is not None
            ratio = prev["seconds"] / cur["seconds"] if ok else None
            out["designs"].append({"design": name, "current": cur, "previous": prev, "ratio_previous_current": ratio})
            if cur.get("error"):
                print(f"{name:10} FAILED {cur['error']}", flush=True)
                continue
            print(f"{name:10} {cur['gamma']:8.4f} {_fmt(cur['gamma_opt'], '.4f'):>7} {_fmt(cur['thesis'], '.2f'):>6} "
                  f"{cur['seconds']:9.1f} {TARGET_DESIGN_S:6.0f} {cur['solves']:6d} "
                  f"{_fmt(prev and prev.get('gamma'), '.4f'):>10} {_fmt(prev and prev['seconds'], '.1f'):>9} "
                  f"{_fmt(ratio, '.1f'):>8}", flush=True)
            st, sp = cur.get("stages") or {}, cur.get("split") or {}
            print(f"           runs {cur['all_seconds']} s, gammas {cur['gammas']}; lower bound "
                  f"{st.get('lower_bound', 0):.1f} s, synthesis {st.get('synthesis', 0):.1f} s (solver "
                  f"{sp.get('solver', 0):.1f}, construction {sp.get('construction', 0):.1f}, dense check "
                  f"{sp.get('dense_check', 0):.1f}, acceptance {sp.get('acceptance', 0):.1f}, reconstruction "
                  f"{sp.get('reconstruction', 0):.1f}), checks {st.get('checks', 0):.1f} s", flush=True)
    finally:
        if tmp is not None:
            subprocess.run(["git", "worktree", "remove", "--force", str(tmp / "tree")], cwd=ROOT, capture_output=True)
    from gantry.io.results import write_json

    write_json(args.out, out)
    print(f"\nwritten {args.out}")


if __name__ == "__main__":
    main()
