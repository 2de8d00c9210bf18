"""``tlp run``: one recorded episode of the environment, its response, MCAP and rerun files.

The main job of the project (README: ``pip install -e ".[telemetry]" && tlp run``). Every
input is checked before a file is created: the environment id (``tlp_env/*`` only), the
duration, the recording name (a file name, never a path), the output directory, an existing
recording (refused without ``--force``) and the sea state (the environment is reset once
before the recorder is attached, which also compiles the simulator).
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
import time
import warnings
from pathlib import Path
from typing import Any

from ..base.files import WriteError
from .common import (
    HelpFormatter,
    add_sea_state_arguments,
    check_output_dir,
    check_positive,
    format_size,
    nearest_existing,
    numba_cache_is_cold,
    sea_state_from_args,
    warn,
)
from .errors import (
    EXIT_WRITE_FAILED,
    LOAD_FLAGS,
    CommandFailedError,
    UsageError,
    given_flags,
    named_value_error,
    one_line_failures,
    simulator_errors,
)
from .summary import format_summary, ramp_note

__all__ = ["AGENT_ENV", "DEFAULT_CURRENT", "DEFAULT_DURATION", "DEFAULT_ENV", "DEFAULT_HS",
           "DEFAULT_SEED", "build", "check_episode_size", "default_name"]

DEFAULT_ENV = "tlp_env/Passive-v0"
"""``--env`` of the plain ``tlp run`` (``--agent zero``): the paper's passive platform."""
AGENT_ENV = "tlp_env/StationKeeping-v2"
"""``--env`` of ``tlp run --agent`` with any other agent (a model: the id it was trained
on), :data:`agents.env_ids.DEFAULT_ENV_ID`."""
#: ``--agent`` values that are not a controller or a model.
_OWN_AGENTS = ("zero", "random")
DEFAULT_HS = 9.0
DEFAULT_CURRENT = 1.0
DEFAULT_SEED = 1
DEFAULT_DURATION = 600.0
#: Cold compile of the simulator [s] per second of :func:`speed_probe`:
#: numba's typing and lowering are CPython work, so the compile scales with the machine's
#: CPython speed, which on the 2-core reference machine varies from day to day by a factor of
#: about 4 (cold `tlp run`, ``NUMBA_CACHE_DIR`` a new directory each: compile 34-35 s on
#: 2026-12-16, 7-8 s on 2026-12-18). Calibrated by ``benchmarks/bench_first_run.py`` on
#: 2026-12-18: compile 7.9 s and probe 3.36 ms (medians of 5 cold runs), ratio 2321; again
#: after the telemetry moved to the mcap and protobuf libraries (``--rounds 3 --no-rrd``, idle
#: machine, 2026-12-23): compile 15.3 s and probe 5.17 ms, ratio 2913.
COMPILE_PER_PROBE_SECOND = 2900.0


def speed_probe() -> float:
    """Seconds of a fixed small CPython workload (dictionary, tuple and string work, the kind
    numba's compiler does), the best of 5: about 3.5 ms on the reference machine."""
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        table: dict[tuple[str, int], int] = {}
        for i in range(20_000):
            key = ("v", i & 255)
            table[key] = table.get(key, 0) + len(str(i))
        best = min(best, time.perf_counter() - t0)
    return best


#: Slowest cold compile seen against the idle estimate: 62.8 s for an announced 5 s on a
#: loaded 2-core machine (2026-12-22), so the notice gives a range up to this many times the
#: idle figure, and never less than a minute.
BUSY_FACTOR = 12.0


def compile_estimate(probe_seconds: float) -> tuple[int, int]:
    """The cold compile [s] to announce for a :func:`speed_probe` of ``probe_seconds``: the
    idle machine's figure (rounded to 5 s, at least 5 s) and the figure when the machine is
    busy (:data:`BUSY_FACTOR` times it, at least 60 s): the probe is too short to see the
    load that a compile of several seconds meets."""
    idle = max(5, 5 * round(COMPILE_PER_PROBE_SECOND * probe_seconds / 5.0))
    return idle, max(60, 5 * round(BUSY_FACTOR * idle / 5.0))


_ENV_PREFIX = "tlp_env/"


def default_name(env_id: str, agent: str, sea: Any, duration: float) -> str:
    """``passive-zero-hs9-u1-seed1-600s``: env, agent, Hs [m], current [m/s], seed, duration
    (the env's version after its name from v1 on: ``passive_v1-zero-...``)."""
    base, _, version = env_id.split("/")[-1].partition("-")
    short = base.lower() + (f"_{version.lower()}" if version.lower() not in ("", "v0") else "")
    return (f"{short}-{agent}-hs{sea.hs:g}-u{sea.current_tidal:g}-seed{sea.seed}"
            f"-{duration:g}s")


def _make_env(gym: Any, env_id: str, duration: float, *,
              own_default: bool = False) -> tuple[Any, int]:
    """The environment with a time limit of at least ``duration`` [s], and the control steps
    of ``duration``: one ``gymnasium.make``, the longer limit (if needed) read from the id's
    registered keyword arguments.

    ``own_default``: ``env_id`` is the command's own :data:`DEFAULT_ENV`, not the user's
    choice, so gymnasium's "out of date" warning for that legacy id (which the user could
    not have avoided) is not shown; an id given with ``--env`` keeps it."""
    if not env_id.startswith(_ENV_PREFIX):
        raise UsageError(f"--env must be a tlp_env/* environment id (e.g. {DEFAULT_ENV}, "
                         f"tlp_env/StationKeeping-v0), got {env_id!r}")
    try:
        spec = gym.spec(env_id)
    except gym.error.Error as exc:
        known = sorted(k for k in gym.registry if k.startswith(_ENV_PREFIX))
        raise UsageError(f"--env {env_id!r}: {exc} (known: {', '.join(known)})") from None
    from ..env.settings import DEFAULT_CONTROL_DT

    control_dt = float(spec.kwargs.get("control_dt", DEFAULT_CONTROL_DT))
    steps = max(1, math.ceil(duration / control_dt - 1e-9))
    longer = {}
    if spec.max_episode_steps is not None and spec.max_episode_steps < steps:
        # the entry point's own TimeLimit follows episode_seconds; gymnasium.make's outer
        # one (the registered default horizon) needs the same number of steps
        longer = {"episode_seconds": steps * control_dt, "max_episode_steps": steps}
    with warnings.catch_warnings():
        if own_default:
            warnings.filterwarnings("ignore", f".*The environment {env_id} is out of date",
                                    DeprecationWarning)
        return gym.make(env_id, disable_env_checker=True, **longer), steps


def check_episode_size(base: Any, duration: float, out_dir: Path, rrd: bool) -> None:
    """Refuse an episode that could not finish: too many time steps, or recordings larger
    than the free disk space.

    Parameters
    ----------
    base : TLPEnv
        The unwrapped environment after a reset (its ``model.dt`` [s], ``control_dt`` [s]).
    duration : float
        Simulated time [s].
    out_dir : Path
        Where the recordings go.
    rrd : bool
        The rerun file is written too (about twice the MCAP size).
    """
    from ..model.simulate import MAX_TIME_STEPS  # the kernels: not for --help

    model = getattr(base, "model", None)
    control_dt = getattr(base, "control_dt", None)
    if model is None or not control_dt:
        return
    steps = math.ceil(duration / model.dt - 1e-9)
    if steps > MAX_TIME_STEPS:
        raise UsageError(f"--duration {duration:g} s needs {steps:.3g} time steps of "
                         f"{model.dt:.3g} s, more than the limit of {MAX_TIME_STEPS:.0e}: "
                         "shorten --duration")
    per_step = 8.0 * (3 * (model.n + 1) + 40) * (3.0 if rrd else 1.0)  # measured ~2.8 kB MCAP
    need = math.ceil(duration / control_dt - 1e-9) * per_step
    free = shutil.disk_usage(nearest_existing(out_dir)).free
    if need > free:
        raise UsageError(f"--duration {duration:g} s would record about {format_size(need)}, "
                         f"more than the {format_size(free)} free under --out {out_dir}")


@one_line_failures()
def run_run(args: argparse.Namespace) -> int:
    """Run ``tlp run``: one recorded episode."""
    import gymnasium as gym  # optional extra: telemetry
    import mcap  # noqa: F401  optional extra: telemetry

    from logging_tools.recorder import check_recording_name, record_episode  # (telemetry)

    from ..env.episode import policy_actions, random_actions, telemetry_statistics, zero_actions
    from ..physics import kernels
    from ..sea.current_variation import MAX_HORIZON, check_ramp_within

    if not args.no_rrd:
        import rerun  # noqa: F401  optional extra: telemetry (the .rrd file)
    duration = check_positive("--duration", args.duration, "s")
    if duration > MAX_HORIZON:
        raise UsageError(f"--duration must be <= {MAX_HORIZON:g} s (116 days: an episode's "
                         f"longest, the varying current's horizon), got {duration:g}")
    sea = sea_state_from_args(args)
    try:  # an eddy that would start or end after the episode (as tlp simulate)
        check_ramp_within(sea, duration)
    except ValueError as exc:
        raise UsageError(named_value_error(exc, args)) from None
    env_id, label = _env_and_label(args)
    try:
        name = check_recording_name(args.name, "--name") if args.name is not None else \
            default_name(env_id, label, sea, duration)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    out_dir = check_output_dir(args.out, "--out")
    mcap_path = out_dir / f"{name}.mcap"
    rrd_path = mcap_path.with_suffix(".rrd")
    existing = [p for p in (mcap_path, *(() if args.no_rrd else (rrd_path,)))
                if os.path.lexists(p)]  # (a link too, also a dangling one)
    if existing and not args.force:
        raise UsageError(f"{existing[0]} exists (another run of the same name); give --name "
                         "or --force to overwrite it")
    if any(p.is_dir() for p in existing):
        raise UsageError(f"{existing[0]} is a directory; give another --name")
    env, steps = _make_env(gym, env_id, duration,
                           own_default=args.env is None and env_id == DEFAULT_ENV)
    policy = _policy(args.agent, env_id, float(env.unwrapped.control_dt))
    cold = numba_cache_is_cold([kernels])
    print(f"tlp run: {env_id}, Hs {sea.hs:g} m, current {sea.current_tidal:g} m/s, "
          f"seed {sea.seed}, {duration:g} s, agent {args.agent}", flush=True)
    if cold:
        idle, busy = compile_estimate(speed_probe())
        print(f"compiling the simulator once: about {idle} s on this machine when idle, up "
              f"to {busy} s when it is busy (later runs use numba's cache)...", flush=True)
    t0 = time.perf_counter()
    options = {"sea_state": sea}
    with simulator_errors(args):  # the sea state and the static equilibrium, no file yet
        obs, info = env.reset(seed=sea.seed, options=options)
        failure, why = env.unwrapped.static_failure()
        if failure:
            loads = given_flags(args, LOAD_FLAGS) or "the default current and wind"
            raise UsageError(f"{loads}: the static equilibrium already breaks the "
                             f"{failure} limit ({why}): the episode would end at its first "
                             "step; give a current the platform can hold")
        check_episode_size(env.unwrapped, duration, out_dir, not args.no_rrd)
    ramp = env.unwrapped.config.numerics.ramp_duration
    if note := ramp_note(duration, ramp):
        warn(note)
    out_dir.mkdir(parents=True, exist_ok=True)
    # the recording is created exclusively (a link or another run's file there is refused;
    # --force unlinks the old one first); a failed write is one line naming tlp recover
    flush = {} if args.flush_interval is None else {"flush_interval": args.flush_interval}
    act = (zero_actions(env.action_space) if args.agent == "zero" else
           random_actions(env.action_space, sea.seed) if args.agent == "random" else
           policy_actions(policy, env.unwrapped))
    warm = time.perf_counter() - t0
    try:
        run, columns, end = record_episode(env, mcap_path, act, obs, info, seed=sea.seed,
                                           options=options, max_steps=steps, until=duration,
                                           overwrite=args.force, **flush)
    except WriteError as exc:  # the streamed recording stays: tlp recover salvages it
        raise CommandFailedError(str(exc), EXIT_WRITE_FAILED) from None
    t_end = float(run.info["time"])
    failure = str(run.info["failure"])
    notes = [f"{run.steps} steps to t = {t_end:.1f} s",
             f"episode end: {end.get('closed_by', 'not finished')}"]
    if failure:
        notes.append(f"failure: {failure}")
    print(format_summary(telemetry_statistics(columns, ramp), ramp=ramp,
                         duration=t_end, notes=notes))
    first, rest = run.first_step_wall, run.rest_wall
    per_step = t_end / max(run.steps, 1)
    speed = (f"{(t_end - per_step) / rest:,.0f} x real time after the first step"
             if run.steps > 1 and rest > 0 else "one step")
    compiled = f"; compiling {warm + first:.1f} s" if cold else ""
    print(f"wall time {warm + first + rest:.2f} s ({speed}{compiled}); wrote {mcap_path} "
          f"({format_size(mcap_path.stat().st_size)})")
    if not args.no_rrd:
        from logging_tools.reader import read_recording  # optional extra: telemetry
        from logging_tools.replay import to_rerun  # (rerun)

        try:
            to_rerun(read_recording(mcap_path), save=rrd_path)
        except WriteError as exc:
            raise CommandFailedError(f"{exc}; the recording {mcap_path} is complete: write "
                                     f"the .rrd later with `tlp replay {mcap_path} --save "
                                     "OUT.rrd`", EXIT_WRITE_FAILED) from None
        print(f"wrote {rrd_path} ({format_size(rrd_path.stat().st_size)}); view it with "
              f"`rerun {rrd_path}` or `tlp replay {mcap_path}`")
    if failure:
        print(f"tlp run: the episode stopped early at t = {t_end:.1f} s of {duration:g} s: "
              f"{failure} (the recording keeps every step up to it)", file=sys.stderr)
        return 3
    return 0


def _env_and_label(args: argparse.Namespace) -> tuple[str, str]:
    """The env id of ``tlp run`` and the agent's label in the recording's default name.

    ``--env`` if given; else :data:`DEFAULT_ENV` for ``--agent zero``, the id a model was
    trained on (its run.json) for a model, :data:`AGENT_ENV` for the others. A model
    trained on another id than ``--env`` is refused (one line naming both).
    """
    agent = args.agent
    if agent == "zero":
        return args.env or DEFAULT_ENV, agent
    from agents.policy_sets import controller_names

    if agent == "random" or agent in controller_names():
        if args.env is None:
            return AGENT_ENV, agent
        if agent != "random" and args.env.startswith(_ENV_PREFIX):
            _station_keeping(args.env)
        return args.env, agent
    path = Path(agent)
    if not path.exists():
        raise UsageError(f"--agent must be zero, random, one of "
                         f"{', '.join(controller_names())} or a model (.zip or run directory "
                         f"of tlp train), got {agent!r}: no such file")
    from agents.evaluate import env_of_model  # optional extra: rl

    try:
        env_id = env_of_model(path, _station_keeping(args.env) if args.env else None,
                              what="--agent")
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    stem = path.name if path.is_dir() else path.stem
    return env_id, "".join(c if c.isalnum() or c in "_.-" else "_" for c in stem) or "model"


def _station_keeping(env_id: str) -> str:
    """``env_id`` if a controller or a model can act in it (:func:`check_env_id`)."""
    from agents.env_ids import check_env_id

    try:
        return check_env_id(env_id)
    except ValueError as exc:
        raise UsageError(f"{exc} (with --agent)") from None


def _policy(agent: str, env_id: str, control_dt: float) -> Any:
    """The policy of ``--agent`` (None for zero and random): a controller of ``env_id``'s
    version by name, or the model (after its digests are checked)."""
    if agent in _OWN_AGENTS:
        return None
    from agents.evaluate import resolve_policy  # optional extra: rl

    try:
        return resolve_policy(agent, env_kwargs={"control_dt": control_dt}, env_id=env_id)
    except ValueError as exc:
        raise UsageError(f"--agent {agent!r}: {exc}") from None


def build(sub: Any) -> None:
    """Add ``tlp run`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "run", help="run one recorded episode (the main job) and print its response",
        formatter_class=HelpFormatter,
        description="Run one episode of the environment (default: the passive quarter-ISSC "
                    f"platform in a {DEFAULT_HS:g} m sea with a {DEFAULT_CURRENT:g} m/s current) "
                    "and record every step to OUT/NAME.mcap (MCAP, protobuf) and "
                    "OUT/NAME.rrd (rerun). Prints the response statistics after the "
                    "wave ramp. SI units. Needs the telemetry extra.",
    )
    p.add_argument("--env", default=None,
                   help=f"environment id, tlp_env/* only (default: {DEFAULT_ENV} with --agent "
                        f"zero; with another --agent {AGENT_ENV}, or for a model the id it "
                        "was trained on)")
    p.add_argument("--agent", default="zero", metavar="AGENT",
                   help="actions: zero (the passive platform), random (uniform), a "
                        "controller of agents/ for --env's version (baseline: the stroke "
                        "scheduled on the measured current; damping; lqg) or a model (.zip or "
                        "run directory of tlp train; trusted files only: loading runs their "
                        "code)")
    add_sea_state_arguments(p)
    p.set_defaults(hs=DEFAULT_HS, current=DEFAULT_CURRENT, seed=DEFAULT_SEED)
    p.add_argument("--duration", type=float, default=DEFAULT_DURATION,
                   help="simulated time [s], > 0 (the episode may end earlier)")
    p.add_argument("--name", default=None,
                   help="recording file name without extension (default: "
                        "ENV-AGENT-hsHS-uCURRENT-seedSEED-DURATIONs)")
    p.add_argument("--out", "--out-dir", dest="out", default="recordings", metavar="DIR",
                   help="directory of the recordings")
    p.add_argument("--force", action="store_true",
                   help="overwrite a recording of the same name")
    p.add_argument("--flush-interval", type=float, default=None,
                   help="simulated seconds between flushes to disk [s]: a killed run loses "
                        "at most this much (default: the recorder's, 5 s)")
    p.add_argument("--no-rrd", action="store_true", help="do not write the rerun .rrd file")
    p.set_defaults(func=run_run, _parser=p)
