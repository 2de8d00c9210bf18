"""Constants and small array helpers shared by the modules of :mod:`tlp_env.sea`.

Standard library and numpy only.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..base.validation import check_real

__all__ = ["G_DEFAULT"]

G_DEFAULT = 9.81
"""Default gravitational acceleration [m/s^2]."""


def scalar_or_array(a: NDArray[np.float64]) -> float | NDArray[np.float64]:
    """Return a 0-d array as a numpy scalar and any other array unchanged."""
    return a[()] if a.ndim == 0 else a


def check_gravity(name: str, g: Any) -> float:
    """Return the gravitational acceleration ``g`` [m/s^2] as a float if finite and ``> 0``."""
    return float(check_real(name, g, gt=0.0, unit="m/s^2"))


def check_depth(depth: Any, *, allow_inf: bool = False) -> NDArray[np.float64]:
    """Validate a water depth [m] (scalar or array, ``> 0``) and return it as a float array.

    ``numpy.inf`` (deep water) is accepted only with ``allow_inf``.
    """
    d = np.asarray(depth, dtype=float)
    bad = np.isnan(d) | (d <= 0.0)
    if not allow_inf:
        bad |= np.isinf(d)
    if np.any(bad):
        rng = "> 0 m" if allow_inf else "finite and > 0 m"
        raise ValueError(f"depth must be {rng}, got {depth!r}")
    return d


PM_ALPHA = 0.0081
"""Phillips constant of the one-parameter Pierson-Moskowitz spectrum, ``A0 = PM_ALPHA g^2``
(eq 94) [-]."""

PM_B_COEFFICIENT = 3.11
"""Numerator of ``B = 3.11 / Hs^2`` (eq 95) [m^2/s^4]."""
