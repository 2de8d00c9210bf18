"""Grid tuning of the v1 controllers (:mod:`agents.controllers`) on hard training sea states.

    PYTHONPATH=. python -m agents.tuning_v1 tune --seeds 16 [--which baseline,damping]

The sea states are those of the first ``--seeds`` *hard* seeds of
``agents.sea_states.TUNING_SEEDS`` (:func:`hard_seeds`: regime a storm or an eddy onset),
drawn by :func:`agents.sea_states.draw_episodes` and pinned in
``tlp_env/StationKeeping-v1``. Every point of a grid runs one episode per sea state
(:func:`agents.evaluate.run_episode`) and is scored by its mean return
(:func:`agents.metrics.summarise`'s ``reward``).

This module imports numpy, gymnasium, :mod:`tlp_env`, :mod:`agents.evaluate` and
:mod:`agents.metrics`.
"""

from __future__ import annotations

import argparse
import itertools
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium as gym

from tlp_env.env import ENV_ID_STATION_KEEPING_V1

from .evaluate import run_episode
from .metrics import summarise
from .sea_states import TUNING_SEEDS, Distribution, draw_episodes

__all__ = ["hard_seeds", "tune_grid"]


def _v1_climate(distribution: Distribution) -> Distribution:
    """``distribution``, or the default :class:`~tlp_env.sea.climate.SiteClimate` of v1."""
    if distribution is not None:
        return distribution
    from tlp_env.sea.climate import SiteClimate

    return SiteClimate()


def hard_seeds(n: int, start: int = TUNING_SEEDS.start, stop: int = TUNING_SEEDS.stop,
               distribution: Distribution = None) -> list[int]:
    """The first ``n`` seeds in ``[start, stop)`` whose v1 regime is a storm or an eddy
    onset (the regimes of :func:`agents.sea_states.draw_episodes`, as ``env.reset(seed)``;
    ``distribution`` defaults to v1's ``SiteClimate()``)."""
    drawn = draw_episodes(stop - start, start, _v1_climate(distribution))
    out = [start + k for k, (_, reg) in enumerate(drawn)
           if reg and (reg["storm"] or reg["eddy"] == "onset")]
    return out[:n]


def tune_grid(make_policy: Callable[..., Any], grid: Mapping[str, Sequence[float]],
              seeds: Sequence[int], env: gym.Env | None = None, verbose: bool = True
              ) -> tuple[dict[str, float], list[dict[str, float]]]:
    """Mean return of ``make_policy(**params)`` over the sea states of ``seeds`` for every
    point of ``grid`` (a dict of lists; points where ``make_policy`` raises ``ValueError``
    are skipped); returns the best parameters and the table.

    :param env: the env to run in (default: ``tlp_env/StationKeeping-v1``, closed after);
        the sea states are drawn from its ``sea_distribution``.
    """
    import tlp_env  # noqa: F401 - registers the ids

    own = env is None
    env = gym.make(ENV_ID_STATION_KEEPING_V1) if env is None else env
    dist = env.unwrapped.sea_distribution
    episodes = [(s, *draw_episodes(1, s, dist)[0]) for s in seeds]
    table: list[dict[str, float]] = []
    try:
        for values in itertools.product(*grid.values()):
            params = dict(zip(grid, values, strict=True))
            try:
                policy = make_policy(**params)
            except ValueError:
                continue
            runs = [run_episode(env, policy, sea, s, regime=regime)
                    for s, sea, regime in episodes]
            ret = summarise(runs)["reward"]
            table.append({**params, "mean_return": ret})
            if verbose:
                print(params, round(ret, 1), flush=True)
    finally:
        if own:
            env.close()
    best = max(table, key=lambda row: row["mean_return"])
    return {k: best[k] for k in grid}, table


def main(argv: list[str] | None = None) -> None:
    """``python -m agents.tuning_v1 tune [--seeds N] [--which baseline,damping]``."""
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
