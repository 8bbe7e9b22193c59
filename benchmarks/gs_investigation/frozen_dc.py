# frozen closed-loop stability over x_H of the design-coordinates GS2 controller with N=1/ideal and N=5/compensated
import sys, os, time, json, numpy as np, warnings
warnings.filterwarnings("ignore")
import gantry.designs.weights as wm
sd0 = float(os.environ.get("SD0", "1e-7")); wm.FIRST_ORDER_ZERO_RATIO = wm.FIRST_ORDER_POLE_RATIO * sd0
from gantry.designs.gs import gs_weights, _blocks, _build, DESIGN_GRID, VERIFY_GRID, default_gs_options, PROTOTYPE
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.lpv import hinf_lpv
from gantry.synthesis.lpv_plant import GriddedLPVPlant, SchedulingParameter
from gantry.synthesis.verify import closed_loop_matrices
kind = sys.argv[1]; R = float(sys.argv[2])
wt = gs_weights(kind); b = _blocks(wt, PROTOTYPE, 1, "ideal")
sc = DesignCoordinates().scaling(_build(b, 0.4))
par = SchedulingParameter("x_H", bounds=(0.18, 0.65), rate_bounds=(-3.5e-3, 3.5e-3), unit="m")
lpv = GriddedLPVPlant.from_function(lambda th: sc.apply(_build(b, th["x_H"])), [par], {"x_H": list(DESIGN_GRID)})
s = hinf_lpv(lpv, options=default_gs_options(variable_bound=R, frequency_scale=1.0, state_scaling=False), verify_grid={"x_H": VERIFY_GRID})
print(kind, "SD0", sd0, "R", R, "gamma", round(s.gamma, 3), flush=True)
def Kfun(th, thd):
    K = s.controller({"x_H": th}, {"x_H": thd * 1e-3})
    return sc.unscale_controller(np.asarray(K.A), np.asarray(K.B), np.asarray(K.C), np.asarray(K.D))
for N, act in ((1, "ideal"), (5, "compensated")):
    bb = _blocks(gs_weights("GS2"), PROTOTYPE, N, act)
    worst = []
    for x in np.linspace(0.2, 0.6, 41):
        for thd in (0.0, 3.5, -3.5):
            Acl = closed_loop_matrices(_build(bb, float(x), performance=False), Kfun(float(x), thd))[0]
            ev = np.linalg.eigvals(Acl); worst.append((float(np.max(ev.real)), float(x), thd))
    for rr in (0.0, 3.5, -3.5):
        sub = [p for p in worst if p[2] == rr]; ww = max(sub)
        print(f"  N={N} {act} theta_dot={rr}: worst max Re {ww[0]:.4g} at x_H={ww[1]:.2f}; unstable x_H:", [round(p[1],2) for p in sub if p[0] > 0], flush=True)
    w = max(worst); print(f"N={N} {act}: worst max Re(pole) {w[0]:.4g} at x_H={w[1]:.2f}, theta_dot={w[2]}; unstable points:",
                          sorted({(p[1], p[2]) for p in worst if p[0] > 0})[:12], flush=True)
