"""The environment ids the agents train and are evaluated on, and their passive twins.

=================================  ============================  ==============================
id (``--env``)                     passive twin (the reference)  version
=================================  ============================  ==============================
``tlp_env/StationKeeping-v2``      ``tlp_env/Passive-v2``        v2 (the default)
``tlp_env/StationKeeping-v1``      ``tlp_env/Passive-v1``        v1 (legacy: the v1 benchmark)
``tlp_env/StationKeeping-v0``      ``tlp_env/Passive-v0``        v0 (legacy)
=================================  ============================  ==============================

The passive ids lock the tensioner: nothing to train or evaluate an agent on, so
:func:`check_env_id` refuses them with the id to use instead. Making a v0 or v1 id makes
gymnasium warn that it is "out of date" (a ``DeprecationWarning``): they stay registered
and their published results reproduce, but new work belongs on v2.

This module imports only :mod:`tlp_env.env.ids` (the ids' table) and the validation error.
"""

from __future__ import annotations

from tlp_env.base.validation import ValidationError
from tlp_env.env.ids import ENV_ID_STATION_KEEPING_V2, VERSIONS

__all__ = ["ACTIVE_IDS", "DEFAULT_ENV_ID", "check_env_id", "has_regimes", "is_v1",
           "passive_id", "version_of"]

#: Station-keeping id -> its version, newest first (from :data:`tlp_env.env.ids.VERSIONS`).
_VERSION_OF = {i: v for i, (v, acts) in reversed(VERSIONS.items()) if acts}
#: Station-keeping id -> the passive id of its version.
_PASSIVE_OF = {i: next(p for p, (w, acts) in VERSIONS.items() if w == v and not acts)
               for i, v in _VERSION_OF.items()}
ACTIVE_IDS = tuple(_VERSION_OF)
"""The ids an agent acts in (``--env`` choices), the default first."""
DEFAULT_ENV_ID = ENV_ID_STATION_KEEPING_V2
"""``--env`` when neither the flag nor a model says otherwise (v2)."""


def passive_id(env_id: str) -> str:
    """The passive twin of a station-keeping id (``tlp_env/Passive-vN``)."""
    return _PASSIVE_OF[check_env_id(env_id)]


def is_v1(env_id: str) -> bool:
    """Whether ``env_id`` is the v1 benchmark."""
    return _VERSION_OF.get(env_id) == "v1"


def version_of(env_id: str) -> str:
    """``"v0"``, ``"v1"`` or ``"v2"``: the version of a station-keeping id (checked)."""
    return _VERSION_OF[check_env_id(env_id)]


def has_regimes(env_id: str) -> bool:
    """Whether the episodes of ``env_id`` are drawn from the site climate with their regimes
    (storms, eddies): v1 and v2. Their evaluations show the hard episodes and the plots."""
    return version_of(env_id) in ("v1", "v2")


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
