"""Gusty wind: NPD (Froya) and API wind spectra, mean profiles and random-phase gusts.

One-point, along-wind turbulence. The gust ``u'(t)`` is generated at the reference height
``h = sea.wind_reference_height`` as a sum of random-phase cosines (like the waves), and at
any height ``z`` above the mean water level over the hull the wind is

    ``U(z, t) = U_mean(z) + (sigma_u(z) / sigma_u(h)) u'(t)``,

i.e. fully coherent over the hull. Neglecting the loss of vertical (and lateral) coherence
is conservative: gusts that are in phase over the whole exposed hull give the largest
resultant force, whereas a real gust field partly cancels over its height (the aerodynamic
admittance of a finite body is <= 1). Direction: along ``+y`` with the waves and currents
(no lateral or vertical gust components, no directional spreading).

Sources
-------
* NPD / Froya: ISO 19901-1:2015 sec. 7 and A.7; DNV-RP-C205 (2021) sec. 2.3.2.11-2.3.2.12
  (the constants were checked against two independent open implementations: OpenFAST
  TurbSim ``TS_Profiles`` for the profile and ``ndspec`` for the spectrum and the
  turbulence-intensity / averaging-time relation).

  - mean profile (1-hour mean): ``U(z) = U0 [1 + C ln(z/10)]``,
    ``C = 5.73e-2 sqrt(1 + 0.148 U0)``, ``U0`` [m/s] the 1-hour mean at 10 m;
  - turbulence intensity: ``I_u(z) = 0.06 (1 + 0.043 U0) (z/10)^-0.22``;
  - averaging time ``T < T0 = 3600 s``: ``U(T, z) = U(z) [1 - 0.41 I_u(z) ln(T/T0)]``;
  - spectrum [m^2/s^2/Hz]: ``S(f) = 320 (U0/10)^2 (z/10)^0.45 / (1 + f~^n)^(5/(3n))``,
    ``f~ = 172 f (z/10)^(2/3) (U0/10)^-0.75``, ``n = 0.468``.

  The spectrum integrates (all frequencies) to ``sigma^2 = 320 (U0/10)^2.75 (z/10)^(-13/60)
  B_n / 172``, ``B_n = (1/n) B(1/n, 2/(3n))``, i.e. ``sigma_u(z) / sigma_u(h) =
  (z/h)^(-13/120)``: this is the gust scale used for ``"npd"``. Note that this variance is
  larger than ``(I_u U0)^2`` of the intensity relation (at 10 m, 20 m/s: ``sigma / U0`` =
  0.133 for the whole spectrum, 0.124 in the default band, against ``I_u`` = 0.112): the
  two relations of the standard are not mutually consistent. The gusts follow the spectrum
  as published (as OrcaFlex and SIMA do), which is the conservative choice for the
  low-frequency surge response.
* API: API RP 2A-WSD (20th ed., 1993) sec. 2.3.2 (spectrum form checked against its
  normalisation, ``int S df = sigma^2``; the text of the standard was not available here):

  - mean profile (1-hour): ``U(z) = U10 (z/10)^0.125``;
  - turbulence intensity: ``I(z) = 0.15 (z/z_s)^-0.125`` for ``z <= z_s``,
    ``0.15 (z/z_s)^-0.275`` above, ``z_s = 20 m``; ``sigma(z) = I(z) U(z)``;
  - spectrum: ``S(f) = sigma^2 / f_p / (1 + 1.5 f / f_p)^(5/3)``, ``f_p = a U(z) / z``,
    ``a = 0.025`` (the standard's value when no site data exist; range 0.01-0.1).

Discretisation: ``N = sea.wind_components`` components at the geometric midpoints of ``N``
log-uniform bins of ``[wind_frequency_min, wind_frequency_max]``, amplitude
``sqrt(2 S(f_k) df_k)``, phases uniform in ``[0, 2 pi)`` from
``numpy.random.default_rng(numpy.random.SeedSequence(sea.seed, spawn_key=(1,)))``.
Log bins resolve the spectrum evenly over its decades (the surge resonance near 0.01 Hz as
well as the 0.1 Hz range). Numpy and the standard library only.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..validation import check_real
from .common import scalar_or_array
from .state import SeaState

__all__ = [
    "API_PEAK_COEFFICIENT",
    "API_PROFILE_EXPONENT",
    "API_SURFACE_LAYER",
    "GUST_STREAM",
    "NPD_EXPONENT",
    "NPD_REFERENCE_HEIGHT",
    "PROFILE_LOG",
    "PROFILE_POWER",
    "PROFILE_Z_FLOOR",
    "GustComponents",
    "WindProfile",
    "api_spectrum",
    "api_turbulence_intensity",
    "gust_components",
    "gust_scale",
    "gust_spectrum",
    "mean_wind_speed",
    "npd_averaging_factor",
    "npd_mean_profile",
    "npd_spectrum",
    "npd_turbulence_intensity",
    "npd_u0_from_reference",
    "profile_gust_scale",
    "profile_mean_speed",
    "steady_profile",
    "wind_profile",
    "wind_speed_at",]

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

PROFILE_POWER = 0
"""``WindProfile.kind`` of a power law ``U = u_ref (z / z_ref)^shape``."""

PROFILE_LOG = 1
"""``WindProfile.kind`` of the NPD log law ``U = u_ref max(0, 1 + shape ln(z / z_ref))``."""

PROFILE_Z_FLOOR = 1.0
"""Height [m] below which the NPD and API profiles take their value at this height: the
formulas are fitted above the wave zone and the log law diverges at ``z -> 0``."""

GUST_STREAM = 1
"""``spawn_key`` of the gust phases' random stream: ``SeedSequence(seed, spawn_key=(1,))``."""

_NPD_GUST_EXPONENT = (0.45 - 2.0 / 3.0) / 2.0  # sigma_u(z) ~ z^(-13/120), see module doc
_T0 = 3600.0  # reference averaging time of the NPD relations [s]


# --------------------------------------------------------------------------------------------
# the standards' relations (plain formulas)
# --------------------------------------------------------------------------------------------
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
    c = 5.73e-2 * math.sqrt(1.0 + 0.148 * abs(u0))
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


# --------------------------------------------------------------------------------------------
# mean profile and gust scale as plain parameters (for a numba kernel)
# --------------------------------------------------------------------------------------------
class WindProfile(NamedTuple):
    """Mean wind profile and gust scale of a sea state as plain numbers (kernel-ready).

    For ``z > 0`` with ``zz = max(z, z_floor)``:

    * mean speed: ``kind == PROFILE_POWER``: ``u_ref (zz / z_ref)^shape``;
      ``kind == PROFILE_LOG``: ``u_ref max(0, 1 + shape ln(zz / z_ref))``;
    * gust scale ``sigma_u(z) / sigma_u(h)``:
      ``gust_norm (min(zz, gust_break) / gust_break)^gust_low
      (max(zz, gust_break) / gust_break)^gust_high``.

    Both are 0 for ``z <= 0`` (no wind below the mean water level).
    """

    kind: int
    """:data:`PROFILE_POWER` or :data:`PROFILE_LOG`."""
    u_ref: float
    """Reference speed [m/s] (signed along ``+y``)."""
    z_ref: float
    """Reference height [m]."""
    shape: float
    """Power-law exponent [-] or log-law coefficient ``C`` [-]."""
    z_floor: float
    """Height [m] below which the value at ``z_floor`` is used (0: none)."""
    gust_break: float
    """Height [m] where the gust-scale exponent changes."""
    gust_low: float
    """Gust-scale exponent below ``gust_break`` [-]."""
    gust_high: float
    """Gust-scale exponent above ``gust_break`` [-]."""
    gust_norm: float
    """Normalisation [-] making the gust scale 1 at the reference height (0: no gusts)."""


def steady_profile(sea: SeaState) -> WindProfile:
    """Eq 101, ``U(h) (z/h)^(1/n)`` with ``h = sea.wind_reference_height``, ``n =
    sea.wind_exponent`` and ``U(h) = sea.wind_speed``, as a :class:`WindProfile` without
    gusts (the ``"steady"`` profile; :func:`~tlp_env.sea.wind.wind_velocity` evaluates it
    whatever the sea state's wind spectrum)."""
    h = sea.wind_reference_height
    return WindProfile(PROFILE_POWER, sea.wind_speed, h, 1.0 / sea.wind_exponent, 0.0, h,
                       0.0, 0.0, 0.0)


def wind_profile(sea: SeaState) -> WindProfile:
    """The mean profile and gust scale of ``sea`` as a :class:`WindProfile`.

    ``"steady"``: eq 101, ``U(h) (z/h)^(1/n)`` (exactly :func:`~tlp_env.sea.wind.wind_velocity`),
    no gusts (``gust_norm = 0``). ``"npd"``: the NPD log profile through ``U(h)`` (``U0``
    from :func:`npd_u0_from_reference`), gust scale ``(z/h)^(-13/120)``. ``"api"``: the API
    1/8 power law through ``U(h)``, gust scale ``sigma(z) = I(z) U(z)``, i.e. constant up to
    20 m and ``(z/20)^-0.15`` above.

    Parameters
    ----------
    sea : SeaState
        The sea state.

    Returns
    -------
    WindProfile
    """
    h = sea.wind_reference_height
    if sea.wind_spectrum == "steady":
        return steady_profile(sea)
    zh = max(h, PROFILE_Z_FLOOR)
    if sea.wind_spectrum == "npd":
        u0 = npd_u0_from_reference(sea.wind_speed, zh)
        c = 5.73e-2 * math.sqrt(1.0 + 0.148 * abs(u0))
        e = _NPD_GUST_EXPONENT
        return WindProfile(PROFILE_LOG, u0, NPD_REFERENCE_HEIGHT, c, PROFILE_Z_FLOOR,
                           NPD_REFERENCE_HEIGHT, e, e, 1.0 / (zh / NPD_REFERENCE_HEIGHT) ** e)
    u10 = sea.wind_speed * (NPD_REFERENCE_HEIGHT / zh) ** API_PROFILE_EXPONENT
    low, high = 0.0, API_PROFILE_EXPONENT - 0.275
    zs = API_SURFACE_LAYER
    norm = 1.0 / ((min(zh, zs) / zs) ** low * (max(zh, zs) / zs) ** high)
    return WindProfile(PROFILE_POWER, u10, NPD_REFERENCE_HEIGHT, API_PROFILE_EXPONENT,
                       PROFILE_Z_FLOOR, zs, low, high, norm)


def profile_mean_speed(p: WindProfile, z: ArrayLike) -> float | NDArray[np.float64]:
    """Numpy reference of the closed-form mean speed of a :class:`WindProfile` [m/s].

    Parameters
    ----------
    p : WindProfile
        The profile parameters.
    z : float or array_like
        Height above the mean water level [m].
    """
    z = np.asarray(z, dtype=float)
    if np.any(np.isnan(z)):
        raise ValueError("the wind profile's z must not be NaN")
    zz = np.maximum(z, max(p.z_floor, 0.0))
    with np.errstate(divide="ignore"):
        if p.kind == PROFILE_POWER:
            u = (zz / p.z_ref) ** p.shape * p.u_ref
        else:
            u = p.u_ref * np.maximum(0.0, 1.0 + p.shape * np.log(zz / p.z_ref))
    return scalar_or_array(np.where(z > 0.0, u, 0.0))


def profile_gust_scale(p: WindProfile, z: ArrayLike) -> float | NDArray[np.float64]:
    """Numpy reference of the closed-form gust scale ``sigma_u(z) / sigma_u(h)`` [-].

    Parameters
    ----------
    p : WindProfile
        The profile parameters.
    z : float or array_like
        Height above the mean water level [m].
    """
    z = np.asarray(z, dtype=float)
    if np.any(np.isnan(z)):
        raise ValueError("gust_scale: z must not be NaN")
    zz = np.maximum(z, max(p.z_floor, 1e-300))
    b = p.gust_break
    s = p.gust_norm * (np.minimum(zz, b) / b) ** p.gust_low * (np.maximum(zz, b) / b) ** p.gust_high
    return scalar_or_array(np.where(z > 0.0, s, 0.0))


def mean_wind_speed(sea: SeaState, z: ArrayLike) -> float | NDArray[np.float64]:
    """1-hour mean wind speed ``U_mean(z)`` [m/s] of the sea state's profile (0 for ``z <= 0``).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    z : float or array_like
        Height above the mean water level [m].
    """
    return profile_mean_speed(wind_profile(sea), z)


def gust_scale(sea: SeaState, z: ArrayLike) -> float | NDArray[np.float64]:
    """Gust scale ``sigma_u(z) / sigma_u(h)`` [-] (1 at ``h``; 0 for ``"steady"``, ``z <= 0``).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    z : float or array_like
        Height above the mean water level [m].
    """
    return profile_gust_scale(wind_profile(sea), z)


# --------------------------------------------------------------------------------------------
# random-phase gust components
# --------------------------------------------------------------------------------------------
class GustComponents(NamedTuple):
    """Gust components at the reference height: ``u'(t) = sum a cos(omega t + phase)``."""

    omega: NDArray[np.float64]
    """Angular frequencies [rad/s] (increasing)."""
    amplitude: NDArray[np.float64]
    """Amplitudes [m/s]."""
    phase: NDArray[np.float64]
    """Phases [rad], in ``[0, 2 pi)``."""


def _band(sea: SeaState) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Geometric bin midpoints and widths [Hz] of the gust band."""
    n = sea.wind_components
    lo, hi = math.log(sea.wind_frequency_min), math.log(sea.wind_frequency_max)
    edges = np.exp(np.linspace(lo, hi, n + 1))
    return np.sqrt(edges[1:] * edges[:-1]), np.diff(edges)


def gust_spectrum(sea: SeaState, f: ArrayLike) -> float | NDArray[np.float64]:
    """Target one-sided gust spectrum at the reference height [m^2/s^2 / Hz] (0 if steady).

    Parameters
    ----------
    sea : SeaState
        The sea state (``wind_spectrum``, ``wind_speed`` at ``wind_reference_height``).
    f : float or array_like
        Frequency [Hz].
    """
    f = np.asarray(f, dtype=float)
    if not sea.has_gusts:
        return scalar_or_array(np.zeros(f.shape))
    zh = max(sea.wind_reference_height, PROFILE_Z_FLOOR)
    p = wind_profile(sea)
    if sea.wind_spectrum == "npd":
        return npd_spectrum(f, p.u_ref, zh)
    return api_spectrum(f, float(profile_mean_speed(p, zh)), zh)


def gust_components(sea: SeaState) -> GustComponents:
    """Random-phase gust components of a sea state (see the module docstring).

    Parameters
    ----------
    sea : SeaState
        The sea state.

    Returns
    -------
    GustComponents
        ``sea.wind_components`` components; empty arrays if ``sea.has_gusts`` is False
        (``"steady"`` or no wind): then no random numbers are drawn.
    """
    if not sea.has_gusts:
        empty = np.zeros(0)
        return GustComponents(empty, empty.copy(), empty.copy())
    f, df = _band(sea)
    amplitude = np.sqrt(2.0 * np.asarray(gust_spectrum(sea, f)) * df)
    rng = np.random.default_rng(np.random.SeedSequence(sea.seed, spawn_key=(GUST_STREAM,)))
    phase = rng.uniform(0.0, 2.0 * math.pi, f.size)
    return GustComponents(2.0 * math.pi * f, amplitude, phase)


def wind_speed_at(sea: SeaState, z: ArrayLike, t: ArrayLike,
                  components: GustComponents | None = None) -> float | NDArray[np.float64]:
    """Numpy reference of the wind ``U(z, t) = U_mean(z) + gust_scale(z) u'(t)`` [m/s].

    Parameters
    ----------
    sea : SeaState
        The sea state.
    z : float or array_like
        Height above the mean water level [m] (0 wind for ``z <= 0``).
    t : float or array_like
        Time [s]; broadcast with ``z``.
    components : GustComponents, optional
        Precomputed :func:`gust_components` of ``sea``.

    Returns
    -------
    float or ndarray
        Wind speed [m/s], signed along ``+y``, broadcast shape of ``z`` and ``t``.
    """
    z, t = np.broadcast_arrays(np.asarray(z, dtype=float), np.asarray(t, dtype=float))
    p = wind_profile(sea)
    comps = gust_components(sea) if components is None else components
    u = np.asarray(profile_mean_speed(p, z), dtype=float)
    if comps.omega.size:
        gust = np.cos(comps.omega * t[..., None] + comps.phase) @ comps.amplitude
        u = u + np.asarray(profile_gust_scale(p, z)) * gust
    return scalar_or_array(np.asarray(u, dtype=float))
