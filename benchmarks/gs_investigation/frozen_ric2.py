import sys, time, numpy as np, warnings
warnings.filterwarnings("ignore")
from gantry.designs.gs import gs_plant, gs_weights
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.riccati import hinf_riccati
from gantry.synthesis.options import SynthesisOptions
def run(kind, x, **ov):
    w = gs_weights(kind, **ov)
    P = gs_plant(x, kind=kind, weights=w)
    sc = DesignCoordinates().scaling(P)
    Pd = sc.apply(P)
    try:
        r = hinf_riccati(Pd, options=SynthesisOptions(scale=False))
        return round(r.gamma_opt,3)
    except Exception as e:
        return f"fail {type(e).__name__}"
for kind in ["GS1","GS2","GS3"]:
    for qf in ["q1","q1_k_normalized"]:
        row=[run(kind,x,W_z2=1e-8,q_flex=qf) for x in [0.2,0.3,0.4,0.5,0.6]]
        print(kind, qf, "x=0.2..0.6", row, flush=True)
