import sys, time, numpy as np, warnings
warnings.filterwarnings("ignore")
from gantry.designs.gs import gs_plant, gs_weights
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.riccati import hinf_riccati
from gantry.synthesis.options import SynthesisOptions
kind = sys.argv[1] if len(sys.argv) > 1 else "GS2"
xs = [0.4]
def run(x, **ov):
    w = gs_weights(kind, **ov)
    P = gs_plant(x, kind=kind, weights=w)
    sc = DesignCoordinates().scaling(P)
    Pd = sc.apply(P)
    t=time.time()
    try:
        r = hinf_riccati(Pd, options=SynthesisOptions(scale=False))
        return r.gamma_opt, time.time()-t
    except Exception as e:
        return f"fail {type(e).__name__}: {str(e)[:80]}", time.time()-t
for wz2 in [1e-4, 1e-6, 1e-8]:
    print(kind, "x=0.4 Wz2", wz2, run(0.4, W_z2=wz2), flush=True)
