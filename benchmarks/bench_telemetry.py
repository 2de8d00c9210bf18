"""Telemetry benchmark: the cost of recording, the size of a recording, replay speed.

Prints

1. environment steps per second, unlogged and logged (``McapRecorder``, default settings and
   variants), for the passive platform in the ``tlp run`` sea state;
2. where the recorder's time goes (``telemetry()``, encoding, writing and flushing);
3. bytes per simulated hour of a default recording;
4. the time to read a one-hour recording and to convert it to rerun (``.rrd``).

Run: ``python benchmarks/bench_telemetry.py [--steps 2000] [--hours 1]``. Timings are the
best of several interleaved rounds (the machine may be shared).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import tlp_env  # noqa: F401 - registers the environments
from logging_tools import McapRecorder, read_recording, to_rerun
from logging_tools.recorder import step_fields
from tlp_env import SeaState

ENV_ID = "tlp_env/Passive-v0"  # timing: the physics cost does not depend on the action
HOUR_ENV_ID = "tlp_env/StationKeeping-v0"  # the one-hour recording: a moving tensioner
SEA = SeaState(hs=9.0, current_tidal=1.0, seed=1)
VARIANTS = {
    "default (lz4, flush every 1 s, scene every step)": {},
    "zstd": {"compression": "zstd"},
    "scene every 10 steps": {"scene_every": 10},
    "flush every 10 s": {"flush_interval": 10.0},
    "flush every 10 s, scene every 10 steps": {"flush_interval": 10.0, "scene_every": 10},
}


def _make(control_dt: float) -> gym.Env:
    return gym.make(ENV_ID, control_dt=control_dt, episode_seconds=1e7)


def steps_per_second(control_dt: float, steps: int, rounds: int, directory: Path) -> None:
    print(f"\n## steps per second ({ENV_ID}, control_dt {control_dt:g} s, Hs {SEA.hs:g} m, "
          f"current {SEA.current_tidal:g} m/s)")
    options = {"sea_state": SEA.to_dict()}
    plain = _make(control_dt)
    plain.reset(seed=1, options=options)
    logged = {}
    for name, kwargs in VARIANTS.items():
        env = McapRecorder(_make(control_dt), directory / f"v{len(logged)}.mcap", **kwargs)
        env.reset(seed=1, options=options)
        logged[name] = env
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(steps, 1)).astype(np.float32)
    best = dict.fromkeys(["unlogged", *logged], np.inf)
    for _ in range(rounds):
        for name, env in [("unlogged", plain), *logged.items()]:
            t0 = time.perf_counter()
            for a in actions:
                _, _, term, trunc, _ = env.step(a)
                if term or trunc:  # (not expected in this sea state) a new episode
                    env.reset(seed=1, options=options)
            best[name] = min(best[name], (time.perf_counter() - t0) / steps)
    base = best["unlogged"]
    print(f"{'':48} {'steps/s':>9} {'us/step':>8} {'cost':>7}")
    for name, dt in best.items():
        cost = "" if name == "unlogged" else f"{100 * (dt / base - 1):6.0f} %"
        print(f"{name:48} {1 / dt:9.0f} {1e6 * dt:8.1f} {cost:>7}")
    for env in logged.values():
        env.close()
    plain.close()


def breakdown(directory: Path, n: int = 3000) -> None:
    print("\n## where a logged step's extra time goes (us per step, best of 5)")
    env = McapRecorder(_make(1.0), directory / "breakdown.mcap")
    obs, info = env.reset(seed=1, options={"sea_state": SEA.to_dict()})
    base = env.unwrapped
    a = np.zeros(1, np.float32)

    def timed(fn) -> float:
        fn()
        out = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            out = min(out, (time.perf_counter() - t0) / n)
        return 1e6 * out

    tel = base.telemetry()
    rows = {
        "env.unwrapped.telemetry() (the env's snapshot)": timed(base.telemetry),
        "step_fields (telemetry -> Step fields)": timed(lambda: step_fields(
            tel, step=1, episode=0, action=a, observation=obs, reward=1.0, info=info)),
        "_record (encode + write the 4 messages, flush)": timed(lambda: env._record(
            action=a, obs=obs, reward=1.0, terminated=False, truncated=False, info=info)),
        "env.step (physics, 1 s)": timed(lambda: base.step(a)),
    }
    for name, us in rows.items():
        print(f"{name:52} {us:8.1f}")
    env.close()


def size_and_replay(hours: float, directory: Path) -> None:
    seconds = 3600.0 * hours
    print(f"\n## a {hours:g} h recording ({HOUR_ENV_ID}, random actions, control_dt 1 s, "
          "default settings)")
    path = directory / "hour.mcap"
    env = McapRecorder(gym.make(HOUR_ENV_ID, control_dt=1.0, episode_seconds=seconds), path)
    env.reset(seed=1, options={"sea_state": SEA.to_dict()})
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, size=(1,)).astype(np.float32))
        done = term or trunc
    env.close()
    wall = time.perf_counter() - t0
    size = path.stat().st_size
    rec = read_recording(path)
    sim = rec.end["time_end"]
    print(f"recorded {rec.n_steps} steps ({sim:g} s simulated) in {wall:.2f} s of wall time; "
          f"episode end: {rec.end['closed_by']} {rec.end['failure']}")
    print(f"file size {size / 1e6:.2f} MB: {size / sim * 3600 / 1e6:.2f} MB per simulated hour "
          f"({size / (rec.n_steps + 1):.0f} bytes per step)")
    for topic, count in sorted(rec.message_counts.items()):
        print(f"  {topic:22} {count} messages")
    t0 = time.perf_counter()
    read_recording(path).load(["/tlp/telemetry", "/tlp/tendon"])
    print(f"read telemetry + tendon into numpy: {time.perf_counter() - t0:.2f} s")
    t0 = time.perf_counter()
    to_rerun(path, save=directory / "hour.rrd")
    rrd = (directory / "hour.rrd").stat().st_size
    print(f"convert to rerun (tlp replay --save): {time.perf_counter() - t0:.2f} s, "
          f".rrd {rrd / 1e6:.2f} MB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="steps per timing round")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved timing rounds")
    parser.add_argument("--hours", type=float, default=1.0, help="simulated hours to record")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp)
        for control_dt in (1.0, 0.25):
            steps_per_second(control_dt, args.steps, args.rounds, directory)
        breakdown(directory)
        size_and_replay(args.hours, directory)


if __name__ == "__main__":
    main()
