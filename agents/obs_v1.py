"""Helpers shared by the v1 controllers: the v1 observation as a batch, filter restarts.

Imports numpy and :mod:`tlp_env.env` (the v1 observation table and settings).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tlp_env.env.observation import OBSERVATION_V1, Observer
from tlp_env.env.settings import EnvSettings
from tlp_env.env.v1 import v1_kwargs

__all__ = ["N_OBS", "SCALE", "WATCH_CIRCLE", "batch_v1", "restart"]

_SETTINGS = EnvSettings.from_kwargs(**v1_kwargs())
#: The watch circle [m] of the default v1 env (5 % of the 450 m depth; the scale of the
#: observation "surge").
WATCH_CIRCLE = _SETTINGS.watch_circle
#: The divisor of each v1 observation entry (``obs = (value - offset) / SCALE``), as the
#: default v1 env scales them (:class:`tlp_env.env.observation.Observer`).
SCALE = Observer(_SETTINGS, OBSERVATION_V1).scale
#: Entries of the v1 observation.
N_OBS = len(OBSERVATION_V1)

def batch_v1(obs: Any) -> tuple[np.ndarray, bool]:
    """Observations as an ``(n, 14)`` float array and whether the input was a single one."""
    arr = np.asarray(obs, dtype=np.float64)
    if arr.ndim == 1:
        arr, single = arr[None, :], True
    elif arr.ndim == 2:
        single = False
    else:
        raise ValueError(f"observations must have shape ({N_OBS},) or (n, {N_OBS}), "
                         f"got {arr.shape}")
    if arr.shape[1] != N_OBS:
        raise ValueError(f"v1 observations have {N_OBS} entries, got {arr.shape[1]}")
    return arr, single


def restart(state: Any, fresh: np.ndarray, episode_start: Any) -> np.ndarray:
    """The filter state: ``fresh`` where there is no state or an episode starts."""
    if state is None:
        return fresh.copy()
    st = np.array(state, dtype=np.float64)
    if st.shape != fresh.shape:
        raise ValueError(f"state must have shape {fresh.shape}, got {st.shape}")
    if episode_start is not None:
        start = np.asarray(episode_start, dtype=bool).reshape(-1)
        st = np.where(start[:, None] if st.ndim == 2 else start, fresh, st)
    return st


