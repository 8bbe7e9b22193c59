# LPV synthesis (hinf_lpv) of the GS plant pre-transformed into the LTI design's DesignCoordinates
# (u in 1e5 N, time in ms, states balanced at x_H=0.4, one common transform), no internal scaling.
import sys, time, numpy as np, warnings
warnings.filterwarnings("ignore")
from gantry.designs import gs
from gantry.designs.gs import gs_weights, _blocks, _build, DESIGN_GRID, VERIFY_GRID, default_gs_options
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.lpv import hinf_lpv
from gantry.synthesis.lpv_plant import GriddedLPVPlant, SchedulingParameter
from gantry.designs.gs import PROTOTYPE
kind = sys.argv[1]; R = float(sys.argv[2]); grid = DESIGN_GRID if sys.argv[3] == "full" else tuple(float(v) for v in sys.argv[3].split(","))
basis = sys.argv[4] if len(sys.argv) > 4 else "quadratic"
verify = len(sys.argv) > 5 and sys.argv[5] == "verify"
qf = sys.argv[6] if len(sys.argv) > 6 else "q1"
import os, json
import gantry.designs.weights as wm
wm.FIRST_ORDER_ZERO_RATIO = wm.FIRST_ORDER_POLE_RATIO * float(os.environ.get("SD0", "1e-7"))
wov = json.loads(os.environ.get("WOV", "{}"))
wt = gs_weights(kind, q_flex=qf, **wov)
b = _blocks(wt, PROTOTYPE, 1, "ideal")
sc = DesignCoordinates().scaling(_build(b, 0.4))
w0 = sc.omega0 if hasattr(sc, "omega0") else 1e3
ev = lambda th: sc.apply(_build(b, th["x_H"]))
par = SchedulingParameter("x_H", bounds=(0.18, 0.65), rate_bounds=(-3.5 / 1e3, 3.5 / 1e3), unit="m")
lpv = GriddedLPVPlant.from_function(ev, [par], {"x_H": list(grid)})
import os, json
extra = json.loads(os.environ.get("LPVOPTS", "{}"))
opts = default_gs_options(basis=basis, variable_bound=R, frequency_scale=1.0, state_scaling=False, **extra)
t = time.time()
try:
    s = hinf_lpv(lpv, options=opts, verify_grid={"x_H": VERIFY_GRID} if verify else None)
    rec = s.record()
    print(os.environ.get("LPVOPTS",""), "SD0", os.environ.get("SD0","1e-7"), os.environ.get("WOV",""), kind, qf, "R", R, "grid", len(grid), basis, "gamma", round(s.gamma, 3), "gamma_opt", rec.get("gamma_opt"), "time", round(time.time() - t, 1), flush=True)
    pass
except Exception as e:
    print(kind, qf, "R", R, "grid", len(grid), basis, "FAIL", type(e).__name__, str(e)[:300], round(time.time() - t, 1), flush=True)
