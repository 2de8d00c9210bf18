"""The wind standards' relations as plain formulas: NPD (Froya) and API RP 2A.

Mean profiles, turbulence intensities, the one-point along-wind gust spectra and the
variance of a spectrum above a frequency (the part a band-limited gust series leaves out);
each function gives its formula. Sources:

* NPD / Froya: ISO 19901-1:2015 sec. 7 and A.7; DNV-RP-C205 (2021) sec. 2.3.2.11-2.3.2.12
  (constants checked against OpenFAST TurbSim ``TS_Profiles`` and ``ndspec``).
* API: API RP 2A-WSD (20th ed., 1993) sec. 2.3.2 (the spectrum's form checked through its
  normalisation ``int S df = sigma^2``; the standard's text was not available here).

``docs/sea.md`` ("Gusty wind") lists the relations and shows that the NPD spectrum and the
NPD turbulence intensity disagree (the gusts follow the spectrum, as OrcaFlex and SIMA do).
Numpy, scipy and the standard library only.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import beta, betainc

from ..base.validation import check_real
from .common import scalar_or_array

__all__ = [
    "API_PEAK_COEFFICIENT",
    "API_PROFILE_EXPONENT",
    "API_SURFACE_LAYER",
    "NPD_EXPONENT",
    "NPD_REFERENCE_HEIGHT",
    "api_spectrum",
    "api_turbulence_intensity",
    "api_variance_above",
    "npd_averaging_factor",
    "npd_mean_profile",
    "npd_profile_coefficient",
    "npd_spectrum",
    "npd_turbulence_intensity",
    "npd_u0_from_reference",
    "npd_variance_above",
]

NPD_REFERENCE_HEIGHT = 10.0
"""Reference height of the NPD relations [m]."""

NPD_EXPONENT = 0.468
"""The ``n`` of the NPD spectrum [-]."""

API_PEAK_COEFFICIENT = 0.025
"""The ``a`` of the API spectral peak ``f_p = a U(z) / z`` [-]."""

API_SURFACE_LAYER = 20.0
"""The ``z_s`` of the API turbulence intensity [m]."""

API_PROFILE_EXPONENT = 0.125
"""Exponent of the API 1-hour mean profile ``U(z) = U10 (z/10)^0.125`` [-]."""

_T0 = 3600.0  # reference averaging time of the NPD relations [s]


# --------------------------------------------------------------------------------------------
# the standards' relations (plain formulas)
# --------------------------------------------------------------------------------------------
def npd_profile_coefficient(u0: float) -> float:
    """The ``C = 5.73e-2 sqrt(1 + 0.148 |U0|)`` [-] of the NPD profile, ``U0`` [m/s] at 10 m."""
    return 5.73e-2 * math.sqrt(1.0 + 0.148 * abs(u0))


def npd_mean_profile(u0: float, z: ArrayLike) -> float | NDArray[np.float64]:
    """NPD 1-hour mean wind speed ``U(z) = U0 [1 + C ln(z/10)]`` (ISO 19901-1, DNV-RP-C205).

    Parameters
    ----------
    u0 : float
        1-hour mean wind speed at 10 m [m/s] (signed; ``C`` uses ``|U0|``).
    z : float or array_like
        Height above the mean water level [m], ``> 0``.

    Returns
    -------
    float or ndarray
        ``U(z)`` [m/s], ``C = 5.73e-2 sqrt(1 + 0.148 |U0|)``.
    """
    z = np.asarray(z, dtype=float)
    c = npd_profile_coefficient(u0)
    return scalar_or_array(u0 * (1.0 + c * np.log(z / NPD_REFERENCE_HEIGHT)))


def npd_u0_from_reference(speed: float, height: float) -> float:
    """The NPD ``U0`` (1-hour mean at 10 m) [m/s] whose profile gives ``speed`` at ``height``.

    Solves ``U0 [1 + C(U0) ln(height/10)] = speed`` by Newton's method (exact ``U0 = speed``
    at 10 m).

    Parameters
    ----------
    speed : float
        1-hour mean wind speed at ``height`` [m/s] (signed).
    height : float
        Its height above the mean water level [m], ``> 0``.

    Returns
    -------
    float
        ``U0`` [m/s], same sign as ``speed``.

    Raises
    ------
    ValueError
        If no positive profile passes through the point (``height`` far below 10 m).
    """
    check_real("height", height, gt=0.0, unit="m")
    s, u = abs(float(speed)), abs(float(speed))
    ln = math.log(height / NPD_REFERENCE_HEIGHT)
    if ln == 0.0 or s == 0.0:
        return float(speed)
    for _ in range(60):
        root = math.sqrt(1.0 + 0.148 * u)
        g = u * (1.0 + 5.73e-2 * root * ln) - s
        dg = 1.0 + 5.73e-2 * ln * (root + 0.148 * u / (2.0 * root))
        if not dg > 0.0:
            break
        step = g / dg
        u -= step
        if abs(step) <= 1e-14 * max(u, 1.0):
            return math.copysign(u, speed)
    raise ValueError(f"no NPD mean profile gives {speed!r} m/s at {height!r} m")


def npd_turbulence_intensity(u0: float, z: ArrayLike) -> float | NDArray[np.float64]:
    """NPD turbulence intensity ``I_u(z) = 0.06 (1 + 0.043 U0) (z/10)^-0.22`` [-].

    Parameters
    ----------
    u0 : float
        1-hour mean wind speed at 10 m [m/s] (``|U0|`` is used).
    z : float or array_like
        Height above the mean water level [m], ``> 0``.
    """
    z = np.asarray(z, dtype=float)
    return scalar_or_array(0.06 * (1.0 + 0.043 * abs(u0)) * (z / NPD_REFERENCE_HEIGHT) ** -0.22)


def npd_averaging_factor(u0: float, z: ArrayLike, averaging_time: float) -> float | NDArray:
    """Ratio ``U(T, z) / U(z) = 1 - 0.41 I_u(z) ln(T / T0)`` of the NPD gust relation [-].

    Parameters
    ----------
    u0 : float
        1-hour mean wind speed at 10 m [m/s].
    z : float or array_like
        Height above the mean water level [m], ``> 0``.
    averaging_time : float
        Averaging time ``T`` [s], in ``(0, 3600]`` (``T0 = 3600 s``).

    Returns
    -------
    float or ndarray
        The factor [-] (1 for ``T = T0``; 1.32 for a 3 s gust at 10 m, 20 m/s).
    """
    t = check_real("averaging_time", averaging_time, gt=0.0, le=_T0, unit="s")
    i_u = np.asarray(npd_turbulence_intensity(u0, z))
    return scalar_or_array(1.0 - 0.41 * i_u * math.log(t / _T0))


def npd_spectrum(f: ArrayLike, u0: float, z: float) -> float | NDArray[np.float64]:
    """NPD (Froya) one-sided spectrum of the along-wind gust [m^2/s^2 / Hz].

    ``S(f) = 320 (U0/10)^2 (z/10)^0.45 / (1 + f~^n)^(5/(3n))``,
    ``f~ = 172 f (z/10)^(2/3) (U0/10)^-0.75``, ``n = 0.468`` (ISO 19901-1; DNV-RP-C205
    eq. 2.22).

    Parameters
    ----------
    f : float or array_like
        Frequency [Hz], ``>= 0``.
    u0 : float
        1-hour mean wind speed at 10 m [m/s] (``|U0|`` is used).
    z : float
        Height above the mean water level [m], ``> 0``.
    """
    f = np.asarray(f, dtype=float)
    u = abs(u0) / 10.0
    zr = z / NPD_REFERENCE_HEIGHT
    if u == 0.0:
        return scalar_or_array(np.zeros(f.shape))
    ft = 172.0 * f * zr ** (2.0 / 3.0) * u**-0.75
    n = NPD_EXPONENT
    return scalar_or_array(320.0 * u**2 * zr**0.45 / (1.0 + ft**n) ** (5.0 / (3.0 * n)))


def api_turbulence_intensity(z: ArrayLike) -> float | NDArray[np.float64]:
    """API RP 2A turbulence intensity ``I(z)`` [-]: ``0.15 (z/20)^-0.125`` up to 20 m,
    ``0.15 (z/20)^-0.275`` above.

    Parameters
    ----------
    z : float or array_like
        Height above the mean water level [m], ``> 0``.
    """
    z = np.asarray(z, dtype=float)
    r = z / API_SURFACE_LAYER
    return scalar_or_array(0.15 * np.where(r <= 1.0, r**-0.125, r**-0.275))


def api_spectrum(f: ArrayLike, u_z: float, z: float) -> float | NDArray[np.float64]:
    """API RP 2A one-sided spectrum of the along-wind gust [m^2/s^2 / Hz].

    ``S(f) = sigma^2 / f_p / (1 + 1.5 f / f_p)^(5/3)``, ``f_p = 0.025 U(z) / z``,
    ``sigma = I(z) U(z)`` (:func:`api_turbulence_intensity`); ``int_0^inf S df = sigma^2``.

    Parameters
    ----------
    f : float or array_like
        Frequency [Hz], ``>= 0``.
    u_z : float
        1-hour mean wind speed at ``z`` [m/s] (``|U|`` is used).
    z : float
        Height above the mean water level [m], ``> 0``.
    """
    f = np.asarray(f, dtype=float)
    u = abs(u_z)
    if u == 0.0:
        return scalar_or_array(np.zeros(f.shape))
    sigma = float(api_turbulence_intensity(z)) * u
    fp = API_PEAK_COEFFICIENT * u / z
    return scalar_or_array(sigma**2 / fp / (1.0 + 1.5 * f / fp) ** (5.0 / 3.0))


def npd_variance_above(f: float, u0: float, z: float) -> float:
    """Variance of the NPD spectrum above ``f``, ``int_f^inf S df`` [m^2/s^2] (closed form).

    With ``x = f~^n`` the integral is a complementary incomplete beta function:
    ``(A / c) (1/n) B(a, b) I_{1/(1+x)}(b, a)``, ``A = 320 (U0/10)^2 (z/10)^0.45``,
    ``c = 172 (z/10)^(2/3) (U0/10)^-0.75``, ``a = 1/n``, ``b = 2/(3n)``; ``f = 0`` gives the
    whole spectrum, ``320 (U0/10)^2.75 (z/10)^(-13/60) B(a, b) / (172 n)``.

    Parameters
    ----------
    f : float
        Frequency [Hz], ``>= 0``.
    u0 : float
        1-hour mean wind speed at 10 m [m/s] (``|U0|`` is used).
    z : float
        Height above the mean water level [m], ``> 0``.
    """
    u = abs(u0) / NPD_REFERENCE_HEIGHT
    if u == 0.0:
        return 0.0
    zr = z / NPD_REFERENCE_HEIGHT
    n = NPD_EXPONENT
    amp = 320.0 * u**2 * zr**0.45
    c = 172.0 * zr ** (2.0 / 3.0) * u**-0.75
    a, b = 1.0 / n, 2.0 / (3.0 * n)
    x = (c * float(f)) ** n
    return float(amp / c / n * beta(a, b) * betainc(b, a, 1.0 / (1.0 + x)))


def api_variance_above(f: float, u_z: float, z: float) -> float:
    """Variance of the API spectrum above ``f``, ``sigma^2 (1 + 1.5 f / f_p)^(-2/3)``
    [m^2/s^2] (``sigma^2`` for ``f = 0``).

    Parameters
    ----------
    f : float
        Frequency [Hz], ``>= 0``.
    u_z : float
        1-hour mean wind speed at ``z`` [m/s] (``|U|`` is used).
    z : float
        Height above the mean water level [m], ``> 0``.
    """
    u = abs(u_z)
    if u == 0.0:
        return 0.0
    sigma = float(api_turbulence_intensity(z)) * u
    fp = API_PEAK_COEFFICIENT * u / z
    return sigma**2 * (1.0 + 1.5 * float(f) / fp) ** (-2.0 / 3.0)
