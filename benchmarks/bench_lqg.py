"""Per-step cost of the v2 LQG (:class:`agents.lqg.LQGController`) against the v2 env step
(prints medians of several runs).

Each run resets ``tlp_env/StationKeeping-v2`` on a validation sea state and times, step by
step and in the same loop, ``LQGController.predict`` (one observation, the way
:func:`agents.episodes.run_episode` calls it) and ``env.step``: the env step is the
baseline, measured in the same process, interleaved with the controller, so that the
shared machine's load falls on both alike. The first run is a warm-up (the gain cache, the
v2 fatigue prices) and is left out of the medians; the gains designed during the timed
runs are counted (``gains designed``).

Usage::

    PYTHONPATH=. python benchmarks/bench_lqg.py [--steps 900] [--repeats 5] [--seed 9100057]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym

import tlp_env  # noqa: F401  (registers the ids)
from agents import lqg
from agents.lqg import LQGController
from agents.sea_states import draw_episodes


def run(steps: int, seed: int) -> tuple[float, float]:
    """Mean seconds per ``predict`` and per ``env.step`` over ``steps`` steps of one
    episode of ``seed``."""
    env = gym.make("tlp_env/StationKeeping-v2", episode_seconds=float(steps))
    sea, _ = draw_episodes(1, seed, env.unwrapped.sea_distribution)[0]
    ctrl = LQGController(control_dt=float(env.unwrapped.control_dt), layout="v2")
    obs, _ = env.reset(seed=seed, options={"sea_state": sea})
    ctrl.reset(env.unwrapped)
    state = None
    t_pred = t_env = 0.0
    clock = time.perf_counter
    for _ in range(steps):
        t0 = clock()
        action, state = ctrl.predict(obs, state)
        t1 = clock()
        obs, _, term, trunc, _ = env.step(action)
        t2 = clock()
        t_pred += t1 - t0
        t_env += t2 - t1
        if term or trunc:
            break
    env.close()
    return t_pred / steps, t_env / steps


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=900)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--seed", type=int, default=9_100_057,
                   help="episode seed (default 9100057: an eddy inside, validation set)")
    a = p.parse_args()
    run(min(a.steps, 200), a.seed)  # warm-up
    cached = len(lqg._GAINS)
    pred, step = zip(*(run(a.steps, a.seed) for _ in range(a.repeats)), strict=True)
    mp, ms = statistics.median(pred), statistics.median(step)
    print(f"v2 LQG, {a.repeats} runs of {a.steps} steps (seed {a.seed}), medians:")
    print(f"  LQGController.predict  {mp * 1e3:8.3f} ms/step")
    print(f"  env.step (baseline)    {ms * 1e3:8.3f} ms/step")
    print(f"  predict / env.step     {mp / ms:8.3f}")
    print(f"  gains designed in the timed runs: {len(lqg._GAINS) - cached}")


if __name__ == "__main__":
    main()
