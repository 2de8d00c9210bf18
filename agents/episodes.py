"""One episode of a policy, measured (:func:`run_episode`, on the shared episode loop
:func:`tlp_env.env.episode.run_policy`), and an evaluation's episodes
over worker processes (:func:`compare_in_pool`, what :func:`agents.evaluate.compare` runs
with ``workers > 1``)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import gymnasium as gym
import numpy as np

from tlp_env.env.episode import policy_actions, run_policy

from .env_ids import passive_id
from .metrics import EpisodeMetrics

__all__ = ["compare_in_pool", "run_episode"]


def run_episode(env: gym.Env, policy: Any, sea_state: Any, seed: int, *,
                regime: Mapping[str, Any] | None = None,
                samples: list[tuple[np.ndarray, np.ndarray]] | None = None
                ) -> EpisodeMetrics:
    """Run one episode of ``policy`` in ``env`` with the pinned ``sea_state``.

    :param env: the (time-limited) environment, possibly wrapped (e.g. a recorder).
    :param policy: anything with SB3's ``predict(obs, state, episode_start, deterministic)``;
        its ``reset(env.unwrapped)``, if it has one, is called right after the reset.
    :param sea_state: the :class:`~tlp_env.sea.SeaState` to pin.
    :param seed: its seed (passed to ``reset`` for the episode's metadata).
    :param regime: the episode's regime (v1, :func:`agents.sea_states.draw_episodes`):
        recorded, with the v1 metrics (``outside_s``).
    :param samples: if given, ``(|surge| [m], T_top [N])`` arrays of the steps are appended.
    """
    base = env.unwrapped
    t0 = base.config.tension_top_still
    circle = base.watch_circle
    obs, info = env.reset(seed=int(seed), options={"sea_state": sea_state})
    offs: list[float] = []
    tens: list[float] = []
    # sums and extremes of the steps: outside steps, offset sum and max, squared tension
    # excursion, stroke travel, cost, reward, surge sum and squares; tension min and max
    acc = {"outside": 0, "off_sum": 0.0, "off_max": 0.0, "exc_sq": 0.0, "travel": 0.0,
           "cost": 0.0, "total": 0.0, "y_sum": 0.0, "y_sq": 0.0, "t_min": math.inf,
           "t_max": -math.inf, "stroke": float(info["stroke"])}

    def on_step(reward: float, info: Mapping[str, Any]) -> None:
        y = float(info["surge"])
        acc["y_sum"] += y
        acc["y_sq"] += y * y
        off = abs(y)
        acc["off_sum"] += off
        acc["off_max"] = max(acc["off_max"], off)
        acc["outside"] += off > circle
        t = float(info["tension_top"])
        if samples is not None:
            offs.append(off)
            tens.append(t)
        acc["t_min"], acc["t_max"] = min(acc["t_min"], t), max(acc["t_max"], t)
        acc["exc_sq"] += ((t - t0) / t0) ** 2
        stroke = float(info["stroke"])
        acc["travel"] += abs(stroke - acc["stroke"])
        acc["stroke"] = stroke
        acc["cost"] += float(info["cost"])
        acc["total"] += float(reward)

    run = run_policy(env, policy_actions(policy, base), obs, on_step=on_step)
    failure = str(run.info["failure"])  # (the loop ends only at the episode end)
    outside = acc["outside"]
    metrics = EpisodeMetrics(seed=int(seed), hs=float(sea_state.hs),
                             current=float(sea_state.current_tidal), steps=run.steps,
                             offset_abs_sum=acc["off_sum"], offset_max=acc["off_max"],
                             outside_steps=int(outside), tension_min=acc["t_min"],
                             tension_max=acc["t_max"], excursion_sq_sum=acc["exc_sq"],
                             travel=acc["travel"], cost=acc["cost"], reward=acc["total"],
                             failure=failure, surge_sum=acc["y_sum"], surge_sq_sum=acc["y_sq"],
                             outside_s=(None if regime is None
                                        else float(outside) * float(base.control_dt)),
                             regime=None if regime is None else dict(regime))
    if samples is not None:
        samples.append((np.asarray(offs), np.asarray(tens)))
    return metrics


def _episodes_task(task: tuple[str, dict[str, Any], Any, list[tuple[int, Any, Any]], bool]
                   ) -> tuple[Any, list[tuple[int, EpisodeMetrics, Any]]]:
    """A worker's chunk ``(env_id, kwargs, (name, policy), episodes, samples)``: the policy's
    name and ``(seed, metrics, samples)`` of each episode ``(seed, sea, regime)``."""
    import tlp_env  # noqa: F401 - registers the ids (a spawned process)

    env_id, kwargs, (name, policy), episodes, samples = task
    env = gym.make(env_id, **kwargs)
    out = []
    try:
        for seed, sea, regime in episodes:
            trace: list[Any] | None = [] if samples else None
            out.append((seed, run_episode(env, policy, sea, seed, regime=regime,
                                          samples=trace), trace))
    finally:
        env.close()
    return name, out


def compare_in_pool(policies: Mapping[str, Any], drawn: Sequence[tuple[Any, Any]], seed: int,
                    env_id: str, kwargs: dict[str, Any], samples: dict[str, Any] | None,
                    bar: Any, backend: Any) -> dict[str, list[EpisodeMetrics]]:
    """:func:`agents.evaluate.compare`'s episodes on a campaign backend
    (:mod:`tlp_env.campaign.backends`: a local process pool or a Dask cluster), in chunks of
    at most four episodes of one policy, so that the progress moves and the load balances.
    Each episode is reset by its seed and pinned sea state: the metrics do not depend on
    where or in which order the chunks run."""
    passive = passive_id(env_id)
    n = len(drawn)
    workers = max(1, int(getattr(backend, "workers", 0) or 1))
    size = max(1, min(4, -(-n * len(policies) // (4 * workers))))
    tasks = [(passive if name == "passive" else env_id, kwargs, (name, policy),
              [(seed + k, *drawn[k]) for k in range(lo, min(n, lo + size))],
              samples is not None)
             for name, policy in policies.items() for lo in range(0, n, size)]
    found: dict[str, dict[int, tuple[EpisodeMetrics, Any]]] = {name: {} for name in policies}
    try:
        for name, chunk in backend.map_unordered(_episodes_task, tasks):
            for episode_seed, metrics, trace in chunk:
                found[name][episode_seed - seed] = (metrics, trace)
            bar.update(len(chunk), policy=name)
    except RuntimeError as exc:  # the backend's words are a campaign's (runs kept, resume)
        if not isinstance(exc.__cause__, BrokenProcessPool):
            raise
        raise RuntimeError("a worker process of the evaluation died; nothing was written. "
                           "From a script, guard the call with `if __name__ == "
                           "\"__main__\":` (worker processes are spawned and import the main "
                           "module), or pass workers=1") from exc.__cause__
    if samples is not None:
        for name in policies:
            samples.setdefault(name, []).extend(t for k in range(n) for t in found[name][k][1])
    return {name: [found[name][k][0] for k in range(n)] for name in policies}
