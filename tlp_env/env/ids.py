"""The Gymnasium ids of tlp_env and their default horizons (imports nothing).

Registering the ids (:mod:`.registration`) reads only this module, so that ``import
tlp_env`` registers them without loading the physics; the environment reads the same names.
"""

from __future__ import annotations

__all__ = [
    "ENV_ID_PASSIVE",
    "ENV_ID_PASSIVE_V1",
    "ENV_ID_PASSIVE_V2",
    "ENV_ID_STATION_KEEPING",
    "ENV_ID_STATION_KEEPING_V1",
    "ENV_ID_STATION_KEEPING_V2",
    "REGISTERED_STEPS",
    "V1_EPISODE_SECONDS",
    "V2_EPISODE_SECONDS",
    "VERSIONS",
]

ENV_ID_STATION_KEEPING = "tlp_env/StationKeeping-v0"
"""Gymnasium id of the actuated environment."""
ENV_ID_PASSIVE = "tlp_env/Passive-v0"
"""Gymnasium id of the passive platform (locked tensioner; the action has no effect)."""
ENV_ID_STATION_KEEPING_V1 = "tlp_env/StationKeeping-v1"
"""Gymnasium id of the v1 benchmark (site climate with storms and eddies, gusts, drift)."""
ENV_ID_PASSIVE_V1 = "tlp_env/Passive-v1"
"""Gymnasium id of the v1 benchmark's passive platform."""
ENV_ID_STATION_KEEPING_V2 = "tlp_env/StationKeeping-v2"
"""Gymnasium id of v2 (reward and cost apart, fatigue, realistic sensing; docs/env.md, v2)."""
ENV_ID_PASSIVE_V2 = "tlp_env/Passive-v2"
"""Gymnasium id of v2's passive platform."""

V1_EPISODE_SECONDS = 3600.0
"""Episode length of v1 [s] (1 h: 31 surge periods)."""
V2_EPISODE_SECONDS = 3600.0
"""Episode length of v2 [s] (1 h, as v1: 31 periods of the 117 s surge mode)."""

#: Each id's version (the ``task`` and the entry point of :mod:`.registration`) and whether
#: its tensioner acts (``actuation``), in the order of registration.
VERSIONS: dict[str, tuple[str, bool]] = {
    ENV_ID_STATION_KEEPING: ("v0", True), ENV_ID_PASSIVE: ("v0", False),
    ENV_ID_STATION_KEEPING_V1: ("v1", True), ENV_ID_PASSIVE_V1: ("v1", False),
    ENV_ID_STATION_KEEPING_V2: ("v2", True), ENV_ID_PASSIVE_V2: ("v2", False),
}

#: The time limit registered for each id [control steps] (the default horizon at the
#: default 1 s control step).
_EPISODE_SECONDS = {"v0": 600.0, "v1": V1_EPISODE_SECONDS, "v2": V2_EPISODE_SECONDS}
REGISTERED_STEPS: dict[str, int] = {env_id: round(_EPISODE_SECONDS[version])
                                    for env_id, (version, _) in VERSIONS.items()}
