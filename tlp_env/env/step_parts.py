"""The parts of :class:`~tlp_env.env.TLPEnv`'s ``reset()`` and ``step()`` that a task
overrides (a mixin of the environment, which holds the episode state): the observer of the
task's observation table, the reward terms and cost of a step, the model cache of the sea
states, and the reading of the physics state into the observation and ``info``.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

import gymnasium as gym
import numpy as np

from ..model.build import build_model
from ..model.model import Model, SimState
from ..physics import quantities
from ..sea import SeaState
from .observation import Observer, observation_table
from .reward import constraint_cost, constraint_cost_v1
from .settings import EnvSettings

__all__ = ["INFO_KEYS", "MODEL_CACHE_SIZE", "StepParts"]

#: Sea states whose model the environment keeps (least recently used dropped first).
MODEL_CACHE_SIZE = 16
#: The physics quantities of the step `info`, in order.
INFO_KEYS = tuple(q.name for q in quantities.QUANTITIES if q.info)
_INFO_INDEX = np.array([quantities.INDEX[n] for n in INFO_KEYS], dtype=np.intp)


class StepParts:
    """The task-specific parts of the step loop of :class:`~tlp_env.env.TLPEnv` (a mixin:
    it reads and sets the environment's episode state)."""

    REWARD_KEYS: tuple[str, ...]

    def _require_state(self, method: str) -> SimState:
        """The episode's physics state (``ResetNeeded`` naming ``method`` before a reset)."""
        if self._state is None:
            raise gym.error.ResetNeeded(f"call reset() before {method}()")
        return self._state

    def _make_observer(self, settings: EnvSettings) -> Observer:
        """The observer of the task's observation table (a subclass may read others)."""
        return Observer(settings, observation_table(settings.task))

    def _score(self, surge: float, t_top: float, stroke_change: float, t_min: float,
               t_max: float, failure: str) -> float:
        """Set ``self._terms`` (the reward terms, :attr:`REWARD_KEYS`) and ``self._cost`` of
        the step, return the reward (surge [m], top tension [N], stroke change [m], the
        step's smallest and largest tensions [N], the failure or ``""``)."""
        self._terms = terms = self._reward_terms(
            self._w, surge, self.watch_circle, t_top, self._t0, stroke_change,
            self._effort_scale, bool(failure))
        if self._v1:
            self._cost = constraint_cost_v1(surge, self.watch_circle, t_min, t_max, self._t_lo,
                                            self._t_hi, self._t0)
        else:
            self._cost = constraint_cost(t_min, t_max, self._t_lo, self._t_hi, self._t0)
        w_alive, r_offset, r_tension, r_effort, r_failure = terms
        return w_alive + r_offset + r_tension + r_effort + r_failure

    def _model_for(self, sea: SeaState) -> Model:
        """The physics model of ``sea`` (:meth:`_cached_model`)."""
        return self._cached_model(sea, sea, {})

    def _cached_model(self, key: Hashable, sea: SeaState, changes: dict[str, Any]) -> Model:
        """The model of ``sea`` on ``self.config`` with the dotted ``changes`` (an LRU cache
        under ``key``: pinned sea states skip the static solve; models are read-only for the
        kernels)."""
        model = self._models.get(key)
        if model is not None:
            self._models.move_to_end(key)
            return model
        config = self.config.replace(**changes) if changes else self.config
        model = build_model(config, sea, tendon_loads=self.tendon_loads,
                            sync_dt=self.control_dt, actuator=self.tensioner)
        self._models[key] = model
        if len(self._models) > MODEL_CACHE_SIZE:
            self._models.popitem(last=False)
        return model

    def _observe(self, state: SimState,
                 first: bool = False) -> tuple[np.ndarray, bool, float, float]:
        """The scaled observation, whether the readings were finite, surge [m] and top
        tension [N] (``first``: the episode's first, which resets the observer)."""
        values = state.quantities(self._values)
        if first:
            obs, finite = self._observer.reset(values, self._noise_seed)
        else:
            obs, finite = self._observer.observe(values)
        return (obs, finite, float(values[quantities.INDEX["surge"]]),
                float(values[quantities.INDEX["tension_top"]]))

    def _info(self, state: SimState, clipped: bool, invalid: bool) -> dict[str, Any]:
        """The step ``info`` (physical values of the last finite state, as :meth:`_observe`
        read them into ``self._values``; ``state`` is not read again)."""
        if self._failure != "non_finite":  # the values _observe read from this state
            self._info_values = tuple(self._values[_INFO_INDEX].tolist())
        terms = self._terms
        info: dict[str, Any] = dict(zip(self.REWARD_KEYS, terms, strict=True))
        info["cost"] = self._cost
        info["failure"] = self._failure
        info.update(zip(INFO_KEYS, self._info_values, strict=True))
        info["tension_min"] = self._step_min
        info["tension_max"] = self._step_max
        info["action_clipped"] = clipped
        info["action_invalid"] = invalid
        return info
