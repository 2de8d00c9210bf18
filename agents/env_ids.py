"""The environment ids the agents train and are evaluated on, and their passive twins.

=================================  ============================  =========================
id (``--env``)                     passive twin (the reference)  version
=================================  ============================  =========================
``tlp_env/StationKeeping-v0``      ``tlp_env/Passive-v0``        v0 (the default)
``tlp_env/StationKeeping-v1``      ``tlp_env/Passive-v1``        v1 (the benchmark)
=================================  ============================  =========================

The passive ids lock the tensioner: nothing to train or evaluate an agent on, so
:func:`check_env_id` refuses them with the id to use instead.

This module imports only :mod:`tlp_env.env.settings`'s constants and the validation error.
"""

from __future__ import annotations

from tlp_env.base.validation import ValidationError
from tlp_env.env import (
    ENV_ID_PASSIVE,
    ENV_ID_PASSIVE_V1,
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
)

__all__ = ["ACTIVE_IDS", "DEFAULT_ENV_ID", "check_env_id", "is_v1", "passive_id"]

DEFAULT_ENV_ID = ENV_ID_STATION_KEEPING
"""``--env`` when not given (v0: today's behaviour)."""

_PASSIVE_OF = {ENV_ID_STATION_KEEPING: ENV_ID_PASSIVE,
               ENV_ID_STATION_KEEPING_V1: ENV_ID_PASSIVE_V1}
ACTIVE_IDS = tuple(_PASSIVE_OF)
"""The ids an agent acts in (``--env`` choices)."""


def passive_id(env_id: str) -> str:
    """The passive twin of a station-keeping id (``tlp_env/Passive-vN``)."""
    return _PASSIVE_OF[check_env_id(env_id)]


def is_v1(env_id: str) -> bool:
    """Whether ``env_id`` is the v1 benchmark."""
    return env_id == ENV_ID_STATION_KEEPING_V1


def check_env_id(env_id: str, *, flag: str = "--env") -> str:
    """``env_id`` if it is one of :data:`ACTIVE_IDS`.

    :raises ValueError: one line naming ``flag``: a passive id (naming the station-keeping
        id to use instead) or an unknown id (naming the choices).
    """
    if env_id in _PASSIVE_OF:
        return env_id
    for active, passive in _PASSIVE_OF.items():
        if env_id == passive:
            raise ValidationError(flag, f"{flag} {env_id!r} locks the tensioner (the passive "
                                        f"reference runs there anyway); use {active!r}")
    raise ValidationError(flag, f"{flag} must be one of {list(ACTIVE_IDS)}, got {env_id!r}")
