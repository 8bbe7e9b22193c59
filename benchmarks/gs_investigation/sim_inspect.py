import sys, numpy as np, warnings, pickle
warnings.filterwarnings("ignore")
from gantry.simulation import Scenario, simulate, ScheduledGrid
from gantry.motion.profile import head_profile, thesis_profile
ic = pickle.load(open(sys.argv[1], "rb"))
ctrl = ScheduledGrid.from_object(ic)
r = simulate(Scenario(name="x", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=ctrl, head_profile=head_profile()))
print("warnings", r.warnings[:5]); print("signals", list(r.signals)); print("t", r.t[0], r.t[-1], len(r.t))
print({k: v for k, v in r.info.items() if not isinstance(v, (list, dict))})
for k in r.signals:
    v = r.signals[k]
    if v.ndim == 1: print(k, "max|.|", np.max(np.abs(v)), "end", v[-1])
