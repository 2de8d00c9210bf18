"""Compiled generalised forces of the coupled tendon-hull model (numba, ``cache=True``):
tension (eq 71, exact geometry), hydrostatics and pitch restoring of the hull, Morison
loads on the tendon (eq 115, relative velocity) and on the hull over its instantaneous
wetted length (eqs 104, 116-122), wind on the column and the topsides, and the
second-order wave drift force (Newman's approximation).

Generalised coordinates ``z`` (length ``N + 1``): ``z[i - 1]`` is the lateral displacement
``y_i`` [m] of tendon node ``i`` (``i = 1..N``; node 0 is the anchor, node ``N`` the keel pin,
so ``z[N - 1]`` is the hull surge) and ``z[N]`` is the hull pitch ``phi`` [rad].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import (
    DG_DECK_WET,
    DG_DRIFT_FORCE,
    DG_ETA,
    DG_ETA_BUOY,
    DG_F_HULL,
    DG_KEEL_DRY,
    DG_L,
    DG_M_HULL,
    DG_P_TOP,
    DG_T_BOTTOM,
    DG_T_TOP,
    DG_U_HULL,
    DG_V_MIN,
    DG_WIND_FORCE,
    FP_AO,
    FP_AWP,
    FP_CD_HULL,
    FP_CD_TENDON,
    FP_CD_WIND,
    FP_CM_HULL,
    FP_CM_TENDON,
    FP_DEPTH,
    FP_DH,
    FP_DLEV,
    FP_DO,
    FP_FK,
    FP_G,
    FP_GUST_LEVELS,
    FP_GUST_LN_RATIO,
    FP_GUST_Z0,
    FP_IWP,
    FP_KPHI,
    FP_LENGTH,
    FP_LEV0,
    FP_LH,
    FP_MASS,
    FP_PONTOON_MORISON,
    FP_RHO,
    FP_RHO_AIR,
    FP_TOP_COEF,
    FP_TOP_ZETA,
    FP_VP,
    FP_WET_WEIGHT,
    FP_WP_KIND,
    FP_WP_SHAPE,
    FP_WP_UREF,
    FP_WP_ZFLOOR,
    FP_WP_ZREF,
    FP_ZG,
    FP_ZP,
    IP_N,
    IP_NLEV,
    STATUS_GEOMETRY,
    STATUS_OK,
)
from .loads import gust_at, wind_mean

__all__ = ["forces"]

# Gauss-Legendre nodes and weights on [0, 1] (6 points) for the wind integral above water.
_GL_X = np.array(
    [0.033765242898424, 0.169395306766868, 0.380690406958402,
     0.619309593041598, 0.830604693233132, 0.966234757101576]
)
_GL_W = np.array(
    [0.085662246189585, 0.180380786524069, 0.233956967286346,
     0.233956967286346, 0.180380786524069, 0.085662246189585]
)


# ============================================================================ forces
@njit(cache=True, inline="always")
def _hull_integrand(zs, stretch, length, cphi, sphi, vpin, phidot, fp, kin, ucl, jlo, jhi, wlo):
    """Normal Morison force per unit axial length at stretched height ``zs`` of the column.

    Kinematics and current are interpolated between hull levels ``jlo`` and ``jhi`` with
    weight ``wlo`` on ``jlo``. Returns ``(f_n, zeta)``: the force normal to the hull axis
    [N/m] and the axial distance of the point from the pin [m].
    """
    whi = 1.0 - wlo
    u = wlo * kin[jlo, 0] + whi * kin[jhi, 0]
    du = wlo * kin[jlo, 1] + whi * kin[jhi, 1]
    w = wlo * kin[jlo, 2] + whi * kin[jhi, 2]
    dw = wlo * kin[jlo, 3] + whi * kin[jhi, 3]
    uc = wlo * ucl[jlo] + whi * ucl[jhi]
    x = zs * stretch
    zeta = (x - length) / cphi
    vy = vpin + zeta * phidot * cphi
    vn = -w * sphi + (u + uc - vy) * cphi
    rho = fp[FP_RHO]
    dh = fp[FP_DH]
    fn = 0.5 * rho * fp[FP_CD_HULL] * dh * abs(vn) * vn
    fn += fp[FP_CM_HULL] * rho * fp[FP_AWP] * (du * cphi - dw * sphi)
    return fn, zeta


@njit(cache=True, inline="always")
def _level_bracket(zs, fp, nlev):
    """Levels bracketing stretched height ``zs`` and the weight on the lower one."""
    lev0 = fp[FP_LEV0]
    dlev = fp[FP_DLEV]
    pos = (zs - lev0) / dlev
    if pos <= 0.0:
        return 0, 0, 1.0
    if pos >= nlev - 1:
        return nlev - 1, nlev - 1, 1.0
    jlo = int(pos)
    return jlo, jlo + 1, 1.0 - (pos - jlo)


@njit(cache=True)
def forces(z, zv, stroke, fp, ip, kin_t, kin_h, kin_s, kin_d, uc_node, uc_lev, mask, gust,
           drift_tail, out_f, dg, seg):
    """Generalised forces on the tendon nodes and the hull, bending excluded.

    Parameters
    ----------
    z, zv : ndarray (N + 1,)
        Generalised coordinates [m, rad] and their rates [m/s, rad/s].
    stroke : float
        Tensioner stroke [m]: the effective tendon length is ``l - stroke``.
    kin_t, kin_h, kin_s, kin_d : ndarray
        Current (ramped) kinematics at tendon nodes, hull levels and the surface point, and
        the two wave-drift sums (rows of ``(Re, ., Im, .)``; no rows: no drift force).
    uc_node, uc_lev : ndarray
        Current velocity [m/s] at tendon nodes and hull levels.
    gust : ndarray
        Gusts ``u'(z_l, t)`` [m/s] at the gust levels (ramped; the first
        ``fp[FP_GUST_LEVELS]`` are used, none for steady wind).
    mask : ndarray (N + 1,)
        1.0 where the tendon node carries fluid loads.
    drift_tail : float
        Mean drift force [N] of the waves above the components' cut-off (ramped; added to
        Newman's force when the drift sums are present).
    out_f : ndarray (N + 1,)
        Output: generalised forces [N, N m].
    dg : ndarray
        Output: diagnostics (``DG_*`` slots).
    seg : ndarray (2, N + 1)
        Work array: segment ``dy`` and ``dx`` [m].

    Returns
    -------
    int
        ``STATUS_OK`` or ``STATUS_GEOMETRY`` if a segment turned horizontal.
    """
    n = ip[IP_N]
    nlev = ip[IP_NLEV]
    h = (fp[FP_LENGTH] - stroke) / n
    h2 = h * h
    rho = fp[FP_RHO]
    g = fp[FP_G]
    depth = fp[FP_DEPTH]
    status = STATUS_OK

    # ---- geometry: projected length L = sum of segment heights (exact set-down)
    length = 0.0
    yprev = 0.0
    for k in range(1, n + 1):
        yk = z[k - 1]
        dy = yk - yprev
        dx2 = h2 - dy * dy
        if dx2 < 1e-8 * h2:
            dx2 = 1e-8 * h2
            status = STATUS_GEOMETRY
        dx = math.sqrt(dx2)
        seg[0, k] = dy / dx  # slope dy/dx, turned into H_k below
        seg[1, k] = dx
        length += dx
        yprev = yk

    # ---- hull: hydrostatics with the instantaneous (or Froude-Krylov) elevation
    phi = z[n]
    phidot = zv[n]
    vpin = zv[n - 1]
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    tphi = sphi / cphi
    eta = kin_s[0, 0]
    eta_b = kin_s[0, 2] if fp[FP_FK] > 0.5 else eta
    lh = fp[FP_LH]
    wet_actual = depth + eta - length
    dg[DG_KEEL_DRY] = 1.0 if wet_actual <= 0.0 else 0.0
    dg[DG_DECK_WET] = 1.0 if wet_actual >= lh * cphi else 0.0
    wet = depth + eta_b - length
    if wet < 0.0:
        wet = 0.0
    if wet > lh * cphi:
        wet = lh * cphi
    awp = fp[FP_AWP]
    iwp = fp[FP_IWP]
    vp = fp[FP_VP]
    zp = fp[FP_ZP]
    mass = fp[FP_MASS]
    zg = fp[FP_ZG]
    p_top = rho * g * (awp * wet / cphi + vp) - mass * g
    q_phi = -fp[FP_KPHI] * phi
    q_phi -= rho * g * (awp * wet * wet * sphi / (2.0 * cphi * cphi)
                        + iwp * sphi * (1.0 + 0.5 * tphi * tphi))
    q_phi += (mass * g * zg - rho * g * vp * zp) * sphi

    # ---- hull: Morison over the wetted column (Wheeler-stretched levels)
    f_hull = 0.0
    m_hull = 0.0
    fv_hull = 0.0
    if wet_actual > 0.0:
        stretch = (depth + eta) / depth
        top = lh * cphi + length
        zs_top = depth
        if top < depth + eta:
            zs_top = top / stretch
        zs0 = length / stretch
        jlo, jhi, wlo = _level_bracket(zs0, fp, nlev)
        fa, za = _hull_integrand(zs0, stretch, length, cphi, sphi, vpin, phidot, fp,
                                 kin_h, uc_lev, jlo, jhi, wlo)
        zsa = zs0
        lev0 = fp[FP_LEV0]
        dlev = fp[FP_DLEV]
        j = math.floor((zs0 - lev0) / dlev) + 1  # first level strictly above the keel
        if j < 0:
            j = 0
        sum_f = 0.0
        sum_m = 0.0
        while True:
            zsb = lev0 + j * dlev
            done = False
            if j >= nlev or zsb >= zs_top:
                zsb = zs_top
                done = True
            if zsb > zsa:
                jl, jh, wl = _level_bracket(zsb, fp, nlev)
                fb, zb = _hull_integrand(zsb, stretch, length, cphi, sphi, vpin, phidot, fp,
                                         kin_h, uc_lev, jl, jh, wl)
                dzs = zsb - zsa
                sum_f += 0.5 * (fa + fb) * dzs
                sum_m += 0.5 * (fa * za + fb * zb) * dzs
                fa = fb
                za = zb
                zsa = zsb
            if done:
                break
            j += 1
        # per unit physical height: dx = stretch dzs; axial d(zeta) = dx / cos(phi)
        f_hull = sum_f * stretch
        fv_hull = -f_hull * tphi
        m_hull = sum_m * stretch / cphi
        if fp[FP_PONTOON_MORISON] > 0.5 and vp > 0.0:
            zsp = (length + zp * cphi) / stretch
            jl, jh, wl = _level_bracket(zsp, fp, nlev)
            du = wl * kin_h[jl, 1] + (1.0 - wl) * kin_h[jh, 1]
            dw = wl * kin_h[jl, 3] + (1.0 - wl) * kin_h[jh, 3]
            fy = fp[FP_CM_HULL] * rho * vp * du
            # vertical wave inertia of the pontoon only with the Froude-Krylov option: the
            # paper's quasi-static model lets buoyancy alone carry the vertical wave force
            fx = fp[FP_CM_HULL] * rho * vp * dw if fp[FP_FK] > 0.5 else 0.0
            f_hull += fy
            fv_hull += fx
            m_hull += zp * (cphi * fy - sphi * fx)
    # mid-draft velocity for the diagnostics (current meter reading)
    jmid, jmid2, wmid = _level_bracket(0.5 * (length + depth), fp, nlev)
    dg[DG_U_HULL] = (wmid * (kin_h[jmid, 0] + uc_lev[jmid])
                     + (1.0 - wmid) * (kin_h[jmid2, 0] + uc_lev[jmid2]))

    # ---- wind on the column above the water line and on the topsides:
    # U(z, t) = U_mean(z) + u'(z, t), the gust interpolated between the gust levels
    # (tlp_env.sea.gusts), relative to the hull
    u_ref = fp[FP_WP_UREF]
    n_lev = int(fp[FP_GUST_LEVELS])
    f_wind = 0.0
    if u_ref != 0.0 or n_lev > 0:
        kind = int(fp[FP_WP_KIND])
        z_ref = fp[FP_WP_ZREF]
        shape = fp[FP_WP_SHAPE]
        z_floor = fp[FP_WP_ZFLOOR]
        z0, ln_ratio = fp[FP_GUST_Z0], fp[FP_GUST_LN_RATIO]
        x_s = depth + eta
        x_top = length + lh * cphi
        if x_top > x_s:
            span = x_top - x_s
            coef = 0.5 * fp[FP_RHO_AIR] * fp[FP_CD_WIND] * fp[FP_DH]
            for q in range(_GL_X.shape[0]):
                x = x_s + _GL_X[q] * span
                za_ = x - depth
                uw = wind_mean(za_, kind, u_ref, z_ref, shape, z_floor)
                if n_lev > 0:
                    uw += gust_at(za_, z_floor, z0, ln_ratio, n_lev, gust)
                zeta = (x - length) / cphi
                vn = (uw - vpin - zeta * phidot * cphi) * cphi
                f = coef * abs(vn) * vn * _GL_W[q] * span
                f_hull += f
                fv_hull -= f * tphi
                m_hull += zeta * f / cphi
                f_wind += f
        coef_t = fp[FP_TOP_COEF]
        if coef_t > 0.0:
            zeta = fp[FP_TOP_ZETA]
            za_ = length + zeta * cphi - depth
            uw = wind_mean(za_, kind, u_ref, z_ref, shape, z_floor)
            if n_lev > 0:
                uw += gust_at(za_, z_floor, z0, ln_ratio, n_lev, gust)
            vn = (uw - vpin - zeta * phidot * cphi) * cphi
            f = coef_t * abs(vn) * vn
            f_hull += f
            fv_hull -= f * tphi
            m_hull += zeta * f / cphi
            f_wind += f
    dg[DG_WIND_FORCE] = f_wind

    # ---- second-order wave drift (Newman): Re(S_D conj(S)) of the ramped sums plus the
    # spectral tail's mean (tlp_env.sea.drift.spectral_tail_drift_force), at the mean water line
    f_drift = 0.0
    if kin_d.shape[0] == 2:
        f_drift = kin_d[1, 0] * kin_d[0, 0] + kin_d[1, 2] * kin_d[0, 2] + drift_tail
        f_hull += f_drift
        zeta = (depth - length) / cphi
        fv_hull -= f_drift * tphi
        m_hull += zeta * f_drift / cphi
    dg[DG_DRIFT_FORCE] = f_drift
    p_top += fv_hull

    # ---- tendon: tension (eq 71, exact geometry) and its horizontal components
    we = fp[FP_WET_WEIGHT]
    v_min = 1e300
    for k in range(1, n + 1):
        vk = p_top - we * h * (n - k + 0.5)
        if vk < v_min:
            v_min = vk
        seg[0, k] = vk * seg[0, k]  # H_k = V_k dy/dx
    v_bottom = p_top - we * h * n
    if v_bottom < v_min:
        v_min = v_bottom
    for i in range(1, n):
        out_f[i - 1] = seg[0, i + 1] - seg[0, i]
    out_f[n - 1] = -seg[0, n] + f_hull
    out_f[n] = q_phi + m_hull

    # ---- Morison on the tendon (eq 115 in vector form, relative velocity)
    cd_t = 0.5 * rho * fp[FP_CD_TENDON] * fp[FP_DO]
    cm_t = fp[FP_CM_TENDON] * rho * fp[FP_AO]
    inv2h = 0.5 / h
    for i in range(1, n + 1):
        # unit tangent at the node: mean of the adjacent segments (exact to second order)
        y_i = z[i - 1]
        y_m = z[i - 2] if i >= 2 else 0.0
        if i < n:
            sy = (z[i] - y_m) * inv2h
            cy = (seg[1, i] + seg[1, i + 1]) * inv2h
            dl = h
        else:
            sy = (y_i - y_m) / h
            cy = seg[1, i] / h
            dl = 0.5 * h
        if mask[i] == 0.0:
            # no environmental load here: the node still moves through (still) water,
            # so its drag on its own velocity (the tendon's only damping) remains
            vn = -zv[i - 1] * cy
            fn = cd_t * abs(vn) * vn
        else:
            u = kin_t[i, 0]
            du = kin_t[i, 1]
            w = kin_t[i, 2]
            dw = kin_t[i, 3]
            vn = -w * sy + (u + uc_node[i] - zv[i - 1]) * cy
            fn = cd_t * abs(vn) * vn + cm_t * (du * cy - dw * sy)
        out_f[i - 1] += fn * cy * dl

    dg[DG_L] = length
    dg[DG_P_TOP] = p_top
    dg[DG_T_TOP] = p_top * h / seg[1, n]
    dg[DG_T_BOTTOM] = v_bottom * h / seg[1, 1]
    dg[DG_V_MIN] = v_min
    dg[DG_ETA] = eta
    dg[DG_ETA_BUOY] = eta_b
    dg[DG_F_HULL] = f_hull
    dg[DG_M_HULL] = m_hull
    return status
