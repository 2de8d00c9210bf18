"""Compiled kernels of the coupled tendon-hull model (numba, ``cache=True``).

The time step and the integration loop: the banded linear algebra of the bending and mass
matrices, the energy, the tensioner's lag, the environment of each step (gusts, varying
current, events), the implicit-explicit step and the output recording
(:func:`integrate`). They call the wave kinematics of :mod:`.kinematics` (exact evaluation at
interval ends, cubic Hermite interpolation in between), the generalised forces of
:mod:`.forces` (tension, Morison on tendon and hull, wind, hydrostatics), the low-frequency
loads of :mod:`.loads` and the output reader of :mod:`.quantities`. The set-up code in
:mod:`tlp_env.model.model` packs the dataclasses into the flat arrays these functions take;
slot names are in :mod:`.layout`.

Generalised coordinates ``z`` (length ``N + 1``): ``z[i - 1]`` is the lateral displacement
``y_i`` [m] of tendon node ``i`` (``i = 1..N``; node 0 is the anchor, node ``N`` the keel pin,
so ``z[N - 1]`` is the hull surge) and ``z[N]`` is the hull pitch ``phi`` [rad].

Time step (Strang splitting, symplectic without drag): half kick with the explicit forces,
then the tendon's linear bending and the free flight integrated together by the
Crank-Nicolson (trapezoidal) rule, which is unconditionally stable for bending, then a half
kick. The stability limit is therefore set by the tension (string) waves only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .forces import forces
from .kinematics import kinematics_at, ramp_factor
from .layout import (
    DG_CURRENT_HULL,
    DG_CURRENT_SURFACE,
    DG_DECK_WET,
    DG_ENERGY,
    DG_KEEL_DRY,
    DG_T_TOP,
    DG_V_MIN,
    DG_WIND_SPEED,
    EX_T_TOP_MAX,
    EX_V_MIN,
    EX_V_MIN_TIME,
    FP_ACT_MAX,
    FP_ACT_MIN,
    FP_ACT_RATE,
    FP_ACT_TAU,
    FP_AWP,
    FP_CUR_DT,
    FP_CUR_DUR,
    FP_CUR_FROM,
    FP_CUR_START,
    FP_CUR_TF_MID,
    FP_CUR_TO,
    FP_CUR_WIND,
    FP_CUR_WP_MID,
    FP_CURRENT_HULL,
    FP_CURRENT_SURFACE,
    FP_DEPTH,
    FP_DRIFT_TAIL,
    FP_DT,
    FP_G,
    FP_GUST_DT,
    FP_GUST_LEVELS,
    FP_GUST_REF_LEVEL,
    FP_IWP,
    FP_KPHI,
    FP_LENGTH,
    FP_MASS,
    FP_RAMP,
    FP_RHO,
    FP_VP,
    FP_WET_WEIGHT,
    FP_WIND_MEAN_REF,
    FP_ZG,
    FP_ZP,
    IP_CUR_VARIES,
    IP_GUST_EVERY,
    IP_N,
    IP_NGUST,
    ST_GUST_J,
    ST_STEP,
    ST_STROKE,
    ST_STROKE_CMD,
    ST_STROKE_RATE,
    ST_TIME,
    STATUS_NONFINITE,
    STATUS_OK,
)
from .loads import gust_levels_sum, gust_phasors, gust_rotate, hermite1, surface_current
from .quantities import read_state


@njit(cache=True, inline="always")
def band_matvec(kband, x, out):
    """``out = K x`` for a symmetric band matrix (diagonal, first and second subdiagonal)."""
    m = x.shape[0]
    for i in range(m):
        s = kband[0, i] * x[i]
        if i >= 1:
            s += kband[1, i - 1] * x[i - 1]
        if i + 1 < m:
            s += kband[1, i] * x[i + 1]
        if i >= 2:
            s += kband[2, i - 2] * x[i - 2]
        if i + 2 < m:
            s += kband[2, i] * x[i + 2]
        out[i] = s


@njit(cache=True, inline="always")
def band_cholesky_solve(chol, b):
    """Solve ``A x = b`` in place given the lower band Cholesky factor of ``A`` (bandwidth 2),
    in scipy's ``cholesky_banded(lower=True)`` layout except that row 0 holds the
    reciprocals of the diagonal (multiplications keep the substitution chains short)."""
    m = b.shape[0]
    b[0] = b[0] * chol[0, 0]
    if m > 1:
        b[1] = (b[1] - chol[1, 0] * b[0]) * chol[0, 1]
    for i in range(2, m):
        b[i] = (b[i] - chol[1, i - 1] * b[i - 1] - chol[2, i - 2] * b[i - 2]) * chol[0, i]
    b[m - 1] = b[m - 1] * chol[0, m - 1]
    if m > 1:
        b[m - 2] = (b[m - 2] - chol[1, m - 2] * b[m - 1]) * chol[0, m - 2]
    for i in range(m - 3, -1, -1):
        b[i] = (b[i] - chol[1, i] * b[i + 1] - chol[2, i] * b[i + 2]) * chol[0, i]


@njit(cache=True, inline="always")
def mass_solve(mdiag, moff, f, out):
    """``out = M^-1 f``: diagonal mass, plus the 2 x 2 block coupling hull surge and pitch."""
    m = f.shape[0]
    for i in range(m - 2):
        out[i] = f[i] / mdiag[i]
    a = mdiag[m - 2]
    b = moff
    c = mdiag[m - 1]
    det = a * c - b * b
    f1 = f[m - 2]
    f2 = f[m - 1]
    out[m - 2] = (c * f1 - b * f2) / det
    out[m - 1] = (a * f2 - b * f1) / det


@njit(cache=True, inline="always")
def energy(z, zv, stroke, fp, ip, mdiag, moff, kband, seg):
    """Mechanical energy [J] in still water: kinetic + bending + gravity + buoyancy + spring.

    ``seg`` must hold the segment heights of the current ``z`` in ``seg[1]`` (as left by
    :func:`forces`). With waves the potential uses the still water level, so it is a
    diagnostic only.
    """
    n = ip[IP_N]
    m = n + 1
    ke = 0.0
    for i in range(m):
        ke += 0.5 * mdiag[i] * zv[i] * zv[i]
    ke += moff * zv[m - 2] * zv[m - 1]
    kz = np.empty(m)
    band_matvec(kband, z, kz)
    ub = 0.0
    for i in range(m):
        ub += 0.5 * z[i] * kz[i]
    h = (fp[FP_LENGTH] - stroke) / n
    we = fp[FP_WET_WEIGHT]
    ut = 0.0
    length = 0.0
    for k in range(1, n + 1):
        ut += we * h * seg[1, k] * (n - k + 0.5)
        length += seg[1, k]
    phi = z[n]
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    rho = fp[FP_RHO]
    g = fp[FP_G]
    wet = fp[FP_DEPTH] - length
    uh = rho * g * (fp[FP_AWP] * wet * wet + fp[FP_IWP] * sphi * sphi) / (2.0 * cphi)
    uh -= rho * g * fp[FP_VP] * (length + fp[FP_ZP] * cphi)
    uh += fp[FP_MASS] * g * (length + fp[FP_ZG] * cphi)
    uh += 0.5 * fp[FP_KPHI] * phi * phi
    return ke + ub + ut + uh


# ============================================================================ time loop
@njit(cache=True, inline="always")
def _actuator(st, fp, dt):
    """First-order lag with rate and stroke limits: the tensioner's stroke for one step."""
    s = st[ST_STROKE]
    tau = fp[FP_ACT_TAU]
    rate_max = fp[FP_ACT_RATE]
    err = st[ST_STROKE_CMD] - s
    rate = err / tau if tau > 0.0 else err / dt
    if rate > rate_max:
        rate = rate_max
    elif rate < -rate_max:
        rate = -rate_max
    s_new = s + rate * dt
    if s_new > fp[FP_ACT_MAX]:
        s_new = fp[FP_ACT_MAX]
    elif s_new < fp[FP_ACT_MIN]:
        s_new = fp[FP_ACT_MIN]
    st[ST_STROKE_RATE] = (s_new - s) / dt
    st[ST_STROKE] = s_new


@njit(cache=True, inline="always")
def record(row, z, zv, st, fp, ip, dg, out_sc, out_shape, sources):
    """Write one output row: the quantities of ``sources`` (:func:`read_state`) and the
    tendon shape."""
    n = ip[IP_N]
    # np.int64(0), not 0: a literal argument would compile a second read_state
    read_state(z, zv, st, dg, fp, n, sources, out_sc[row], np.int64(0))
    out_shape[row, 0] = 0.0
    for i in range(n):
        out_shape[row, i + 1] = z[i]


@njit(cache=True, inline="always")
def _events(dg, t, dt, ev_active, ev_count, ev_times, ev_duration):
    """Track slack / keel-dry / deck-wet episodes: start times, counts and durations."""
    flags = (dg[DG_V_MIN] <= 0.0, dg[DG_KEEL_DRY] > 0.5, dg[DG_DECK_WET] > 0.5)
    for k in range(3):
        if flags[k]:
            ev_duration[k] += dt
            if ev_active[k] == 0:
                ev_active[k] = 1
                c = ev_count[k]
                if c < ev_times.shape[1]:
                    ev_times[k, c] = t
                ev_count[k] = c + 1
        else:
            ev_active[k] = 0


@njit(cache=True, inline="always")
def environment(st, fp, ip, dg, gust_omega, gust_acos, gust_asin, gust_cstep, gust_sstep,
                gust_cs, knots, uc_node, uc_lev, tf_node, wp_node, tf_lev, wp_lev, ucn, ucl):
    """The low-frequency environment at the state's time: the gust ``u'(z_l, t)`` [m/s] at
    every gust level (exact at the ends of gust intervals, cubic Hermite in between, ramped
    in with the waves; into ``gust_cs[6]``) and the current arrays of the step (the model's
    steady ``uc_node``, ``uc_lev``, or the varying current ``tf u_t(t) + wp`` of the eddy
    ramp and the Ornstein-Uhlenbeck knots, written into ``ucn``, ``ucl``); sets the wind and
    current diagnostics. Returns ``(gust levels, uc_node, uc_lev)`` of the step."""
    n_lev = int(fp[FP_GUST_LEVELS])
    gust = gust_cs[6]
    ref_gust = 0.0
    if ip[IP_NGUST] > 0 and n_lev > 0:
        t = st[ST_TIME]
        every = ip[IP_GUST_EVERY]
        dtg = fp[FP_GUST_DT]
        step = int(st[ST_STEP])
        j = step // every
        held = int(st[ST_GUST_J])
        gc, gs = gust_cs[0], gust_cs[1]
        ua, dua, ub, dub = gust_cs[2], gust_cs[3], gust_cs[4], gust_cs[5]
        if j != held:
            if held >= 0 and j == held + 1:  # the next interval: rotate the phasors
                for lev in range(n_lev):
                    ua[lev] = ub[lev]
                    dua[lev] = dub[lev]
                gust_rotate(gc, gs, gust_cstep, gust_sstep)
            else:
                gust_phasors(j * dtg, gust_omega, gc, gs)
                gust_levels_sum(gust_omega, gust_acos, gust_asin, gc, gs, ua, dua)
                gust_phasors((j + 1) * dtg, gust_omega, gc, gs)
            gust_levels_sum(gust_omega, gust_acos, gust_asin, gc, gs, ub, dub)
            st[ST_GUST_J] = j
        ramp = ramp_factor(t, fp[FP_RAMP])[0]
        tau = (step - j * every) / every
        for lev in range(n_lev):
            gust[lev] = ramp * hermite1(ua[lev], dua[lev], ub[lev], dub[lev], tau, dtg)
        ref_gust = gust[int(fp[FP_GUST_REF_LEVEL])]
    dg[DG_WIND_SPEED] = fp[FP_WIND_MEAN_REF] + ref_gust
    if ip[IP_CUR_VARIES] == 0:
        dg[DG_CURRENT_SURFACE] = fp[FP_CURRENT_SURFACE]
        dg[DG_CURRENT_HULL] = fp[FP_CURRENT_HULL]
        return gust, uc_node, uc_lev
    u = surface_current(st[ST_TIME], fp[FP_CUR_FROM], fp[FP_CUR_TO], fp[FP_CUR_START],
                        fp[FP_CUR_DUR], knots, fp[FP_CUR_DT])
    for i in range(ucn.shape[0]):
        ucn[i] = tf_node[i] * u + wp_node[i]
    for i in range(ucl.shape[0]):
        ucl[i] = tf_lev[i] * u + wp_lev[i]
    dg[DG_CURRENT_SURFACE] = u + fp[FP_CUR_WIND]
    dg[DG_CURRENT_HULL] = fp[FP_CUR_TF_MID] * u + fp[FP_CUR_WP_MID]
    return gust, ucn, ucl


#: ``n_steps`` of :func:`integrate` that evaluates the current state instead of stepping
#: (:meth:`~tlp_env.model.model.SimState.refresh`).
REFRESH = -1


@njit(cache=True)
def integrate(z, zv, acc, st, kin_a, kin_b, kin_now, ev_active, ev_count, ev_times,
              ev_duration, extremes, dg, seg, force, uc_node_now, uc_lev_now, gust_cs, fp, ip,
              omega, tab, nact, groups, uc_node, uc_lev, mask, mdiag, moff, kband, chol, gust,
              knots, tfwp_node, tfwp_lev, n_steps, out_every, out_sc, out_shape, sources, row0,
              with_energy):
    """Advance the state by ``n_steps`` steps of ``fp[FP_DT]`` and record every
    ``out_every`` steps into ``out_sc``, ``out_shape`` (the quantities ``sources``; rows
    from ``row0``; ``out_every <= 0`` records nothing).

    The arguments are the fields of :class:`~tlp_env.physics.arrays.StateArrays`,
    :class:`~tlp_env.physics.arrays.ModelArrays` and
    :class:`~tlp_env.physics.arrays.Output` in their order (``tests/test_quantities.py``
    checks it; few and packed: numba types each on every call).

    ``acc`` must hold the accelerations of the current state. ``n_steps == REFRESH``
    computes them instead (kinematics, loads, forces and accelerations at the state's own
    rates, and the energy into ``dg[DG_ENERGY]``) without stepping: Python calls this one
    compiled function, whose callees are inlined into it (but :func:`forces`, which the
    statics call too, and the ``fastmath`` :func:`kinematics_exact`).

    ``extremes`` = (min vertical tension [N], its time [s], max axial top tension [N]; slots
    ``EX_*`` of :mod:`.layout`);
    ``dg`` receives the diagnostics (``DG_*``) of the last step and ``seg[1]`` its segment
    heights [m].

    Returns
    -------
    (status, rows_written, steps_done)
    """
    # the packed arrays taken apart (views: the groups' row ranges, the rows)
    g0, g1, g2, g3, g4 = groups[0], groups[1], groups[2], groups[3], groups[4]
    tabs = (tab[g0:g1], tab[g1:g2], tab[g2:g3], tab[g3:g4])
    nacts = (nact[g0:g1], nact[g1:g2], nact[g2:g3], nact[g3:g4])
    kas = (kin_a[g0:g1], kin_a[g1:g2], kin_a[g2:g3], kin_a[g3:g4])
    kbs = (kin_b[g0:g1], kin_b[g1:g2], kin_b[g2:g3], kin_b[g3:g4])
    nows = (kin_now[g0:g1], kin_now[g1:g2], kin_now[g2:g3], kin_now[g3:g4])
    n_lev = (gust.shape[0] - 3) // 2  # rows: omega, a cos(phi), a sin(phi) per level, steps
    g_omega, g_acos, g_asin = gust[0], gust[1:1 + n_lev], gust[1 + n_lev:1 + 2 * n_lev]
    g_cstep, g_sstep = gust[1 + 2 * n_lev], gust[2 + 2 * n_lev]
    tf_node, wp_node, tf_lev, wp_lev = tfwp_node[0], tfwp_node[1], tfwp_lev[0], tfwp_lev[1]
    f, ucn, ucl = force, uc_node_now, uc_lev_now
    n = ip[IP_N]
    m = n + 1
    dt = fp[FP_DT]
    half = 0.5 * dt
    qdt = 0.25 * dt * dt
    w = np.empty(m)
    rhs = np.empty(m)
    zv_old = np.empty(m)
    row = row0
    status = STATUS_OK
    refresh = n_steps == REFRESH
    for it in range(1 if refresh else n_steps):
        if refresh:  # evaluate at the state's own rates
            for i in range(m):
                w[i] = zv[i]
        else:
            # half kick (explicit forces)
            for i in range(m):
                zv[i] += half * acc[i]
            # free flight with bending, Crank-Nicolson:
            # (M + dt^2/4 K) v' = M v - K (dt^2/4 v + dt z)
            for i in range(m):
                w[i] = qdt * zv[i] + dt * z[i]
                zv_old[i] = zv[i]
            band_matvec(kband, w, rhs)
            for i in range(m):
                rhs[i] = mdiag[i] * zv[i] - rhs[i]
            rhs[m - 2] += moff * zv[m - 1]
            rhs[m - 1] += moff * zv[m - 2]
            band_cholesky_solve(chol, rhs)
            for i in range(m):
                zv[i] = rhs[i]
                z[i] += half * (zv_old[i] + zv[i])
            st[ST_STEP] += 1.0
            st[ST_TIME] = st[ST_STEP] * dt
            _actuator(st, fp, dt)
            # explicit forces at the new positions, drag with the predicted velocity
            for i in range(m):
                w[i] = zv[i] + half * acc[i]
        rec = out_every > 0 and (int(st[ST_STEP]) % out_every == 0)
        # kinematics, loads, forces and accelerations at z with the rates w
        kinematics_at(st[ST_TIME], int(st[ST_STEP]), fp, ip, st, omega, tabs, nacts, kas, kbs,
                      nows, z[n - 1], w[n - 1])
        gust, uc_n, uc_l = environment(st, fp, ip, dg, g_omega, g_acos, g_asin, g_cstep,
                                       g_sstep, gust_cs, knots, uc_node, uc_lev, tf_node,
                                       wp_node, tf_lev, wp_lev, ucn, ucl)
        ramp = ramp_factor(st[ST_TIME], fp[FP_RAMP])[0]
        status = forces(z, w, st[ST_STROKE], fp, ip, nows[0], nows[1], nows[2], nows[3], uc_n,
                        uc_l, mask, gust, fp[FP_DRIFT_TAIL] * ramp * ramp, f, dg, seg)
        mass_solve(mdiag, moff, f, acc)
        if not refresh:
            for i in range(m):
                zv[i] += half * acc[i]
        if refresh or (with_energy and rec):  # one call site: inlined once
            dg[DG_ENERGY] = energy(z, zv, st[ST_STROKE], fp, ip, mdiag, moff, kband, seg)
        if refresh:
            return status, 0, 0
        _events(dg, st[ST_TIME], dt, ev_active, ev_count, ev_times, ev_duration)
        if dg[DG_V_MIN] < extremes[EX_V_MIN]:
            extremes[EX_V_MIN] = dg[DG_V_MIN]
            extremes[EX_V_MIN_TIME] = st[ST_TIME]
        if dg[DG_T_TOP] > extremes[EX_T_TOP_MAX]:
            extremes[EX_T_TOP_MAX] = dg[DG_T_TOP]
        finite = True
        for i in range(m):
            if not (math.isfinite(z[i]) and math.isfinite(zv[i])):
                finite = False
                break
        if not finite:
            return STATUS_NONFINITE, row - row0, it + 1
        if status != STATUS_OK:
            return status, row - row0, it + 1
        if rec and row < out_sc.shape[0]:
            record(row, z, zv, st, fp, ip, dg, out_sc, out_shape, sources)
            row += 1
    return STATUS_OK, row - row0, n_steps
