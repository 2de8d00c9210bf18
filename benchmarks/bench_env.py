"""Environment steps per second of ``tlp_env.TLPEnv`` (prints medians of several runs).

Case: the default configuration (quarter ISSC, 50 nodes), 1 s control step, actuation on,
a pinned sea state of Hs 15 m (one-parameter PM, 100 components) with a 1 m/s tidal
current, uniformly random actions; an episode that terminates (the tendon goes slack in
such a sea now and then) is reset on the same sea state. Also: resets that draw a new sea
state from the site distribution every 600 steps (each builds a model, about 5 ms), the
physics alone (``SimState.step``, the floor), and vector envs. The v1 benchmark
(``tlp_env/StationKeeping-v1``: topsides, NPD gusts, wave drift, 14 observations) beside
v0: a pinned storm with an eddy onset, and episodes drawn from its site climate; v2
(``tlp_env/StationKeeping-v2``: Froude-Krylov keel pressure, rainflow fatigue, sensor noise,
a model build per episode for the drawn hull coefficients) on the same pinned storm and on
its site-climate episodes. The v1 and v2 cases run interleaved (v1, v2, v1, v2, ...) so that
the shared machine's load falls on both alike; ``--v1-v2`` runs only those.

Usage::

    python benchmarks/bench_env.py [--steps 5000] [--repeats 5] [--envs 2] [--v1-v2]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import tlp_env  # noqa: F401  (registers the ids)
from tlp_env import SeaState, TLPEnv
from tlp_env.env import (
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    ENV_ID_STATION_KEEPING_V2,
)

SEA = SeaState(hs=15.0, current_tidal=1.0, seed=1)
#: A v1 storm with an eddy onset (NPD gusts about 20 m/s).
SEA_V1 = SeaState(hs=5.0, tp=9.0, spectrum="jonswap", gamma=2.0, current_tidal=0.3,
                  current_ramp_to=1.5, current_ramp_start=600.0, current_ramp_duration=1200.0,
                  current_wind=0.4, wind_speed=20.0, wind_spectrum="npd", seed=3)


def _single(steps: int, pinned: bool, v1: bool = False, v2: bool = False) -> float:
    import gymnasium as gym

    if v2:
        env = gym.make(ENV_ID_STATION_KEEPING_V2).unwrapped
    else:
        env = gym.make(ENV_ID_STATION_KEEPING_V1).unwrapped if v1 else TLPEnv()
    v1 = v1 or v2
    options = {"sea_state": SEA_V1 if v1 else SEA} if pinned else None
    env.reset(seed=0, options=options)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 1)).astype(np.float32)
    t0 = time.perf_counter()
    k = 0
    for a in actions:
        _, _, terminated, _, _ = env.step(a)
        k += 1
        if terminated or k == (3600 if v1 else 600):
            env.reset(options=options)
            k = 0
    return steps / (time.perf_counter() - t0)


def _physics_only(steps: int) -> float:
    env = TLPEnv()
    env.reset(seed=0, options={"sea_state": SEA})
    state, n_sub = env.sim_state, round(1.0 / env.model.dt)
    strokes = np.random.default_rng(0).uniform(-3, 3, steps)
    t0 = time.perf_counter()
    for s in strokes:
        state.command_stroke(s)
        state.step(n_sub)
    return steps / (time.perf_counter() - t0)


def _vector(kind: str, n_envs: int, steps: int) -> float:
    import gymnasium as gym

    fns = [lambda: gym.make(ENV_ID_STATION_KEEPING) for _ in range(n_envs)]
    if kind == "sync":
        venv = gym.vector.SyncVectorEnv(fns)
    else:
        venv = gym.vector.AsyncVectorEnv(fns)
    venv.reset(seed=0, options={"sea_state": SEA})
    actions = np.random.default_rng(0).uniform(-1, 1, (steps // n_envs, n_envs, 1))
    actions = actions.astype(np.float32)
    venv.step(actions[0])  # warm up the workers
    t0 = time.perf_counter()
    for a in actions:
        venv.step(a)
    rate = len(actions) * n_envs / (time.perf_counter() - t0)
    venv.close()
    return rate


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark and print medians (env steps per wall-clock second)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=5000, help="env steps per run")
    parser.add_argument("--repeats", type=int, default=5, help="runs per case (median)")
    parser.add_argument("--envs", type=int, default=2, help="sub-envs of the vector envs")
    parser.add_argument("--v1-v2", action="store_true", help="only the v1 and v2 cases")
    args = parser.parse_args(argv)

    _single(200, True)  # compile/load kernels, fill the model cache
    _single(200, True, v1=True)
    _single(200, True, v2=True)
    print(f"env steps per second (1 s control step; median of {args.repeats} runs of "
          f"{args.steps} steps)")
    pairs = {
        "pinned storm + eddy onset": (lambda: _single(args.steps, True, True),
                                      lambda: _single(args.steps, True, v2=True)),
        "new site-climate episode every 3600 steps":
            (lambda: _single(args.steps, False, True),
             lambda: _single(args.steps, False, v2=True)),
    }
    for name, (f1, f2) in pairs.items():
        r1, r2 = [], []
        for _ in range(args.repeats):  # interleaved
            r1.append(f1())
            r2.append(f2())
        m1, m2 = statistics.median(r1), statistics.median(r2)
        print(f"  v1, {name:<44s} {m1:9.0f}   (min {min(r1):.0f}, max {max(r1):.0f})")
        print(f"  v2, {name:<44s} {m2:9.0f}   (min {min(r2):.0f}, max {max(r2):.0f})"
              f"   v2/v1 {m2 / m1:.2f}")
    if args.v1_v2:
        return
    cases = {
        "physics only (SimState.step, 23 substeps)": lambda: _physics_only(args.steps),
        "TLPEnv, pinned Hs 15 m + 1 m/s current": lambda: _single(args.steps, True),
        "TLPEnv, new drawn sea state every 600 steps": lambda: _single(args.steps, False),
        f"SyncVectorEnv x{args.envs} (gym.make, pinned)":
            lambda: _vector("sync", args.envs, args.steps),
        f"AsyncVectorEnv x{args.envs} (gym.make, pinned)":
            lambda: _vector("async", args.envs, args.steps),
    }
    for name, fn in cases.items():
        rates = [fn() for _ in range(args.repeats)]
        print(f"  {name:<48s} {statistics.median(rates):9.0f}   "
              f"(min {min(rates):.0f}, max {max(rates):.0f})")


if __name__ == "__main__":
    main()
