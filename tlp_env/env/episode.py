"""One episode of a policy, step by step: the loop that ``tlp run``, the evaluation of agents
(:func:`agents.episodes.run_episode`) and the tests share, and the response statistics of
an episode's telemetry (the table that ``tlp run`` prints).

:func:`run_policy` starts from the observation of a reset done by the caller (who may check
the reset state first, as ``tlp run`` does before it creates its recording) and steps until
the episode terminates or is truncated, or a number of steps or a simulated time is
reached. The actions come from a callable ``act(obs) -> action``: :func:`zero_actions`,
:func:`random_actions` or :func:`policy_actions` (SB3's ``predict``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.simulate import summary_statistics as telemetry_statistics

if TYPE_CHECKING:  # (gymnasium is imported by the environment, not by this module)
    import gymnasium as gym

__all__ = ["EpisodeRun", "TelemetryColumns", "policy_actions", "random_actions",
           "run_policy", "telemetry_statistics", "zero_actions"]

#: An action source: the action for an observation.
Act = Callable[[np.ndarray], Any]
#: Called after every step with its reward and ``info``.
OnStep = Callable[[float, Mapping[str, Any]], None]


def zero_actions(space: gym.spaces.Box) -> Act:
    """Always the zero action (the neutral stroke; the passive platform)."""
    zero = np.zeros(space.shape, dtype=space.dtype)
    return lambda obs: zero


def random_actions(space: gym.spaces.Box, seed: int) -> Act:
    """Uniform actions in [-1, 1] from ``numpy.random.default_rng(seed)``."""
    rng = np.random.default_rng(seed)
    return lambda obs: rng.uniform(-1.0, 1.0, size=space.shape).astype(space.dtype)


def policy_actions(policy: Any, base: gym.Env) -> Act:
    """The deterministic actions of ``policy`` (SB3's ``predict(obs, state, episode_start,
    deterministic)``, its recurrent state carried over the steps) in an episode that was just
    reset; its ``reset(base)`` (the unwrapped environment), if it has one, is called now."""
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset(base)
    memory: list[Any] = [None, np.ones(1, dtype=bool)]  # recurrent state, episode start

    def act(obs: np.ndarray) -> Any:
        action, memory[0] = policy.predict(obs, state=memory[0], episode_start=memory[1],
                                           deterministic=True)
        memory[1] = np.zeros(1, dtype=bool)
        return action

    return act


@dataclass(frozen=True)
class EpisodeRun:
    """What :func:`run_policy` did.

    :param steps: control steps taken.
    :param terminated: the episode terminated (``info["failure"]`` says why).
    :param truncated: the time limit truncated it.
    :param info: the ``info`` of the last step.
    :param first_step_wall: wall time of the first step [s] (a cold start compiles in it).
    :param rest_wall: wall time of the other steps [s].
    """

    steps: int
    terminated: bool
    truncated: bool
    info: Mapping[str, Any]
    first_step_wall: float
    rest_wall: float


def run_policy(env: gym.Env, act: Act, obs: np.ndarray, *, max_steps: int | None = None,
               until: float | None = None, on_step: OnStep | None = None) -> EpisodeRun:
    """Step ``env`` from ``obs`` (what its reset returned) with the actions of ``act``.

    :param env: the environment (possibly wrapped, e.g. a recorder), just reset.
    :param act: the action for an observation (:func:`zero_actions`, ...).
    :param obs: the observation of the reset.
    :param max_steps: stop after this many steps (None: no limit).
    :param until: stop at this simulated time [s] (``info["time"]``; None: no limit).
    :param on_step: called after every step with its reward and ``info``.
    :return: the steps, how the episode ended, the last ``info`` and the wall times.
    """
    steps, t0 = 0, time.perf_counter()
    t1 = t0
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs))
        steps += 1
        if steps == 1:
            t1 = time.perf_counter()
        if on_step is not None:
            on_step(reward, info)
        if terminated or truncated or (max_steps is not None and steps >= max_steps) or \
                (until is not None and float(info["time"]) >= until - 1e-9):
            break
    return EpisodeRun(steps, bool(terminated), bool(truncated), info, t1 - t0,
                      time.perf_counter() - t1)


#: The telemetry columns of :func:`telemetry_statistics` (``reward`` is the step's).
_COLUMNS = ("time", "surge", "setdown", "tension_top", "tension_bottom", "pitch",
            "tension_min", "stroke", "cost")


class TelemetryColumns:
    """The telemetry columns of :func:`telemetry_statistics`, collected while an episode
    runs: the values a recorder writes (``env.unwrapped.telemetry_scalars()``, SI units),
    with the reward of each step (0 for the reset state).

    Call :meth:`add` after the reset and after every step (``on_step`` of
    :func:`run_policy`)."""

    def __init__(self, env: gym.Env) -> None:
        self._base = base = env.unwrapped
        keys = base.TELEMETRY_SCALARS
        self._index = [keys.index(name) for name in _COLUMNS]
        self._rows: list[tuple[float, ...]] = []

    def add(self, reward: float = 0.0, info: Any = None) -> None:
        """Collect the state now, with the step's ``reward`` (``info`` is not read)."""
        values = self._base.telemetry_scalars()
        self._rows.append((*(values[i] for i in self._index), float(reward)))

    def arrays(self) -> dict[str, np.ndarray]:
        """The columns so far, one float array per name (and ``reward``)."""
        table = np.array(self._rows, dtype=float).reshape(-1, len(_COLUMNS) + 1)
        return {name: table[:, k].copy() for k, name in enumerate((*_COLUMNS, "reward"))}
