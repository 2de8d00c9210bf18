"""What the environment offers loggers: telemetry of every step and the metadata that
re-simulates an episode (a mixin of :class:`~tlp_env.env.TLPEnv`).

The telemetry's physics part is the table :data:`tlp_env.physics.quantities.TELEMETRY`,
read by the compiled :func:`~tlp_env.physics.quantities.read_state`; the recorder
(``logging_tools``) writes it field by field.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict
from typing import Any, ClassVar, Self

import gymnasium as gym
import numpy as np

from ..params.config import TLPConfig
from ..physics import quantities
from .reward import REWARD_TERMS

__all__ = ["CONTROL_KEYS", "LoggerInterface"]

#: The physics quantities of the telemetry.
_TELEMETRY = quantities.TELEMETRY
_TELEMETRY_SOURCES = np.ascontiguousarray(
    quantities.SOURCES[[quantities.INDEX[q.name] for q in _TELEMETRY]])
_TELEMETRY_SOURCES.setflags(write=False)  # as SOURCES: one compiled read_state
_TELEMETRY_BOOL = tuple(i for i, q in enumerate(_TELEMETRY) if q.kind == "bool")
#: The entries of the telemetry that are not read from the physics state.
CONTROL_KEYS = ("action", "reward", *REWARD_TERMS, "cost", "failure", "episode_min_tension",
                "episode_max_tension")


class LoggerInterface:
    """Telemetry and episode metadata of :class:`~tlp_env.env.TLPEnv` (a mixin: it reads
    the environment's episode state)."""

    #: Keys of :meth:`telemetry_scalars`, in order: the physics quantities of the telemetry
    #: (:data:`tlp_env.physics.quantities.TELEMETRY`), then :data:`CONTROL_KEYS`.
    TELEMETRY_SCALARS: ClassVar[tuple[str, ...]] = (*(q.name for q in _TELEMETRY),
                                                   *CONTROL_KEYS)

    def telemetry(self) -> dict[str, Any]:
        """The current state for loggers (one flat dict per step).

        Keys: the physics quantities of :data:`tlp_env.physics.quantities.TELEMETRY` (SI
        units), ``tendon_x``, ``tendon_y``, ``tendon_velocity`` arrays (anchor first), then
        :data:`CONTROL_KEYS`: ``action`` (the last action after clipping, float in [-1, 1]),
        ``reward`` and the ``reward_*`` terms of the last step, ``cost``, ``failure`` (str,
        ``""`` if none), ``episode_min_tension`` and ``episode_max_tension`` [N] (extremes
        since reset over every time step); and ``sea_state`` (dict of SeaState fields).

        Loggers that run every step can use the cheaper :meth:`telemetry_scalars` (the same
        values as a tuple, keys :attr:`TELEMETRY_SCALARS`) and :meth:`tendon_arrays`.
        """
        values = self.telemetry_scalars()
        keys = self.TELEMETRY_SCALARS
        k = len(_TELEMETRY)
        snap = dict(zip(keys[:k], values[:k], strict=True))
        snap["tendon_x"], snap["tendon_y"], snap["tendon_velocity"] = self.tendon_arrays()
        snap.update(zip(keys[k:], values[k:], strict=True))
        snap["sea_state"] = dict(self._sea_dict)  # a copy (its values are scalars)
        return snap

    def telemetry_scalars(self) -> tuple[Any, ...]:
        """The scalar entries of :meth:`telemetry` (all but the tendon arrays and
        ``sea_state``) as a tuple in the order of :attr:`TELEMETRY_SCALARS`: ``float``
        values, except the flags (``keel_dry``, ``deck_wet``: ``bool``) and ``failure``
        (``str``). The physics quantities are read by the compiled
        :func:`~tlp_env.physics.quantities.read_state`; the rest are
        :meth:`telemetry_controls`."""
        state = self._require_state("telemetry")
        out = self._tel_values
        quantities.read_state(state.z, state.zv, state.st, state.dg, state.model.fp,
                              self._n, _TELEMETRY_SOURCES, out, 0)
        values = out.tolist()
        for i in _TELEMETRY_BOOL:  # (the flags' indices)
            values[i] = bool(values[i])
        return (*values, *self.telemetry_controls())

    def telemetry_controls(self) -> tuple[Any, ...]:
        """The entries of :meth:`telemetry_scalars` not read from the physics state, in the
        order of :data:`CONTROL_KEYS`."""
        terms = self._terms
        return (float(self._action), float(sum(terms)), *terms, self._cost, self._failure,
                self._ep_min_tension, self._ep_max_tension)

    def tendon_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """New arrays ``(tendon_x, tendon_y, tendon_velocity)`` of :meth:`telemetry`
        (:meth:`~tlp_env.model.model.SimState.tendon_arrays`): node heights above the anchor
        and lateral displacements [m], lateral velocities [m/s], anchor first."""
        return self._require_state("telemetry").tendon_arrays()

    def env_kwargs(self) -> dict[str, Any]:
        """JSON-safe keyword arguments that rebuild this env with ``config`` (see
        :meth:`episode_metadata`)."""
        return self.settings.env_kwargs()

    def episode_metadata(self) -> dict[str, Any]:
        """What re-simulates the current episode exactly (JSON-safe).

        Keys: ``config`` (``TLPConfig.to_dict()`` of the effective config, the wave ramp
        applied), ``sea_state`` (dict), ``env_kwargs`` (:meth:`env_kwargs`), ``seed`` (the
        seed of the last ``reset``, None if it had none), ``env_id`` (None if not made by
        ``gymnasium.make``), ``physics_dt`` [s], ``substeps`` per control step, ``actuator``
        (the tensioner's limits), ``tendon_loads``, ``max_episode_steps`` (the env's own
        time limit, ``round(episode_seconds / control_dt)``). Replay:
        ``TLPEnv.from_episode_metadata(m)`` then ``reset(options={"sea_state":
        m["sea_state"]})`` and the same actions.
        """
        if self._sea is None or self._model is None:
            raise gym.error.ResetNeeded("call reset() before episode_metadata()")
        return {
            "config": self.config.to_dict(),
            "sea_state": self._sea.to_dict(),
            "env_kwargs": self.env_kwargs(),
            "seed": self._reset_seed,
            "env_id": self.spec.id if self.spec is not None else None,
            "physics_dt": self._model.dt,
            "substeps": self._n_sub,
            "actuator": asdict(self.tensioner),
            "tendon_loads": self.tendon_loads,
            "max_episode_steps": self.max_episode_steps,
        }

    @classmethod
    def from_episode_metadata(cls, metadata: Mapping[str, Any], **overrides: Any) -> Self:
        """Rebuild the env of :meth:`episode_metadata` (unwrapped; ``overrides`` replace
        keyword arguments, e.g. ``render_mode``)."""
        kwargs = dict(metadata["env_kwargs"])
        kwargs.update(overrides)
        return cls(config=TLPConfig.from_dict(metadata["config"]), **kwargs)
