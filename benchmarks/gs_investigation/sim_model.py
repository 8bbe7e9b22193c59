# moving-head simulation with the design model (N=1, ideal actuator, no friction, no quantization/limit)
import sys, numpy as np, warnings, pickle
warnings.filterwarnings("ignore")
from gantry.simulation import Scenario, simulate, ScheduledGrid
from gantry.simulation.scenario import FrictionSplit
from gantry.motion.profile import head_profile, thesis_profile
ctrl = ScheduledGrid.from_object(pickle.load(open(sys.argv[1], "rb")))
sw = lambda M: M[:, ::-1].copy()
avg = lambda M: np.repeat(M.mean(axis=1, keepdims=True), 2, axis=1)
for lab, f in (("as built", lambda M: M), ("rate ignored", avg), ("rate sign flipped", sw)):
    c = ScheduledGrid(ctrl.theta_grid, ctrl.rate_pair, f(ctrl.A), f(ctrl.B), f(ctrl.C), f(ctrl.D), ctrl.T, ctrl.inputs, lab)
    for N, act, fr, q, lim in ((1, "ideal", 0.0, False, False), (5, "compensated", 1.0, True, True)):
        for hk in (dict(head_profile=head_profile()), dict(head_fixed=0.6), dict(head_fixed=0.4)):
          try:
            r = simulate(Scenario(name="m", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=c, **hk,
                              actuator=act, N=N, friction=FrictionSplit(scale=fr), quantize=q, force_limit=lim))
            e = r.signals["e_J"]
            print(f"{lab:18s} {str(hk)[:22]:22s} N={N} {act:11s} friction {fr}: peak |e_J| {np.abs(e[:4000]).max()*1e3:7.1f} mm (t<0.4 s), max |e_J| t>0.4 s {np.abs(e[4000:]).max()*1e3:8.2f} mm, |e_J(1.5)| {abs(e[-1])*1e6:9.1f} um", flush=True)
          except Exception as ex:
            print(f"{lab:18s} {str(hk)[:22]:22s} N={N} {act:11s} friction {fr}: {str(ex)[:60]}", flush=True)
