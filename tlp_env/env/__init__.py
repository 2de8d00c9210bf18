"""The Gymnasium environment of the single-tendon TLP (needs the ``env`` extra).

* :mod:`.core` — :class:`TLPEnv` and the registered entry point :func:`make_time_limited`;
* :mod:`.settings` — the validated keyword arguments (:class:`EnvSettings`) and defaults;
* :mod:`.observation` — the observation table (:data:`OBSERVATION`) and its scaling;
* :mod:`.reward` — reward terms, constraint cost and termination;
* :mod:`.action` — parsing the action;
* :mod:`.loggers` — telemetry and episode metadata for recorders;
* :mod:`.v1` — the defaults of the v1 benchmark.

Registered ids (when :mod:`tlp_env` is imported with gymnasium installed):
``"tlp_env/StationKeeping-v0"`` (tensioner on) and ``"tlp_env/Passive-v0"`` (locked); the
v1 benchmark ``"tlp_env/StationKeeping-v1"`` and ``"tlp_env/Passive-v1"`` (:mod:`.v1`).
"""

from __future__ import annotations

from .core import TLPEnv, make_time_limited, make_v1
from .loggers import CONTROL_KEYS
from .observation import INDEX as OBSERVATION_INDEX
from .observation import INDEX_V1 as OBSERVATION_INDEX_V1
from .observation import OBSERVATION, OBSERVATION_V1, ObservationEntry
from .settings import (
    DEFAULT_TENSIONER,
    ENV_ID_PASSIVE,
    ENV_ID_PASSIVE_V1,
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    FAILURE_REASONS,
    OBS_CLIP,
    REWARD_WEIGHTS,
    REWARD_WEIGHTS_V1,
    TASKS,
    EnvSettings,
)
from .v1 import V1_EPISODE_SECONDS, v1_kwargs, v1_platform

__all__ = [
    "CONTROL_KEYS",
    "DEFAULT_TENSIONER",
    "ENV_ID_PASSIVE",
    "ENV_ID_PASSIVE_V1",
    "ENV_ID_STATION_KEEPING",
    "ENV_ID_STATION_KEEPING_V1",
    "FAILURE_REASONS",
    "OBSERVATION",
    "OBSERVATION_INDEX",
    "OBSERVATION_INDEX_V1",
    "OBSERVATION_V1",
    "OBS_CLIP",
    "REWARD_WEIGHTS",
    "REWARD_WEIGHTS_V1",
    "TASKS",
    "V1_EPISODE_SECONDS",
    "EnvSettings",
    "ObservationEntry",
    "TLPEnv",
    "make_time_limited",
    "make_v1",
    "v1_kwargs",
    "v1_platform",
]
