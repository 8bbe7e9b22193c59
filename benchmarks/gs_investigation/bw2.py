import sys, numpy as np, warnings
warnings.filterwarnings("ignore")
from gantry.designs.lti_analysis import loop_plant
w = np.logspace(0, 5, 600)
def fr(sys_abcd, w):
    A,B,C,D = [np.atleast_2d(np.asarray(M, float)) for M in sys_abcd]
    return np.array([C @ np.linalg.solve(1j*x*np.eye(A.shape[0]) - A, B) + D for x in w])
G = fr(loop_plant(x_H=0.4), w)[:,0,0]
K = tuple(np.load(sys.argv[1], allow_pickle=True))
Kf = fr(K, w); Kr, Ke = Kf[:,0,0], Kf[:,0,1]
L = G*Ke; S = 1/(1+L); Try = G*(Kr+Ke)*S
bw = lambda H: w[np.where(np.abs(H) < 1/np.sqrt(2))[0][0]]
sbw = lambda S: w[np.where(np.abs(S) > 1/np.sqrt(2))[0][0]]
i10 = np.argmin(abs(w-10))
print(sys.argv[1], f"T_ry -3dB {bw(Try):.1f} | S 0.707 {sbw(S):.1f} | |S|max {np.abs(S).max():.2f} | |1-Try|(10) {abs(1-Try[i10]):.3g} | |Ke(1)| {abs(Ke[0]):.3g} | |Kr(1)| {abs(Kr[0]):.3g}")
print("K poles", np.sort_complex(np.linalg.eigvals(K[0])))
