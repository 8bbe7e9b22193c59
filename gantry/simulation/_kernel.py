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

The y-axis kernel :func:`run_y_axis` is *fused*: one loop with every helper
inlined, no array views or calls in the inner loop, and the mode shapes
W(x_H) of (2.8) evaluated inside the loop at the head position of every stage
time, by cubic Hermite interpolation of W and W' tabulated on a fine grid
(:meth:`gantry.simulation.plant.PlantArrays.W_fast`; error ~1e-15 relative).
The mass matrix M(x_H) = I + M_H W W^T of (2.17) enters through
Sherman-Morrison: M^{-1} x = x - M_H (w^T x) w / (1 + M_H w^T w).
The previous kernel, which read these quantities from stage tables built in
numpy, is kept as the reference implementation in
:mod:`gantry.simulation._kernel_reference`; both give the same trajectories
to ~1e-15 relative (``tests/test_simulation.py``).

Stage times of the head trajectory ``x_st``: t_k + (m + c) h for c in
{0, 1/2, 2/3} and every internal step m (3 entries per step, plus the last end
point), i.e. all stage times of both schemes (ARS(4,4,3): c = 0, 1/2, 2/3,
1/2, 1; RK4: 0, 1/2, 1/2, 1).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# ---- channel indices of the y-axis output array (one row per channel, one column per control sample)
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
# both schemes in one stage loop: scheme 0 = ARS(4,4,3), scheme 1 = classical RK4 (c = 0, 1/2, 1/2, 1;
# no implicit part). Stage tableaux, number of stages and head-table row of every stage.
RK4_A = np.array([[0.0, 0.0, 0.0, 0.0, 0.0],
                  [0.5, 0.0, 0.0, 0.0, 0.0],
                  [0.0, 0.5, 0.0, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0, 0.0],
                  [0.0, 0.0, 0.0, 0.0, 0.0]])
STAGE_AE = np.stack([ARS_AE, RK4_A])
STAGE_AI = np.stack([ARS_AI, np.zeros((5, 5))])
N_STAGES = np.array([5, 4])
STAGE_ROW = np.array([ARS_ROW, [0, 1, 1, 3, 0]])


@njit(cache=True, inline="always")
def _sat(z):
    if z > 1.0:
        return 1.0
    if z < -1.0:
        return -1.0
    return z


@njit(cache=True, inline="always")
def _quant(x, q):
    if q > 0.0:
        return q * np.round(x / q)
    return x


@njit(cache=True, inline="always")
def _friction(v, Fc, Fv, ks):
    """(2.16) with sgn replaced by a saturation of slope ks."""
    return Fc * _sat(ks * v) + Fv * v


@njit(cache=True, inline="always")
def _friction_linear(v, Fc, Fv, ks, region):
    """Slope and offset of the friction law in a given region (-1, 0, +1)."""
    if region == 0:
        return Fc * ks + Fv, 0.0
    return Fv, region * Fc


@njit(cache=True, inline="always")
def _region(v, ks):
    z = ks * v
    if z > 1.0:
        return 1
    if z < -1.0:
        return -1
    return 0


@njit(cache=True, inline="always")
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


#: The stroke over which ``belt_stiffness_change`` is the relative change of the belt stiffness [m].
BELT_STROKE = 0.5


@njit(cache=True, inline="always")
def _belt_force(k, r1, phi, yJ, kappa, clear):
    """Belt force F_ty = k (r_1 phi_1 - y_J) (2.23), with the optional unmodelled terms (docs/uncertainty.md,
    item 5): stiffness k (1 + kappa y_J / BELT_STROKE) (the belt tension varying along the stroke) and a
    clearance ``clear`` [m] in the belt and joint coupling (no force within +-clear/2). Both 0: (2.23)."""
    d = r1 * phi - yJ
    if clear > 0.0:
        half = 0.5 * clear
        if d > half:
            d -= half
        elif d < -half:
            d += half
        else:
            d = 0.0
    if kappa != 0.0:
        return k * (1.0 + kappa * yJ / BELT_STROKE) * d
    return k * d


@njit(cache=True, inline="always")
def _current_lag(a, u_lag, u_in):
    """The current loop as a first-order lag of the motor torque, ZOH at the sample rate:
    u_lag <- a u_lag + (1 - a) u_in, a = exp(-T / tau_i) (docs/uncertainty.md, item 5; a = 0: no lag)."""
    return a * u_lag + (1.0 - a) * u_in


@njit(cache=True, inline="always")
def _applied_command(u_in, u_held, u_lag, delay, lag_a, mode):
    """The actuator input applied over the next sample, from the command ``u_in`` just computed: with
    ``delay`` = 1 the one computed a sample earlier (``u_held``; the command computed at t_k is applied from
    t_k+1 on), then through the current-loop lag (:func:`_current_lag`, drive mode 0 only). Returns
    (applied input, the command held for the next sample, the lag's state)."""
    if delay > 0:
        u_in, u_held = u_held, u_in
    if lag_a > 0.0 and mode == 0:
        u_lag = _current_lag(lag_a, u_lag, u_in)
        u_in = u_lag
    return u_in, u_held, u_lag


@njit(cache=True, inline="always")
def _actuator_command(mode, closed_loop, uK, z0, yJ, yJm, xt, k, r1, qrot, ad, bd0, bd1, ct, dt0, dt1, g, tc,
                      i_max, F_max_ideal, kappa, clear):
    """Actuator input over the next sample: inner loop (3.5) from r~ = u_K / k and y~ = r_1 phi_1 - y_J
    (measured), torque and current command (2.26) with the drive limit (mode 0), or the ideal actuator
    (3.6) driven by u_K (mode 1). z0: phi_1 or the actuator state. Returns (u_in, F_ty, limit active,
    u~, T_1, i_q, inner-loop state)."""
    ut = 0.0
    T1 = 0.0
    iq = 0.0
    if mode == 0:
        phim = _quant(z0, qrot)
        rt = uK / k
        yt = r1 * phim - yJm
        e1 = rt
        e2 = rt - yt
        if closed_loop:
            ut = ct * xt + dt0 * e1 + dt1 * e2
            xt = ad * xt + bd0 * e1 + bd1 * e2
        T1 = g * ut
        iq, sat = _limit(T1 / tc, i_max)
        T1 = iq * tc
        u_in = T1
        Fty = _belt_force(k, r1, z0, yJ, kappa, clear)
    else:
        u_in, sat = _limit(uK, F_max_ideal)
        Fty = z0
    return u_in, Fty, sat, ut, T1, iq, xt


@njit(cache=True, inline="always")
def _sample_record(t, r, yJ, yT, yH, yJm, yTm, vJ, vT, vJe, uK, ut, T1, iq, Fty, fJ, fT, theta, rate, phi, sat,
                   sch, rcl, vH):
    """The N_CH logged values of one sample, in channel order (CH_T ... CH_VH)."""
    return (t, r, yJ, yT, yH, yJm, yTm, vJ, vT, vJe, uK, ut, T1, iq, Fty, fJ, fT, theta, rate, phi, sat, sch, rcl, vH)


@njit(cache=True, inline="always")
def _write_record(out, kk, rec):
    """out[:, kk] = rec (the N_CH values of :func:`_sample_record`; literal indices, which numba keeps in registers)."""
    out[0, kk] = rec[0]; out[1, kk] = rec[1]; out[2, kk] = rec[2]; out[3, kk] = rec[3]; out[4, kk] = rec[4]
    out[5, kk] = rec[5]; out[6, kk] = rec[6]; out[7, kk] = rec[7]; out[8, kk] = rec[8]; out[9, kk] = rec[9]
    out[10, kk] = rec[10]; out[11, kk] = rec[11]; out[12, kk] = rec[12]; out[13, kk] = rec[13]
    out[14, kk] = rec[14]; out[15, kk] = rec[15]; out[16, kk] = rec[16]; out[17, kk] = rec[17]
    out[18, kk] = rec[18]; out[19, kk] = rec[19]; out[20, kk] = rec[20]; out[21, kk] = rec[21]
    out[22, kk] = rec[22]; out[23, kk] = rec[23]


@njit(cache=True, inline="always")
def _controller_input(channel, r, yJm, yTm):
    """Input of the position controller by channel code: 0 = r, 1 = e_J = r - y_J, 2 = e_T = r - y_T (measured)."""
    if channel == 0:
        return r
    if channel == 1:
        return r - yJm
    return r - yTm


@njit(cache=True, inline="always")
def _limit(value, bound):
    """(value clamped to [-bound, bound], 1.0 if it was clamped else 0.0)."""
    if value > bound:
        return bound, 1.0
    if value < -bound:
        return -bound, 1.0
    return value, 0.0


@njit(cache=True, inline="always")
def _corner_weights(i0, eta, etad, qgrid):
    """Upper cell index and the weights of the four corner controllers in (4.28)."""
    i1 = i0 + 1 if qgrid > 1 else 0
    return (i1, (1.0 - etad) * (1.0 - eta), (1.0 - etad) * eta, etad * (1.0 - eta), etad * eta)


@njit(cache=True, inline="always")
def _grid_weights(theta, rate, th0, dth, qgrid, rate0, rate1):
    """Grid cell and weights of (4.24)-(4.26): (kappa, eta, eta_d, theta clamped, rate clamped).

    theta and rate outside the grid are clamped to its border (flag 1.0), never extrapolated;
    an LTI controller (q = 1) has no cell and no rate flag.
    """
    sch = 0.0
    rcl = 0.0
    if qgrid == 1:
        i0 = 0
        eta = 0.0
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
    return i0, eta, etad, sch, rcl


@njit(cache=True)
def run_y_axis(n_steps, T, n_sub, om2, cd, W0, Wl, MH, x_st, w_fixed, Wg, dWg, grid, l,
               r_ref, xHm, vHe, vH_true,
               mode, k, r1, J1, g, tc, i_max, F_max_ideal,
               ad, bd0, bd1, ct, dt0, dt1, wt, zt,
               FcJ, FvJ, FcT, FvT, ks, qlin, qrot,
               KA, KB, KC, KD, th0, dth, rate0, rate1, in_idx, closed_loop,
               xi0, q0, qd0, z0, scheme, delay, terms, out, q_out):
    """Closed-loop y-axis simulation; fills ``out`` (N_CH, n_steps) and ``q_out`` (N+1, n_steps), the
    modal coordinates q(t_k) of (2.17). ``terms`` = (a, kappa, clearance): the optional unmodelled terms
    (:func:`_current_lag`, :func:`_belt_force`; all 0: the nominal model).

    ``x_st`` is the head position at the stage times (module docstring);
    with ``w_fixed`` non-empty the head is fixed and ``w_fixed = W(x_H)``
    (evaluated exactly by the caller) is used throughout. ``delay`` (0 or 1)
    is the controller's computation delay in samples: with 1, the actuator
    command computed from the samples at t_k is held over [t_k+1, t_k+2).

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
    u_lag = 0.0    # the lagged motor torque (at rest: 0)
    yv = np.zeros(ny)
    # interpolated controller matrices (4.28), recomputed only when the weights change
    Ab = np.zeros((nk, nk)); Bb = np.zeros((nk, ny)); Cb = np.zeros(nk); Db = np.zeros(ny)
    last_i0 = -1; last_eta = 0.0; last_etad = 0.0
    # mode shapes and M^{-1} data at the stage times c = 0, 1/2, 2/3, 1 of the current internal step
    SW = np.zeros((4, n)); SA = np.zeros((4, 2, n)); SG = np.zeros((4, 4))
    # stage values and stage derivatives (ARS(4,4,3): 5 stages; RK4: 4)
    Yq = np.zeros((5, n)); Yv = np.zeros((5, n)); Yz = np.zeros((5, 2))
    SEq = np.zeros((5, n)); SEv = np.zeros((5, n)); SEz = np.zeros((5, 2)); SIv = np.zeros((5, n))
    tmp = np.zeros(n)
    fixed = w_fixed.size > 0

    # The helpers below are closures over the work arrays: numba inlines them
    # without the reference counting that array arguments would cost.
    def mass_data(r):
        """Sherman-Morrison data of row r from w = SW[r]: SA[r] = (M^{-1} W(0), M^{-1} W(l)),
        SG[r] = (w^T w, W(0)^T M^{-1} W(0), W(0)^T M^{-1} W(l), W(l)^T M^{-1} W(l)), M = I + M_H w w^T (2.17)."""
        ww = 0.0
        p0 = 0.0
        pl = 0.0
        for j in range(n):
            ww += SW[r, j] * SW[r, j]
            p0 += SW[r, j] * W0[j]
            pl += SW[r, j] * Wl[j]
        sm = MH / (1.0 + MH * ww)
        c0 = sm * p0
        cl = sm * pl
        g00 = 0.0
        g01 = 0.0
        g11 = 0.0
        for j in range(n):
            a0 = W0[j] - c0 * SW[r, j]
            al = Wl[j] - cl * SW[r, j]
            SA[r, 0, j] = a0
            SA[r, 1, j] = al
            g00 += a0 * W0[j]
            g01 += al * W0[j]
            g11 += al * Wl[j]
        SG[r, 0] = ww
        SG[r, 1] = g00
        SG[r, 2] = g01
        SG[r, 3] = g11

    def stage_mass(x, r):
        """Row r of the stage arrays at head position x: w = W(x) (2.8) by cubic Hermite
        interpolation of Wg = W(grid), dWg = W'(grid) (the formula of PlantArrays.W_fast)."""
        if x < 0.0:
            x = 0.0
        elif x > l:
            x = l
        hstep = grid[1] - grid[0]
        i = int(x / hstep)
        if i > grid.size - 2:
            i = grid.size - 2
        s = (x - grid[i]) / hstep
        s2 = s * s
        s3 = s2 * s
        h00 = 2.0 * s3 - 3.0 * s2 + 1.0
        h01 = -2.0 * s3 + 3.0 * s2
        c10 = (s3 - 2.0 * s2 + s) * hstep
        c11 = (s3 - s2) * hstep
        for j in range(n):
            SW[r, j] = h00 * Wg[i, j] + c10 * dWg[i, j] + h01 * Wg[i + 1, j] + c11 * dWg[i + 1, j]
        mass_data(r)

    def copy_row(src, dst):
        for j in range(n):
            SW[dst, j] = SW[src, j]
            SA[dst, 0, j] = SA[src, 0, j]
            SA[dst, 1, j] = SA[src, 1, j]
        for j in range(4):
            SG[dst, j] = SG[src, j]

    if fixed:
        for j in range(n):
            SW[0, j] = w_fixed[j]
        mass_data(0)
        for rr in range(1, 4):
            copy_row(0, rr)
    else:
        stage_mass(x_st[0], 0)
    has_fr = (FcJ + FvJ + FcT + FvT) > 0.0
    yJm_prev = 0.0
    for kk in range(n_steps):
        # ---------------- measurements at t_k (row 0 holds W(x_H(t_k)))
        yJ = 0.0; yT = 0.0; yH = 0.0; vJ = 0.0; vT = 0.0
        for i in range(n):
            q_out[i, kk] = q[i]
            yJ += W0[i] * q[i]
            yT += Wl[i] * q[i]
            yH += SW[0, i] * q[i]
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
            if i0 != last_i0 or eta != last_eta or etad != last_etad:
                i1, w00, w10, w01, w11 = _corner_weights(i0, eta, etad, qgrid)
                for a in range(nk):
                    for b in range(nk):
                        Ab[a, b] = (w00 * KA[i0, 0, a, b] + w10 * KA[i1, 0, a, b]
                                    + w01 * KA[i0, 1, a, b] + w11 * KA[i1, 1, a, b])
                    for j in range(ny):
                        Bb[a, j] = (w00 * KB[i0, 0, a, j] + w10 * KB[i1, 0, a, j]
                                    + w01 * KB[i0, 1, a, j] + w11 * KB[i1, 1, a, j])
                for b in range(nk):
                    Cb[b] = w00 * KC[i0, 0, b] + w10 * KC[i1, 0, b] + w01 * KC[i0, 1, b] + w11 * KC[i1, 1, b]
                for j in range(ny):
                    Db[j] = w00 * KD[i0, 0, j] + w10 * KD[i1, 0, j] + w01 * KD[i0, 1, j] + w11 * KD[i1, 1, j]
                last_i0 = i0; last_eta = eta; last_etad = etad
            for a in range(nk):
                acc = 0.0
                for b in range(nk):
                    acc += Ab[a, b] * xi[b]
                for j in range(ny):
                    acc += Bb[a, j] * yv[j]
                xi_new[a] = acc
            for b in range(nk):
                uK += Cb[b] * xi[b]
            for j in range(ny):
                uK += Db[j] * yv[j]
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
            if not fixed:
                j0 = (kk * n_sub + m) * ROWS_PER_STEP
                for rr in range(1, 4):
                    stage_mass(x_st[j0 + rr], rr)
            n_st = N_STAGES[scheme]
            for st in range(n_st):
                rr = STAGE_ROW[scheme, st]
                # stage value: explicit part (AE), implicit friction of the earlier stages (AI)
                for i in range(n):
                    aq = 0.0
                    av = 0.0
                    for jj in range(st):
                        aq += STAGE_AE[scheme, st, jj] * SEq[jj, i]
                        av += STAGE_AE[scheme, st, jj] * SEv[jj, i] - STAGE_AI[scheme, st, jj] * SIv[jj, i]
                    Yq[st, i] = q[i] + h * aq
                    Yv[st, i] = qd[i] + h * av
                for i in range(2):
                    az = 0.0
                    for jj in range(st):
                        az += STAGE_AE[scheme, st, jj] * SEz[jj, i]
                    Yz[st, i] = z[i] + h * az
                if scheme == 0 and st > 0 and has_fr:
                    # implicit friction stage: Yv <- Yv - dt M^{-1} B f(v(Yv_new))
                    dtf = h * ARS_AI[st, st]
                    v0J = 0.0
                    v0T = 0.0
                    for i in range(n):
                        v0J += W0[i] * Yv[st, i]
                        v0T += Wl[i] * Yv[st, i]
                    fJ, fT = _solve_friction2(v0J, v0T, SG[rr, 1], SG[rr, 2], SG[rr, 2], SG[rr, 3], dtf,
                                              FcJ, FvJ, FcT, FvT, ks)
                    for i in range(n):
                        corr = SA[rr, 0, i] * fJ + SA[rr, 1, i] * fT
                        SIv[st, i] = corr
                        Yv[st, i] -= dtf * corr
                if scheme == 1 or st < 4:
                    # explicit stage derivative: (2.17) with (2.23)-(2.24), or (3.6) for the ideal
                    # actuator; friction (2.16) in the right-hand side only for RK4
                    fJ = 0.0
                    fT = 0.0
                    if scheme == 1:
                        vJs = 0.0
                        vTs = 0.0
                        for i in range(n):
                            vJs += W0[i] * Yv[st, i]
                            vTs += Wl[i] * Yv[st, i]
                        fJ = _friction(vJs, FcJ, FvJ, ks)
                        fT = _friction(vTs, FcT, FvT, ks)
                    yJs = 0.0
                    for i in range(n):
                        yJs += W0[i] * Yq[st, i]
                    if mode == 0:
                        Ftys = _belt_force(k, r1, Yz[st, 0], yJs, kappa, clear)
                        SEz[st, 0] = Yz[st, 1]
                        SEz[st, 1] = (-r1 * Ftys + u_in) / J1
                    else:
                        Ftys = Yz[st, 0]
                        SEz[st, 0] = Yz[st, 1]
                        SEz[st, 1] = wt * wt * (u_in - Yz[st, 0]) - 2.0 * zt * wt * Yz[st, 1]
                    wx = 0.0
                    for i in range(n):
                        SEq[st, i] = Yv[st, i]
                        ti = -cd[i] * Yv[st, i] - om2[i] * Yq[st, i] + W0[i] * (Ftys - fJ) - Wl[i] * fT
                        tmp[i] = ti
                        wx += SW[rr, i] * ti
                    # M^{-1} by Sherman-Morrison
                    fm = MH * wx / (1.0 + MH * SG[rr, 0])
                    for i in range(n):
                        SEv[st, i] = tmp[i] - fm * SW[rr, i]
            if scheme == 0:
                # ARS(4,4,3) is stiffly accurate: the step ends at the last stage value
                for i in range(n):
                    q[i] = Yq[4, i]
                    qd[i] = Yv[4, i]
                z[0] = Yz[4, 0]
                z[1] = Yz[4, 1]
            else:
                for i in range(n):
                    q[i] += h / 6.0 * (SEq[0, i] + 2.0 * SEq[1, i] + 2.0 * SEq[2, i] + SEq[3, i])
                    qd[i] += h / 6.0 * (SEv[0, i] + 2.0 * SEv[1, i] + 2.0 * SEv[2, i] + SEv[3, i])
                for i in range(2):
                    z[i] += h / 6.0 * (SEz[0, i] + 2.0 * SEz[1, i] + 2.0 * SEz[2, i] + SEz[3, i])
            if not fixed:
                copy_row(3, 0)   # c = 1 of this step is c = 0 of the next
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
               Kp, Ki, Kd, alpha_d, ff_on, Fc_ff, Fv_ff, F_max, h_fir, c_st, x_st, out):
    """x-axis head simulation (2.25) with a discrete PID + feedforward controller.

    Integrated with ARS(4,4,3) (friction implicit). Fills ``out`` (N_HX,
    n_steps) per control sample and ``x_st`` (3 n_steps n_sub + 1,) with the
    head position at the stage times c = 0, 1/2, 2/3 of every internal step
    plus the final end point: c = 0 is the step boundary, the others cubic
    Hermite interpolation of (x, v) between the boundaries, with the weights
    ``c_st[i] = (h00, h10 h, h01, h11 h)`` of c = 1/2 (i = 0) and 2/3 (i = 1).
    The velocity estimate is the FIR filter ``h_fir`` ((3.12) for p = 2)
    applied to the quantized position.
    """
    h = T / n_sub
    p = h_fir.size - 1
    hist = np.full(p + 1, _quant(x0, qlin))
    x = x0
    v = 0.0
    integ = 0.0
    dfilt = 0.0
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
        out[HX_X, kk] = x
        out[HX_V, kk] = v
        out[HX_XM, kk] = xm
        out[HX_VE, kk] = ve
        out[HX_REF, kk] = x_ref[kk]
        out[HX_F, kk] = F
        out[HX_FF, kk] = _friction(v, Fc, Fv, ks)
        out[HX_SAT, kk] = sat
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
            j = (kk * n_sub + m) * 3
            x_st[j] = x
            for i in range(2):
                x_st[j + 1 + i] = c_st[i, 0] * x + c_st[i, 1] * v + c_st[i, 2] * Yx[4] + c_st[i, 3] * Yv[4]
            x = Yx[4]
            v = Yv[4]
    x_st[3 * n_steps * n_sub] = x
    return 0
