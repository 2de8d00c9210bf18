"""The Gymnasium environment of the single-tendon TLP (needs the ``env`` extra).

* :mod:`.core` — :class:`TLPEnv` and the registered entry point :func:`make_time_limited`;
* :mod:`.settings` — the validated keyword arguments (:class:`EnvSettings`) and defaults;
* :mod:`.observation` — the observation table (:data:`OBSERVATION`) and its scaling;
* :mod:`.reward` — reward terms, constraint cost and termination;
* :mod:`.action` — parsing the action;
* :mod:`.loggers` — telemetry and episode metadata for recorders;
* :mod:`.v1` — the defaults of the v1 benchmark;
* :mod:`.v2` — :class:`TLPEnvV2`, the v2 task (with :mod:`.fatigue`, :mod:`.sensors`);
* :mod:`.entry` — the entry points of the registered ids.

Registered ids (when :mod:`tlp_env` is imported with gymnasium installed):
``"tlp_env/StationKeeping-v0"`` (tensioner on) and ``"tlp_env/Passive-v0"`` (locked); the
v1 benchmark ``"tlp_env/StationKeeping-v1"`` and ``"tlp_env/Passive-v1"`` (:mod:`.v1`); v2
``"tlp_env/StationKeeping-v2"`` and ``"tlp_env/Passive-v2"`` (:mod:`.v2`).
"""

from __future__ import annotations

from .core import TLPEnv
from .entry import REGISTERED_STEPS, make_time_limited, make_v1, make_v2
from .loggers import CONTROL_KEYS
from .observation import INDEX as OBSERVATION_INDEX
from .observation import INDEX_V1 as OBSERVATION_INDEX_V1
from .observation import OBSERVATION, OBSERVATION_V1, ObservationEntry
from .sensors import INDEX_V2 as OBSERVATION_INDEX_V2
from .sensors import OBSERVATION_V2
from .settings import (
    DEFAULT_TENSIONER,
    ENV_ID_PASSIVE,
    ENV_ID_PASSIVE_V1,
    ENV_ID_PASSIVE_V2,
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    ENV_ID_STATION_KEEPING_V2,
    FAILURE_REASONS,
    OBS_CLIP,
    REWARD_WEIGHTS,
    REWARD_WEIGHTS_V1,
    REWARD_WEIGHTS_V2,
    TASKS,
    EnvSettings,
)
from .v1 import V1_EPISODE_SECONDS, v1_kwargs, v1_platform
from .v2 import V2_EPISODE_SECONDS, TLPEnvV2, v2_platform

__all__ = [
    "CONTROL_KEYS",
    "DEFAULT_TENSIONER",
    "ENV_ID_PASSIVE",
    "ENV_ID_PASSIVE_V1",
    "ENV_ID_PASSIVE_V2",
    "ENV_ID_STATION_KEEPING",
    "ENV_ID_STATION_KEEPING_V1",
    "ENV_ID_STATION_KEEPING_V2",
    "FAILURE_REASONS",
    "OBSERVATION",
    "OBSERVATION_INDEX",
    "OBSERVATION_INDEX_V1",
    "OBSERVATION_INDEX_V2",
    "OBSERVATION_V1",
    "OBSERVATION_V2",
    "OBS_CLIP",
    "REGISTERED_STEPS",
    "REWARD_WEIGHTS",
    "REWARD_WEIGHTS_V1",
    "REWARD_WEIGHTS_V2",
    "TASKS",
    "V1_EPISODE_SECONDS",
    "V2_EPISODE_SECONDS",
    "EnvSettings",
    "ObservationEntry",
    "TLPEnv",
    "TLPEnvV2",
    "make_time_limited",
    "make_v1",
    "make_v2",
    "v1_kwargs",
    "v1_platform",
    "v2_platform",
]
