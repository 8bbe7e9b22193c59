import sys, time, numpy as np, warnings
warnings.filterwarnings("ignore")
import gantry.designs.weights as wm
from gantry.designs.gs import gs_plant, gs_weights
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.lmi import hinf_lmi
from gantry.synthesis.riccati import hinf_riccati
from gantry.synthesis.options import SynthesisOptions
kind = sys.argv[1]; sd0 = float(sys.argv[2])   # S_d(0)
wm.FIRST_ORDER_ZERO_RATIO = wm.FIRST_ORDER_POLE_RATIO * sd0
x = 0.4
for wz2 in [None]:
    P = gs_plant(x, kind=kind, weights=gs_weights(kind))
    sc = DesignCoordinates().scaling(P); Pd = sc.apply(P)
    print("W_z1 poles", np.sort(np.linalg.eigvals(P.A).real)[-3:])
    for R in [1e2, 1e4, 1e6, 1e8]:
        t=time.time()
        try:
            r = hinf_lmi(Pd, options=SynthesisOptions(scale=False, variable_bound=R, backoff=0.01))
            print(kind, "S_d(0)", sd0, "LTI-engine LMI design coords R", R, "gamma_opt", round(r.gamma_opt,3), round(time.time()-t,1), flush=True)
        except Exception as e:
            print(kind, "S_d(0)", sd0, "R", R, "FAIL", type(e).__name__, str(e)[:100], flush=True)
for wz2 in [1e-6, 1e-8]:
    P = gs_plant(x, kind=kind, weights=gs_weights(kind, W_z2=wz2))
    sc = DesignCoordinates().scaling(P); Pd = sc.apply(P)
    try:
        r = hinf_riccati(Pd, options=SynthesisOptions(scale=False)); print(kind, "S_d(0)", sd0, "Riccati Wz2", wz2, round(r.gamma_opt,3), flush=True)
    except Exception as e: print("ric fail", e)
