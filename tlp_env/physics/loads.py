"""Compiled low-frequency environmental loads: gusty wind, slowly varying current, wave drift.

The closed forms of :mod:`tlp_env.sea.gusts` (mean wind profile and gust scale),
:mod:`tlp_env.sea.current_variation` (Ornstein-Uhlenbeck knots and the half-cosine eddy
ramp) and :mod:`tlp_env.drift` (Newman's approximation), evaluated inside the time step.
The numpy functions of those modules are the references the tests compare with.

This module imports only numpy and numba.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "PROFILE_LOG",
    "PROFILE_POWER",
    "gust_advance",
    "gust_exact",
    "gust_start",
    "surface_current",
    "wind_gust_scale",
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
def wind_gust_scale(z, z_floor, brk, low, high, norm):
    """Gust scale ``sigma_u(z) / sigma_u(h)`` [-] at height ``z`` [m] (0 below the water)."""
    if z <= 0.0 or norm == 0.0:
        return 0.0
    zz = z if z > z_floor else z_floor
    if zz < 1e-300:
        zz = 1e-300
    lo = zz if zz < brk else brk
    hi = zz if zz > brk else brk
    return norm * (lo / brk) ** low * (hi / brk) ** high


@njit(cache=True, inline="always")
def gust_exact(t, omega, a_cos, a_sin, out):
    """Gust ``u'(t) = sum a cos(omega t + phi)`` [m/s] and its rate [m/s^2] into ``out[0:2]``,
    from ``a_cos = a cos(phi)`` and ``a_sin = a sin(phi)``."""
    u = 0.0
    du = 0.0
    for n in range(omega.shape[0]):
        c = math.cos(omega[n] * t)
        s = math.sin(omega[n] * t)
        u += a_cos[n] * c - a_sin[n] * s
        du -= omega[n] * (a_cos[n] * s + a_sin[n] * c)
    out[0] = u
    out[1] = du


@njit(cache=True, inline="always")
def gust_advance(omega, a_cos, a_sin, c, s, c_step, s_step, out):
    """:func:`gust_exact` one interval later by rotating the phasors: ``c + i s =
    e^{i omega t}`` of the last evaluation times ``c_step + i s_step = e^{i omega dt_g}``
    (four products per component instead of a cosine and a sine; the phasors are kept in
    ``c``, ``s``)."""
    u = 0.0
    du = 0.0
    for n in range(omega.shape[0]):
        cn = c[n] * c_step[n] - s[n] * s_step[n]
        sn = s[n] * c_step[n] + c[n] * s_step[n]
        c[n] = cn
        s[n] = sn
        u += a_cos[n] * cn - a_sin[n] * sn
        du -= omega[n] * (a_cos[n] * sn + a_sin[n] * cn)
    out[0] = u
    out[1] = du


@njit(cache=True, inline="always")
def gust_start(t, omega, a_cos, a_sin, c, s, out):
    """:func:`gust_exact` at ``t`` [s], keeping the phasors ``c + i s = e^{i omega t}`` for
    :func:`gust_advance`."""
    u = 0.0
    du = 0.0
    for n in range(omega.shape[0]):
        c[n] = math.cos(omega[n] * t)
        s[n] = math.sin(omega[n] * t)
        u += a_cos[n] * c[n] - a_sin[n] * s[n]
        du -= omega[n] * (a_cos[n] * s[n] + a_sin[n] * c[n])
    out[0] = u
    out[1] = du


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
