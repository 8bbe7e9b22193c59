import numpy as np, warnings
warnings.filterwarnings("ignore")
from gantry.designs.gs import gs_weights, _blocks, _build, PROTOTYPE
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.lmi import hinf_lmi
from gantry.synthesis.options import SynthesisOptions
wt = gs_weights("GS2"); b = _blocks(wt, PROTOTYPE, 1, "ideal")
sc = DesignCoordinates().scaling(_build(b, 0.4)); Pd = sc.apply(_build(b, 0.4))
for rb in [0, 3]:
    r = hinf_lmi(Pd, options=SynthesisOptions(scale=False, variable_bound=1e8, backoff=0.01, rebalance_iter=rb))
    print("rebalance_iter", rb, "gamma_opt", r.gamma_opt)
    for l in r.info.get("solves", [])[:8]: print("   ", {k: l.get(k) for k in ("phase","mode","status","gamma","time")})
