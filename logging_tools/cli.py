"""The telemetry sub-commands of ``tlp``: ``run``, ``replay`` and ``recover``.

The builders only declare arguments (``tlp --help`` imports nothing heavy); gymnasium,
mcap and rerun are imported when a command runs.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

__all__ = ["build_recover", "build_replay", "build_run", "response_summary"]

DEFAULT_ENV = "tlp_env/Passive-v0"
DEFAULT_HS = 9.0
DEFAULT_CURRENT = 1.0
DEFAULT_SEED = 1
DEFAULT_DURATION = 600.0


def _error(message: str) -> int:
    print(f"tlp: error: {message}", file=sys.stderr)
    return 2


def _needs_extra(func: Any) -> Any:
    """Turn a missing optional dependency into one line saying what to install."""
    def run(args: argparse.Namespace) -> int:
        try:
            return func(args)
        except ModuleNotFoundError as exc:
            if (exc.name or "").split(".")[0] in ("gymnasium", "mcap", "mcap_protobuf",
                                                  "google", "foxglove_schemas_protobuf",
                                                  "rerun"):
                return _error(f"tlp {args.command} needs {exc.name}: "
                              "pip install 'tlp-env[telemetry]'")
            raise
    return run


def _size(path: Path) -> str:
    n = path.stat().st_size
    return f"{n / 1e6:.2f} MB" if n >= 1e5 else f"{n / 1e3:.1f} kB"


# ============================================================================ summary
def response_summary(rec: Any) -> str:
    """The summary table of a recording's response (statistics after the wave ramp)."""
    import numpy as np

    tel = rec.telemetry
    meta = rec.metadata
    ramp = float((meta.get("config") or {}).get("numerics", {}).get("ramp_duration", 0.0))
    t = tel["time"]
    s = t >= ramp
    if not np.any(s):
        s = np.ones_like(t, dtype=bool)

    def stat(key: str, fn: Any, scale: float = 1.0) -> float:
        return float(fn(tel[key][s])) * scale if key in tel else math.nan

    rows = [
        ("surge mean", stat("surge", np.mean), "m"),
        ("surge std", stat("surge", np.std), "m"),
        ("surge max |.|", stat("surge", lambda a: np.max(np.abs(a))), "m"),
        ("set-down mean", stat("setdown", np.mean), "m"),
        ("set-down max", stat("setdown", np.max), "m"),
        ("pitch std", stat("pitch", np.std, 180.0 / math.pi), "deg"),
        ("pitch max |.|", stat("pitch", lambda a: np.max(np.abs(a)), 180.0 / math.pi), "deg"),
        ("top tension min", stat("tension_top", np.min, 1e-6), "MN"),
        ("top tension max", stat("tension_top", np.max, 1e-6), "MN"),
        ("bottom tension min", stat("tension_bottom", np.min, 1e-6), "MN"),
        ("bottom tension max", stat("tension_bottom", np.max, 1e-6), "MN"),
        ("min tension (all nodes)", stat("tension_min", np.min, 1e-6), "MN"),
        ("steps with slack", float(np.sum(tel["tension_min"] <= 0.0))
         if "tension_min" in tel else math.nan, "-"),
        ("stroke max |.|", stat("stroke", lambda a: np.max(np.abs(a))), "m"),
        ("reward total", float(np.sum(tel["reward"])), "-"),
        ("cost total", float(np.sum(tel["cost"])) if "cost" in tel else math.nan, "-"),
    ]
    width = max(len(r[0]) for r in rows)
    lines = [f"{'quantity':<{width}}  {'value':>12}  unit", "-" * (width + 20)]
    lines += [f"{name:<{width}}  {value:>12.4f}  {unit}" for name, value, unit in rows]
    failure = next((f for f in tel["failure"][::-1] if f), "") if "failure" in tel else ""
    end = rec.end or {}
    how = end.get("closed_by", "not finished")
    lines.append(f"({rec.n_steps} steps to t = {t[-1]:.1f} s; statistics after the "
                 f"{ramp:g} s wave ramp; episode end: {how}"
                 + (f", failure: {failure}" if failure else "") + ")")
    return "\n".join(lines)


# ============================================================================ run
def _control_steps(env: Any, duration: float) -> int | None:
    """Steps of ``duration`` [s] if the environment tells its control interval."""
    base = env.unwrapped
    for name in ("dt", "control_dt", "control_interval"):
        dt = getattr(base, name, None)
        if isinstance(dt, (int, float)) and dt > 0:
            return max(1, math.ceil(duration / dt - 1e-9))
    return None


def _cmd_run(args: argparse.Namespace) -> int:
    import gymnasium as gym
    import numpy as np

    import tlp_env  # noqa: F401 - registers the environments

    from .reader import read_recording
    from .recorder import McapRecorder

    sea = _sea_state(args)
    if args.env is None:  # the baseline controller needs the tensioner
        args.env = "tlp_env/StationKeeping-v0" if args.agent == "baseline" else DEFAULT_ENV
    out_dir = Path(args.out_dir)
    name = args.name or (f"{args.env.split('/')[-1].split('-')[0].lower()}-hs{sea.hs:g}"
                         f"-u{sea.current_tidal:g}-seed{sea.seed}")
    mcap_path = out_dir / f"{name}.mcap"
    try:
        env = gym.make(args.env, disable_env_checker=True)
    except gym.error.Error as exc:
        return _error(f"cannot make {args.env!r}: {exc}")
    steps = _control_steps(env, args.duration)
    limit = env.spec.max_episode_steps if env.spec is not None else None
    if steps is not None and limit is not None and limit < steps:  # a longer time limit
        env.close()
        env = gym.make(args.env, max_episode_steps=steps, disable_env_checker=True)
    rec_env = McapRecorder(env, mcap_path, flush_interval=args.flush_interval)
    print(f"tlp run: {args.env}, Hs {sea.hs:g} m, current {sea.current_tidal:g} m/s, "
          f"seed {sea.seed}, {args.duration:g} s, agent {args.agent}")
    t0 = time.perf_counter()
    obs, _ = rec_env.reset(seed=sea.seed, options={"sea_state": sea.to_dict()})
    rng = np.random.default_rng(sea.seed)
    space = rec_env.action_space
    controller, ctrl_state = None, None
    if args.agent == "baseline":
        from agents.baselines import ScheduledController

        controller = ScheduledController(control_dt=float(rec_env.unwrapped.control_dt))
    k = 0
    try:
        while True:
            if args.agent == "random":
                action = rng.uniform(-1.0, 1.0, size=space.shape).astype(space.dtype)
            elif controller is not None:
                action, ctrl_state = controller.predict(obs, ctrl_state)
            else:
                action = np.zeros(space.shape, dtype=space.dtype)
            obs, _, terminated, truncated, _ = rec_env.step(action)
            k += 1
            t = float(rec_env.unwrapped.telemetry()["time"])
            if terminated or truncated:
                break
            if (steps is not None and k >= steps) or t >= args.duration - 1e-9:
                break
    finally:
        rec_env.close()
    wall = time.perf_counter() - t0
    rec = read_recording(mcap_path)
    print(response_summary(rec))
    print(f"wall time {wall:.2f} s ({float(rec.telemetry['time'][-1]) / wall:,.0f} x real "
          f"time); wrote {mcap_path} ({_size(mcap_path)})")
    if not args.no_rrd:
        from .replay import to_rerun

        rrd_path = mcap_path.with_suffix(".rrd")
        to_rerun(rec, save=rrd_path)
        print(f"wrote {rrd_path} ({_size(rrd_path)}); view it with `rerun {rrd_path}` "
              f"or `tlp replay {mcap_path}`")
    return 0


def _sea_state(args: argparse.Namespace) -> Any:
    from tlp_env.cli import sea_state_from_args

    return sea_state_from_args(args)


def build_run(sub: Any) -> None:
    """Add ``tlp run``: one recorded default episode."""
    from tlp_env.cli import add_sea_state_arguments

    p = sub.add_parser(
        "run", help="run one recorded episode (the main job) and print its response",
        description="Run one episode of the environment (default: the passive quarter-ISSC "
                    f"platform in a {DEFAULT_HS:g} m sea with a {DEFAULT_CURRENT:g} m/s current) "
                    "and record every step to recordings/NAME.mcap (MCAP, protobuf) and "
                    "recordings/NAME.rrd (rerun). Prints the response statistics after the "
                    "wave ramp. SI units.",
    )
    p.add_argument("--env", default=None,
                   help=f"environment id (default {DEFAULT_ENV}; tlp_env/StationKeeping-v0 "
                        "with --agent baseline)")
    p.add_argument("--agent", choices=("zero", "random", "baseline"), default="zero",
                   help="actions: zero (the passive platform; default), uniform random, or "
                        "baseline (the current-scheduled tensioner controller of agents/)")
    add_sea_state_arguments(p)
    p.set_defaults(hs=DEFAULT_HS, current=DEFAULT_CURRENT, seed=DEFAULT_SEED)
    p.add_argument("--duration", type=float, default=DEFAULT_DURATION,
                   help=f"simulated time [s] (default {DEFAULT_DURATION:g}; the episode may "
                        "end earlier)")
    p.add_argument("--name", default=None,
                   help="recording name (default: ENV-hsHS-uCURRENT-seedSEED)")
    p.add_argument("--out-dir", default="recordings", help="directory of the recordings")
    p.add_argument("--flush-interval", type=float, default=1.0,
                   help="simulated seconds between flushes to disk [s]")
    p.add_argument("--no-rrd", action="store_true", help="do not write the rerun .rrd file")
    p.set_defaults(func=_needs_extra(_cmd_run))


# ============================================================================ replay
def _cmd_replay(args: argparse.Namespace) -> int:
    from .reader import RecordingError, read_recording

    try:
        rec = read_recording(args.recording)
    except (RecordingError, FileNotFoundError) as exc:
        return _error(str(exc))
    status = 0
    if args.resimulate:
        from .resimulate import resimulate

        report = resimulate(args.recording)
        print(report.summary())
        status = 0 if report.identical else 1
    if args.save or not args.resimulate:
        from .replay import to_rerun

        t0 = time.perf_counter()
        if args.save:
            to_rerun(rec, save=args.save, lateral_scale=args.lateral_scale)
            print(f"wrote {args.save} ({_size(Path(args.save))}) in "
                  f"{time.perf_counter() - t0:.2f} s: {rec.n_steps} steps")
        else:
            try:
                to_rerun(rec, spawn=True, lateral_scale=args.lateral_scale)
            except RuntimeError as exc:  # no viewer binary, no display
                return _error(f"cannot spawn the rerun viewer ({str(exc).splitlines()[0]}); "
                              "on a headless machine write a file instead: tlp replay "
                              f"{args.recording} --save out.rrd")
    return status


def build_replay(sub: Any) -> None:
    """Add ``tlp replay``: view a recording in rerun, or re-simulate it."""
    p = sub.add_parser(
        "replay", help="view a recording in rerun (or save an .rrd; or re-simulate it)",
        description="Replay an MCAP recording in the rerun viewer (spawned), or write it to "
                    "an .rrd file with --save (headless machines). --resimulate re-runs the "
                    "episode from the recorded metadata and actions and reports the largest "
                    "deviation from the recording (exit status 1 if any).",
    )
    p.add_argument("recording", help="the .mcap file")
    p.add_argument("--save", metavar="OUT.rrd", default=None,
                   help="write an .rrd file instead of spawning the viewer")
    p.add_argument("--resimulate", action="store_true",
                   help="re-run the episode and compare (no viewer unless --save)")
    p.add_argument("--lateral-scale", type=float, default=10.0,
                   help="magnification of lateral displacements in the side view [-]")
    p.set_defaults(func=_needs_extra(_cmd_replay))


# ============================================================================ recover
def _cmd_recover(args: argparse.Namespace) -> int:
    from .reader import NotMcapError
    from .recover import recover

    try:
        report = recover(args.input, args.output)
    except (NotMcapError, FileNotFoundError, ValueError) as exc:
        return _error(str(exc))
    print(report.summary())
    return 0 if report.messages else 1


def build_recover(sub: Any) -> None:
    """Add ``tlp recover``: salvage a recording whose process was killed."""
    p = sub.add_parser(
        "recover", help="salvage an unfinished or damaged recording",
        description="Salvage an MCAP recording that was not finished (its process was "
                    "killed) or is damaged: keep every complete chunk whose CRC checks and "
                    "write a complete, indexed file. The input is only read.",
    )
    p.add_argument("input", help="the damaged .mcap file")
    p.add_argument("-o", "--output", required=True, help="the salvaged .mcap file to write")
    p.set_defaults(func=_needs_extra(_cmd_recover))
