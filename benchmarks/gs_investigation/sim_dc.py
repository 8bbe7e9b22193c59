# LPV GS synthesis in DesignCoordinates (+ optional S_d(0) change), controller back to SI, interpolated ZOH, simulate
import sys, os, time, json, numpy as np, warnings, pickle
warnings.filterwarnings("ignore")
import gantry.designs.weights as wm
sd0 = float(os.environ.get("SD0", "1e-7")); wm.FIRST_ORDER_ZERO_RATIO = wm.FIRST_ORDER_POLE_RATIO * sd0
from gantry.designs.gs import gs_weights, _blocks, _build, DESIGN_GRID, VERIFY_GRID, default_gs_options, PROTOTYPE
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.lpv import hinf_lpv
from gantry.synthesis.lpv_plant import GriddedLPVPlant, SchedulingParameter
from gantry.controllers.interpolation import build_interpolated_controller
from gantry.simulation import Scenario, simulate, ScheduledGrid
from gantry.motion.profile import head_profile, thesis_profile
kind = sys.argv[1]; R = float(sys.argv[2]); basis = sys.argv[3] if len(sys.argv) > 3 else "quadratic"
wt = gs_weights(kind, **json.loads(os.environ.get("WOV", "{}")))
b = _blocks(wt, PROTOTYPE, 1, "ideal")
sc = DesignCoordinates().scaling(_build(b, 0.4))
par = SchedulingParameter("x_H", bounds=(0.18, 0.65), rate_bounds=(-3.5e-3, 3.5e-3), unit="m")
lpv = GriddedLPVPlant.from_function(lambda th: sc.apply(_build(b, th["x_H"])), [par], {"x_H": list(DESIGN_GRID)})
t = time.time()
s = hinf_lpv(lpv, options=default_gs_options(basis=basis, variable_bound=R, frequency_scale=1.0, state_scaling=False),
             verify_grid={"x_H": VERIFY_GRID})
print(kind, "SD0", sd0, "R", R, basis, "gamma", round(s.gamma, 3), "synth time", round(time.time() - t, 1), flush=True)
def Kfun(th, thd):
    K = s.controller({"x_H": th}, {"x_H": thd * 1e-3})
    A, B, C, D = sc.unscale_controller(np.asarray(K.A), np.asarray(K.B), np.asarray(K.C), np.asarray(K.D))
    if kind == "GS1":
        AK, BK, CK, DK = A, B, C, D; nK = AK.shape[0]; b2, d2 = BK[:, [1]], DK[:, [1]]
        A = np.block([[AK, wt.c_I * b2], [np.zeros((1, nK)), np.zeros((1, 1))]]); B = np.vstack([BK, np.array([[0.0, 1.0]])])
        C = np.hstack([CK, wt.c_I * d2]); D = DK.copy()
    return A, B, C, D
np.save(f"/tmp/gsinv/K04_{kind}.npy", np.array(Kfun(0.4, 0.0), dtype=object), allow_pickle=True)
yn = ("r", "e_J", "e_T") if kind == "GS3" else ("r", "e_J")
ic = build_interpolated_controller(Kfun, theta_grid=np.linspace(0.2, 0.6, 41), rate_bounds=(-3.5, 3.5), T=1e-4,
                                   method="zoh", input_names=yn, output_names=("u_K",))
ctrl = ScheduledGrid.from_object(ic)
pickle.dump(ic, open("/tmp/gsinv/ic_dc_%s_%g_%g_%s.pkl" % (kind, sd0, R, os.environ.get("TAG", "")), "wb"))
t = time.time()
m = simulate(Scenario(name="gsdc", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=ctrl,
                      head_profile=head_profile())).metrics
print("sim moving head: joint", m.joint.time_ms, "tip", m.tip.time_ms, "peak err", m.peak_error_motion, "sim time", round(time.time() - t, 1), flush=True)
for xh in (0.2, 0.4, 0.6):
    m = simulate(Scenario(name="gsdc", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=ctrl, head_fixed=xh)).metrics
    print("sim fixed head", xh, "joint", m.joint.time_ms, "tip", m.tip.time_ms, "peak err", m.peak_error_motion, flush=True)
