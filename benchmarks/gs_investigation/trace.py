import sys, numpy as np, warnings, pickle
warnings.filterwarnings("ignore")
from gantry.simulation import Scenario, simulate, ScheduledGrid
from gantry.motion.profile import head_profile, thesis_profile
ctrl = ScheduledGrid.from_object(pickle.load(open(sys.argv[1], "rb")))
kw = dict(head_profile=head_profile()) if sys.argv[2] == "moving" else dict(head_fixed=float(sys.argv[2]))
r = simulate(Scenario(name="x", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=ctrl, **kw))
s = r.signals
for t in [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.7, 1.0, 1.5]:
    k = min(int(round(t / 1e-4)), len(r.t) - 1)
    print(f"t {t:4.2f} r {s['r'][k]:.4f} y_J {s['y_J'][k]:.4f} e_J {s['e_J'][k]*1e3:8.2f} mm  x_H {s['x_H'][k]:.3f} rate {s['theta_rate'][k]:5.2f} u_K {s['u_K'][k]:8.1f}")
