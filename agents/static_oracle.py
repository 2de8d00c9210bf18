"""The static oracle: the best constant stroke of each episode in hindsight. NOT deployable.

:class:`StaticOracle` (``name = "static"``, ``deployable = False``) is the lower end of the
dynamic references: what holding one stroke for the whole episode can score when the stroke
is chosen knowing the episode. The dynamic headroom of ``agents.scorecard.scorecard``
(``static=``) is ``(top - static) / (top - passive)``: what any time-varying policy adds
over it.

How it knows the episode (a deep copy of the env at the reset), why the return is close to
unimodal in the constant and the search (a 5-point bracket, then bounded Brent: at most 12
episode simulations): ``docs/agents.md``, "v2 references" (**The static oracle**).

This module imports numpy and scipy.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["StaticOracle", "constant_return"]


def constant_return(env: Any, level: float) -> float:
    """Return of the episode of ``env`` (an unwrapped env just reset; left untouched) with
    the constant action ``level`` in [-1, 1], simulated on a copy: the sum of the step
    rewards until a failure terminates it or ``env.max_episode_steps`` steps."""
    twin = copy.deepcopy(env)
    action = np.array([level], dtype=np.float32)
    total = 0.0
    try:
        for _ in range(int(twin.max_episode_steps)):
            _, reward, terminated, _, _ = twin.step(action)
            total += float(reward)
            if terminated:
                break
    finally:
        twin.close()
    return total


class StaticOracle:
    """The best constant action of each episode in hindsight (module docstring); NOT
    deployable (it simulates the episode ahead).

    Parameters
    ----------
    grid : sequence of float
        The bracketing constants in [-1, 1] (at least two, sorted on use).
    xatol : float
        Absolute tolerance of the refinement in action units (1 = the half stroke, 3 m by
        default), > 0.
    max_refine : int
        Most evaluations of the refinement, >= 0 (0: the grid only).

    Attributes
    ----------
    level : float
        The episode's constant action (after :meth:`reset`).
    evaluations : dict of float to float
        Every evaluated constant and its return in the last :meth:`reset`.
    """

    name = "static"
    deployable = False

    def __init__(self, *, grid: Sequence[float] = (-1.0, -0.5, 0.0, 0.5, 1.0),
                 xatol: float = 1.0 / 32.0, max_refine: int = 7) -> None:
        points = sorted(float(g) for g in grid)
        if len(points) < 2 or not all(-1.0 <= g <= 1.0 and math.isfinite(g) for g in points):
            raise ValueError(f"grid must have at least two actions in [-1, 1], got {grid!r}")
        if not (math.isfinite(xatol) and xatol > 0.0):
            raise ValueError(f"xatol must be > 0 (action units), got {xatol!r}")
        if isinstance(max_refine, bool) or not isinstance(max_refine, int) or max_refine < 0:
            raise ValueError(f"max_refine must be an int >= 0, got {max_refine!r}")
        self.grid, self.xatol, self.max_refine = tuple(points), float(xatol), max_refine
        self.level: float | None = None
        self.evaluations: dict[float, float] = {}

    def reset(self, env: Any) -> None:
        """Find the episode's best constant on copies of ``env`` (the unwrapped env, just
        reset; it is not stepped)."""
        from scipy.optimize import minimize_scalar

        base = getattr(env, "unwrapped", env)
        pristine = copy.deepcopy(base)
        found: dict[float, float] = {}

        def value(level: float) -> float:
            level = float(level)
            if level not in found:
                found[level] = constant_return(pristine, level)
            return found[level]

        for g in self.grid:
            value(g)
        i = max(range(len(self.grid)), key=lambda j: found[self.grid[j]])
        lo, hi = self.grid[max(0, i - 1)], self.grid[min(len(self.grid) - 1, i + 1)]
        if self.max_refine > 0 and hi > lo:
            minimize_scalar(lambda x: -value(x), bounds=(lo, hi), method="bounded",
                            options={"xatol": self.xatol, "maxiter": self.max_refine})
        pristine.close()
        self.evaluations = found
        self.level = max(found, key=found.__getitem__)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        """The episode's constant action, ``(1,)`` for one observation or ``(n, 1)`` for a
        batch."""
        if self.level is None:
            raise RuntimeError("StaticOracle.reset(env) must be called after env.reset")
        obs = np.asarray(observation)
        if obs.ndim == 1:
            return np.array([self.level], dtype=np.float32), None
        return np.full((obs.shape[0], 1), self.level, dtype=np.float32), None
