"""The Gymnasium environment of the single-tendon TLP (needs the ``env`` extra).

* :mod:`.core` — :class:`TLPEnv` and the registered entry point :func:`make_time_limited`;
* :mod:`.settings` — the validated keyword arguments (:class:`EnvSettings`) and defaults;
* :mod:`.observation` — the observation table (:data:`OBSERVATION`) and its scaling;
* :mod:`.reward` — reward terms, constraint cost and termination;
* :mod:`.action` — parsing the action;
* :mod:`.loggers` — telemetry and episode metadata for recorders;
* :mod:`.v1` — the defaults of the v1 benchmark;
* :mod:`.v2` — :class:`TLPEnvV2`, the v2 task (with :mod:`.fatigue`, :mod:`.sensors`);
* :mod:`.entry` — the entry points of the registered ids;
* :mod:`.ids` — the ids, their versions and default horizons; :mod:`.registration`
  registers them;
* :mod:`.render` — the ``rgb_array`` frames and the rerun viewer.

The names below load their module at first use (PEP 562), so that :mod:`.registration`
and :mod:`.ids` import without gymnasium and the physics. The registered ids (when
:mod:`tlp_env` is imported with gymnasium installed) are listed in :mod:`.registration`.
"""

from __future__ import annotations

import importlib
from typing import Any

#: public name -> (submodule, name in it)
_LAZY: dict[str, tuple[str, str]] = {
    "TLPEnv": (".core", "TLPEnv"),
    "make_time_limited": (".entry", "make_time_limited"),
    "make_v1": (".entry", "make_v1"),
    "make_v2": (".entry", "make_v2"),
    "settings_of": (".entry", "settings_of"),
    "ENV_ID_PASSIVE": (".ids", "ENV_ID_PASSIVE"),
    "ENV_ID_PASSIVE_V1": (".ids", "ENV_ID_PASSIVE_V1"),
    "ENV_ID_PASSIVE_V2": (".ids", "ENV_ID_PASSIVE_V2"),
    "ENV_ID_STATION_KEEPING": (".ids", "ENV_ID_STATION_KEEPING"),
    "ENV_ID_STATION_KEEPING_V1": (".ids", "ENV_ID_STATION_KEEPING_V1"),
    "ENV_ID_STATION_KEEPING_V2": (".ids", "ENV_ID_STATION_KEEPING_V2"),
    "REGISTERED_STEPS": (".ids", "REGISTERED_STEPS"),
    "V1_EPISODE_SECONDS": (".ids", "V1_EPISODE_SECONDS"),
    "V2_EPISODE_SECONDS": (".ids", "V2_EPISODE_SECONDS"),
    "CONTROL_KEYS": (".loggers", "CONTROL_KEYS"),
    "OBSERVATION": (".observation", "OBSERVATION"),
    "OBSERVATION_V1": (".observation", "OBSERVATION_V1"),
    "ObservationEntry": (".observation", "ObservationEntry"),
    "OBSERVATION_V2": (".sensors", "OBSERVATION_V2"),
    "DEFAULT_TENSIONER": (".settings", "DEFAULT_TENSIONER"),
    "FAILURE_REASONS": (".settings", "FAILURE_REASONS"),
    "OBS_CLIP": (".settings", "OBS_CLIP"),
    "REWARD_WEIGHTS": (".settings", "REWARD_WEIGHTS"),
    "REWARD_WEIGHTS_V1": (".settings", "REWARD_WEIGHTS_V1"),
    "REWARD_WEIGHTS_V2": (".settings", "REWARD_WEIGHTS_V2"),
    "TASKS": (".settings", "TASKS"),
    "EnvSettings": (".settings", "EnvSettings"),
    "v1_kwargs": (".v1", "v1_kwargs"),
    "v1_platform": (".v1", "v1_platform"),
    "TLPEnvV2": (".v2", "TLPEnvV2"),
    "v2_platform": (".v2", "v2_platform"),
    "OBSERVATION_INDEX": (".observation", "INDEX"),
    "OBSERVATION_INDEX_V1": (".observation", "INDEX_V1"),
    "OBSERVATION_INDEX_V2": (".sensors", "INDEX_V2"),
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module, __name__), attr)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
