"""numba kernels of the closed-loop simulation (private).

Integration scheme (both axes), per internal step h = T / n_sub, with the
actuator input held constant over T (ZOH):

* ``scheme 0`` (default): the IMEX Runge-Kutta method ARS(4,4,3) of Ascher,
  Ruuth & Spiteri (1997), third order, stiffly accurate. The smooth dynamics
  (beam modes with M(x_H(t)) at the stage times, belt, motor pulley, actuator)
  are treated explicitly; the friction (2.16) with its saturated sign function
  -- a stiff damper of F_c * 1e4 N s/m near zero velocity -- implicitly. Each
  implicit stage solves the piecewise-linear friction equations exactly (two
  unknowns: joint and tip velocity), so the friction stiffness never limits h
  and the quasi-static creep under friction is reproduced for any h (the
  method is stiffly accurate; a Strang splitting with implicit-Euler friction
  half-steps was tried first and got the creep velocity wrong by up to 2x for
  large h F_c 1e4 / M).
* ``scheme 1``: classical explicit RK4 with the friction inside the right-hand
  side -- an independent reference, stable only for h below the friction time
  constant (n_sub >~ 32 with friction at the tip).

Head-trajectory table ``Wtab``: W(x_H) at t_k + (m + c) h for c in
{0, 1/2, 2/3} and every internal step m (3 rows per step, plus the last end
point), i.e. at all stage times of both schemes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# ---- channel indices of the y-axis output array (one row per control sample)
CH_T, CH_R, CH_YJ, CH_YT, CH_YH, CH_YJM, CH_YTM, CH_VJ, CH_VT, CH_VJE, CH_UK, CH_UT, CH_T1, \
    CH_IQ, CH_FTY, CH_FF0, CH_FFL, CH_TH, CH_RATE, CH_PHI, CH_SAT, CH_SCH, CH_RCL, CH_VH = range(24)
N_CH = 24

# ---- channel indices of the x-axis output array
HX_X, HX_V, HX_XM, HX_VE, HX_REF, HX_F, HX_FF, HX_SAT = range(8)
N_HX = 8

# ---- ARS(4,4,3) IMEX Butcher tableaux (Ascher, Ruuth, Spiteri 1997, Sec. 2.8)
ARS_AI = np.array([[0.0, 0.0, 0.0, 0.0, 0.0],
                   [0.0, 0.5, 0.0, 0.0, 0.0],
                   [0.0, 1.0 / 6.0, 0.5, 0.0, 0.0],
                   [0.0, -0.5, 0.5, 0.5, 0.0],
                   [0.0, 1.5, -1.5, 0.5, 0.5]])
ARS_AE = np.array([[0.0, 0.0, 0.0, 0.0, 0.0],
                   [0.5, 0.0, 0.0, 0.0, 0.0],
                   [11.0 / 18.0, 1.0 / 18.0, 0.0, 0.0, 0.0],
                   [5.0 / 6.0, -5.0 / 6.0, 0.5, 0.0, 0.0],
                   [0.25, 1.75, 0.75, -1.75, 0.0]])
# table offset (in thirds-table rows) of the stage times c = 0, 1/2, 2/3, 1/2, 1
ARS_ROW = np.array([0, 1, 2, 1, 3])
ROWS_PER_STEP = 3


@njit(cache=True)
def _sat(z):
    if z > 1.0:
        return 1.0
    if z < -1.0:
        return -1.0
    return z


@njit(cache=True)
def _quant(x, q):
    if q > 0.0:
        return q * np.round(x / q)
    return x


@njit(cache=True)
def _friction(v, Fc, Fv, ks):
    """(2.16) with sgn replaced by a saturation of slope ks."""
    return Fc * _sat(ks * v) + Fv * v


@njit(cache=True)
def _minv(w, MH, x, out):
    """out = M^{-1} x with M = I + M_H w w^T (Sherman-Morrison)."""
    n = w.size
    ww = 0.0
    wx = 0.0
    for i in range(n):
        ww += w[i] * w[i]
        wx += w[i] * x[i]
    s = MH * wx / (1.0 + MH * ww)
    for i in range(n):
        out[i] = x[i] - s * w[i]


@njit(cache=True)
def _friction_linear(v, Fc, Fv, ks, region):
    """Slope and offset of the friction law in a given region (-1, 0, +1)."""
    if region == 0:
        return Fc * ks + Fv, 0.0
    return Fv, region * Fc


@njit(cache=True)
def _region(v, ks):
    z = ks * v
    if z > 1.0:
        return 1
    if z < -1.0:
        return -1
    return 0


@njit(cache=True)
def _solve_friction2(v0J, v0T, G00, G01, G10, G11, dt, FcJ, FvJ, FcT, FvT, ks):
    """Solve v + dt G f(v) = v0 (2 unknowns, f piecewise linear and monotone).

    Returns the friction forces (fJ, fT) at the implicit velocities.
    The solution is unique (it minimizes a strictly convex function); a
    region-switching Newton iteration is tried first, then all 9 regions.
    """
    rJ = _region(v0J, ks)
    rT = _region(v0T, ks)
    vJ = v0J
    vT = v0T
    for it in range(30):
        if it < 12:
            pass
        else:
            # enumerate all region pairs
            k = it - 12
            if k >= 9:
                break
            rJ = k // 3 - 1
            rT = k % 3 - 1
        dJ, eJ = _friction_linear(0.0, FcJ, FvJ, ks, rJ)
        dT, eT = _friction_linear(0.0, FcT, FvT, ks, rT)
        a00 = 1.0 + dt * G00 * dJ
        a01 = dt * G01 * dT
        a10 = dt * G10 * dJ
        a11 = 1.0 + dt * G11 * dT
        b0 = v0J - dt * (G00 * eJ + G01 * eT)
        b1 = v0T - dt * (G10 * eJ + G11 * eT)
        det = a00 * a11 - a01 * a10
        vJ = (b0 * a11 - a01 * b1) / det
        vT = (a00 * b1 - a10 * b0) / det
        nJ = _region(vJ, ks)
        nT = _region(vT, ks)
        # tolerant consistency check at region borders
        okJ = nJ == rJ or abs(abs(ks * vJ) - 1.0) < 1e-9
        okT = nT == rT or abs(abs(ks * vT) - 1.0) < 1e-9
        if okJ and okT:
            break
        if it < 12:
            rJ = nJ
            rT = nT
    return _friction(vJ, FcJ, FvJ, ks), _friction(vT, FcT, FvT, ks)


@njit(cache=True)
def _friction_step(qd, a0, al, G, W0, Wl, dt, FcJ, FvJ, FcT, FvT, ks, corr):
    """Implicit friction stage: qd <- qd - dt M^{-1} B f(v(qd_new)) (in place).

    ``a0 = M^{-1} W(0)``, ``al = M^{-1} W(l)`` and ``G = (B^T M^{-1} B)`` entries
    ``(G00, G01, G11)`` at the stage time are precomputed along the head
    trajectory. ``corr`` receives M^{-1} B f, i.e. minus the friction
    contribution to dqd/dt.
    """
    n = qd.size
    v0J = 0.0
    v0T = 0.0
    for i in range(n):
        v0J += W0[i] * qd[i]
        v0T += Wl[i] * qd[i]
    fJ, fT = _solve_friction2(v0J, v0T, G[0], G[1], G[1], G[2], dt, FcJ, FvJ, FcT, FvT, ks)
    for i in range(n):
        corr[i] = a0[i] * fJ + al[i] * fT
        qd[i] -= dt * corr[i]


@njit(cache=True)
def _deriv(q, qd, z, w, u, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, dq, dqd, dz, tmp, tmp2,
           Wl, FcJ, FvJ, FcT, FvT, ks, fr_in):
    """y-axis dynamics; friction included only if ``fr_in`` (explicit scheme)."""
    n = q.size
    yJ = 0.0
    fJ = 0.0
    fT = 0.0
    if fr_in:
        vJ = 0.0
        vT = 0.0
        for i in range(n):
            vJ += W0[i] * qd[i]
            vT += Wl[i] * qd[i]
        fJ = _friction(vJ, FcJ, FvJ, ks)
        fT = _friction(vT, FcT, FvT, ks)
    for i in range(n):
        yJ += W0[i] * q[i]
    if mode == 0:
        Fty = k * (r1 * z[0] - yJ)
        dz[0] = z[1]
        dz[1] = (-r1 * Fty + u) / J1
    else:
        Fty = z[0]
        dz[0] = z[1]
        dz[1] = wt * wt * (u - z[0]) - 2.0 * zt * wt * z[1]
    for i in range(n):
        dq[i] = qd[i]
        tmp[i] = -cd[i] * qd[i] - om2[i] * q[i] + W0[i] * (Fty - fJ) - Wl[i] * fT
    _minv(w, MH, tmp, tmp2)
    for i in range(n):
        dqd[i] = tmp2[i]


@njit(cache=True)
def run_y_axis(n_steps, T, n_sub, om2, cd, W0, Wl, MH, Wtab, A0tab, ALtab, Gtab,
               r_ref, xHm, vHe, vH_true,
               mode, k, r1, J1, g, tc, i_max, F_max_ideal,
               ad, bd0, bd1, ct, dt0, dt1, wt, zt,
               FcJ, FvJ, FcT, FvT, ks, qlin, qrot,
               KA, KB, KC, KD, th0, dth, rate0, rate1, in_idx, closed_loop,
               xi0, q0, qd0, z0, scheme, out):
    """Closed-loop y-axis simulation; fills ``out`` (n_steps, N_CH).

    Returns (status, k_fail): status 0 = ok, 1 = diverged at sample k_fail.
    """
    n = om2.size
    nk = xi0.size
    ny = in_idx.size
    qgrid = KA.shape[0]
    h = T / n_sub
    q = q0.copy()
    qd = qd0.copy()
    z = z0.copy()
    xi = xi0.copy()
    xi_new = np.zeros(nk)
    xt = 0.0
    yv = np.zeros(ny)
    # RK4 work arrays
    k1q = np.zeros(n); k1v = np.zeros(n); k1z = np.zeros(2)
    k2q = np.zeros(n); k2v = np.zeros(n); k2z = np.zeros(2)
    k3q = np.zeros(n); k3v = np.zeros(n); k3z = np.zeros(2)
    k4q = np.zeros(n); k4v = np.zeros(n); k4z = np.zeros(2)
    qs = np.zeros(n); vs = np.zeros(n); zs = np.zeros(2)
    tmp = np.zeros(n); tmp2 = np.zeros(n); a0 = np.zeros(n); al = np.zeros(n)
    # ARS(4,4,3) stage values and stage derivatives
    Yq = np.zeros((5, n)); Yv = np.zeros((5, n)); Yz = np.zeros((5, 2))
    SEq = np.zeros((5, n)); SEv = np.zeros((5, n)); SEz = np.zeros((5, 2)); SIv = np.zeros((5, n))
    const_w = Wtab.shape[0] == 1
    has_fr = (FcJ + FvJ + FcT + FvT) > 0.0
    yJm_prev = 0.0
    for kk in range(n_steps):
        w = Wtab[0] if const_w else Wtab[kk * n_sub * ROWS_PER_STEP]
        # ---------------- measurements at t_k
        yJ = 0.0; yT = 0.0; yH = 0.0; vJ = 0.0; vT = 0.0
        for i in range(n):
            yJ += W0[i] * q[i]
            yT += Wl[i] * q[i]
            yH += w[i] * q[i]
            vJ += W0[i] * qd[i]
            vT += Wl[i] * qd[i]
        if not (abs(yJ) < 1e3 and abs(yT) < 1e3):
            return 1, kk
        yJm = _quant(yJ, qlin)
        yTm = _quant(yT, qlin)
        if kk == 0:
            yJm_prev = yJm
        r = r_ref[kk]
        # ---------------- position controller (3.14), (4.24)-(4.28)
        uK = 0.0
        sch = 0.0
        rcl = 0.0
        theta = xHm[kk]
        rate = vHe[kk]
        if closed_loop:
            for j in range(ny):
                c = in_idx[j]
                if c == 0:
                    yv[j] = r
                elif c == 1:
                    yv[j] = r - yJm
                else:
                    yv[j] = r - yTm
            if qgrid == 1:
                i0 = 0; eta = 0.0
            else:
                s = (theta - th0) / dth
                # round-off (e.g. quantize(0.2) = 0.19999999999999998) is not an excursion
                if s < 0.0:
                    if s < -1e-9:
                        sch = 1.0
                    s = 0.0
                elif s > qgrid - 1.0:
                    if s > qgrid - 1.0 + 1e-9:
                        sch = 1.0
                    s = qgrid - 1.0
                i0 = int(s)
                if i0 > qgrid - 2:
                    i0 = qgrid - 2
                eta = s - i0
            etad = (rate - rate0) / (rate1 - rate0)
            if etad < 0.0:
                if etad < -1e-9:
                    rcl = 1.0
                etad = 0.0
            elif etad > 1.0:
                if etad > 1.0 + 1e-9:
                    rcl = 1.0
                etad = 1.0
            if qgrid == 1:
                rcl = 0.0
            i1 = i0 + 1 if qgrid > 1 else 0
            w00 = (1.0 - etad) * (1.0 - eta)
            w10 = (1.0 - etad) * eta
            w01 = etad * (1.0 - eta)
            w11 = etad * eta
            for a in range(nk):
                acc = 0.0
                for b in range(nk):
                    acc += (w00 * KA[i0, 0, a, b] + w10 * KA[i1, 0, a, b]
                            + w01 * KA[i0, 1, a, b] + w11 * KA[i1, 1, a, b]) * xi[b]
                for j in range(ny):
                    acc += (w00 * KB[i0, 0, a, j] + w10 * KB[i1, 0, a, j]
                            + w01 * KB[i0, 1, a, j] + w11 * KB[i1, 1, a, j]) * yv[j]
                xi_new[a] = acc
            for b in range(nk):
                uK += (w00 * KC[i0, 0, b] + w10 * KC[i1, 0, b] + w01 * KC[i0, 1, b] + w11 * KC[i1, 1, b]) * xi[b]
            for j in range(ny):
                uK += (w00 * KD[i0, 0, j] + w10 * KD[i1, 0, j] + w01 * KD[i0, 1, j] + w11 * KD[i1, 1, j]) * yv[j]
            for a in range(nk):
                xi[a] = xi_new[a]
        # ---------------- actuator command
        sat = 0.0
        ut = 0.0
        T1 = 0.0
        iq = 0.0
        if mode == 0:
            phim = _quant(z[0], qrot)
            rt = uK / k
            yt = r1 * phim - yJm
            e1 = rt
            e2 = rt - yt
            if closed_loop:
                ut = ct * xt + dt0 * e1 + dt1 * e2
                xt = ad * xt + bd0 * e1 + bd1 * e2
            T1 = g * ut
            iq = T1 / tc
            if iq > i_max:
                iq = i_max; sat = 1.0
            elif iq < -i_max:
                iq = -i_max; sat = 1.0
            T1 = iq * tc
            u_in = T1
            Fty = k * (r1 * z[0] - yJ)
        else:
            u_in = uK
            if u_in > F_max_ideal:
                u_in = F_max_ideal; sat = 1.0
            elif u_in < -F_max_ideal:
                u_in = -F_max_ideal; sat = 1.0
            Fty = z[0]
        # ---------------- log the sample
        out[kk, CH_T] = kk * T
        out[kk, CH_R] = r
        out[kk, CH_YJ] = yJ
        out[kk, CH_YT] = yT
        out[kk, CH_YH] = yH
        out[kk, CH_YJM] = yJm
        out[kk, CH_YTM] = yTm
        out[kk, CH_VJ] = vJ
        out[kk, CH_VT] = vT
        out[kk, CH_VJE] = (yJm - yJm_prev) / T
        out[kk, CH_UK] = uK
        out[kk, CH_UT] = ut
        out[kk, CH_T1] = T1
        out[kk, CH_IQ] = iq
        out[kk, CH_FTY] = Fty
        out[kk, CH_FF0] = _friction(vJ, FcJ, FvJ, ks)
        out[kk, CH_FFL] = _friction(vT, FcT, FvT, ks)
        out[kk, CH_TH] = theta
        out[kk, CH_RATE] = rate
        out[kk, CH_PHI] = z[0]
        out[kk, CH_SAT] = sat
        out[kk, CH_SCH] = sch
        out[kk, CH_RCL] = rcl
        out[kk, CH_VH] = vH_true[kk]
        yJm_prev = yJm
        # ---------------- integrate the plant over [t_k, t_k + T) (ZOH input)
        for m in range(n_sub):
            j0 = (kk * n_sub + m) * ROWS_PER_STEP
            if scheme == 0:
                for st in range(5):
                    row = 0 if const_w else j0 + ARS_ROW[st]
                    w_st = Wtab[row]
                    for i in range(n):
                        aq = 0.0
                        av = 0.0
                        for jj in range(st):
                            aq += ARS_AE[st, jj] * SEq[jj, i]
                            av += ARS_AE[st, jj] * SEv[jj, i] - ARS_AI[st, jj] * SIv[jj, i]
                        Yq[st, i] = q[i] + h * aq
                        Yv[st, i] = qd[i] + h * av
                    for i in range(2):
                        az = 0.0
                        for jj in range(st):
                            az += ARS_AE[st, jj] * SEz[jj, i]
                        Yz[st, i] = z[i] + h * az
                    if st > 0:
                        if has_fr:
                            _friction_step(Yv[st], A0tab[row], ALtab[row], Gtab[row], W0, Wl, h * ARS_AI[st, st],
                                           FcJ, FvJ, FcT, FvT, ks, SIv[st])
                    if st < 4:
                        _deriv(Yq[st], Yv[st], Yz[st], w_st, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt,
                               SEq[st], SEv[st], SEz[st], tmp, tmp2, Wl, FcJ, FvJ, FcT, FvT, ks, False)
                for i in range(n):
                    q[i] = Yq[4, i]
                    qd[i] = Yv[4, i]
                z[0] = Yz[4, 0]
                z[1] = Yz[4, 1]
            else:
                if const_w:
                    wa = Wtab[0]; wm = Wtab[0]; wb = Wtab[0]
                else:
                    wa = Wtab[j0]; wm = Wtab[j0 + 1]; wb = Wtab[j0 + ROWS_PER_STEP]
                _deriv(q, qd, z, wa, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, k1q, k1v, k1z, tmp, tmp2,
                       Wl, FcJ, FvJ, FcT, FvT, ks, True)
                for i in range(n):
                    qs[i] = q[i] + 0.5 * h * k1q[i]
                    vs[i] = qd[i] + 0.5 * h * k1v[i]
                zs[0] = z[0] + 0.5 * h * k1z[0]
                zs[1] = z[1] + 0.5 * h * k1z[1]
                _deriv(qs, vs, zs, wm, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, k2q, k2v, k2z, tmp, tmp2,
                       Wl, FcJ, FvJ, FcT, FvT, ks, True)
                for i in range(n):
                    qs[i] = q[i] + 0.5 * h * k2q[i]
                    vs[i] = qd[i] + 0.5 * h * k2v[i]
                zs[0] = z[0] + 0.5 * h * k2z[0]
                zs[1] = z[1] + 0.5 * h * k2z[1]
                _deriv(qs, vs, zs, wm, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, k3q, k3v, k3z, tmp, tmp2,
                       Wl, FcJ, FvJ, FcT, FvT, ks, True)
                for i in range(n):
                    qs[i] = q[i] + h * k3q[i]
                    vs[i] = qd[i] + h * k3v[i]
                zs[0] = z[0] + h * k3z[0]
                zs[1] = z[1] + h * k3z[1]
                _deriv(qs, vs, zs, wb, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, k4q, k4v, k4z, tmp, tmp2,
                       Wl, FcJ, FvJ, FcT, FvT, ks, True)
                for i in range(n):
                    q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i])
                    qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i])
                z[0] += h / 6.0 * (k1z[0] + 2.0 * k2z[0] + 2.0 * k3z[0] + k4z[0])
                z[1] += h / 6.0 * (k1z[1] + 2.0 * k2z[1] + 2.0 * k3z[1] + k4z[1])
        for i in range(n):
            if not np.isfinite(q[i]):
                return 1, kk
    return 0, n_steps


@njit(cache=True)
def _friction1(v0, dt_over_m, Fc, Fv, ks):
    """Implicit Euler for one mass: solve v + dt/M f(v) = v0; return v."""
    v = v0 / (1.0 + dt_over_m * (Fc * ks + Fv))
    if abs(ks * v) <= 1.0:
        return v
    s = 1.0 if v0 > 0.0 else -1.0
    return (v0 - dt_over_m * s * Fc) / (1.0 + dt_over_m * Fv)


@njit(cache=True)
def run_x_axis(n_steps, T, n_sub, MH, Fc, Fv, ks, qlin, x_ref, v_ref, a_ref, x0,
               Kp, Ki, Kd, alpha_d, ff_on, Fc_ff, Fv_ff, F_max, h_fir, x_end, v_end, out):
    """x-axis head simulation (2.25) with a discrete PID + feedforward controller.

    Integrated with ARS(4,4,3) (friction implicit). Fills ``x_end``, ``v_end``
    (n_steps*n_sub + 1,) with the head position and velocity at every internal
    step boundary, and ``out`` (n_steps, N_HX) per control sample. The
    velocity estimate is the FIR filter ``h_fir`` ((3.12) for p = 2) applied
    to the quantized position.
    """
    h = T / n_sub
    p = h_fir.size - 1
    hist = np.full(p + 1, _quant(x0, qlin))
    x = x0
    v = 0.0
    integ = 0.0
    dfilt = 0.0
    x_end[0] = x
    v_end[0] = v
    Yx = np.zeros(5); Yv = np.zeros(5); SEx = np.zeros(5); SEv = np.zeros(5); SIv = np.zeros(5)
    for kk in range(n_steps):
        xm = _quant(x, qlin)
        for i in range(p, 0, -1):
            hist[i] = hist[i - 1]
        hist[0] = xm
        ve = 0.0
        for i in range(p + 1):
            ve += h_fir[i] * hist[i]
        e = x_ref[kk] - xm
        ed = v_ref[kk] - ve
        dfilt = alpha_d * dfilt + (1.0 - alpha_d) * ed
        F = Kp * e + Ki * integ + Kd * dfilt
        if ff_on:
            F += MH * a_ref[kk] + Fv_ff * v_ref[kk] + Fc_ff * _sat(ks * v_ref[kk])
        sat = 0.0
        if F > F_max:
            F = F_max; sat = 1.0
        elif F < -F_max:
            F = -F_max; sat = 1.0
        integ += T * e
        out[kk, HX_X] = x
        out[kk, HX_V] = v
        out[kk, HX_XM] = xm
        out[kk, HX_VE] = ve
        out[kk, HX_REF] = x_ref[kk]
        out[kk, HX_F] = F
        out[kk, HX_FF] = _friction(v, Fc, Fv, ks)
        out[kk, HX_SAT] = sat
        a = F / MH
        for m in range(n_sub):
            for st in range(5):
                ax = 0.0
                av = 0.0
                for jj in range(st):
                    ax += ARS_AE[st, jj] * SEx[jj]
                    av += ARS_AE[st, jj] * SEv[jj] - ARS_AI[st, jj] * SIv[jj]
                Yx[st] = x + h * ax
                vr = v + h * av
                if st > 0:
                    dtm = h * ARS_AI[st, st] / MH
                    Yv[st] = _friction1(vr, dtm, Fc, Fv, ks)
                    SIv[st] = _friction(Yv[st], Fc, Fv, ks) / MH
                else:
                    Yv[st] = vr
                SEx[st] = Yv[st]
                SEv[st] = a
            x = Yx[4]
            v = Yv[4]
            x_end[kk * n_sub + m + 1] = x
            v_end[kk * n_sub + m + 1] = v
    return 0
