"""Compiled linear-wave kinematics of the time step (numba, ``cache=True``).

Exact evaluation at the ends of kinematics intervals from precomputed per-point coefficient
tables (:func:`kinematics_exact`), cubic Hermite interpolation in between
(:func:`hermite`), the half-cosine wave ramp (:func:`ramp_factor`, the one definition of
the ramp used by the physics, the renderer and the recorder). The table groups are the
tendon nodes, the hull levels, the surface point at the hull and the two wave-drift sums
(:mod:`tlp_env.physics.build`).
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
)

__all__ = ["hermite", "kinematics_at", "kinematics_exact", "ramp_factor"]


@njit(cache=True, fastmath=True)
def kinematics_exact(t, omega, table, n_active, out, shift=0.0):
    """Exact linear-wave kinematics at time ``t`` [s] for every point of a table.

    ``table[p, :, n] = (TcC, TcS, TsC, TsS)`` are the precomputed coefficients of component
    ``n`` at point ``p``; ``out[p, :] = (u, du/dt, d2u/dt2, w, dw/dt, d2w/dt2)`` (for the
    surface point: the elevation and its Froude-Krylov counterpart in place of u and w).
    ``omega`` holds the angular frequencies [rad/s] of the ``table.shape[2]`` components,
    then their wave numbers [rad/m]. ``shift`` [m] moves every point of the table by that
    distance along ``+y`` (``omega t`` replaced by ``omega t - k shift``; time derivatives at
    the moved point); ``0`` is the tabulated position, bit for bit.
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
        out[p, 0] = u
        out[p, 1] = du
        out[p, 2] = ddu
        out[p, 3] = w
        out[p, 4] = dw
        out[p, 5] = ddw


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
def hermite(ka, kb, tau, dtk, r, rdot, out):
    """Cubic Hermite interpolation of kinematics between interval ends, then the ramp.

    Each of ``u, du/dt, w, dw/dt`` is interpolated from its exact value and exact time
    derivative at both ends (fourth-order accurate: relative amplitude error below
    ``(omega dt_k)^4 / 384``).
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
    and surge velocity ``v_hull`` [m/s] given, the hull levels and the surface point are evaluated,
    for the whole interval, at the hull surge extrapolated linearly to the interval's middle
    (``y_hull + v_hull (t_mid - t)``, relative to the tabulated ``fp[FP_Y_HULL_REF]``): both
    ends at that one position, so that the Hermite interpolation between them is that of a
    fixed point (ends at two positions with the local time derivatives as slopes give a
    biased mean force). The kinematics step by ``k v dt_k`` of the phase at the interval
    ends. Otherwise (and for the tendon) at the tabulated static positions.
    """
    if ip[IP_NCOMP] == 0:
        return
    kin_every = ip[IP_KIN_EVERY]
    dtk = fp[FP_KIN_DT]
    j = step // kin_every
    sub = step - j * kin_every
    held = int(st[ST_KIN_INTERVAL])
    if j != held:
        moving = ip[IP_KIN_AT] == 1 and not math.isnan(y_hull)
        dy = y_hull - fp[FP_Y_HULL_REF] if moving else 0.0
        for g in range(len(tabs)):
            shift = 0.0
            if moving and 0 < g < 3:  # the hull levels and the surface point
                shift = dy + v_hull * ((j + 0.5) * dtk - t)
            if held >= 0 and j == held + 1 and shift == 0.0:
                _copy_rows(kbs[g], kas[g])
            else:
                kinematics_exact(j * dtk, omega, tabs[g], nacts[g], kas[g], shift)
            kinematics_exact((j + 1) * dtk, omega, tabs[g], nacts[g], kbs[g], shift)
        st[ST_KIN_INTERVAL] = j
    r, rdot = ramp_factor(t, fp[FP_RAMP])
    tau = sub / kin_every
    for g in range(len(tabs)):
        hermite(kas[g], kbs[g], tau, dtk, r, rdot, nows[g])
