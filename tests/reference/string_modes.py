"""Transverse modes of a taut string with linearly varying tension (hanging-chain Bessel form).

Independent reference (numpy/scipy only, no ``tlp_env``). The tendon is a string of constant
mass per length ``m_bar`` (structure + added mass) on ``x in [0, l]``, with tension
``P(x) = P_b + w x``, ``w = (P_t - P_b) / l`` (the effective weight per length). Harmonic
motion ``v(x) e^{i omega t}`` obeys

    (P v')' + omega^2 m_bar v = 0.

With ``z = 2 omega sqrt(m_bar P(x)) / w`` this is Bessel's equation of order 0, so
``v = A J0(z) + B Y0(z)``. Pinned bottom, pinned top (``v(0) = v(l) = 0``) gives

    J0(z_b) Y0(z_t) - J0(z_t) Y0(z_b) = 0,

and a bottom pin with a free-sliding top (``v(0) = 0``, ``P v'(l) = 0``: the massless-hull
limit), using ``J0' = -J1``, ``Y0' = -Y1``:

    J0(z_b) Y1(z_t) - J1(z_t) Y0(z_b) = 0.

The WKB (travel-time) estimate is ``omega_n = n pi / tau`` (pinned) or ``(n - 1/2) pi / tau``
(sliding top), ``tau = int_0^l sqrt(m_bar / P) dx = 2 sqrt(m_bar) (sqrt(P_t) - sqrt(P_b)) / w``.
Exact roots are found by scanning ``omega`` on a grid much finer than the WKB spacing
``pi / tau`` and polishing every sign change with Brent's method.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import j0, j1, y0, y1

__all__ = [
    "beam_string_rayleigh_frequencies",
    "bessel_frequencies",
    "bessel_mode_shape",
    "travel_time",
    "wkb_frequencies",
]


def _check(P_bottom, P_top, length, m_bar):
    if not (P_bottom >= 0.0 and P_top > 0.0 and length > 0.0 and m_bar > 0.0):
        raise ValueError("need P_bottom >= 0, P_top > 0, length > 0, m_bar > 0")


def travel_time(P_bottom, P_top, length, m_bar):
    """Transverse wave travel time along the string, ``int_0^l sqrt(m_bar / P(x)) dx``.

    Parameters
    ----------
    P_bottom, P_top : float
        Tension at the bottom (``x = 0``) and top (``x = l``) [N].
    length : float
        String length ``l`` [m].
    m_bar : float
        Mass per unit length, including added mass [kg/m].

    Returns
    -------
    float
        Travel time ``tau`` [s].
    """
    _check(P_bottom, P_top, length, m_bar)
    if math.isclose(P_bottom, P_top, rel_tol=1e-12):
        return length * math.sqrt(m_bar / P_top)
    w = (P_top - P_bottom) / length
    return 2.0 * math.sqrt(m_bar) * (math.sqrt(P_top) - math.sqrt(P_bottom)) / w


def wkb_frequencies(P_bottom, P_top, length, m_bar, n_modes, top="pinned"):
    """WKB (travel-time) estimate of the transverse natural frequencies.

    Parameters
    ----------
    P_bottom, P_top : float
        Tension at the bottom and top [N].
    length : float
        String length [m].
    m_bar : float
        Mass per unit length, including added mass [kg/m].
    n_modes : int
        Number of modes.
    top : {"pinned", "sliding"}
        Top end: ``v(l) = 0`` or ``v'(l) = 0`` (massless hull).

    Returns
    -------
    ndarray
        ``omega_n = n pi / tau`` (pinned) or ``(n - 1/2) pi / tau`` (sliding) [rad/s].
    """
    tau = travel_time(P_bottom, P_top, length, m_bar)
    n = np.arange(1, n_modes + 1, dtype=float)
    if top == "pinned":
        return n * math.pi / tau
    if top == "sliding":
        return (n - 0.5) * math.pi / tau
    raise ValueError(f"unknown top condition {top!r}")


def _characteristic(P_bottom, P_top, length, m_bar, top):
    """Return f(omega) whose positive roots are the natural frequencies (scaled to O(1))."""
    if math.isclose(P_bottom, P_top, rel_tol=1e-12):
        c = math.sqrt(m_bar / P_top) * length

        if top == "pinned":
            return lambda om: math.sin(om * c)
        return lambda om: math.cos(om * c)

    w = (P_top - P_bottom) / length
    sb, st = math.sqrt(m_bar * P_bottom), math.sqrt(m_bar * P_top)

    if P_bottom == 0.0:  # hanging chain: Y0 excluded by regularity at z = 0
        if top == "pinned":
            return lambda om: j0(2 * om * st / w) * math.sqrt(2 * om * st / w)
        return lambda om: j1(2 * om * st / w) * math.sqrt(2 * om * st / w)

    def f(om):
        zb, zt = 2.0 * om * sb / w, 2.0 * om * st / w
        scale = math.sqrt(zb * zt)  # Bessel functions decay like 1/sqrt(z)
        if top == "pinned":
            return scale * (j0(zb) * y0(zt) - j0(zt) * y0(zb))
        return scale * (j0(zb) * y1(zt) - j1(zt) * y0(zb))

    return f


def bessel_frequencies(P_bottom, P_top, length, m_bar, n_modes, top="pinned"):
    """Exact transverse natural frequencies of a string with linearly varying tension.

    Parameters
    ----------
    P_bottom, P_top : float
        Tension at the bottom (``x = 0``, pinned) and at the top (``x = l``) [N].
        ``P_bottom = P_top`` (uniform) is handled. ``P_bottom = 0`` gives the hanging chain
        (regular solution ``J0`` only, no pin condition), which is the limit of the pinned
        string as ``P_bottom -> 0+``, approached only like ``1 / ln(P_bottom)``.
    length : float
        String length ``l`` [m].
    m_bar : float
        Mass per unit length including added mass [kg/m].
    n_modes : int
        Number of modes returned.
    top : {"pinned", "sliding"}
        ``"pinned"``: ``v(l) = 0`` (hull fixed); ``"sliding"``: ``v'(l) = 0`` (massless hull).

    Returns
    -------
    ndarray
        The ``n_modes`` lowest natural frequencies ``omega`` [rad/s], ascending.
    """
    if top not in ("pinned", "sliding"):
        raise ValueError(f"unknown top condition {top!r}")
    tau = travel_time(P_bottom, P_top, length, m_bar)
    f = _characteristic(P_bottom, P_top, length, m_bar, top)
    spacing = math.pi / tau
    om_grid = np.linspace(1e-3 * spacing, (n_modes + 2) * spacing, 64 * (n_modes + 2))
    vals = np.array([f(om) for om in om_grid])
    roots = []
    for a, b, fa, fb in zip(om_grid[:-1], om_grid[1:], vals[:-1], vals[1:], strict=True):
        if fa == 0.0:
            roots.append(a)
        elif fa * fb < 0.0:
            roots.append(brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps))
        if len(roots) == n_modes:
            break
    if len(roots) < n_modes:  # pragma: no cover - the scan covers n_modes + 2 spacings
        raise RuntimeError("root scan found too few modes")
    return np.array(roots)


def bessel_mode_shape(omega, P_bottom, P_top, length, m_bar):
    """Mode shape with a pinned bottom at frequency ``omega``, and its slope.

    Parameters
    ----------
    omega : float
        Natural frequency [rad/s] (from :func:`bessel_frequencies`).
    P_bottom, P_top : float
        Bottom and top tension [N] (``P_bottom > 0``).
    length : float
        String length [m].
    m_bar : float
        Mass per unit length [kg/m].

    Returns
    -------
    callable
        ``shape(x) -> (v, v_x)`` for ``x`` in [m]; ``v(0) = 0``, unnormalised (``O(1)``).
    """
    _check(P_bottom, P_top, length, m_bar)
    if math.isclose(P_bottom, P_top, rel_tol=1e-12):
        k = omega * math.sqrt(m_bar / P_top)
        return lambda x: (np.sin(k * np.asarray(x)), k * np.cos(k * np.asarray(x)))
    w = (P_top - P_bottom) / length
    zb = 2.0 * omega * math.sqrt(m_bar * P_bottom) / w
    a, b = y0(zb), -j0(zb)  # v(0) = a J0(zb) + b Y0(zb) = 0
    scale = math.sqrt(zb)

    def shape(x):
        p = P_bottom + w * np.asarray(x, dtype=float)
        z = 2.0 * omega * np.sqrt(m_bar * p) / w
        dzdx = omega * np.sqrt(m_bar / p)
        v = scale * (a * j0(z) + b * y0(z))
        vx = -scale * dzdx * (a * j1(z) + b * y1(z))
        return v, vx

    return shape


def beam_string_rayleigh_frequencies(P_bottom, P_top, length, m_bar, bending_stiffness, n_modes):
    """First-order bending correction of the pinned-pinned string frequencies (Rayleigh).

    ``omega^2 ~ omega_s^2 + EI int (v'')^2 dx / (m_bar int v^2 dx)`` with ``v`` the exact
    string mode (``v'' = -(omega_s^2 m_bar v + w v') / P`` from the string equation). The
    string mode is admissible for the pinned-pinned beam-string (``v = 0`` at both ends;
    ``v'' = 0`` is a natural condition), so this is a Rayleigh upper bound, first-order
    accurate in ``EI``. It is exact for uniform tension (``omega^2 = (P k^2 + EI k^4) / m``).

    Parameters
    ----------
    P_bottom, P_top : float
        Bottom and top tension [N] (``P_bottom > 0``).
    length : float
        Length [m].
    m_bar : float
        Mass per unit length [kg/m].
    bending_stiffness : float
        ``E I`` [N m^2].
    n_modes : int
        Number of modes.

    Returns
    -------
    ndarray
        Corrected frequencies [rad/s], ascending by string mode number.
    """
    om_s = bessel_frequencies(P_bottom, P_top, length, m_bar, n_modes)
    w = (P_top - P_bottom) / length
    out = []
    for n, om in enumerate(om_s, start=1):
        shape = bessel_mode_shape(om, P_bottom, P_top, length, m_bar)

        def curvature_sq(x, om=om, shape=shape):
            v, vx = shape(x)
            return ((om**2 * m_bar * v + w * vx) / (P_bottom + w * x)) ** 2

        def displacement_sq(x, shape=shape):
            return shape(x)[0] ** 2

        opts = {"limit": 200 + 50 * n, "epsabs": 0.0, "epsrel": 1e-12}
        num = quad(curvature_sq, 0.0, length, **opts)[0]
        den = quad(displacement_sq, 0.0, length, **opts)[0]
        out.append(math.sqrt(om**2 + bending_stiffness * num / (m_bar * den)))
    return np.array(out)
