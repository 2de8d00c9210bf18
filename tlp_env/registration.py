"""Registers the Gymnasium ids of :class:`tlp_env.env.TLPEnv` (imported by :mod:`tlp_env`
when gymnasium is installed).

* ``"tlp_env/StationKeeping-v0"``: the tensioner acts.
* ``"tlp_env/Passive-v0"``: the passive platform (``actuation=False``).

Both are wrapped in ``TimeLimit(round(episode_seconds / control_dt))`` by their entry
point, so the time limit follows the keyword arguments given to ``gymnasium.make``
(``gymnasium.spec(id).max_episode_steps`` is therefore None; ``gymnasium.make(id).spec``
has the actual limit, 600 steps by default).
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from .env import ENV_ID_PASSIVE, ENV_ID_STATION_KEEPING

__all__ = ["register_envs"]

_ENTRY_POINT = "tlp_env.env:make_time_limited"


def register_envs() -> None:
    """Register both ids (idempotent)."""
    for env_id, kwargs in ((ENV_ID_STATION_KEEPING, {"actuation": True}),
                           (ENV_ID_PASSIVE, {"actuation": False})):
        if env_id not in registry:
            register(id=env_id, entry_point=_ENTRY_POINT, kwargs=kwargs)


register_envs()
