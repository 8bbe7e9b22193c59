import time, numpy as np, warnings, json
warnings.filterwarnings("ignore")
from gantry.designs.gs import gs_plant, gs_weights, design_gs
from gantry.designs.lti import DesignCoordinates, design_lti
from gantry.designs.lti_analysis import loop_plant
from gantry.synthesis.riccati import hinf_riccati
from gantry.synthesis.options import SynthesisOptions
import control
w = np.logspace(0, 5, 600)
def fr(sys_abcd, w):
    A,B,C,D = sys_abcd
    return np.array([C @ np.linalg.solve(1j*x*np.eye(A.shape[0]) - A, B) + D for x in w])
G = fr(loop_plant(x_H=0.4), w)[:,0,0]
def metrics(K, label):
    Kf = fr(K, w)
    Kr, Ke = Kf[:,0,0], Kf[:,0,1]
    L = G*Ke; S = 1/(1+L); Try = G*(Kr+Ke)*S
    def bw(H):  # first freq where |H| < 1/sqrt2
        i = np.where(np.abs(H) < 1/np.sqrt(2))[0]; return w[i[0]] if len(i) else np.nan
    def sbw(S):  # first freq where |S| crosses 1/sqrt2 going up
        i = np.where(np.abs(S) > 1/np.sqrt(2))[0]; return w[i[0]] if len(i) else np.nan
    iw = lambda f: np.argmin(abs(w-f))
    print(f"{label:35s} T_ry -3dB {bw(Try):8.1f} rad/s | S 0.707 {sbw(S):8.1f} rad/s | |S| peak {np.abs(S).max():5.2f} | |S(10)| {abs(S[iw(10)]):.3g} |S(1)| {abs(S[iw(1)]):.3g} | |1-Try|(10) {abs(1-Try[iw(10)]):.3g} | |Ke(1)| {abs(Ke[0]):.3g} |Kr+Ke|(1) {abs(Kr[0]+Ke[0]):.3g}", flush=True)
# frozen Riccati GS2 controllers
for wz2 in [1e-6, 1e-8]:
    P = gs_plant(0.4, kind="GS2", weights=gs_weights("GS2", W_z2=wz2))
    sc = DesignCoordinates().scaling(P); Pd = sc.apply(P)
    r = hinf_riccati(Pd, options=SynthesisOptions(scale=False))
    K = sc.unscale_controller(*[np.asarray(M) for M in (r.controller.A, r.controller.B, r.controller.C, r.controller.D)])
    metrics(K, f"frozen Riccati GS2 Wz2={wz2} g={r.gamma_opt:.2f}")
d = design_lti()
K = d.final_controller
metrics((np.asarray(K.A),np.asarray(K.B),np.asarray(K.C),np.asarray(K.D)), "LTI literal (bound 1e2)")
t=time.time()
dg = design_gs("GS2", controllers=False, checks=False)
print("GS2 design", dg.gamma, time.time()-t, flush=True)
metrics(dg.continuous_controller(0.4, 0.0), f"GS2 LPV x_H=0.4 g={dg.gamma:.2f}")
Kc = dg.continuous_controller(0.4,0.0)
print("GS2 K poles", np.sort_complex(np.linalg.eigvals(Kc[0]))[:10])
import pickle; pickle.dump(dg.synthesis, open("/tmp/gsinv/gs2_synth.pkl","wb")) if False else None
