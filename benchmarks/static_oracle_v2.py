"""The static oracle's search against a fine grid of constants, per episode of v2.

    PYTHONPATH=. python benchmarks/static_oracle_v2.py --seeds 0 12 [--levels 17]

For each seed (training seeds by default: the check of the unimodality claim of
:mod:`agents.static_oracle`), prints the regime, the oracle's constant action, its return,
the number of episode simulations and the wall time of its search, the best of ``--levels``
evenly spaced constants in [-1, 1] with its return, the number of sign changes of the
return's slope along that grid (1: one maximum inside; 0: monotone) and the returns.
Every constant is a whole episode on a copy of the reset env (about 0.7-1 s for 3600 s).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import tlp_env  # noqa: F401  (registers the ids)
from agents.sea_states import draw_episodes
from agents.static_oracle import StaticOracle, constant_return


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs=2, default=[0, 12], metavar=("START", "STOP"))
    p.add_argument("--levels", type=int, default=17)
    p.add_argument("--episode-seconds", type=float, default=3600.0)
    a = p.parse_args(argv)
    env = gym.make("tlp_env/StationKeeping-v2", episode_seconds=a.episode_seconds)
    u = env.unwrapped
    levels = np.linspace(-1.0, 1.0, a.levels)
    for seed in range(*a.seeds):
        sea, regime = draw_episodes(1, seed, u.sea_distribution)[0]
        env.reset(seed=seed, options={"sea_state": sea})
        t = time.perf_counter()
        oracle = StaticOracle()
        oracle.reset(u)
        wall = time.perf_counter() - t
        curve = np.array([constant_return(u, lv) for lv in levels])
        slope = np.sign(np.diff(curve))
        changes = int(np.sum(slope[1:] != slope[:-1]))
        j = int(np.argmax(curve))
        print(f"{seed} {regime} | oracle {oracle.level:+.4f}: "
              f"{oracle.evaluations[oracle.level]:.2f} ({len(oracle.evaluations)} runs, "
              f"{wall:.1f} s) | grid best {levels[j]:+.3f}: {curve[j]:.2f} | sign changes "
              f"{changes} | " + " ".join(f"{c:.1f}" for c in curve), flush=True)
    env.close()


if __name__ == "__main__":
    main()
