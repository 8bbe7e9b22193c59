# design_gs with the (4.31) zero moved: S_d(0) = SD0 (thesis 1e-7); all else default
import sys, time, os, json, warnings
warnings.filterwarnings("ignore")
import gantry.designs.weights as wm
sd0 = float(sys.argv[2]); wm.FIRST_ORDER_ZERO_RATIO = wm.FIRST_ORDER_POLE_RATIO * sd0
from gantry.designs.gs import design_gs, default_gs_options
kind = sys.argv[1]
ov = json.loads(os.environ.get("WOV", "{}")); oo = json.loads(os.environ.get("LPVOPTS", "{}"))
t = time.time()
try:
    d = design_gs(kind, options=default_gs_options(**oo), controllers=os.environ.get("CTRL") == "1", checks=True, **ov)
    rec = d.synthesis.record()
    print(kind, "S_d(0)", sd0, ov, oo, "gamma", round(d.gamma, 3), "gamma_opt", round(rec["gamma_opt"], 3), "rounds", rec["refinement_rounds"],
          "frozen", [c.stable for c in d.frozen_checks], "time", round(time.time() - t, 1), flush=True)
    if os.environ.get("CTRL") == "1":
        import pickle
        pickle.dump(d.controller, open(f"/tmp/gsinv/ctrl_{kind}_{sd0:g}.pkl", "wb"))
except Exception as e:
    print(kind, "S_d(0)", sd0, ov, oo, "FAIL", type(e).__name__, str(e)[:300], round(time.time() - t, 1), flush=True)
