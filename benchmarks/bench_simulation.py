"""Benchmark: closed-loop simulation speed, ratios measured inside one run (issue 15).

Scenario: the 1 s moving-head GS2 scenario -- the GS2 design of ``experiments/gs2.yaml`` (designed
once into ``results/cache``, ~15 s, then loaded), 0.5 m smooth beam move, head 0.2 -> 0.6 m, runner
defaults (stiction, friction at the joint, quantized encoders, compensated drive, n_sub = 2), 1 s
horizon. The contenders are timed in turn, round after round, on the same inputs, and the medians and
the medians of the per-round ratios are printed:

* ``simulate()`` (whole call, numba cache warm) -> real-time factor (target >= 50x);
* the fused kernel alone (timed inside the same call) -> simulate() / kernel;
* the hand-written limit loop (``benchmarks/limit_loop.py``) on the same data -> kernel / limit
  (target <= 3);
* the previous kernel, kept as the reference (``simulate(..., kernel="reference")``) -> previous /
  current, for simulate() and for the kernels;
* ``write_mcap`` of the run: its serialization (with the Foxglove scene, uncompressed, and without
  the scene) and its atomic file write, against simulate() (target: serialization < 10 %);
* the same move at the runner's own settings (``gantry.scenario`` with ``experiments/gs2.yaml``'s
  simulation section: n_sub = 4, friction half at the joint), ``simulate()`` against the limit loop at the
  same step (its 4 substeps) -> target <= 2 (issue 27).

Run:  python benchmarks/bench_simulation.py [--rounds 9]
      python benchmarks/bench_simulation.py --scaling    (+ cost vs the number of modes N)
      python benchmarks/bench_simulation.py --study      (+ convergence and friction-split tables)
      python benchmarks/bench_simulation.py --lti-table  (+ Tables 4.1/4.2 LTI rows, both LTI readings)
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np

from gantry.errors import GantryWarning
from gantry.motion.profile import head_profile, thesis_profile
from gantry.simulation import FrictionSplit, Scenario, simulate, simulate_many
from gantry.simulation.baseline import baseline_pid

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from limit_loop import limit_loop  # noqa: E402

TARGET_RT = 50.0        # simulate() of 1 s at least 50x faster than real time
TARGET_LIMIT = 3.0      # kernel within 3x of the limit loop
TARGET_MCAP = 0.10      # MCAP serialization below 10 % of simulate()
TARGET_RUNNER = 2.0     # issue 27: one run at the runner's own settings within 2x of the limit loop at the same step


def gs2_controller():
    """The GS2 design of experiments/gs2.yaml, from the design cache under results/ (designed if missing)."""
    from gantry.io.controller_store import load_design, position_controller
    from gantry.io.experiment_loader import load_experiment
    from gantry.runner.designs import design_dirs, run_designs
    from gantry.runner.options import RunOptions

    exp = load_experiment(ROOT / "experiments" / "gs2.yaml")
    opts = RunOptions(results_root=ROOT / "results")
    run_designs(exp, opts)
    return position_controller(load_design(design_dirs(exp, opts)["GS2"]), method="zoh", name="GS2")


def gs2_scenario(horizon: float = 1.0, **kw) -> tuple[Scenario, object]:
    """(scenario, simulation parameters) of the benchmark, with the runner's defaults (stiction)."""
    from gantry.params import PROTOTYPE
    from gantry.runner.scenarios import simulation_parameters

    sc = Scenario(name="bench-gs2", beam_profile=thesis_profile(500, "smooth"), horizon=horizon,
                  controller=gs2_controller(), head_profile=head_profile(), **kw)
    return sc, simulation_parameters(PROTOTYPE, "stiction")


def runner_gs2_scenario(horizon: float = 1.0) -> tuple[Scenario, object]:
    """(scenario, simulation parameters) of the same run as ``gantry simulate experiments/gs2.yaml`` builds it
    (``gantry.scenario``: the experiment's simulation settings, n_sub = 4, friction half at the joint)."""
    import gantry
    from gantry.io.experiment_loader import load_experiment
    from gantry.runner.scenarios import simulation_parameters

    exp = load_experiment(ROOT / "experiments" / "gs2.yaml")
    sc = gantry.scenario("bench-gs2-runner", thesis_profile(500, "smooth"), horizon, gs2_controller(),
                         head_profile=head_profile(), simulation=exp.simulation)
    return sc, simulation_parameters(exp.model.parameters(), exp.simulation.friction_model)


def limit_call(setup):
    """A closure running the limit loop on the data of a simulator setup (RK4, 4 substeps, thesis slope)."""
    a = setup.args
    grid, Wg, dWg = setup.plant.hermite_tables()
    out = np.zeros((24, a["n_steps"]))
    ks = 1e4  # explicit friction: the thesis's slope (stiction would need h < 1e-8 s)

    def run():
        limit_loop(a["n_steps"], a["T"], 4, a["om2"], a["cd"], a["W0"], a["Wl"], a["MH"], setup.head.x, grid, Wg,
                   dWg, a["r_ref"], a["xHm"], a["vHe"], a["k"], a["r1"], a["J1"], a["g"], a["tc"], a["i_max"],
                   a["ad"], a["bd0"], a["bd1"], a["ct"], a["dt0"], a["dt1"], a["FcJ"], a["FvJ"], a["FcT"], a["FvT"],
                   ks, a["qlin"], a["qrot"], a["KA"], a["KB"], a["KC"], a["KD"], a["th0"], a["dth"], a["rate0"],
                   a["rate1"], a["xi0"], a["q0"], a["z0"], out)
        return out

    return run


def _ratio_line(name: str, a: list[float], b: list[float], target: str = "") -> str:
    r = np.median(np.asarray(a) / np.asarray(b))
    return f"  {name:44s} {r:7.2f}  {target}"


def main(rounds: int) -> None:
    from gantry.io import mcap_log
    from gantry.simulation import kernel_setup as S

    sc, params = gs2_scenario()
    setup = S.prepare_scenario(sc, params)
    limit = limit_call(setup)
    rsc, rparams = runner_gs2_scenario()
    rlimit = limit_call(S.prepare_scenario(rsc, rparams))    # the limit loop's 4 substeps = the runner's n_sub
    written: dict[str, float] = {}
    orig_write = mcap_log.atomic_write_bytes

    def timed_write(path, data):       # splits write_mcap into serialization and the atomic file write
        t0 = time.perf_counter()
        out = orig_write(path, data)
        written["file"] = time.perf_counter() - t0
        return out

    mcap_log.atomic_write_bytes = timed_write
    res = simulate(sc, params=params)             # compile / load the numba caches
    simulate(sc, params=params, kernel="reference")
    limit()
    simulate(rsc, params=rparams)
    rlimit()
    import tempfile

    tmp = Path(tempfile.mkdtemp())
    mcap_log.write_mcap(res, tmp / "warm.mcap")
    t = {k: [] for k in ("sim", "kernel", "limit", "ref_sim", "ref_kernel", "mcap_ser", "mcap_file", "mcap_raw",
                         "mcap_noscene", "runner_sim", "runner_kernel", "runner_limit")}

    def timed(key: str, fn, *args, **kw):
        """fn(*args, **kw), its wall time appended to t[key]."""
        t0 = time.perf_counter()
        out = fn(*args, **kw)
        t[key].append(time.perf_counter() - t0)
        return out

    for _ in range(rounds):
        t["runner_kernel"].append(timed("runner_sim", simulate, rsc, params=rparams).info["kernel_time_s"])
        timed("runner_limit", rlimit)
        res = timed("sim", simulate, sc, params=params)
        t["kernel"].append(res.info["kernel_time_s"])
        timed("limit", limit)
        ref = timed("ref_sim", simulate, sc, params=params, kernel="reference")
        t["ref_kernel"].append(ref.info["kernel_time_s"])
        # write_mcap: the serialization is its time minus the atomic file write (timed_write)
        for key, kw in (("mcap_ser", {}), ("mcap_raw", {"compression": "none"}), ("mcap_noscene", {"scene": False})):
            timed(key, mcap_log.write_mcap, res, tmp / f"{key}.mcap", **kw)
            t[key][-1] -= written["file"]
            if key == "mcap_ser":
                t["mcap_file"].append(written["file"])
    med = {k: float(np.median(v)) for k, v in t.items()}
    print(f"1 s moving-head GS2 scenario (GS2 of experiments/gs2.yaml, q = {sc.controller.theta_grid.size}, "
          f"{sc.controller.n_states} states, stiction, n_sub = {sc.n_sub}); medians of {rounds} rounds [ms]:")
    for k, lab in (("sim", "simulate() (fused kernel)"), ("kernel", "  fused kernel alone"),
                   ("limit", "limit loop (RK4, 4 substeps)"), ("ref_sim", "simulate(kernel='reference')"),
                   ("ref_kernel", "  reference kernel alone"), ("mcap_ser", "write_mcap: serialization (zstd)"),
                   ("mcap_raw", "write_mcap: serialization, uncompressed"),
                   ("mcap_noscene", "write_mcap: serialization, no 3-D scene"),
                   ("mcap_file", "write_mcap: atomic file write (fsync)")):
        print(f"  {lab:44s} {1e3 * med[k]:8.2f}")
    rt = 1.0 / med["sim"]
    print("ratios (median of per-round ratios):")
    print(f"  {'real-time factor of simulate()':44s} {rt:7.1f}x  target >= {TARGET_RT:.0f}x -> "
          f"{'OK' if rt >= TARGET_RT else 'MISSED'}")
    kl = float(np.median(np.asarray(t["kernel"]) / np.asarray(t["limit"])))
    print(f"  {'fused kernel / limit loop':44s} {kl:7.2f}   target <= {TARGET_LIMIT:.0f} -> "
          f"{'OK' if kl <= TARGET_LIMIT else 'MISSED'}")
    print(_ratio_line("simulate() / fused kernel", t["sim"], t["kernel"]))
    print(_ratio_line("previous / current: simulate()", t["ref_sim"], t["sim"]))
    print(_ratio_line("previous / current: kernel", t["ref_kernel"], t["kernel"]))
    ms = float(np.median(np.asarray(t["mcap_ser"]) / np.asarray(t["sim"])))
    print(f"  {'MCAP serialization / simulate()':44s} {ms:7.3f}   target < {TARGET_MCAP:.2f} -> "
          f"{'OK' if ms < TARGET_MCAP else 'MISSED'}")
    print(_ratio_line("MCAP serialization, uncompressed / simulate()", t["mcap_raw"], t["sim"]))
    print(_ratio_line("MCAP serialization, no 3-D scene / simulate()", t["mcap_noscene"], t["sim"]))
    print(_ratio_line("MCAP serialization + file write / simulate()", np.add(t["mcap_ser"], t["mcap_file"]),
                      t["sim"]))
    print(f"the runner's own settings (gantry.scenario with experiments/gs2.yaml's simulation: n_sub = {rsc.n_sub}, "
          f"friction {rsc.friction.joint_fraction:g} at the joint, stiction):")
    for k, lab in (("runner_sim", "simulate()"), ("runner_kernel", "  fused kernel alone"),
                   ("runner_limit", "limit loop (RK4, 4 substeps: the same step)")):
        print(f"  {lab:44s} {1e3 * med[k]:8.2f}")
    rr = float(np.median(np.asarray(t["runner_sim"]) / np.asarray(t["runner_limit"])))
    print(f"  {'real-time factor of simulate()':44s} {1.0 / med['runner_sim']:7.1f}x")
    print(f"  {'simulate() / limit loop, same step':44s} {rr:7.2f}   target <= {TARGET_RUNNER:.0f} -> "
          f"{'OK' if rr <= TARGET_RUNNER else 'MISSED'}")
    print(_ratio_line("fused kernel / limit loop, same step", t["runner_kernel"], t["runner_limit"]))
    diff = max(float(np.max(np.abs(res[k] - ref[k]))) / max(float(np.max(np.abs(ref[k]))), 1e-300)
               for k in ("y_J", "y_T", "y_H", "v_J", "u_K", "i_q"))
    def ms(st) -> str:
        return f"{st.time_ms:.4f} ms" if st.settled else "not settled"

    print(f"fused vs reference: largest trace difference {diff:.1e} of the peak; joint settling "
          f"{ms(res.metrics.joint)} / {ms(ref.metrics.joint)}")


def scaling(rounds: int = 5) -> None:
    """Cost of one simulated second vs the number of flexible modes N (docs/simulation.md)."""
    import math

    from gantry.simulation import kernel_setup as S
    from gantry.simulation.plant import plant_arrays

    print("\ncost vs number of flexible modes N (1 s moving head, baseline PID, thesis friction slope; n_sub by "
          "the stability rule omega_N T / n_sub <= 1.5):")
    print("   N  n_sub  omega_N [rad/s]  simulate() [ms]  kernel [ms]  kernel per substep [us]")
    for N in (1, 2, 3, 5, 7, 9):
        w_max = float(np.max(plant_arrays(N=N).omega))
        n_sub = max(2, int(math.ceil(w_max * 1e-4 / S.OMEGA_H_MAX)))
        sc = Scenario(name=f"N{N}", beam_profile=thesis_profile(500, "smooth"), horizon=1.0, controller=baseline_pid(),
                      head_profile=head_profile(), N=N, n_sub=n_sub)
        simulate(sc)
        w, k = [], []
        for _ in range(rounds):
            t0 = time.perf_counter()
            r = simulate(sc)
            w.append(time.perf_counter() - t0)
            k.append(r.info["kernel_time_s"])
        kernel = float(np.median(k))
        print(f"  {N:2d}  {n_sub:5d}  {w_max:15.0f}  {1e3 * np.median(w):15.1f}  {1e3 * kernel:11.1f}  "
              f"{1e6 * kernel / (10001 * n_sub):23.2f}")


def study() -> None:
    """Convergence in h and effect of the friction split (numbers quoted in docs/simulation.md)."""
    from gantry.simulation.baseline import baseline_pid

    ctrl = baseline_pid()
    try:
        from gantry.designs.lti import design_lti
        from gantry.simulation import DiscreteLTI

        lti = DiscreteLTI.from_object(design_lti().zoh)
    except Exception as exc:  # pragma: no cover - depends on the LTI helper
        print(f"(LTI design unavailable: {exc})")
        lti = None
    fmt = lambda s: "   -   " if s is None or s.time_ms is None else f"{s.time_ms:7.2f}"  # noqa: E731
    print("\nconvergence: baseline PID, 25 mm smooth, head 0.2 -> 0.225 m, 0.8 s; joint / tip / head_y / head_x [ms]")
    for quant in (False, True):
        for split_name, split in (("joint", FrictionSplit()), ("rails", FrictionSplit.rails())):
            for n_sub in (2, 4, 8):
                sc = Scenario(name="c", beam_profile=thesis_profile(25, "smooth"), horizon=0.8, controller=ctrl,
                              head_profile=head_profile(x_start=0.2, x_end=0.225), friction=split,
                              quantize=quant, n_sub=n_sub)
                m = simulate(sc).metrics
                print(f"  quantize={quant!s:5} friction={split_name:5} n_sub={n_sub}: "
                      f"{fmt(m.joint)} {fmt(m.tip)} {fmt(m.head_y)} {fmt(m.head_x)}")
    ctrls = [("baseline", ctrl)] + ([("LTI", lti)] if lti is not None else [])
    print("\nfriction split: 0.5 m smooth, moving head 0.2 -> 0.6 m, 1.5 s; joint / tip / head_y [ms] "
          "(thesis LTI 372 / 371)")
    for cname, c in ctrls:
        for split_name, split in (("joint 1.0", FrictionSplit()), ("0.8", FrictionSplit(joint_fraction=0.8)),
                                  ("rails 0.5", FrictionSplit.rails())):
            for quant in (True, False):
                sc = Scenario(name="l", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=c,
                              head_profile=head_profile(), friction=split, quantize=quant)
                m = simulate(sc).metrics
                print(f"  {cname:8} friction={split_name:9} quantize={quant!s:5}: {fmt(m.joint)} "
                      f"{fmt(m.tip)} {fmt(m.head_y)}  peak err {1e3 * m.peak_error_motion:.1f} mm, "
                      f"limit {m.limit_samples} samples")

def lti_table() -> None:
    """Tables 4.1/4.2 (LTI rows) with both readings of the LTI design (docs/simulation.md)."""
    from gantry.designs.figure_4_1 import REPRODUCING_READING
    from gantry.designs.lti import THESIS_GAMMA_OPTIONS, design_lti
    from gantry.reference import thesis_tables
    from gantry.simulation import DiscreteLTI

    th = thesis_tables()
    ctrls = {"LTI-1.67": DiscreteLTI.from_object(design_lti(reading=REPRODUCING_READING,
                                                            options=THESIS_GAMMA_OPTIONS).zoh, name="LTI-1.67"),
             "LTI-2.9": DiscreteLTI.from_object(design_lti().zoh, name="LTI-2.9")}
    scs, keys = [], []
    for cn, c in ctrls.items():
        for split_name, split in (("joint", FrictionSplit()), ("rails", FrictionSplit.rails())):
            for kind, tab in (("smooth", "table_4_1"), ("bang-bang", "table_4_2")):
                for head in ("0.2", "0.4", "0.6", "moving"):
                    kw = dict(head_profile=head_profile()) if head == "moving" else dict(head_fixed=float(head))
                    scs.append(Scenario(name=f"{cn}-{split_name}-{kind}-{head}", beam_profile=thesis_profile(500, kind),
                                        horizon=1.5, controller=c, friction=split, **kw))
                    keys.append((cn, split_name, kind, head, th[tab]["LTI"][head]))
    f = lambda st: "   -  " if st is None or st.time_ms is None else f"{st.time_ms:6.1f}"  # noqa: E731
    print("\nTables 4.1 / 4.2, LTI: joint / tip / tip with offset removed [ms] (simulated, 1.5 s) vs thesis (experiment)")
    for k, r in zip(keys, simulate_many(scs, jobs=2)):
        m = r.metrics
        print(f"  {k[0]:8} {k[1]:5} {k[2]:9} {k[3]:6} {f(m.joint)} {f(m.tip)} {f(m.tip_offset_removed)}   thesis {k[4]}"
              f"   peak error {1e3 * m.peak_error_motion:.1f} mm, limit {m.limit_samples} samples")

if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--scaling", action="store_true")
    ap.add_argument("--study", action="store_true")
    ap.add_argument("--lti-table", action="store_true")
    cli = ap.parse_args()
    warnings.simplefilter("ignore", GantryWarning)
    main(cli.rounds)
    if cli.scaling:
        scaling()
    if cli.study:
        study()
    if cli.lti_table:
        lti_table()
