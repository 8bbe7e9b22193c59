import numpy as np, warnings, json
warnings.filterwarnings("ignore")
from gantry.designs.gs import gs_weights, _blocks, _build, default_gs_options, PROTOTYPE
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.lmi import hinf_lmi
from gantry.synthesis.options import SynthesisOptions
from gantry.synthesis.lpv import hinf_lpv
from gantry.synthesis.lpv_plant import GriddedLPVPlant, SchedulingParameter
from gantry.synthesis.verify import closed_loop_matrices
wt = gs_weights("GS2"); b = _blocks(wt, PROTOTYPE, 1, "ideal")
sc = DesignCoordinates().scaling(_build(b, 0.4)); Pd = sc.apply(_build(b, 0.4))
r = hinf_lmi(Pd, options=SynthesisOptions(scale=False, variable_bound=1e8, backoff=0.01))
print("hinf_lmi gamma_opt", r.gamma_opt, "gamma", r.gamma)
print({k: v for k, v in r.info.items() if k in ("variable_bound",)} if hasattr(r, "info") else "")
try: print(json.dumps(r.residuals.get("variable_bound"), default=str)[:400])
except Exception as e: print(e)
K = r.controller
import control
Acl, Bcl, Ccl, Dcl = closed_loop_matrices(Pd, (np.asarray(K.A), np.asarray(K.B), np.asarray(K.C), np.asarray(K.D)))[:4]
print("cl max re", np.max(np.linalg.eigvals(Acl).real))
par = SchedulingParameter("x_H", bounds=(0.18, 0.65), rate_bounds=(-3.5e-3, 3.5e-3), unit="m")
lpv = GriddedLPVPlant.from_function(lambda th: sc.apply(_build(b, th["x_H"])), [par], {"x_H": [0.4]})
for R in [1e8, 1e10]:
  s = hinf_lpv(lpv, options=default_gs_options(basis="constant", variable_bound=R, frequency_scale=1.0, state_scaling=False, dhat_free=True))
  rec = s.record()
  print("LPV R", R, "gamma", s.gamma)
  for rep in rec.get("solves", rec.get("reports", []))[:8]:
    print("  ", {k: rep[k] for k in ("stage","status","gamma","residual","coupling_min_eig") if k in rep})
print(list(rec.keys()))
