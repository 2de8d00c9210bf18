"""Dynamic headroom of ``tlp_env/StationKeeping-v2``: how much of the passive -> best
gap a *time-varying* stroke adds over the best *constant* stroke in hindsight.

    PYTHONPATH=. python benchmarks/headroom_v2.py --episodes 3 --seed 10000000

Per test episode (``reset(seed=s)``: the sea state, the hull coefficients and the sensor
noise of seed ``s``), on the real simulator, open loop (hindsight: no sensing involved):

* **passive**: ``tlp_env/Passive-v2``;
* **best constant**: the best of the constant actions ``--levels`` (in [-1, 1]) in hindsight;
* **best schedule**: a piecewise-constant action over ``--blocks`` equal blocks, improved from
  the best constant by coordinate search over the same levels (``--sweeps`` passes): a
  dynamic policy in hindsight, a *lower bound* of the preview oracle, so the headroom
  ``(schedule - constant) / (schedule - passive)`` it gives is a lower bound too (the ratio
  grows with the top reference).

Prints each episode (regime, returns, cost) and the headroom of the summed returns, plain
and weighted back to the site climate (``info["regime"]["weight"]``). The cost of one
episode is about 1 + levels + blocks x levels x sweeps simulations of the episode (1 h each,
about 1 s on one core).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import tlp_env  # noqa: F401  (registers the ids)
from tlp_env.env import ENV_ID_PASSIVE_V2, ENV_ID_STATION_KEEPING_V2

TEST_SEED_START = 10_000_000
"""The first test seed (that of ``agents.sea_states``)."""


def episode_return(env: gym.Env, seed: int, schedule: np.ndarray) -> tuple[float, float]:
    """Return and cost of the episode of ``seed`` under the open-loop ``schedule`` (one
    action per block of equal length)."""
    env.reset(seed=seed)
    steps = env.unwrapped.max_episode_steps
    block = -(-steps // len(schedule))
    ret = cost = 0.0
    for k in range(steps):
        _, r, term, trunc, info = env.step(np.array([schedule[k // block]], np.float32))
        ret += r
        cost += info["cost"]
        if term or trunc:
            break
    return ret, cost


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--seed", type=int, default=TEST_SEED_START)
    p.add_argument("--levels", type=float, nargs="+", default=[-1, -0.5, 0, 0.5, 1])
    p.add_argument("--blocks", type=int, default=6)
    p.add_argument("--sweeps", type=int, default=1)
    a = p.parse_args(argv)
    active = gym.make(ENV_ID_STATION_KEEPING_V2)
    passive = gym.make(ENV_ID_PASSIVE_V2)
    rows = []
    t0 = time.perf_counter()
    for seed in range(a.seed, a.seed + a.episodes):
        _, info = passive.reset(seed=seed)
        weight = info.get("regime", {}).get("weight", 1.0)
        r_passive, c_passive = episode_return(passive, seed, np.zeros(1))
        const = {lv: episode_return(active, seed, np.array([lv])) for lv in a.levels}
        best_level = max(const, key=lambda lv: const[lv][0])
        r_const, c_const = const[best_level]
        schedule = np.full(a.blocks, best_level)
        r_sched, c_sched = r_const, c_const
        for _ in range(a.sweeps):
            for b in range(a.blocks):
                for lv in a.levels:
                    if lv == schedule[b]:
                        continue
                    trial = schedule.copy()
                    trial[b] = lv
                    r, c = episode_return(active, seed, trial)
                    if r > r_sched:
                        schedule, r_sched, c_sched = trial, r, c
        rows.append((seed, info.get("regime"), weight, r_passive, r_const, r_sched))
        print(f"seed {seed} {info.get('regime')}: passive {r_passive:.1f} (cost "
              f"{c_passive:.0f} s), best constant {best_level:+g} {r_const:.1f} (cost "
              f"{c_const:.0f} s), best schedule {[float(x) for x in schedule]} {r_sched:.1f} (cost "
              f"{c_sched:.0f} s)", flush=True)
    arr = np.array([r[3:] for r in rows])
    w = np.array([r[2] for r in rows])
    for name, weights in (("plain", np.ones(len(rows))), ("site-weighted", w)):
        p_, c_, s_ = (weights[:, None] * arr).sum(axis=0)
        gap = s_ - p_
        head = (s_ - c_) / gap if gap > 0 else float("nan")
        print(f"{name}: passive {p_:.1f}, best constant {c_:.1f}, best schedule {s_:.1f}: "
              f"dynamic headroom (schedule - constant) / (schedule - passive) = {head:.1%}")
    print(f"wall time {time.perf_counter() - t0:.0f} s for {len(rows)} episodes")


if __name__ == "__main__":
    main()
