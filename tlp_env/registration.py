"""Registers the Gymnasium ids of :class:`tlp_env.env.TLPEnv` (imported by :mod:`tlp_env`
when gymnasium is installed).

* ``"tlp_env/StationKeeping-v0"``: the tensioner acts.
* ``"tlp_env/Passive-v0"``: the passive platform (``actuation=False``).
* ``"tlp_env/StationKeeping-v1"``, ``"tlp_env/Passive-v1"``: the v1 benchmark
  (:mod:`tlp_env.env.v1`: site climate with storms and eddies, gusts, drift, 1 h episodes).
* ``"tlp_env/StationKeeping-v2"``, ``"tlp_env/Passive-v2"``: v2 (:mod:`tlp_env.env.v2`).

Every id is registered with its default horizon as ``max_episode_steps``
(:data:`tlp_env.env.REGISTERED_STEPS`: 600, 3600, 3600 steps), so tools that read the
registry see it; the entry points (:mod:`tlp_env.env.entry`) add a ``TimeLimit`` of
``round(episode_seconds / control_dt)`` steps when the keyword arguments change it.

v2 is the default of every command; v0 and v1 stay registered (their published results
reproduce) as legacy ids, and gymnasium's ``make`` warns that they are "out of date"
(a ``DeprecationWarning``, shown where Python shows those): the right signal, not
silenced here.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from .env import (
    ENV_ID_PASSIVE,
    ENV_ID_PASSIVE_V1,
    ENV_ID_PASSIVE_V2,
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    ENV_ID_STATION_KEEPING_V2,
    REGISTERED_STEPS,
)

__all__ = ["register_envs"]

_ENTRY_POINT = "tlp_env.env:make_time_limited"
_ENTRY_POINT_V1 = "tlp_env.env:make_v1"
_ENTRY_POINT_V2 = "tlp_env.env:make_v2"



def register_envs() -> None:
    """Register the six ids (idempotent)."""
    for env_id, entry, kwargs in (
            (ENV_ID_STATION_KEEPING, _ENTRY_POINT, {"actuation": True}),
            (ENV_ID_PASSIVE, _ENTRY_POINT, {"actuation": False}),
            (ENV_ID_STATION_KEEPING_V1, _ENTRY_POINT_V1, {"actuation": True}),
            (ENV_ID_PASSIVE_V1, _ENTRY_POINT_V1, {"actuation": False}),
            (ENV_ID_STATION_KEEPING_V2, _ENTRY_POINT_V2, {"actuation": True}),
            (ENV_ID_PASSIVE_V2, _ENTRY_POINT_V2, {"actuation": False})):
        if env_id not in registry:
            register(id=env_id, entry_point=entry, kwargs=kwargs,
                     max_episode_steps=REGISTERED_STEPS[env_id])


register_envs()
