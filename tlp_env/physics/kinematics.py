"""Compiled linear-wave kinematics of the time step (numba, ``cache=True``).

Exact evaluation at the ends of kinematics intervals from precomputed per-point coefficient
tables (:func:`kinematics_exact`), cubic Hermite interpolation in between
(:func:`hermite`), the half-cosine wave ramp (:func:`ramp_factor`, the one definition of
the ramp used by the physics, the renderer and the recorder). The table groups are the
tendon nodes, the hull levels, the surface point at the hull and the two wave-drift sums
(:mod:`tlp_env.model.build`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import (
    FP_KIN_DT,
    FP_RAMP,
    FP_Y_HULL_REF,
    IP_KIN_AT,
    IP_KIN_EVERY,
    IP_NCOMP,
    ST_KIN_INTERVAL,
    ST_KIN_Y1,
    ST_KIN_Y2,
)

__all__ = ["hermite", "kinematics_at", "kinematics_exact", "ramp_factor"]


@njit(cache=True, fastmath=True)
def kinematics_exact(t, omega, table, n_active, out, shift=0.0, col=0):
    """Exact linear-wave kinematics at time ``t`` [s] for every point of a table.

    ``table[p, :, n] = (TcC, TcS, TsC, TsS)`` are the precomputed coefficients of component
    ``n`` at point ``p``; ``out[p, :] = (u, du/dt, d2u/dt2, w, dw/dt, d2w/dt2)`` (for the
    surface point: the elevation and its Froude-Krylov counterpart in place of u and w).
    ``omega`` holds the angular frequencies [rad/s] of the ``table.shape[2]`` components,
    then their wave numbers [rad/m]. ``shift`` [m] moves every point of the table by that
    distance along ``+y`` (``omega t`` replaced by ``omega t - k shift``; time derivatives at
    the moved point); ``0`` is the tabulated position, bit for bit. The six values go to
    columns ``col .. col + 5`` of ``out``.
    ``fastmath`` lets the sums vectorise; the result is still bit-for-bit repeatable for a
    given build.
    """
    ncomp = table.shape[2]
    if table.shape[0] == 0:  # an empty group (e.g. no wave drift)
        return
    cw = np.empty(ncomp)
    sw = np.empty(ncomp)
    ocw = np.empty(ncomp)
    osw = np.empty(ncomp)
    o2cw = np.empty(ncomp)
    o2sw = np.empty(ncomp)
    for n in range(ncomp):
        arg = omega[n] * t
        if shift != 0.0:
            arg -= omega[ncomp + n] * shift
        cw[n] = math.cos(arg)
        sw[n] = math.sin(arg)
        ocw[n] = omega[n] * cw[n]
        osw[n] = omega[n] * sw[n]
        o2cw[n] = omega[n] * ocw[n]
        o2sw[n] = omega[n] * osw[n]
    for p in range(table.shape[0]):
        u = 0.0
        du = 0.0
        ddu = 0.0
        w = 0.0
        dw = 0.0
        ddw = 0.0
        ta = table[p, 0]
        tb = table[p, 1]
        tc = table[p, 2]
        td = table[p, 3]
        for n in range(n_active[p]):
            u += ta[n] * cw[n] + tb[n] * sw[n]
            du += tb[n] * ocw[n] - ta[n] * osw[n]
            ddu -= ta[n] * o2cw[n] + tb[n] * o2sw[n]
            w += td[n] * cw[n] - tc[n] * sw[n]
            dw -= tc[n] * ocw[n] + td[n] * osw[n]
            ddw -= td[n] * o2cw[n] - tc[n] * o2sw[n]
        out[p, col] = u
        out[p, col + 1] = du
        out[p, col + 2] = ddu
        out[p, col + 3] = w
        out[p, col + 4] = dw
        out[p, col + 5] = ddw


@njit(cache=True, inline="always")
def ramp_factor(t, ramp):
    """Half-cosine wave ramp ``r(t)`` and its rate ``dr/dt`` [1/s]."""
    if ramp <= 0.0 or t >= ramp:
        return 1.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0
    x = math.pi * t / ramp
    return 0.5 * (1.0 - math.cos(x)), 0.5 * math.pi / ramp * math.sin(x)


@njit(cache=True, inline="always")
def hermite(ka, kb, tau, dtk, r, rdot, out, lam=0.0):
    """Cubic Hermite interpolation of kinematics between interval ends, then the ramp.

    Each of ``u, du/dt, w, dw/dt`` is interpolated from its exact value and exact time
    derivative at both ends (fourth-order accurate: relative amplitude error below
    ``(omega dt_k)^4 / 384``). With ``lam != 0`` the kinematics of a second position
    (columns 6-11 of ``ka``, ``kb``) are interpolated too and the result is
    ``(1 - lam)`` times the first plus ``lam`` times the second (linear interpolation in
    space between the two fixed points).
    """
    t2 = tau * tau
    t3 = t2 * tau
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = (t3 - 2.0 * t2 + tau) * dtk
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = (t3 - t2) * dtk
    for p in range(ka.shape[0]):
        for q in (0, 3):
            val = h00 * ka[p, q] + h10 * ka[p, q + 1] + h01 * kb[p, q] + h11 * kb[p, q + 1]
            der = (h00 * ka[p, q + 1] + h10 * ka[p, q + 2] + h01 * kb[p, q + 1]
                   + h11 * kb[p, q + 2])
            if lam != 0.0:
                c = q + 6
                val2 = (h00 * ka[p, c] + h10 * ka[p, c + 1] + h01 * kb[p, c]
                        + h11 * kb[p, c + 1])
                der2 = (h00 * ka[p, c + 1] + h10 * ka[p, c + 2] + h01 * kb[p, c + 1]
                        + h11 * kb[p, c + 2])
                val += lam * (val2 - val)
                der += lam * (der2 - der)
            o = 0 if q == 0 else 2
            out[p, o] = r * val
            out[p, o + 1] = r * der + rdot * val


@njit(cache=True, inline="always")
def _copy_rows(src, dst):
    """``dst[:, :] = src`` for arrays of one shape (an explicit loop: slice assignment
    compiles numba's broadcasting checks and their error formatting, seconds of compile)."""
    for p in range(src.shape[0]):
        for q in range(src.shape[1]):
            dst[p, q] = src[p, q]


@njit(cache=True, inline="always")
def kinematics_at(t, step, fp, ip, st, omega, tabs, nacts, kas, kbs, nows, y_hull, v_hull):
    """Fill the current kinematics ``nows`` (tendon, hull levels, surface point, wave-drift
    sums) at step ``step``.

    The exact kinematics are evaluated at the ends of intervals of ``ip[IP_KIN_EVERY]``
    steps and held in ``kas`` / ``kbs``; ``st[ST_KIN_INTERVAL]`` tracks which interval the
    buffers hold. With ``ip[IP_KIN_AT] == 1`` and the hull surge ``y_hull`` [m] (NaN: none)
    and surge velocity ``v_hull`` [m/s] given, the hull levels and the surface point are
    evaluated at the hull's own surge at every step: the exact kinematics of each interval
    are computed at two fixed positions, the hull's surge ``y_1`` when the interval begins
    and ``y_2 = y_1 + v_hull dt_k`` (a bracket of the motion to come, relative to the
    tabulated ``fp[FP_Y_HULL_REF]``), interpolated in time at each (the Hermite
    interpolation of a fixed point) and then linearly in space at the step's ``y_hull``
    (error below ``(k |y_2 - y_1|)^2 / 8`` of the amplitude, in phase: no phase lag, so no
    bias of the mean). Holding one extrapolated position over the interval biased the mean
    force by ``O(dt_k^2)``, and evaluating it half a step ahead of the steps that used it by
    ``O(dt)`` (docs/model.md). Otherwise (and for the tendon) at the tabulated static
    positions.
    """
    if ip[IP_NCOMP] == 0:
        return
    kin_every = ip[IP_KIN_EVERY]
    dtk = fp[FP_KIN_DT]
    j = step // kin_every
    sub = step - j * kin_every
    held = int(st[ST_KIN_INTERVAL])
    moving = ip[IP_KIN_AT] == 1 and not math.isnan(y_hull)
    if j != held:
        if moving:
            y1 = y_hull - fp[FP_Y_HULL_REF]
            span = v_hull * dtk
            if abs(span) < 1e-3:  # at rest: any small bracket (the weight is then ~0)
                span = 1e-3
            st[ST_KIN_Y1] = y1
            st[ST_KIN_Y2] = y1 + span
        for g in range(len(tabs)):
            if moving and 0 < g < 3:  # the hull levels and the surface point
                for c, y in ((0, st[ST_KIN_Y1]), (6, st[ST_KIN_Y2])):
                    kinematics_exact(j * dtk, omega, tabs[g], nacts[g], kas[g], y, c)
                    kinematics_exact((j + 1) * dtk, omega, tabs[g], nacts[g], kbs[g], y, c)
                continue
            if held >= 0 and j == held + 1:
                _copy_rows(kbs[g], kas[g])
            else:
                kinematics_exact(j * dtk, omega, tabs[g], nacts[g], kas[g])
            kinematics_exact((j + 1) * dtk, omega, tabs[g], nacts[g], kbs[g])
        st[ST_KIN_INTERVAL] = j
    r, rdot = ramp_factor(t, fp[FP_RAMP])
    tau = sub / kin_every
    lam = 0.0
    if moving:
        y1 = st[ST_KIN_Y1]
        lam = (y_hull - fp[FP_Y_HULL_REF] - y1) / (st[ST_KIN_Y2] - y1)
    for g in range(len(tabs)):
        if 0 < g < 3:
            hermite(kas[g], kbs[g], tau, dtk, r, rdot, nows[g], lam)
        else:
            hermite(kas[g], kbs[g], tau, dtk, r, rdot, nows[g])
