"""The previous y-axis kernel, kept as the reference implementation (private).

This is the y-axis loop of gantry before the fused kernel of
:mod:`gantry.simulation._kernel`, with its structure unchanged: the
head-trajectory tables (W(x_H), M^{-1} W(0), M^{-1} W(l), W^T M^{-1} W at
every stage time) are precomputed in numpy by :func:`trajectory_tables`, and
every integrator stage calls the helpers ``_friction_step`` and ``_deriv`` with
array views and long argument lists. ``simulate(..., kernel="reference")``
runs it; ``tests/test_simulation.py`` compares the two kernels on three
scenarios and ``benchmarks/bench_simulation.py`` times them against each other.

The scalar helpers (saturation, quantizer, friction law (2.16), the implicit
two-velocity friction solve, the grid weights (4.24)-(4.28), the controller
inputs, the actuator command (3.5)/(3.6) and the logged record) are shared
with the fused kernel: the same numerics, inlined in both.

Head-trajectory table ``Wtab``: W(x_H) at t_k + (m + c) h for c in
{0, 1/2, 2/3} and every internal step m (3 rows per step, plus the last end
point), i.e. at all stage times of both schemes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gantry.simulation._kernel import (ARS_AE, ARS_AI, ARS_ROW, ROWS_PER_STEP, _actuator_command, _applied_command,
                                       _belt_force, _controller_input, _corner_weights, _friction, _grid_weights,
                                       _quant, _sample_record, _solve_friction2, _write_record)


def trajectory_tables(plant, x_stages: np.ndarray) -> tuple[np.ndarray, ...]:
    """W(x_H), M^{-1} W(0), M^{-1} W(l) and W(.)^T M^{-1} W(.) along the head trajectory.

    M^{-1} = I - M_H w w^T / (1 + M_H w^T w) (Sherman-Morrison), w = W(x_H).
    Mode shapes are evaluated once per distinct head position (by
    :meth:`PlantArrays.W_fast` when there are many).
    """
    xu, inv = np.unique(x_stages, return_inverse=True)
    Wu = plant.W(xu) if xu.size <= 64 else plant.W_fast(xu)
    Wu = np.asarray(Wu, dtype=float).reshape(-1, plant.n_modes)
    sm = plant.M_H / (1.0 + plant.M_H * np.sum(Wu * Wu, axis=1))
    a0 = plant.W0[None, :] - (sm * (Wu @ plant.W0))[:, None] * Wu
    al = plant.Wl[None, :] - (sm * (Wu @ plant.Wl))[:, None] * Wu
    G = np.column_stack([a0 @ plant.W0, al @ plant.W0, al @ plant.Wl])
    take = lambda arr: np.ascontiguousarray(arr[inv])  # noqa: E731
    return take(Wu), take(a0), take(al), take(G)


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
           Wl, FcJ, FvJ, FcT, FvT, ks, fr_in, kappa, clear):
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
        Fty = _belt_force(k, r1, z[0], yJ, kappa, clear)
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
               xi0, q0, qd0, z0, scheme, delay, terms, out, q_out):
    """Closed-loop y-axis simulation; fills ``out`` (N_CH, n_steps) and ``q_out`` (N+1, n_steps), the
    modal coordinates q(t_k) of (2.17).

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
    u_held = 0.0   # actuator command held over the first sample with delay = 1 (at rest: 0)
    lag_a, kappa, clear = terms[0], terms[1], terms[2]
    u_lag = 0.0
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
            q_out[i, kk] = q[i]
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
                yv[j] = _controller_input(in_idx[j], r, yJm, yTm)
            i0, eta, etad, sch, rcl = _grid_weights(theta, rate, th0, dth, qgrid, rate0, rate1)
            i1, w00, w10, w01, w11 = _corner_weights(i0, eta, etad, qgrid)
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
        u_in, Fty, sat, ut, T1, iq, xt = _actuator_command(mode, closed_loop, uK, z[0], yJ, yJm, xt, k, r1, qrot,
                                                           ad, bd0, bd1, ct, dt0, dt1, g, tc, i_max, F_max_ideal,
                                                           kappa, clear)
        u_in, u_held, u_lag = _applied_command(u_in, u_held, u_lag, delay, lag_a, mode)
        # ---------------- log the sample
        rec = _sample_record(kk * T, r, yJ, yT, yH, yJm, yTm, vJ, vT, (yJm - yJm_prev) / T, uK, ut, T1, iq, Fty,
                             _friction(vJ, FcJ, FvJ, ks), _friction(vT, FcT, FvT, ks), theta, rate, z[0], sat, sch,
                             rcl, vH_true[kk])
        _write_record(out, kk, rec)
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
                               SEq[st], SEv[st], SEz[st], tmp, tmp2, Wl, FcJ, FvJ, FcT, FvT, ks, False, kappa, clear)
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
                       Wl, FcJ, FvJ, FcT, FvT, ks, True, kappa, clear)
                for i in range(n):
                    qs[i] = q[i] + 0.5 * h * k1q[i]
                    vs[i] = qd[i] + 0.5 * h * k1v[i]
                zs[0] = z[0] + 0.5 * h * k1z[0]
                zs[1] = z[1] + 0.5 * h * k1z[1]
                _deriv(qs, vs, zs, wm, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, k2q, k2v, k2z, tmp, tmp2,
                       Wl, FcJ, FvJ, FcT, FvT, ks, True, kappa, clear)
                for i in range(n):
                    qs[i] = q[i] + 0.5 * h * k2q[i]
                    vs[i] = qd[i] + 0.5 * h * k2v[i]
                zs[0] = z[0] + 0.5 * h * k2z[0]
                zs[1] = z[1] + 0.5 * h * k2z[1]
                _deriv(qs, vs, zs, wm, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, k3q, k3v, k3z, tmp, tmp2,
                       Wl, FcJ, FvJ, FcT, FvT, ks, True, kappa, clear)
                for i in range(n):
                    qs[i] = q[i] + h * k3q[i]
                    vs[i] = qd[i] + h * k3v[i]
                zs[0] = z[0] + h * k3z[0]
                zs[1] = z[1] + h * k3z[1]
                _deriv(qs, vs, zs, wb, u_in, om2, cd, W0, MH, mode, k, r1, J1, wt, zt, k4q, k4v, k4z, tmp, tmp2,
                       Wl, FcJ, FvJ, FcT, FvT, ks, True, kappa, clear)
                for i in range(n):
                    q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i])
                    qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i])
                z[0] += h / 6.0 * (k1z[0] + 2.0 * k2z[0] + 2.0 * k3z[0] + k4z[0])
                z[1] += h / 6.0 * (k1z[1] + 2.0 * k2z[1] + 2.0 * k3z[1] + k4z[1])
        for i in range(n):
            if not np.isfinite(q[i]):
                return 1, kk
    return 0, n_steps
