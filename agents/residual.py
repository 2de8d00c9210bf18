"""Residual learning on top of a classical controller: ``a = clip(a_ctrl + s r, -1, 1)``.

``r`` is the agent's action ``a_agent``, or with a residual filter of time constant
``tau`` [s] (``residual_filter``) its first-order low-pass at the control step ``dt``:
``r_k = r_{k-1} + (1 - exp(-dt / tau)) (a_agent,k - r_{k-1})``, ``r_{-1} = 0`` at every
reset. With a decision interval of ``n`` control steps (``residual_hold`` [s] = ``n dt``)
the agent decides every ``n`` steps and its action is held in between, while the controller
still acts at every step: the agent sees one transition per interval (the sum of the
interval's rewards, and of its ``info["cost"]``), which makes a learning problem of a few
dozen decisions per hour out of 3,600 steps (exploration noise held for ``n dt`` moves the
hull; white noise at 1 s is filtered out by the tensioner and the 117 s surge mode).
The filter keeps a learned correction that varies over the surge period (117 s) and
removes the step-to-step chatter a deterministic policy network passes on from the
wave-frequency motion in its observations (each change of stroke costs effort reward and
tension excursion; docs/agents.md, v1).

* :class:`ResidualWrapper` (training): a Gymnasium wrapper whose action is the agent's
  residual; it computes the controller's action from the current observation (keeping its
  filter state across steps, restarted at every reset) and steps the env with the sum.
* :class:`ResidualPolicy` (evaluation): the same combination of a controller and a trained
  policy with SB3's ``predict`` interface (what :func:`agents.evaluate.load_agent` returns
  for a model trained with ``tlp train --residual``).

Both use the same :func:`combine` and :class:`ResidualFilter`. The controller is named in
``run.json`` (``config.residual``, ``config.residual_scale``, ``config.residual_filter``),
built by :func:`agents.policy_sets.controller`.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["ResidualFilter", "ResidualPolicy", "ResidualWrapper", "combine"]


def combine(a_ctrl: Any, a_agent: Any, scale: float) -> np.ndarray:
    """``clip(a_ctrl + scale * a_agent, -1, 1)`` as float32 (shapes broadcast)."""
    a = np.asarray(a_ctrl, dtype=np.float64) + float(scale) * np.asarray(a_agent,
                                                                          dtype=np.float64)
    return np.clip(a, -1.0, 1.0).astype(np.float32)


class ResidualFilter:
    """First-order low-pass of the agent's residual (module docstring).

    :param tau: time constant [s], >= 0 (0: no filter, the residual passes unchanged).
    :param dt: control step [s], > 0.
    """

    def __init__(self, tau: float = 0.0, dt: float = 1.0) -> None:
        if not (math.isfinite(tau) and tau >= 0.0):
            raise ValueError(f"residual filter time constant must be >= 0 s, got {tau!r}")
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"residual filter control step must be > 0 s, got {dt!r}")
        self.tau, self.dt = float(tau), float(dt)
        self.gain = 1.0 if tau == 0.0 else -math.expm1(-dt / tau)
        self.value: np.ndarray | None = None

    def reset(self) -> None:
        """Back to ``r = 0`` (every episode start)."""
        self.value = None

    def restart(self, episode_start: Any) -> None:
        """Back to ``r = 0`` where ``episode_start`` is true: all of it for one env, the
        rows of the envs that start an episode for a batch ``(n_envs, 1)``."""
        starts = np.asarray(episode_start, dtype=bool).reshape(-1)
        if self.value is None or not starts.any():
            return
        if starts.all() or self.value.ndim < 2 or self.value.shape[0] != starts.size:
            self.value = None
        else:
            self.value = self.value.copy()
            self.value[starts] = 0.0

    def __call__(self, a_agent: Any) -> np.ndarray:
        """The filtered residual after this step's ``a_agent``."""
        a = np.asarray(a_agent, dtype=np.float64)
        if self.gain == 1.0:
            return a
        prev = np.zeros_like(a) if self.value is None else self.value
        self.value = prev + self.gain * (a - prev)
        return self.value


def _check_hold(hold: Any) -> int:
    """``hold`` (a decision interval in control steps) as an int >= 1.

    :raises ValueError: not a whole number >= 1.
    """
    if int(hold) != hold or hold < 1:
        raise ValueError(f"residual decision interval must be >= 1 control step, got {hold!r}")
    return int(hold)


def _reset_controller(ctrl: Any, env: Any) -> None:
    reset = getattr(ctrl, "reset", None)
    if callable(reset):
        reset(env.unwrapped)


class ResidualWrapper(gym.Wrapper):
    """The agent's action is a residual on top of ``controller``.

    Parameters
    ----------
    env : gymnasium.Env
        The environment (its action space ``[-1, 1]``).
    controller : policy
        SB3-style ``predict``; its state is kept across steps, restarted at each reset
        (and its ``reset(env.unwrapped)`` called, if it has one).
    scale : float
        Weight of the agent's action, > 0.
    filter_tau : float
        Time constant of the residual's low-pass [s], >= 0 (0: none; :class:`ResidualFilter`
        at the env's control step).
    hold : int
        Decision interval in control steps, >= 1: one agent action is applied for ``hold``
        env steps (fewer at the episode's end); the step returns the last observation, the
        summed reward and the last ``info`` with ``cost`` summed over the interval and
        ``decision_steps`` the number of env steps taken.
    """

    def __init__(self, env: gym.Env, controller: Any, scale: float = 0.5,
                 filter_tau: float = 0.0, hold: int = 1) -> None:
        super().__init__(env)
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"residual scale must be > 0, got {scale!r}")
        self.hold = _check_hold(hold)
        self.controller = controller
        self.scale = float(scale)
        self.filter = ResidualFilter(filter_tau, float(env.unwrapped.control_dt))
        self._obs: Any = None
        self._state: Any = None
        self._start = True
        self.last_controller_action: np.ndarray | None = None

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        _reset_controller(self.controller, self.env)
        self.filter.reset()
        self._obs, self._state, self._start = obs, None, True
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        total, cost = 0.0, 0.0
        k = 0
        for k in range(self.hold):  # noqa: B007 - k counts the steps taken
            a_ctrl, self._state = self.controller.predict(
                self._obs, state=self._state, episode_start=np.array([self._start]),
                deterministic=True)
            self._start = False
            self.last_controller_action = np.asarray(a_ctrl, dtype=np.float32)
            obs, reward, terminated, truncated, info = self.env.step(
                combine(a_ctrl, self.filter(np.reshape(action, np.shape(a_ctrl))), self.scale))
            self._obs = obs
            total += float(reward)
            cost += float(info.get("cost", 0.0))
            if terminated or truncated:
                break
        if self.hold == 1:
            return obs, reward, terminated, truncated, info
        info = dict(info)
        if "cost" in info:
            info["cost"] = cost
        info["decision_steps"] = k + 1
        return obs, total, terminated, truncated, info


class ResidualPolicy:
    """A controller plus a trained policy's scaled residual, as one policy.

    Parameters
    ----------
    agent : policy
        The trained policy (e.g. :class:`agents.evaluate.SB3Agent`), on raw observations.
    controller : policy
        The classical controller it was trained on top of.
    scale : float
        ``residual_scale`` of the training.
    name : str
        Name in tables and recordings.
    filter_tau : float
        ``residual_filter`` of the training [s] (0: none).
    control_dt : float
        The env's control step [s] (the filter's step).
    hold : int
        Decision interval of the training in control steps (``residual_hold / control_dt``):
        the agent is asked every ``hold`` calls from the episode start, its action held in
        between (as :class:`ResidualWrapper`).
    """

    deployable = True

    def __init__(self, agent: Any, controller: Any, scale: float, name: str = "agent", *,
                 filter_tau: float = 0.0, control_dt: float = 1.0, hold: int = 1) -> None:
        self.agent, self.controller, self.scale, self.name = agent, controller, float(scale), name
        self.filter = ResidualFilter(filter_tau, control_dt)
        self.hold = _check_hold(hold)
        self._calls = 0
        self._held: tuple[Any, Any] | None = None

    def reset(self, env: Any) -> None:
        """Restart the controller's (and the agent's, if it has one) per-episode state and
        the residual filter."""
        self.filter.reset()
        self._calls, self._held = 0, None
        for p in (self.controller, self.agent):
            reset = getattr(p, "reset", None)
            if callable(reset):
                reset(env)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """``(combine(a_ctrl, filter(a_agent), scale), (agent_state, controller_state))``.

        The filter's state advances on every call: call it once per control step, and
        :meth:`reset` at every episode start (as :func:`agents.evaluate.run_episode` does).
        """
        s_agent, s_ctrl = state if state is not None else (None, None)
        a_ctrl, s_ctrl = self.controller.predict(observation, state=s_ctrl,
                                                 episode_start=episode_start,
                                                 deterministic=True)
        if episode_start is not None and np.asarray(episode_start, dtype=bool).all():
            self._calls = 0
        if self._held is None or self._calls % self.hold == 0:
            self._held = self.agent.predict(observation, state=s_agent,
                                            episode_start=episode_start,
                                            deterministic=deterministic)
        a_agent, s_agent = self._held
        self._calls += 1
        if episode_start is not None:
            self.filter.restart(episode_start)
        return combine(a_ctrl, self.filter(np.reshape(a_agent, np.shape(a_ctrl))),
                       self.scale), \
            (s_agent, s_ctrl)
