"""Lagrangian (primal-dual) training for StationKeeping-v2's cost limit.

The constrained problem ``max E[R]`` subject to ``E[C] <= d`` (``C = sum info["cost"]`` [s],
``d`` the env's ``cost_limit`` [s]) is solved by the primal-dual method of PPO- and
SAC-Lagrangian (Ray, Achiam & Amodei 2019): the agent learns from ``r - lambda c``
(:class:`CostShaping`, below ``VecNormalize``) and ``lambda`` [1/s] >= 0 follows projected
dual ascent once per rollout (:class:`DualAscent`, :class:`LagrangianCallback`); ``lr``
[1/s^2]. The choices and their limits: ``docs/agents.md``, "Constrained training".

This module imports numpy, stable-baselines3 and :mod:`tlp_env.base.validation`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnvWrapper

from tlp_env.base.validation import ValidationError, check_real

__all__ = ["CostShaping", "DualAscent", "LagrangianCallback", "Unshaped", "lagrangian_callback"]


class DualAscent:
    """The multiplier ``lambda`` [1/s] and its projected gradient-ascent update.

    Parameters
    ----------
    limit : float
        The cost limit per episode ``d`` [s], >= 0.
    lr : float
        The step ``lr`` [1/s^2] (``lambda`` changes by ``lr`` per second of excess mean
        episode cost), > 0.
    initial : float
        ``lambda`` before the first update [1/s], in ``[0, maximum]``.
    maximum : float
        The upper bound of ``lambda`` [1/s], > 0 (the projection's box ``[0, maximum]``).
    """

    def __init__(self, limit: float, lr: float, initial: float = 0.0,
                 maximum: float = 10.0) -> None:
        self.limit = check_real("cost_limit", limit, ge=0.0, unit="s")
        self.lr = check_real("lagrange_lr", lr, gt=0.0, unit="1/s^2")
        self.maximum = check_real("lagrange_max", maximum, gt=0.0, unit="1/s")
        self.multiplier = check_real("lagrange_init", initial, ge=0.0, le=self.maximum,
                                     unit="1/s")
        #: Updates done.
        self.updates = 0

    def update(self, mean_cost: float) -> float:
        """One step ``lambda <- clip(lambda + lr (mean_cost - limit), 0, maximum)``.

        :param mean_cost: the mean cost of the episodes completed since the last update [s].
        :return: the new ``lambda`` [1/s].
        :raises ValueError: ``mean_cost`` is not a finite number >= 0.
        """
        cost = check_real("mean episode cost", mean_cost, ge=0.0, unit="s")
        step = self.multiplier + self.lr * (cost - self.limit)
        self.multiplier = min(max(step, 0.0), self.maximum)
        self.updates += 1
        return self.multiplier


class CostShaping(VecEnvWrapper):
    """The reward ``r - lambda c`` of every sub-env's step, and the completed episodes' costs.

    Wraps the sub-envs' VecEnv, below ``VecNormalize``. ``c`` is the step's
    ``info["cost"]`` [s]; ``lambda`` is ``dual.multiplier`` at the time of the step. The
    cost of each sub-env's episode is summed until it ends (``done``: terminated or
    truncated) and then queued for :meth:`take_completed`.

    Parameters
    ----------
    venv : VecEnv
        The sub-envs (their steps' ``info`` has ``"cost"``: ``tlp_env/StationKeeping-v2``).
    dual : DualAscent
        The multiplier, shared by all sub-envs.
    """

    def __init__(self, venv: Any, dual: DualAscent) -> None:
        super().__init__(venv)
        self.dual = dual
        self._episode_cost = np.zeros(self.num_envs)
        self._completed: list[float] = []

    def reset(self) -> Any:
        self._episode_cost[:] = 0.0
        return self.venv.reset()

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        try:
            costs = np.array([float(info["cost"]) for info in infos])
        except KeyError:
            raise ValueError("CostShaping: the step's info has no 'cost' (the Lagrangian "
                             "needs tlp_env/StationKeeping-v2)") from None
        if not np.all(np.isfinite(costs)):
            raise ValueError(f"CostShaping: info['cost'] must be finite, got {costs}")
        self._episode_cost += costs
        for i in np.flatnonzero(dones):
            self._completed.append(float(self._episode_cost[i]))
            self._episode_cost[i] = 0.0
        shaped = rewards - self.dual.multiplier * costs
        return obs, shaped.astype(rewards.dtype, copy=False), dones, infos

    def take_completed(self) -> list[float]:
        """The costs [s] of the episodes completed since the last call (then forgotten)."""
        out, self._completed = self._completed, []
        return out


class LagrangianCallback(BaseCallback):
    """The dual update at the end of each rollout, and its log.

    Logs (SB3 logger: ``log/progress.csv``, TensorBoard) ``lagrangian/lambda`` [1/s] after
    every rollout, and, after the rollouts in which episodes completed,
    ``lagrangian/episode_cost`` (their mean cost [s], which drove the update) and
    ``lagrangian/cost_limit`` [s].

    Parameters
    ----------
    shaping : CostShaping
        The wrapper whose completed episodes drive ``shaping.dual``.
    """

    def __init__(self, shaping: CostShaping) -> None:
        super().__init__()
        self.shaping = shaping
        #: Episodes whose cost went into an update.
        self.episodes = 0
        #: The mean episode cost [s] of the last update (NaN before the first).
        self.last_episode_cost = math.nan

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        costs = self.shaping.take_completed()
        dual = self.shaping.dual
        if costs:
            self.last_episode_cost = float(np.mean(costs))
            dual.update(self.last_episode_cost)
            self.episodes += len(costs)
            self.logger.record("lagrangian/episode_cost", self.last_episode_cost)
            self.logger.record("lagrangian/cost_limit", dual.limit)
        self.logger.record("lagrangian/lambda", dual.multiplier)

    def summary(self) -> dict[str, Any]:
        """What ``run.json`` records under ``"lagrangian"``: the final ``lambda`` [1/s], the
        limit [s], the updates, the episodes and the last mean episode cost [s] (None before
        the first update)."""
        dual = self.shaping.dual
        last = self.last_episode_cost
        return {"lambda": dual.multiplier, "cost_limit_s": dual.limit, "lr": dual.lr,
                "lambda_max": dual.maximum, "updates": dual.updates,
                "episodes": self.episodes,
                "last_episode_cost_s": None if math.isnan(last) else last}


class Unshaped(VecEnvWrapper):
    """The evaluation env's counterpart of :class:`CostShaping`: the reward unchanged (the
    validation return is the env's own), the same depth of wrappers, which SB3's
    ``sync_envs_normalization`` walks in step on the training and the evaluation env."""

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        return self.venv.step_wait()


def lagrangian_callback(venv: Any, config: Any) -> LagrangianCallback:
    """The cost shaping on ``venv`` and its callback, from a
    :class:`~agents.config.TrainConfig` (``cost_limit`` None: the env's own ``cost_limit``,
    read from the first sub-env). Wrap ``callback.shaping`` in ``VecNormalize``.

    :raises ValueError: the env has no ``cost_limit`` (not v2), naming the field.
    """
    limit = config.cost_limit
    if limit is None:
        try:
            limit = float(venv.get_attr("cost_limit", indices=[0])[0])
        except AttributeError:
            raise ValidationError("TrainConfig.lagrangian", "TrainConfig.lagrangian needs "
                                  "an env with a cost_limit (tlp_env/StationKeeping-v2)"
                                  ) from None
    dual = DualAscent(limit, config.lagrange_lr, config.lagrange_init, config.lagrange_max)
    return LagrangianCallback(CostShaping(venv, dual))
