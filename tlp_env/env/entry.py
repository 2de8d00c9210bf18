"""The entry points of the registered ids (:mod:`tlp_env.env.registration`).

Each builds the environment from the keyword arguments of ``gymnasium.make`` and wraps it in
a ``TimeLimit`` of ``round(episode_seconds / control_dt)`` steps when that differs from the
limit registered for the id (:data:`REGISTERED_STEPS`), which ``gymnasium.make`` applies
itself. So the limit follows the keyword arguments, and ``gymnasium.spec(id)
.max_episode_steps`` is the default horizon (what tools that read the registry see).

An episode *longer* than the registered limit also needs ``max_episode_steps=`` (the number
of steps, or -1) in ``gymnasium.make``: gymnasium's own ``TimeLimit`` of the registered
limit would stop it first. The entry point cannot see that argument, so it warns once.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from typing import Any

import gymnasium as gym

from .core import TLPEnv
from .ids import (
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    ENV_ID_STATION_KEEPING_V2,
    REGISTERED_STEPS,
    VERSIONS,
)
from .settings import EnvSettings
from .v1 import v1_kwargs
from .v2 import V2_ONLY_KWARGS, TLPEnvV2, v2_kwargs

__all__ = ["REGISTERED_STEPS", "make_time_limited", "make_v1", "make_v2", "settings_of"]

_WARNED: set[tuple[int, int]] = set()


def _make_limit() -> int | None:
    """The ``max_episode_steps`` given to the ``gymnasium.make`` call that is building this
    env, if any (read from its frame: gymnasium passes it to its TimeLimit, not to the
    entry point; None if not found, e.g. another gymnasium version)."""
    frame = sys._getframe(1)
    while frame is not None:
        if frame.f_code.co_name == "make" and \
                frame.f_globals.get("__name__") == "gymnasium.envs.registration":
            value = frame.f_locals.get("max_episode_steps")
            return value if isinstance(value, int) else None
        frame = frame.f_back
    return None


def _limited(env: TLPEnv, registered: int) -> gym.Env:
    steps = env.max_episode_steps
    if steps == registered:
        return env  # gymnasium.make's own TimeLimit is the right one
    given = _make_limit()
    if steps > registered and (given is None or given < steps) and \
            (steps, registered) not in _WARNED:
        _WARNED.add((steps, registered))
        gym.logger.warn(f"episode_seconds / control_dt = {steps} steps is longer than the "
                        f"registered time limit of {registered} steps: pass "
                        f"max_episode_steps={steps} to gymnasium.make as well (it truncates "
                        f"at {registered} otherwise)")
    return gym.wrappers.TimeLimit(env, max_episode_steps=steps)


def make_time_limited(**kwargs: Any) -> gym.Env:
    """Entry point of the v0 ids: ``TLPEnv(**kwargs)``, time-limited as the module says."""
    return _limited(TLPEnv(**kwargs), REGISTERED_STEPS[ENV_ID_STATION_KEEPING])


def make_v1(**kwargs: Any) -> gym.Env:
    """Entry point of ``tlp_env/StationKeeping-v1`` and ``tlp_env/Passive-v1``: the v1
    defaults (:func:`tlp_env.env.v1.v1_kwargs`) overridden by ``kwargs``."""
    return _limited(TLPEnv(**v1_kwargs(**kwargs)), REGISTERED_STEPS[ENV_ID_STATION_KEEPING_V1])


def make_v2(**kwargs: Any) -> gym.Env:
    """Entry point of ``tlp_env/StationKeeping-v2`` and ``tlp_env/Passive-v2``:
    :class:`~tlp_env.env.v2.TLPEnvV2` (its defaults overridden by ``kwargs``)."""
    return _limited(TLPEnvV2(**kwargs), REGISTERED_STEPS[ENV_ID_STATION_KEEPING_V2])


def settings_of(env_id: str, kwargs: Mapping[str, Any] | None = None) -> EnvSettings:
    """The validated settings of ``gymnasium.make(env_id, **kwargs)`` without making it: the
    id's registered keyword arguments and its version's defaults (:func:`v1_kwargs`,
    :func:`v2_kwargs`), then ``kwargs``; no physics is set up. What a caller needs before
    (or instead of) an environment: the sea distribution, the watch circle, the still-water
    tension, the control step.

    :param env_id: a registered ``tlp_env/*`` id.
    :param kwargs: keyword arguments of ``gymnasium.make`` (v2's own ``cost_weight``,
        ``model_uncertainty``, ``model_coefficients`` and ``scf`` are not settings: not
        checked here).
    :raises ValueError: a value the environment refuses (the message of
        :meth:`EnvSettings.from_kwargs <tlp_env.env.settings.EnvSettings.from_kwargs>`).
    """
    spec = gym.spec(env_id)
    merged = {**spec.kwargs, **(kwargs or {})}
    version = VERSIONS.get(env_id, ("v0",))[0]
    if version == "v1":
        merged = v1_kwargs(**merged)
    elif version == "v2":
        merged = {k: v for k, v in v2_kwargs(**merged).items() if k not in V2_ONLY_KWARGS}
    return EnvSettings.from_kwargs(**merged)


for _fn in (make_time_limited, make_v1, make_v2):
    _fn.metadata = TLPEnv.metadata  # type: ignore[attr-defined]
