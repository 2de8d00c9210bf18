"""Current profile over the water column (eq 102) and its split into tidal and wind parts.

Adrezin & Benaroya (1999), eq 102. Numpy and the standard library only.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .common import check_depth, scalar_or_array
from .state import SeaState

__all__ = ["current_profile_parts", "current_velocity"]


def _profile_parts(sea: SeaState, x: ArrayLike, depth: float,
                   caller: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    d = float(check_depth(depth))
    x = np.asarray(x, dtype=float)
    if np.any(~(x >= 0.0)):
        raise ValueError(f"{caller}: x (height above the seabed) must be >= 0 m")
    if sea.current_profile == "uniform":
        return np.ones(x.shape), np.full(x.shape, sea.current_wind)
    xi = np.minimum(x / d, 1.0)
    return xi ** (1.0 / 7.0), xi * sea.current_wind


def current_velocity(sea: SeaState, x: ArrayLike, depth: float) -> float | NDArray[np.float64]:
    """Steady current speed at heights ``x`` above the seabed.

    ``"power"`` profile (eq 102): ``u_c(x) = (x/d)^(1/7) u_t + (x/d) u_w``;
    ``"uniform"``: ``u_t + u_w``. The current is constant above the mean water level:
    ``x > d`` takes the surface value ``u_t + u_w``.

    Parameters
    ----------
    sea : SeaState
        Supplies ``current_tidal`` ``u_t``, ``current_wind`` ``u_w`` [m/s] and
        ``current_profile``.
    x : float or array_like
        Height above the seabed [m], ``>= 0``.
    depth : float
        Water depth ``d`` [m], finite and ``> 0``.

    Returns
    -------
    float or ndarray
        Current speed [m/s], signed along ``+y``, same shape as ``x``.

    Raises
    ------
    ValueError
        If any ``x`` is negative or NaN, or ``depth`` is invalid.
    """
    factor, wind = _profile_parts(sea, x, depth, "current_velocity")
    return scalar_or_array(factor * sea.current_tidal + wind)


def current_profile_parts(sea: SeaState, x: ArrayLike,
                          depth: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The two parts of eq 102 such that ``u_c(x, t) = tidal_factor u_t(t) + wind_part``.

    ``"power"``: ``tidal_factor = (x/d)^(1/7)``, ``wind_part = (x/d) u_w`` (``x > d`` as at
    the surface); ``"uniform"``: 1 and ``u_w``. With ``u_t = current_tidal`` this is
    :func:`current_velocity` (which is computed from it). The time-varying ``u_t(t)``:
    :mod:`tlp_env.sea.current_variation`.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    x : float or array_like
        Height above the seabed [m], ``>= 0``.
    depth : float
        Water depth ``d`` [m], finite and ``> 0``.

    Returns
    -------
    tidal_factor, wind_part : ndarray
        [-] and [m/s], the shape of ``x``.
    """
    return _profile_parts(sea, x, depth, "current_profile_parts")
