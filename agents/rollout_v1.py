"""Episodes of the v1 benchmark with per-episode metrics, and the grid tuning of the v1
controllers (:mod:`agents.controllers`).

:func:`run_v1_episode` runs one episode of a policy (SB3 ``predict``; its ``reset(env)``
hook, if any, is called with the unwrapped env after ``env.reset``) and returns the
metrics of the headroom table (``benchmarks/headroom_v1.py``).

Tuning (``python -m agents.rollout_v1 tune --seeds 16``): the first ``--seeds`` *hard*
training seeds of ``agents.sea_states.TUNING_SEEDS`` (regime a storm or an eddy onset), one episode each, mean return; a grid per controller.

This module imports numpy, gymnasium and :mod:`tlp_env`.
"""

from __future__ import annotations

import argparse
import itertools
import time
from typing import Any

import numpy as np

__all__ = ["hard_seeds", "make_v1_env", "run_v1_episode", "tune_grid"]


def make_v1_env(passive: bool = False, **kwargs: Any) -> Any:
    """``gymnasium.make("tlp_env/Passive-v1" or "tlp_env/StationKeeping-v1", **kwargs)``."""
    import gymnasium as gym

    import tlp_env  # noqa: F401 - registers the ids

    return gym.make("tlp_env/Passive-v1" if passive else "tlp_env/StationKeeping-v1", **kwargs)


def run_v1_episode(env: Any, policy: Any, *, seed: int | None = None,
                   options: dict[str, Any] | None = None) -> dict[str, Any]:
    """One episode; returns its metrics.

    Keys: ``return``, ``cost``, ``steps``, ``mean_offset`` and ``max_offset`` (of ``|surge|``
    [m]), ``surge_std`` [m], ``outside`` (steps outside the watch circle, i.e. seconds at
    the 1 s step), ``tension_rms`` (RMS of ``(T_top - T0) / T0`` [%]), ``travel`` (sum of
    ``|d stroke|`` [m]), ``wall`` [s], ``regime`` (``reset``'s ``info["regime"]``) and
    ``surge`` (the time series [m]).
    """
    u = env.unwrapped
    t_wall = time.perf_counter()
    obs, info = env.reset(seed=seed, options=options)
    if hasattr(policy, "reset"):
        policy.reset(u)
    r = float(u.settings.watch_circle)
    t0 = float(u.settings.tension_top_still)
    state, start = None, True
    total = cost = travel = 0.0
    surge, tension = [], []
    stroke_prev = None
    while True:
        action, state = policy.predict(obs, state=state, episode_start=np.array([start]),
                                       deterministic=True)
        start = False
        obs, reward, terminated, truncated, inf = env.step(action)
        total += float(reward)
        cost += float(inf["cost"])
        surge.append(inf["surge"])
        tension.append(inf["tension_top"])
        s = float(inf["stroke"])
        travel += 0.0 if stroke_prev is None else abs(s - stroke_prev)
        stroke_prev = s
        if terminated or truncated:
            break
    y = np.asarray(surge)
    ten = (np.asarray(tension) - t0) / t0
    return {"return": total, "cost": cost, "steps": y.size,
            "mean_offset": float(np.mean(np.abs(y))), "max_offset": float(np.max(np.abs(y))),
            "surge_std": float(np.std(y)), "outside": int(np.sum(np.abs(y) > r)),
            "tension_rms": 100.0 * float(np.sqrt(np.mean(ten ** 2))), "travel": travel,
            "wall": time.perf_counter() - t_wall, "regime": info.get("regime"),
            "surge": y}


def hard_seeds(n: int, start: int = 0, stop: int = 64) -> list[int]:
    """The first ``n`` seeds in ``[start, stop)`` whose v1 regime is a storm or an eddy
    onset (``SiteClimate().draw(default_rng(seed))``, as ``env.reset(seed)``)."""
    from tlp_env.site_climate import SiteClimate

    climate = SiteClimate()
    out = []
    for s in range(start, stop):
        _, reg = climate.draw(np.random.default_rng(s))
        if reg["storm"] or reg["eddy"] == "onset":
            out.append(s)
        if len(out) == n:
            break
    return out


def tune_grid(make_policy: Any, grid: dict[str, list[float]], seeds: list[int],
              env: Any = None, verbose: bool = True) -> tuple[dict[str, float], list[dict]]:
    """Mean return of ``make_policy(**params)`` over ``seeds`` for every point of ``grid``
    (a dict of lists); returns the best parameters and the table."""
    own = env is None
    env = make_v1_env() if own else env
    table = []
    for values in itertools.product(*grid.values()):
        params = dict(zip(grid, values, strict=True))
        try:
            policy = make_policy(**params)
        except ValueError:
            continue
        ret = float(np.mean([run_v1_episode(env, policy, seed=s)["return"] for s in seeds]))
        table.append({**params, "mean_return": ret})
        if verbose:
            print(params, round(ret, 1), flush=True)
    if own:
        env.close()
    best = max(table, key=lambda row: row["mean_return"])
    return {k: best[k] for k in grid}, table


def main(argv: list[str] | None = None) -> None:
    """``python -m agents.rollout_v1 tune [--seeds N] [--which baseline,damping]``."""
    from .baselines import ScheduledGains
    from .controllers import BaselineV1, DampingController, DampingGains

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("command", choices=["tune"])
    p.add_argument("--seeds", type=int, default=16)
    p.add_argument("--which", default="baseline,damping")
    a = p.parse_args(argv)
    seeds = hard_seeds(a.seeds)
    print("seeds", seeds)
    which = a.which.split(",")
    if "baseline" in which:
        best, _ = tune_grid(
            lambda **g: BaselineV1(ScheduledGains(**g)),
            {"current_start": [0.3, 0.6], "current_full": [0.9, 1.3],
             "velocity_gain": [0.0]}, seeds)
        print("baseline best", best)
    if "damping" in which:
        best, _ = tune_grid(
            lambda **g: DampingController(DampingGains(**g)),
            {"bias_start": [0.2, 0.35], "bias_full": [0.6, 0.9],
             "damping_gain": [0.0, 5.0, 15.0], "filter_time": [8.0]}, seeds)
        print("damping best", best)


if __name__ == "__main__":
    main()
