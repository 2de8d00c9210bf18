"""From the physics' coordinates to the viewers' frame (numpy only).

The physics uses ``x`` up from the anchor and ``y`` horizontal along the waves; viewers
(Foxglove, rerun) expect ``Z`` up. The ``anchor`` frame of a recording therefore has

* ``X`` = physics ``+y`` (horizontal, the wave direction) [m],
* ``Z`` = physics ``+x`` (up from the anchor; the mean water level is at ``Z = depth``) [m],
* ``Y = Z x X`` (lateral, unused: the model is planar).

Pitch (the hull axis turned from vertical towards ``+y``) is a rotation of ``+pitch`` about
``Y``. The ``hull`` frame sits at the keel pin, ``(surge, 0, L)`` with
``L = tendon.length - setdown``, its ``Z`` along the hull axis.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "hull_translation",
    "pitch_quaternion",
    "ramp",
    "tendon_points",
    "water_profile",
]


def pitch_quaternion(pitch: Any) -> np.ndarray:
    """Quaternions ``(x, y, z, w)`` of a rotation by ``pitch`` [rad] about ``Y``.

    Parameters
    ----------
    pitch : float or array_like (n,)
        Hull pitch [rad].

    Returns
    -------
    ndarray (..., 4)
    """
    p = np.asarray(pitch, dtype=float)
    q = np.zeros((*p.shape, 4))
    q[..., 1] = np.sin(0.5 * p)
    q[..., 3] = np.cos(0.5 * p)
    return q


def hull_translation(surge: Any, setdown: Any, tendon_length: float) -> np.ndarray:
    """Keel-pin positions ``(surge, 0, tendon_length - setdown)`` [m] in the anchor frame."""
    s = np.asarray(surge, dtype=float)
    out = np.zeros((*s.shape, 3))
    out[..., 0] = s
    out[..., 2] = tendon_length - np.asarray(setdown, dtype=float)
    return out


def tendon_points(x: Any, y: Any) -> np.ndarray:
    """Tendon node positions ``(y, 0, x)`` [m] in the anchor frame.

    Parameters
    ----------
    x, y : array_like (..., nodes)
        Node heights above the anchor and lateral displacements [m].
    """
    x = np.asarray(x, dtype=float)
    out = np.zeros((*x.shape, 3))
    out[..., 0] = y
    out[..., 2] = x
    return out


def ramp(t: Any, duration: float) -> np.ndarray:
    """The half-cosine wave ramp ``r(t)`` [-] at times ``t`` [s] (1 after ``duration`` [s]):
    the numpy version, for arrays, of ``tlp_env.physics.kinematics.ramp_factor`` (the one the
    physics uses)."""
    t = np.asarray(t, dtype=float)
    if duration <= 0.0:
        return np.ones_like(t)
    r = 0.5 * (1.0 - np.cos(math.pi * np.clip(t, 0.0, duration) / duration))
    return np.where(t >= duration, 1.0, r)


def water_profile(sea_state: dict[str, Any], config: dict[str, Any], times: Any,
                  y: Any, *, max_block: int = 2_000_000) -> np.ndarray:
    """Ramped linear-wave surface elevation ``eta(y, t)`` [m] above the mean water level.

    Parameters
    ----------
    sea_state : dict
        ``SeaState.to_dict()``.
    config : dict
        ``TLPConfig.to_dict()`` (water depth, gravity, ramp duration).
    times : array_like (n,)
        Simulated times [s].
    y : array_like (m,)
        Horizontal positions [m] along the wave direction.
    max_block : int
        Largest ``n x m x components`` evaluated at once (memory bound).

    Returns
    -------
    ndarray (n, m)
        Zero without waves.
    """
    from tlp_env.sea import SeaState, wave_components

    times = np.asarray(times, dtype=float)
    y = np.asarray(y, dtype=float)
    out = np.zeros((times.shape[0], y.shape[0]))
    sea = SeaState.from_dict(sea_state)
    if not sea.has_waves:
        return out
    site = config["site"]
    comps = wave_components(sea, float(site["depth"]), float(site.get("gravity", 9.81)))
    ky = comps.k[None, :] * y[:, None] + comps.phase[None, :]  # (m, N)
    ncomp = comps.n_components
    rows = max(1, max_block // max(1, y.shape[0] * ncomp))
    for i0 in range(0, times.shape[0], rows):
        t = times[i0:i0 + rows]
        theta = ky[None, :, :] - comps.omega[None, None, :] * t[:, None, None]
        out[i0:i0 + rows] = np.cos(theta) @ comps.amplitude
    ramp_duration = float(config.get("numerics", {}).get("ramp_duration", 0.0))
    return out * ramp(times, ramp_duration)[:, None]
