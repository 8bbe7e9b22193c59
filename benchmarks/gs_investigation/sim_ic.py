# simulate a pickled InterpolatedController: fixed heads, moving head, moving head with rate slices averaged (theta_dot ignored)
import sys, numpy as np, warnings, pickle
warnings.filterwarnings("ignore")
from gantry.simulation import Scenario, simulate, ScheduledGrid
from gantry.motion.profile import head_profile, thesis_profile
ic = pickle.load(open(sys.argv[1], "rb"))
ctrl = ScheduledGrid.from_object(ic)
def run(c, **kw):
    r = simulate(Scenario(name="x", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=c, **kw))
    m = r.metrics
    return f"joint {m.joint.time_ms} tip {m.tip.time_ms} peak err {m.peak_error_motion*1e3:.1f} mm, |e_J(end)| {abs(r.signals['e_J'][-1])*1e6:.1f} um"
for xh in (() if "nofixed" in sys.argv else (0.2, 0.4, 0.6)):
    print(sys.argv[1], "fixed", xh, run(ctrl, head_fixed=xh), flush=True)
print(sys.argv[1], "moving", run(ctrl, head_profile=head_profile()), flush=True)
g = ctrl.grid_arrays()
avg = lambda M: np.repeat(M.mean(axis=1, keepdims=True), 2, axis=1)
c0 = ScheduledGrid(ctrl.theta_grid, ctrl.rate_pair, avg(ctrl.A), avg(ctrl.B), avg(ctrl.C), avg(ctrl.D), ctrl.T, ctrl.inputs, "avg")
print(sys.argv[1], "moving, rate ignored", run(c0, head_profile=head_profile()), flush=True)
d = np.abs(ctrl.A[:, 1] - ctrl.A[:, 0]).max() / np.abs(ctrl.A).max()
print("rel. difference of A between rate bounds", d)
sw = lambda M: M[:, ::-1].copy()
c1 = ScheduledGrid(ctrl.theta_grid, ctrl.rate_pair, sw(ctrl.A), sw(ctrl.B), sw(ctrl.C), sw(ctrl.D), ctrl.T, ctrl.inputs, "swapped")
print(sys.argv[1], "moving, rate slices swapped (theta_dot sign flipped)", run(c1, head_profile=head_profile()), flush=True)
