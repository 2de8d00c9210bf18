"""The v1 observation's scaling as the preview oracle (:mod:`agents.oracle`) reads it.

The controllers find their readings through :mod:`agents.observations` (every version);
``batch_v1`` and ``restart`` are its :func:`~agents.observations.batch` of v1 and
:func:`~agents.observations.restart`. Imports numpy and :mod:`tlp_env.env`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tlp_env.env.observation import OBSERVATION_V1, Observer
from tlp_env.env.settings import EnvSettings
from tlp_env.env.v1 import v1_kwargs

from .observations import batch, layout, restart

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
    """Observations as an ``(n, 14)`` float array and whether the input was a single one
    (:func:`agents.observations.batch` of the v1 layout)."""
    return batch(obs, layout("v1"))
