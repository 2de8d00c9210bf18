"""Telemetry benchmark: the cost of recording, the size of a recording, replay speed.

Prints

1. environment steps per second, unlogged and logged (``McapRecorder``, default settings and
   variants), for the passive platform in the ``tlp run`` sea state, with the bytes per
   step of each variant's file;
2. where a logged step's extra time goes (each part timed right after a physics step, as
   in the stepping loop: the caches are then cold, which is what recording costs);
3. bytes per simulated hour of a default recording;
4. the time to read a one-hour recording and to convert it to rerun (``.rrd``).

Run: ``python benchmarks/bench_telemetry.py [--steps 2000] [--rounds 9] [--hours 1]``.
The machine may be shared: unlogged and logged environments step in interleaved rounds in
one process, and the table gives medians over the rounds (the cost is the median of the
per-round ratios logged / unlogged).
"""

from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np

import tlp_env  # noqa: F401 - registers the environments
from logging_tools import McapRecorder, read_recording, to_rerun
from logging_tools.fields import step_fields, step_message
from tlp_env import SeaState

ENV_ID = "tlp_env/Passive-v0"  # timing: the physics cost does not depend on the action
HOUR_ENV_ID = "tlp_env/StationKeeping-v0"  # the one-hour recording: a moving tensioner
SEA = SeaState(hs=9.0, current_tidal=1.0, seed=1)
VARIANTS = {
    "default (flush every 5 s, scene every 10 s)": {},
    "flush every 1 s": {"flush_interval": 1.0},
    "lz4": {"compression": "lz4"},
    "zstd": {"compression": "zstd"},
    "scene every step": {"scene_interval": 0.0},
    "flush every 2 s": {"flush_interval": 2.0},
    "flush every 10 s": {"flush_interval": 10.0},
}


def _make(control_dt: float) -> gym.Env:
    """One long episode (no time limit within the rounds: a reset every 600 steps would be
    timed too, and for a recorder it opens a new file)."""
    seconds = 1e7
    with warnings.catch_warnings():  # (the legacy id on purpose: the docs' benchmark case)
        warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
        return gym.make(ENV_ID, control_dt=control_dt, episode_seconds=seconds,
                        max_episode_steps=round(seconds / control_dt))


def steps_per_second(control_dt: float, steps: int, rounds: int, directory: Path,
                     variants: dict[str, dict] = VARIANTS) -> None:
    print(f"\n## steps per second ({ENV_ID}, control_dt {control_dt:g} s, Hs {SEA.hs:g} m, "
          f"current {SEA.current_tidal:g} m/s; medians of {rounds} interleaved rounds of "
          f"{steps} steps)")
    options = {"sea_state": SEA.to_dict()}
    plain = _make(control_dt)
    plain.reset(seed=1, options=options)
    logged = {}
    for name, kwargs in variants.items():
        path = directory / f"dt{control_dt:g}-v{len(logged)}.mcap"
        env = McapRecorder(_make(control_dt), path, **kwargs)
        env.reset(seed=1, options=options)
        logged[name] = (env, path)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(steps, 1)).astype(np.float32)
    times: dict[str, list[float]] = {name: [] for name in ["unlogged", *logged]}
    for _ in range(rounds):
        for name, env in [("unlogged", plain), *((k, v[0]) for k, v in logged.items())]:
            t0 = time.perf_counter()
            for a in actions:
                _, _, term, trunc, _ = env.step(a)
                if term or trunc:  # (not expected: no time limit, a sea state it holds)
                    raise RuntimeError(f"{name}: the episode ended ({term=}, {trunc=})")
            times[name].append((time.perf_counter() - t0) / steps)
    for env, _ in logged.values():
        env.close()
    plain.close()
    base = np.array(times["unlogged"])
    print(f"{'':46} {'steps/s':>8} {'us/step':>8} {'cost':>6} {'(min-max)':>12} "
          f"{'bytes/step':>10}")
    for name, values in times.items():
        dt = float(np.median(values))
        if name == "unlogged":
            print(f"{name:46} {1 / dt:8.0f} {1e6 * dt:8.1f}")
            continue
        ratios = 100 * (np.array(values) / base - 1)
        size = logged[name][1].stat().st_size / (rounds * steps + 1)
        print(f"{name:46} {1 / dt:8.0f} {1e6 * dt:8.1f} {np.median(ratios):5.0f} % "
              f"{f'({ratios.min():.0f}-{ratios.max():.0f} %)':>12} {size:10.0f}")


def breakdown(directory: Path, n: int = 2000) -> None:
    print("\n## where a logged step's extra time goes (us, each part right after a physics "
          "step; median of 5)")
    options = {"sea_state": SEA.to_dict()}
    rec = McapRecorder(_make(1.0), directory / "breakdown.mcap")
    obs, info = rec.reset(seed=1, options=options)
    base = rec.unwrapped
    a = np.zeros(1, np.float32)

    def in_the_loop(fn) -> float:
        """The cost of ``fn`` called after every physics step (cold caches)."""
        out = []
        for _ in range(5):
            total = 0.0
            for _ in range(n):
                base.step(a)
                t0 = time.perf_counter()
                fn()
                total += time.perf_counter() - t0
            out.append(total / n)
        return 1e6 * float(np.median(out))

    def physics() -> float:
        out = []
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(n):
                base.step(a)
            out.append((time.perf_counter() - t0) / n)
        return 1e6 * float(np.median(out))

    def record() -> None:
        rec._step += 1
        rec._write_step(a, obs, 1.0, False, False, info)

    encoder = rec._encoder

    def encode() -> bytes:
        return encoder.encode(base.telemetry_scalars(), step=1, episode=0, action=a,
                              observation=obs, reward=1.0, terminated=False, truncated=False,
                              info=info)[0]

    def generic() -> bytes:
        fields = step_fields(base.telemetry(), step=1, episode=0, action=a, observation=obs,
                             reward=1.0, info=info)
        return step_message(fields).SerializeToString()

    rows = {
        "env.step (the physics of 1 s, unlogged)": physics(),
        "McapRecorder._write_step (all of it)": in_the_loop(record),
        "  StepEncoder.encode(telemetry_scalars()): the Step": in_the_loop(encode),
        "  tendon_arrays()": in_the_loop(base.tendon_arrays),
        "  (generic: telemetry(), step_fields, step_message)": in_the_loop(generic),
    }
    for name, us in rows.items():
        print(f"{name:52} {us:8.1f}")
    rec.close()


def size_and_replay(hours: float, directory: Path) -> None:
    seconds = 3600.0 * hours
    print(f"\n## a {hours:g} h recording ({HOUR_ENV_ID}, random actions, control_dt 1 s, "
          "default settings)")
    path = directory / "hour.mcap"
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
        env = McapRecorder(gym.make(HOUR_ENV_ID, control_dt=1.0, episode_seconds=seconds,
                                    max_episode_steps=round(seconds)), path)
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
    parser.add_argument("--rounds", type=int, default=9, help="interleaved timing rounds")
    parser.add_argument("--hours", type=float, default=1.0, help="simulated hours to record")
    parser.add_argument("--default-only", action="store_true",
                        help="only the unlogged, the default recorder and one flushing every "
                             "1 s, interleaved (no breakdown, no long recording)")
    parser.add_argument("--control-dt", type=float, nargs="+", default=[1.0, 0.25],
                        help="control steps [s] of the steps-per-second tables")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp)
        variants = {k: v for k, v in VARIANTS.items()
                    if k.startswith(("default", "flush every 1 s"))} \
            if args.default_only else VARIANTS
        for control_dt in args.control_dt:
            steps_per_second(control_dt, args.steps, args.rounds, directory, variants)
        if args.default_only:
            return
        breakdown(directory)
        size_and_replay(args.hours, directory)


if __name__ == "__main__":
    main()
