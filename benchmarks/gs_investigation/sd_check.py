# sampled-data closed loop: ZOH design plant (u_K -> e_J loop) + discrete interpolated controller, spectral radius
import sys, numpy as np, pickle, warnings
warnings.filterwarnings("ignore")
from scipy.linalg import expm
from gantry.designs.gs import physical_plant
ic = pickle.load(open(sys.argv[1], "rb")); T = 1e-4
for N, act in ((1, "ideal"), (5, "compensated")):
    out = []
    for x in (0.2, 0.4, 0.5, 0.55, 0.58, 0.6):
        P = physical_plant(x, N=N, actuator=act)
        A, B2, C2 = P.A, P.B2, P.C2; n = A.shape[0]
        M = expm(np.block([[A, B2], [np.zeros((1, n + 1))]]) * T); Ad, Bd = M[:n, :n], M[:n, n:]
        Ak, Bk, Ck, Dk = [np.asarray(m) for m in ic.matrices(x, 0.0)]
        nk = Ak.shape[0]
        # y = C2 x + D21 w (w = 0), controller u = Ck xi + Dk y, xi+ = Ak xi + Bk y
        Acl = np.block([[Ad + Bd @ Dk @ C2, Bd @ Ck], [Bk @ C2, Ak]])
        out.append((x, round(float(np.max(np.abs(np.linalg.eigvals(Acl)))), 7)))
    # continuous check too
    print(f"N={N} {act}: spectral radius (x_H, rho):", out, flush=True)
