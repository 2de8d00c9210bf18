"""Mean wind profile above the mean water level (eq 101).

Adrezin & Benaroya (1999), eq 101: the ``"steady"`` profile of :mod:`.gusts` (one
implementation of the power law, :func:`~tlp_env.sea.gusts.profile_mean_speed`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .gusts import profile_mean_speed, steady_profile
from .state import SeaState

__all__ = ["wind_velocity"]


def wind_velocity(sea: SeaState, z: ArrayLike) -> float | NDArray[np.float64]:
    """Mean wind speed at heights ``z`` above the mean water level (eq 101).

    ``U(z) = (z / h)^(1/n) U(h)`` with ``h = sea.wind_reference_height``,
    ``n = sea.wind_exponent`` and ``U(h) = sea.wind_speed``; ``U = 0`` for ``z <= 0``.

    Parameters
    ----------
    sea : SeaState
        The sea state.
    z : float or array_like
        Height above the mean water level [m].

    Returns
    -------
    float or ndarray
        Wind speed [m/s], signed along ``+y``, same shape as ``z``.
    """
    return profile_mean_speed(steady_profile(sea), z)
