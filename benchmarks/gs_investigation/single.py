import sys, time, numpy as np, warnings
warnings.filterwarnings("ignore")
import os, gantry.designs.weights as wm
wm.FIRST_ORDER_ZERO_RATIO = wm.FIRST_ORDER_POLE_RATIO * float(os.environ.get("SD0", "1e-7"))
from gantry.designs.gs import design_gs, default_gs_options
kind = sys.argv[1]; x = float(sys.argv[2]); R = float(sys.argv[3]); extra = dict(a.split("=") for a in sys.argv[4:])
t=time.time()
try:
    d = design_gs(kind, options=default_gs_options(basis="constant", variable_bound=R, **{k: float(v) for k,v in extra.items() if k!="q_flex"}),
                  verify=False, controllers=False, checks=False, design_grid=(x,), **({"q_flex": extra["q_flex"]} if "q_flex" in extra else {}))
    s = d.synthesis
    print(kind, x, R, extra, "gamma", round(d.gamma,3), "time", round(time.time()-t,1), [ (r.stage, r.status, round(r.gamma,3)) for r in s.reports][:6] if hasattr(s,"reports") else "", flush=True)
except Exception as e:
    print(kind, x, R, extra, "FAIL", type(e).__name__, str(e)[:200], round(time.time()-t,1), flush=True)
