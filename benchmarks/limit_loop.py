"""The hand-written limit loop: how fast one closed-loop simulated second can be on this machine.

A deliberately plain numba loop of the same model as :mod:`gantry.simulation._kernel`,
written for speed and nothing else: rigid + N flexible modes with M(x_H) by
Sherman-Morrison and W(x_H) from the same cubic Hermite tables, once per
sample (the kernel evaluates it at every stage time), belt drive (2.23)-(2.24) with the discrete inner loop (3.5) and the
drive limit, explicit friction (2.16) at joint and tip, classical RK4 with 4
substeps per sample, the interpolated controller (4.28) blended from its four
corners at every sample, encoder quantization, and the 24 channels of the
kernel logged per sample.

It is the yardstick of ``benchmarks/bench_simulation.py`` (issue 15: the
kernel within 3x of it), not a simulator: explicit friction needs the
thesis's slope 1e4 s/m (with stiction it is unstable), M(x_H) is frozen over
each sample, and nothing is checked. Its answers
are close to the kernel's but not the same (another integrator).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def limit_loop(n_steps, T, n_sub, om2, cd, W0, Wl, MH, x_H, grid, Wg, dWg,
               r_ref, xHm, vHe, k, r1, J1, g, tc, i_max, ad, bd0, bd1, ct, dt0, dt1,
               FcJ, FvJ, FcT, FvT, ks, qlin, qrot, KA, KB, KC, KD, th0, dth, rate0, rate1,
               xi0, q0, z0, out):
    n = om2.size
    nk = xi0.size
    qg = KA.shape[0]
    h = T / n_sub
    hs = grid[1] - grid[0]
    q = q0.copy(); v = np.zeros(n); z = z0.copy(); xi = xi0.copy(); xn = np.zeros(nk)
    kq = np.zeros((4, n)); kv = np.zeros((4, n)); kz = np.zeros((4, 2))
    qs = np.zeros(n); vs = np.zeros(n); w = np.zeros(n); f = np.zeros(n)
    xt = 0.0
    yprev = 0.0
    for kk in range(n_steps):
        # W(x_H) once per sample, at the head position at t_k (cubic Hermite table)
        x = x_H[kk]
        j = min(int(x / hs), grid.size - 2)
        u = (x - grid[j]) / hs
        h00 = 2 * u ** 3 - 3 * u * u + 1; h10 = (u ** 3 - 2 * u * u + u) * hs
        h01 = -2 * u ** 3 + 3 * u * u; h11 = (u ** 3 - u * u) * hs
        ww = 0.0
        for i in range(n):
            w[i] = h00 * Wg[j, i] + h10 * dWg[j, i] + h01 * Wg[j + 1, i] + h11 * dWg[j + 1, i]
            ww += w[i] * w[i]
        smd = MH / (1.0 + MH * ww)
        yJ = 0.0; yT = 0.0; yH = 0.0; vJ = 0.0; vT = 0.0
        for i in range(n):
            yJ += W0[i] * q[i]; yT += Wl[i] * q[i]; vJ += W0[i] * v[i]; vT += Wl[i] * v[i]
            yH += w[i] * q[i]
        yJm = qlin * np.round(yJ / qlin)
        yTm = qlin * np.round(yT / qlin)
        if kk == 0:
            yprev = yJm
        r = r_ref[kk]
        # controller (4.28): blend the four corners every sample
        s = min(max((xHm[kk] - th0) / dth, 0.0), qg - 1.0)
        i0 = min(int(s), qg - 2)
        i1 = i0 + 1
        e = s - i0
        ed = min(max((vHe[kk] - rate0) / (rate1 - rate0), 0.0), 1.0)
        w00 = (1 - ed) * (1 - e); w10 = (1 - ed) * e; w01 = ed * (1 - e); w11 = ed * e
        y0 = r; y1 = r - yJm
        uK = 0.0
        for a in range(nk):
            acc = 0.0
            for b in range(nk):
                acc += (w00 * KA[i0, 0, a, b] + w10 * KA[i1, 0, a, b] + w01 * KA[i0, 1, a, b]
                        + w11 * KA[i1, 1, a, b]) * xi[b]
            acc += (w00 * KB[i0, 0, a, 0] + w10 * KB[i1, 0, a, 0] + w01 * KB[i0, 1, a, 0] + w11 * KB[i1, 1, a, 0]) * y0
            acc += (w00 * KB[i0, 0, a, 1] + w10 * KB[i1, 0, a, 1] + w01 * KB[i0, 1, a, 1] + w11 * KB[i1, 1, a, 1]) * y1
            xn[a] = acc
            uK += (w00 * KC[i0, 0, a] + w10 * KC[i1, 0, a] + w01 * KC[i0, 1, a] + w11 * KC[i1, 1, a]) * xi[a]
        uK += (w00 * KD[i0, 0, 0] + w10 * KD[i1, 0, 0] + w01 * KD[i0, 1, 0] + w11 * KD[i1, 1, 0]) * y0
        uK += (w00 * KD[i0, 0, 1] + w10 * KD[i1, 0, 1] + w01 * KD[i0, 1, 1] + w11 * KD[i1, 1, 1]) * y1
        for a in range(nk):
            xi[a] = xn[a]
        # inner loop (3.5) and drive limit
        rt = uK / k
        e2 = rt - (r1 * qrot * np.round(z[0] / qrot) - yJm)
        ut = ct * xt + dt0 * rt + dt1 * e2
        xt = ad * xt + bd0 * rt + bd1 * e2
        iq = min(max(g * ut / tc, -i_max), i_max)
        T1 = iq * tc
        out[0, kk] = kk * T; out[1, kk] = r; out[2, kk] = yJ; out[3, kk] = yT; out[4, kk] = yH
        out[5, kk] = yJm; out[6, kk] = yTm; out[7, kk] = vJ; out[8, kk] = vT
        out[9, kk] = (yJm - yprev) / T; out[10, kk] = uK; out[11, kk] = ut; out[12, kk] = T1
        out[13, kk] = iq; out[14, kk] = k * (r1 * z[0] - yJ)
        out[15, kk] = FcJ * min(max(ks * vJ, -1.0), 1.0) + FvJ * vJ
        out[16, kk] = FcT * min(max(ks * vT, -1.0), 1.0) + FvT * vT
        out[17, kk] = xHm[kk]; out[18, kk] = vHe[kk]; out[19, kk] = z[0]
        out[20, kk] = 1.0 if abs(iq) >= i_max else 0.0; out[21, kk] = 0.0; out[22, kk] = 0.0; out[23, kk] = 0.0
        yprev = yJm
        # RK4, n_sub substeps, ZOH input
        for m in range(n_sub):
            for st in range(4):
                c = 0.0 if st == 0 else (0.5 if st < 3 else 1.0)
                for i in range(n):
                    qs[i] = q[i] if st == 0 else q[i] + c * h * kq[st - 1, i]
                    vs[i] = v[i] if st == 0 else v[i] + c * h * kv[st - 1, i]
                zs0 = z[0] if st == 0 else z[0] + c * h * kz[st - 1, 0]
                zs1 = z[1] if st == 0 else z[1] + c * h * kz[st - 1, 1]
                yj = 0.0; vj = 0.0; vt = 0.0
                for i in range(n):
                    yj += W0[i] * qs[i]; vj += W0[i] * vs[i]; vt += Wl[i] * vs[i]
                Fty = k * (r1 * zs0 - yj)
                fJ = FcJ * min(max(ks * vj, -1.0), 1.0) + FvJ * vj
                fT = FcT * min(max(ks * vt, -1.0), 1.0) + FvT * vt
                wf = 0.0
                for i in range(n):
                    f[i] = -cd[i] * vs[i] - om2[i] * qs[i] + W0[i] * (Fty - fJ) - Wl[i] * fT
                    wf += w[i] * f[i]
                sm = smd * wf
                for i in range(n):
                    kq[st, i] = vs[i]
                    kv[st, i] = f[i] - sm * w[i]
                kz[st, 0] = zs1
                kz[st, 1] = (-r1 * Fty + T1) / J1
            for i in range(n):
                q[i] += h / 6.0 * (kq[0, i] + 2.0 * kq[1, i] + 2.0 * kq[2, i] + kq[3, i])
                v[i] += h / 6.0 * (kv[0, i] + 2.0 * kv[1, i] + 2.0 * kv[2, i] + kv[3, i])
            z[0] += h / 6.0 * (kz[0, 0] + 2.0 * kz[1, 0] + 2.0 * kz[2, 0] + kz[3, 0])
            z[1] += h / 6.0 * (kz[0, 1] + 2.0 * kz[1, 1] + 2.0 * kz[2, 1] + kz[3, 1])
    return out
