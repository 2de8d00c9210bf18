"""Gusty wind: NPD (Froya) and API mean profiles and random-phase gusts at each height.

One-point, along-wind (``+y``) turbulence, from the standard's spectrum at each height ``z``
above the mean water level and with the same phases at every height (fully coherent over the
hull's height, as the Froya coherence of ISO 19901-1 A.7 / DNV-RP-C205 2.3.2.13 gives at the
frequencies of the slow surge):

    ``U(z, t) = U_mean(z) + u'(z, t)``,  ``u'(z, t) = sum_k a_k(z) cos(2 pi f_k t + phi_k)``,

``a_k(z) = sqrt(2 S(f_k, z) df_k)`` [m/s], ``S(f, z)`` [m^2/s^2/Hz] the NPD or API spectrum
(:mod:`.wind_spectra` gives the formulas and their sources). The gusts that load the hull hold
the band ``[wind_frequency_min, wind_frequency_max]``; the standard's point wind
(:func:`wind_speed_at` with ``tail=True``) adds the tail above it (:func:`tail_components`).
``docs/sea.md`` ("Gusty wind") gives the coherence, the band and the tail, the discretisation
and the gust levels of the time integration with their accuracy.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .common import scalar_or_array
from .state import SeaState
from .wind_spectra import (
    API_PROFILE_EXPONENT,
    NPD_REFERENCE_HEIGHT,
    api_spectrum,
    api_variance_above,
    npd_profile_coefficient,
    npd_spectrum,
    npd_u0_from_reference,
    npd_variance_above,
)

__all__ = [
    "GUST_STREAM",
    "LEVEL_RATIO",
    "PROFILE_LOG",
    "PROFILE_POWER",
    "PROFILE_Z_FLOOR",
    "TAIL_COMPONENTS",
    "TAIL_SPAN",
    "GustComponents",
    "GustLevels",
    "WindProfile",
    "gust_components",
    "gust_levels",
    "gust_spectrum",
    "level_components",
    "mean_wind_speed",
    "point_spectrum",
    "profile_mean_speed",
    "steady_profile",
    "tail_components",
    "variance_above",
    "wind_profile",
    "wind_speed_at",
]

PROFILE_POWER = 0
"""``WindProfile.kind`` of a power law ``U = u_ref (z / z_ref)^shape``."""

PROFILE_LOG = 1
"""``WindProfile.kind`` of the NPD log law ``U = u_ref max(0, 1 + shape ln(z / z_ref))``."""

PROFILE_Z_FLOOR = 1.0
"""Height [m] below which the NPD and API profiles and spectra take their value at this
height: the formulas are fitted above the wave zone and the log law diverges at ``z -> 0``."""

GUST_STREAM = 1
"""``spawn_key`` of the gust phases' random stream: ``SeedSequence(seed, spawn_key=(1,))``."""

LEVEL_RATIO = 2.0
"""Target ratio of consecutive gust levels' heights [-] (:func:`gust_levels`)."""

TAIL_COMPONENTS = 40
"""Components of the point wind's tail above the band [-]."""

TAIL_SPAN = 100.0
"""The tail's components span ``[f_max, TAIL_SPAN f_max]`` [-]; the variance above is added
to the last one (API, 10 m, 40 m/s: 1.1 % of the variance above 50 Hz)."""


# --------------------------------------------------------------------------------------------
# mean profile as plain parameters (for a numba kernel)
# --------------------------------------------------------------------------------------------
class WindProfile(NamedTuple):
    """Mean wind profile of a sea state as plain numbers (kernel-ready).

    For ``z > 0`` with ``zz = max(z, z_floor)``: ``kind == PROFILE_POWER``:
    ``u_ref (zz / z_ref)^shape``; ``kind == PROFILE_LOG``: ``u_ref max(0, 1 + shape ln(zz /
    z_ref))``; 0 for ``z <= 0`` (no wind below the mean water level).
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


def steady_profile(sea: SeaState) -> WindProfile:
    """Eq 101, ``U(h) (z/h)^(1/n)`` with ``h = sea.wind_reference_height``, ``n =
    sea.wind_exponent`` and ``U(h) = sea.wind_speed``, as a :class:`WindProfile` (the
    ``"steady"`` profile; :func:`~tlp_env.sea.wind.wind_velocity` evaluates it whatever the
    sea state's wind spectrum)."""
    h = sea.wind_reference_height
    return WindProfile(PROFILE_POWER, sea.wind_speed, h, 1.0 / sea.wind_exponent, 0.0)


def wind_profile(sea: SeaState) -> WindProfile:
    """The mean profile of ``sea`` as a :class:`WindProfile`.

    ``"steady"``: eq 101 (exactly :func:`~tlp_env.sea.wind.wind_velocity`). ``"npd"``: the
    NPD log profile through ``U(h)`` (``U0`` from :func:`npd_u0_from_reference`). ``"api"``:
    the API 1/8 power law through ``U(h)``.

    Parameters
    ----------
    sea : SeaState
        The sea state.

    Returns
    -------
    WindProfile
    """
    if sea.wind_spectrum == "steady":
        return steady_profile(sea)
    zh = max(sea.wind_reference_height, PROFILE_Z_FLOOR)
    if sea.wind_spectrum == "npd":
        u0 = npd_u0_from_reference(sea.wind_speed, zh)
        return WindProfile(PROFILE_LOG, u0, NPD_REFERENCE_HEIGHT, npd_profile_coefficient(u0),
                           PROFILE_Z_FLOOR)
    u10 = sea.wind_speed * (NPD_REFERENCE_HEIGHT / zh) ** API_PROFILE_EXPONENT
    return WindProfile(PROFILE_POWER, u10, NPD_REFERENCE_HEIGHT, API_PROFILE_EXPONENT,
                       PROFILE_Z_FLOOR)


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


# --------------------------------------------------------------------------------------------
# the standard's spectrum at a height
# --------------------------------------------------------------------------------------------
def _height(z: float) -> float:
    return max(float(z), PROFILE_Z_FLOOR)


def _at_height(sea: SeaState, z: float, npd: Any, api: Any, first: Any) -> Any:
    """``npd(first, U0, z)`` or ``api(first, U(z), z)``, the standard's relation of ``sea``
    at the height ``z`` [m] floored at :data:`PROFILE_Z_FLOOR` (``U0``, ``U(z)`` [m/s])."""
    zz = _height(z)
    p = wind_profile(sea)
    if sea.wind_spectrum == "npd":
        return npd(first, p.u_ref, zz)
    return api(first, float(profile_mean_speed(p, zz)), zz)


def point_spectrum(sea: SeaState, f: ArrayLike, z: float) -> float | NDArray[np.float64]:
    """The standard's one-sided gust spectrum at height ``z`` [m^2/s^2 / Hz] (0 if steady).

    ``"npd"``: :func:`npd_spectrum` with the profile's ``U0``; ``"api"``:
    :func:`api_spectrum` with the mean speed at ``z``; below :data:`PROFILE_Z_FLOOR` the
    value at the floor.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    f : float or array_like
        Frequency [Hz], ``>= 0``.
    z : float
        Height above the mean water level [m], ``> 0``.
    """
    f = np.asarray(f, dtype=float)
    if not sea.has_gusts:
        return scalar_or_array(np.zeros(f.shape))
    return _at_height(sea, z, npd_spectrum, api_spectrum, f)


def variance_above(sea: SeaState, f: float, z: float) -> float:
    """Variance of :func:`point_spectrum` above ``f`` [m^2/s^2] (``f = 0``: all of it).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    f : float
        Frequency [Hz], ``>= 0``.
    z : float
        Height above the mean water level [m], ``> 0``.
    """
    if not sea.has_gusts:
        return 0.0
    return _at_height(sea, z, npd_variance_above, api_variance_above, f)


def gust_spectrum(sea: SeaState, f: ArrayLike) -> float | NDArray[np.float64]:
    """:func:`point_spectrum` at the reference height ``sea.wind_reference_height``.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    f : float or array_like
        Frequency [Hz].
    """
    return point_spectrum(sea, f, sea.wind_reference_height)


# --------------------------------------------------------------------------------------------
# gust levels and random-phase components
# --------------------------------------------------------------------------------------------
class GustLevels(NamedTuple):
    """Geometric grid of gust levels ``z_l = z0 ratio^l``, ``l = 0 .. count - 1`` [m]."""

    z0: float
    """Lowest level [m] (at or below :data:`PROFILE_Z_FLOOR`)."""
    ratio: float
    """Ratio of consecutive levels [-] (about :data:`LEVEL_RATIO`)."""
    count: int
    """Number of levels [-] (>= 2)."""
    reference: int
    """Index of the level at the reference height ``sea.wind_reference_height``."""

    @property
    def heights(self) -> NDArray[np.float64]:
        """The levels' heights above the mean water level [m]."""
        return self.z0 * self.ratio ** np.arange(self.count, dtype=float)


def gust_levels(sea: SeaState, anchor: float | None = None, z_max: float = 0.0) -> GustLevels:
    """The gust levels of the time integration: a geometric grid through the reference
    height ``h`` and ``anchor`` (the topsides' height) that spans ``[PROFILE_Z_FLOOR,
    z_max]``.

    The ratio is ``(anchor / h)^(1/k)`` with ``k`` the smallest integer that makes it at
    most :data:`LEVEL_RATIO` (``LEVEL_RATIO`` without an anchor or with the anchor within
    5 % of ``h``); its lowest level is at or below the floor, its highest at or above ``z_max``
    (beyond them the kernel holds the end values).

    Parameters
    ----------
    sea : SeaState
        The sea state (``wind_reference_height``).
    anchor : float, optional
        A second height [m] to put on the grid (``> 0``).
    z_max : float
        Highest height [m] the wind acts at.

    Returns
    -------
    GustLevels
    """
    h = _height(sea.wind_reference_height)
    ratio = LEVEL_RATIO
    if anchor is not None and anchor > 0.0:
        span = abs(math.log(_height(anchor) / h))
        if span > math.log(1.05):
            ratio = math.exp(span / max(1, math.ceil(span / math.log(LEVEL_RATIO) - 1e-9)))
    ln_r = math.log(ratio)
    below = max(math.ceil(math.log(h / PROFILE_Z_FLOOR) / ln_r - 1e-9), 1)
    top = max(h, _height(z_max), _height(anchor or h))
    above = max(math.ceil(math.log(top / h) / ln_r - 1e-9), 1)
    return GustLevels(h / ratio**below, ratio, below + above + 1, below)


class GustComponents(NamedTuple):
    """Gust components at heights: ``u'(z_l, t) = sum_k a[l, k] cos(omega_k t + phi_k)``."""

    omega: NDArray[np.float64]
    """Angular frequencies [rad/s] (increasing)."""
    amplitude: NDArray[np.float64]
    """Amplitudes [m/s], shape ``(heights, components)``."""
    phase: NDArray[np.float64]
    """Phases [rad], in ``[0, 2 pi)`` (the same at every height: full coherence)."""
    heights: NDArray[np.float64]
    """The heights ``z_l`` [m] of the amplitudes' rows."""


def _log_bins(lo: float, hi: float, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Geometric bin midpoints and widths [Hz] of ``n`` log-uniform bins of ``[lo, hi]``."""
    edges = np.exp(np.linspace(math.log(lo), math.log(hi), n + 1))
    return np.sqrt(edges[1:] * edges[:-1]), np.diff(edges)


def _phases(sea: SeaState, n_tail: int = 0) -> NDArray[np.float64]:
    rng = np.random.default_rng(np.random.SeedSequence(sea.seed, spawn_key=(GUST_STREAM,)))
    band = rng.uniform(0.0, 2.0 * math.pi, sea.wind_components)
    return rng.uniform(0.0, 2.0 * math.pi, n_tail) if n_tail else band


def _components(sea: SeaState, heights: ArrayLike | None, f_lo: float, f_hi: float, n: int,
                tail: bool) -> GustComponents:
    """``n`` components on log bins of ``[f_lo, f_hi]`` [Hz] at ``heights`` [m] (0 at heights
    ``<= 0``); ``tail``: the last one also carries the variance above ``f_hi`` and the phases
    are drawn after the band's."""
    z = np.atleast_1d(np.asarray(sea.wind_reference_height if heights is None else heights,
                                 dtype=float))
    if z.ndim != 1 or np.any(~np.isfinite(z)):
        raise ValueError(f"gust heights must be a 1-D array of finite heights [m], got {z!r}")
    if not sea.has_gusts:
        return GustComponents(np.zeros(0), np.zeros((z.size, 0)), np.zeros(0), z)
    f, df = _log_bins(f_lo, f_hi, n)
    amp = np.zeros((z.size, f.size))
    for i, zz in enumerate(z):
        if zz > 0.0:
            var = 2.0 * np.asarray(point_spectrum(sea, f, zz)) * df
            if tail:
                var[-1] += 2.0 * variance_above(sea, f_hi, zz)
            amp[i] = np.sqrt(var)
    return GustComponents(2.0 * math.pi * f, amp, _phases(sea, n if tail else 0), z)


def gust_components(sea: SeaState, heights: ArrayLike | None = None) -> GustComponents:
    """Random-phase components of the gust band at ``heights``.

    ``sea.wind_components`` components at the geometric midpoints of log-uniform bins of
    ``[wind_frequency_min, wind_frequency_max]``, phases uniform in ``[0, 2 pi)`` from
    ``default_rng(SeedSequence(sea.seed, spawn_key=(GUST_STREAM,)))``.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    heights : float or array_like, optional
        Heights above the mean water level [m] (default: ``sea.wind_reference_height``);
        0 amplitudes at heights ``<= 0``.

    Returns
    -------
    GustComponents
        ``sea.wind_components`` components; none if ``sea.has_gusts`` is False (``"steady"``
        or no wind): then no random numbers are drawn.
    """
    return _components(sea, heights, sea.wind_frequency_min, sea.wind_frequency_max,
                       sea.wind_components, tail=False)


def level_components(sea: SeaState, levels: GustLevels) -> GustComponents:
    """:func:`gust_components` at the gust levels, for the kernel's interpolation in
    ``ln z``: a level below :data:`PROFILE_Z_FLOOR` gets the amplitudes extrapolated
    linearly in ``ln z`` from the floor and the next level, so that the interpolated gust
    is the standard's at the floor (and held below it).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    levels : GustLevels
        The grid (:func:`gust_levels`).
    """
    z = levels.heights
    comps = gust_components(sea, z)
    if comps.omega.size and z[0] < PROFILE_Z_FLOOR < z[1]:
        floor = gust_components(sea, PROFILE_Z_FLOOR).amplitude[0]
        w = math.log(z[1] / z[0]) / math.log(z[1] / PROFILE_Z_FLOOR)
        comps.amplitude[0] = comps.amplitude[1] + w * (floor - comps.amplitude[1])
    return comps


def tail_components(sea: SeaState, heights: ArrayLike | None = None) -> GustComponents:
    """The point wind's tail above the band at ``heights``: :data:`TAIL_COMPONENTS`
    components on log bins of ``[f_max, TAIL_SPAN f_max]``, the last one also carrying the
    variance above ``TAIL_SPAN f_max`` (:func:`variance_above`); phases from the gust
    stream after the band's.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    heights : float or array_like, optional
        Heights above the mean water level [m] (default: ``sea.wind_reference_height``).

    Returns
    -------
    GustComponents
    """
    f_max = sea.wind_frequency_max
    return _components(sea, heights, f_max, TAIL_SPAN * f_max, TAIL_COMPONENTS, tail=True)


def wind_speed_at(sea: SeaState, z: ArrayLike, t: ArrayLike,
                  tail: bool = True) -> float | NDArray[np.float64]:
    """Numpy reference of the wind ``U(z, t) = U_mean(z) + u'(z, t)`` [m/s].

    Parameters
    ----------
    sea : SeaState
        The sea state.
    z : float or array_like
        Height above the mean water level [m] (0 wind for ``z <= 0``).
    t : float or array_like
        Time [s]; broadcast with ``z``.
    tail : bool
        Add the tail above the band (:func:`tail_components`): the standard's point wind.
        False: the band only, the wind that loads the hull in the time integration.

    Returns
    -------
    float or ndarray
        Wind speed [m/s], signed along ``+y``, broadcast shape of ``z`` and ``t``.
    """
    z, t = np.broadcast_arrays(np.asarray(z, dtype=float), np.asarray(t, dtype=float))
    u = np.asarray(mean_wind_speed(sea, z), dtype=float).copy()
    if not sea.has_gusts:
        return scalar_or_array(u)
    heights, index = np.unique(z, return_inverse=True)
    index = index.reshape(z.shape)
    parts = [gust_components(sea, heights)] + ([tail_components(sea, heights)] if tail else [])
    for comps in parts:
        for i in range(heights.size):
            at = index == i
            arg = comps.omega * t[at][:, None] + comps.phase
            u[at] += np.cos(arg) @ comps.amplitude[i]
    return scalar_or_array(u)
