"""Compiled low-frequency environmental loads: gusty wind, slowly varying current, wave drift.

The closed forms of :mod:`tlp_env.sea.gusts` (mean wind profile, gusts at levels),
:mod:`tlp_env.sea.current_variation` (Ornstein-Uhlenbeck knots and the half-cosine eddy
ramp) and :mod:`tlp_env.sea.drift` (Newman's approximation), evaluated inside the time step.
The numpy functions of those modules are the references the tests compare with.

This module imports only numpy and numba.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "PROFILE_LOG",
    "PROFILE_POWER",
    "gust_at",
    "gust_levels_sum",
    "gust_phasors",
    "gust_rotate",
    "hermite1",
    "surface_current",
    "wind_mean",
]

#: Mean wind profile kinds (:class:`tlp_env.sea.gusts.WindProfile`).
PROFILE_POWER = 0
PROFILE_LOG = 1


@njit(cache=True, inline="always")
def wind_mean(z, kind, u_ref, z_ref, shape, z_floor):
    """Mean wind speed [m/s] at height ``z`` [m] above the mean water level (0 below it):
    ``u_ref (zz / z_ref)^shape`` (power) or ``u_ref max(0, 1 + shape ln(zz / z_ref))`` (log),
    ``zz = max(z, z_floor)``."""
    if z <= 0.0:
        return 0.0
    zz = z if z > z_floor else z_floor
    if kind == PROFILE_POWER:
        return u_ref * (zz / z_ref) ** shape
    v = 1.0 + shape * math.log(zz / z_ref)
    return u_ref * v if v > 0.0 else 0.0


@njit(cache=True, inline="always")
def gust_at(z, z_floor, z0, ln_ratio, n_levels, levels):
    """Gust [m/s] at height ``z`` [m] (0 below the water): the gusts ``levels`` of the
    geometric grid ``z0 e^(l ln_ratio)`` (:class:`tlp_env.sea.gusts.GustLevels`)
    interpolated linearly in ``ln z``, held beyond the grid's ends."""
    if z <= 0.0 or n_levels < 2:
        return 0.0
    zz = z if z > z_floor else z_floor
    s = math.log(zz / z0) / ln_ratio
    if s <= 0.0:
        return levels[0]
    lo = int(s)
    if lo >= n_levels - 1:
        return levels[n_levels - 1]
    w = s - lo
    return (1.0 - w) * levels[lo] + w * levels[lo + 1]


@njit(cache=True, inline="always")
def gust_phasors(t, omega, c, s):
    """Phasors ``c + i s = e^{i omega t}`` of the gust components at time ``t`` [s]."""
    for n in range(omega.shape[0]):
        c[n] = math.cos(omega[n] * t)
        s[n] = math.sin(omega[n] * t)


@njit(cache=True, inline="always")
def gust_rotate(c, s, c_step, s_step):
    """Phasors one gust interval later: times ``c_step + i s_step = e^{i omega dt_g}``
    (four products per component instead of a cosine and a sine)."""
    for n in range(c_step.shape[0]):
        cn = c[n] * c_step[n] - s[n] * s_step[n]
        s[n] = s[n] * c_step[n] + c[n] * s_step[n]
        c[n] = cn


@njit(cache=True, fastmath=True)
def gust_levels_sum(omega, a_cos, a_sin, c, s, u, du):
    """Gust ``u'_l = sum a cos(omega t + phi)`` [m/s] and its rate [m/s^2] at every level
    ``l`` into ``u[l]``, ``du[l]`` from the phasors ``c + i s = e^{i omega t}`` and the rows
    ``a_cos[l] = a_l cos(phi)``, ``a_sin[l] = a_l sin(phi)``. ``fastmath`` lets the sums
    vectorise (a call of its own, so that the flag applies); repeatable bit for bit on
    one machine and build."""
    for lev in range(a_cos.shape[0]):
        v = 0.0
        dv = 0.0
        for n in range(omega.shape[0]):
            v += a_cos[lev, n] * c[n] - a_sin[lev, n] * s[n]
            dv -= omega[n] * (a_cos[lev, n] * s[n] + a_sin[lev, n] * c[n])
        u[lev] = v
        du[lev] = dv


@njit(cache=True, inline="always")
def hermite1(va, da, vb, db, tau, h):
    """Cubic Hermite interpolation of one value between ``(va, da)`` at ``tau = 0`` and
    ``(vb, db)`` at ``tau = 1`` over an interval of ``h`` [s]."""
    t2 = tau * tau
    t3 = t2 * tau
    return ((2.0 * t3 - 3.0 * t2 + 1.0) * va + (t3 - 2.0 * t2 + tau) * h * da
            + (-2.0 * t3 + 3.0 * t2) * vb + (t3 - t2) * h * db)


@njit(cache=True, inline="always")
def surface_current(t, u_from, u_to, start, duration, knots, interval):
    """Surface tidal current ``u_t(t)`` [m/s]: the half-cosine eddy ramp from ``u_from`` to
    ``u_to`` over ``[start, start + duration]`` plus the Ornstein-Uhlenbeck variation,
    linear between ``knots`` spaced ``interval`` [s] (no knots: no variation)."""
    u = u_from
    if u_to != u_from:
        if t >= start + duration:
            u = u_to
        elif t >= start and duration > 0.0:
            u = u_from + (u_to - u_from) * (0.5 * (1.0 - math.cos(math.pi * (t - start)
                                                                  / duration)))
    m = knots.shape[0]
    if m > 0:
        pos = t / interval
        k = int(pos)
        if k >= m - 1:
            u += knots[m - 1]
        else:
            w = pos - k
            u += (1.0 - w) * knots[k] + w * knots[k + 1]
    return u
