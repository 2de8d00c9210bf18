"""``tlp train`` and ``tlp evaluate``: station-keeping agents (the rl extra).

Both check every input before the long work: the training config and its SB3 keywords, the
run directory (an existing one is refused without ``--force``), the env keywords of an
evaluation and the files it writes.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from pathlib import Path
from typing import Any

from agents.config import (
    ALL_ALGORITHMS,
    RESIDUAL_FILTER_MAX,
    TrainConfig,
    read_config_file,
    residual_filter_error,
)
from agents.env_ids import ACTIVE_IDS, DEFAULT_ENV_ID, check_env_id, has_regimes
from agents.sea_states import MAX_EPISODES, TEST_SEED_START, TRAIN_SEED_END, seed_set
from agents.trust import TRUST_NOTE
from agents.validation import (
    check_output_dir,
    check_output_file,
    check_residual,
    check_train_out,
    env_settings,
    parse_algo_kwargs,
    parse_env_kwargs,
)
from tlp_env.base.files import atomic_write

from .common import HelpFormatter, check_input_file
from .errors import UsageError, one_line_failures

__all__ = ["build_evaluate", "build_train", "run_evaluate", "run_train"]

_TRUST = TRUST_NOTE


# ---------------------------------------------------------------------------- train
#: TrainConfig field -> the flag of ``tlp train`` that sets it.
_TRAIN_FLAGS = {"algo": "--algo", "timesteps": "--timesteps", "seed": "--seed",
                "n_envs": "--n-envs", "vec_env": "--vec-env", "eval_freq": "--eval-freq",
                "eval_episodes": "--eval-episodes", "checkpoint_freq": "--checkpoint-freq",
                "tensorboard": "--tensorboard", "progress_bar": "--progress",
                "env_id": "--env", "residual": "--residual",
                "residual_scale": "--residual-scale", "residual_filter": "--residual-filter",
                "lagrangian": "--lagrangian", "cost_limit": "--cost-limit",
                "lagrange_lr": "--lagrange-lr", "lagrange_init": "--lagrange-init",
                "lagrange_max": "--lagrange-max"}
_CONFIG_KEY = re.compile(r"TrainConfig\.([A-Za-z_]\w*)(?:\.([A-Za-z_]\w*))?")


def _as_written(text: str, flags: set[str], algo_flags: set[str], config: str | None) -> str:
    """A TrainConfig message with its field named as the user wrote it: the flag that set
    it (``--timesteps``, ``--algo-kwarg buffer_size``), else the key of the config file
    (``algo_kwargs.buffer_size``, the file named first)."""
    where = f"{config}: " if config else ""
    m = _CONFIG_KEY.search(text)
    if m is None:
        return f"{where}{text}"
    field, sub = m.group(1), m.group(2)
    if field == "algo_kwargs" and sub in algo_flags:
        return text.replace(m.group(0), f"--algo-kwarg {sub}", 1)
    if field in flags and field in _TRAIN_FLAGS:
        return text.replace(m.group(0), _TRAIN_FLAGS[field], 1)
    return where + text.replace(m.group(0), m.group(0)[len("TrainConfig."):], 1)


def _remove_empty_tree(top: Path) -> None:
    """Remove ``top`` and the directories under it if no file is left in them."""
    for root, _, _ in sorted(os.walk(top), key=lambda w: -len(w[0])):
        try:
            os.rmdir(root)
        except OSError:
            pass  # holds a file: kept


def _train_kept(args: argparse.Namespace) -> str:
    return (f"no model was saved under {args.out}; run the command again (--force if "
            f"{args.out} now holds files)")


@one_line_failures(_train_kept)
def run_train(args: argparse.Namespace) -> int:
    """Run ``tlp train``; status 130 if interrupted (the model is saved), 4 if a file could
    not be written (no truncated model is left)."""
    import stable_baselines3  # noqa: F401  optional extra: rl

    from agents.training import train  # optional extra: rl (imports gymnasium)

    if args.config:
        check_input_file(args.config, "--config")
    try:
        data = read_config_file(args.config) if args.config else {}
    except ValueError as exc:  # names the file
        raise UsageError(str(exc)) from None
    flags = {field: getattr(args, flag[2:].replace("-", "_"))
             for field, flag in _TRAIN_FLAGS.items()}
    data.update({k: v for k, v in flags.items() if v is not None})
    if args.env is not None:
        check_env_id(args.env)
    if args.residual is not None:
        check_residual(args.residual)
    if args.algo_kwarg:
        given = parse_algo_kwargs(args.algo_kwarg, data.get("algo", "sac"))
        data["algo_kwargs"] = {**data.get("algo_kwargs", {}), **given}
    try:
        cfg = TrainConfig.from_dict(data)
    except (TypeError, ValueError) as exc:
        given = {k for k, v in flags.items() if v is not None}
        algo_given = {k for k, _, _ in (i.partition("=") for i in args.algo_kwarg or ())}
        raise UsageError(_as_written(str(exc), given, {k.strip() for k in algo_given},
                                     args.config)) from None
    if cfg.seed + cfg.n_envs > TRAIN_SEED_END:
        raise UsageError(f"--seed + --n-envs must stay in the training range [0, "
                         f"{TRAIN_SEED_END:_}) (validation and test sea states lie above)")
    out = check_train_out(args.out, force=args.force)
    created = not out.exists()
    command = "tlp " + " ".join(sys.argv[1:]) if args.command_line is None else args.command_line
    if cfg.algo in ("tqc", "recurrent_ppo"):
        import sb3_contrib  # noqa: F401  optional extra: rl
    residual = (f", residual on {cfg.residual} (scale {cfg.residual_scale:g}"
                + (f", filter {cfg.residual_filter:g} s" if cfg.residual_filter else "") + ")"
                if cfg.residual else "") + (", Lagrangian" if cfg.lagrangian else "")
    print(f"tlp train: {cfg.algo}, {cfg.timesteps:,} steps, seed {cfg.seed}, {cfg.n_envs} "
          f"env(s) ({cfg.vec_env}) on {cfg.env_id}{residual} -> {out}", flush=True)
    try:
        res = train(cfg, out, command=command, force=args.force)
    except BaseException:
        if created and out.is_dir():
            _remove_empty_tree(out)  # leave no empty log/ or best/ behind a failed start
        raise
    state = "interrupted" if res.interrupted else "done"
    print(f"tlp train: {state} after {res.timesteps:,} steps in {res.wall_time:.0f} s "
          f"({res.timesteps / max(res.wall_time, 1e-9):.0f} steps/s)")
    print(f"  model          {res.model_path}")
    if res.vecnormalize_path is not None:
        print(f"  normalisation  {res.vecnormalize_path}")
    if res.best_model_path is not None:
        print(f"  best (validation sea states) {res.best_model_path}")
    curve = res.out / "learning_curve.png"
    if curve.is_file():
        print(f"  learning curve {curve}")
    print(f"  evaluate with  tlp evaluate {res.out} --episodes 20  (on {cfg.env_id}: "
          "the model carries its env id)")
    return 130 if res.interrupted else 0


def build_train(sub: Any) -> None:
    """Add ``tlp train`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "train", help="train a station-keeping agent (stable-baselines3)",
        formatter_class=HelpFormatter,
        description=f"Train an SB3 agent on {DEFAULT_ENV_ID} (or --env) with "
                    "VecNormalize, "
                    "evaluation on validation sea states (seeds 9,000,000 + k), checkpoints "
                    "and a progress bar; Ctrl-C saves the model and the normalisation. "
                    "Flags override the --config file, which overrides the defaults "
                    "(agents/config.py). Time in control steps (1 s each by default). "
                    "Needs the rl extra.",
    )
    p.add_argument("--algo", choices=ALL_ALGORITHMS, default=None,
                   help="algorithm: SB3's sac, td3, ppo or sb3-contrib's tqc, recurrent_ppo "
                        "(LSTM) (default: td3)")
    p.add_argument("--env", default=None, metavar="ID",
                   help=f"environment, one of {', '.join(ACTIVE_IDS)} (default: the "
                        f"config's, else {DEFAULT_ENV_ID}; v0 and v1 are legacy); with v1 "
                        "and v2 the run also writes learning_curve.png")
    p.add_argument("--residual", default=None, metavar="CONTROLLER",
                   help="train a residual on top of this classical controller of --env "
                        "(baseline, damping, lqg; v0: baseline): the action is "
                        "clip(a_ctrl + scale a_agent, -1, 1), "
                        "recorded in run.json so that evaluation rebuilds it")
    p.add_argument("--residual-scale", type=float, default=None, metavar="S",
                   help="weight of the agent's residual, in (0, 2] (default: 0.5)")
    p.add_argument("--residual-filter", type=float, default=None, metavar="TAU",
                   help="time constant [s] of a first-order low-pass of the agent's residual, "
                        f"in [0, {RESIDUAL_FILTER_MAX:g}] (default: 0, none)")
    p.add_argument("--lagrangian", action=argparse.BooleanOptionalAction, default=None,
                   help="v2: train on r - lambda cost, lambda [1/s] >= 0 by dual ascent on "
                        "the episodes' cost against --cost-limit, once per rollout (the "
                        "policy evaluates as any; docs/agents.md, Constrained training)")
    p.add_argument("--cost-limit", type=float, default=None, metavar="S",
                   help="mean episode cost limit [s] (default: the env's, 1 %% of the episode)")
    p.add_argument("--lagrange-lr", type=float, default=None, metavar="LR",
                   help="dual step [1/s^2]: lambda change per s of excess (default: 1e-3)")
    p.add_argument("--lagrange-init", type=float, default=None, metavar="L",
                   help="initial lambda [1/s] (default: 0)")
    p.add_argument("--lagrange-max", type=float, default=None, metavar="L",
                   help="upper bound of lambda [1/s] (default: 10)")
    p.add_argument("--timesteps", type=int, default=None,
                   help="environment steps, all sub-envs together (default: 100000)")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the algorithm and of the training sea states: sub-env i is "
                        "reset with seed + i (training range [0, 9e6); default: 0)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel sub-envs (default: 1)")
    p.add_argument("--vec-env", choices=("dummy", "subproc"), default=None,
                   help="DummyVecEnv or SubprocVecEnv (default: dummy)")
    p.add_argument("--out", required=True, metavar="DIR", help="run directory, e.g. runs/sac")
    p.add_argument("--force", action="store_true",
                   help="train into an existing, non-empty --out (its files are replaced)")
    p.add_argument("--config", default=None, help="training config file (.toml or .json)")
    p.add_argument("--algo-kwarg", action="append", metavar="KEY=VALUE",
                   help="SB3 constructor keyword, e.g. --algo-kwarg learning_rate=1e-3 "
                        "(repeatable)")
    p.add_argument("--eval-freq", type=int, default=None,
                   help="steps between evaluations on the validation sea states (0: none; "
                        "default: agents/config.py)")
    p.add_argument("--eval-episodes", type=int, default=None,
                   help="validation sea states per evaluation (default: 32)")
    p.add_argument("--checkpoint-freq", type=int, default=None,
                   help="steps between checkpoints (0: none; default: agents/config.py)")
    p.add_argument("--tensorboard", action=argparse.BooleanOptionalAction, default=None,
                   help="TensorBoard logs in OUT/tb (default: agents/config.py)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress on stderr: set-up, references, timesteps (default: on)")
    p.add_argument("--command-line", default=None, help=argparse.SUPPRESS)
    p.set_defaults(func=run_train)
    p.set_defaults(_parser=p)


# ---------------------------------------------------------------------------- evaluate
_NO_AGENT = ("none", "passive", "baseline")


def _model_path(model: str, env_id: str) -> Path:
    from agents.evaluate import DEFAULT_MODELS  # optional extra: rl

    if model != "default":
        return Path(model)
    path = DEFAULT_MODELS.get(env_id)
    if path is None or not path.is_file():
        have = ", ".join(k for k, p in DEFAULT_MODELS.items() if p.is_file())
        raise UsageError(f"MODEL default: no committed model for {env_id} yet (committed: "
                         f"{have}, with --env); give a model path or none")
    return path


def model_env(model: str | Path | None, given: str | None, *,
              what: str = "MODEL") -> tuple[str, dict[str, Any]]:
    """:func:`agents.evaluate.model_env` (the env id and keyword arguments of a model, from
    its run.json), its error one line of the command."""
    from agents.evaluate import model_env as resolve  # optional extra: rl

    try:
        return resolve(model, given, what=what)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _refuse_existing(paths: list[Path], flag: str, force: bool) -> None:
    """The overwrite rule: an existing output is refused unless ``--force``."""
    existing = [p for p in paths if os.path.lexists(p)]
    if existing and not force:
        raise UsageError(f"{flag}: {str(existing[0])!r} exists; give another name or "
                         "--force to overwrite it")


def _check_outputs(args: argparse.Namespace) -> Path | None:
    """Check --json, --record and --plots before the run (an existing output is refused
    without --force); the plots directory (or None)."""
    from agents.plots import OFFSET_PNG, TENSION_PNG

    if args.json:
        check_output_file(args.json, flag="--json", force=args.force)
    if args.record:
        check_output_dir(args.record, "--record")
        record = Path(args.record)
        if record.is_dir():
            _refuse_existing(sorted(record.glob("*.mcap")), "--record", args.force)
        import mcap  # noqa: F401  optional extra: telemetry (the recordings)
    plots = args.plots
    if plots is None and args.json and has_regimes(args.env):
        plots = str(Path(args.json).parent)  # v1, v2: beside the JSON
    if plots is None:
        return None
    flag = "--plots" if args.plots else "--json (its plots)"
    check_output_dir(plots, flag)
    _refuse_existing([Path(plots) / OFFSET_PNG, Path(plots) / TENSION_PNG], flag, args.force)
    import matplotlib  # noqa: F401  optional extra: viz (the plots)

    try:  # made now: a directory that cannot be made fails before the run
        Path(plots).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{flag} {plots!r} cannot be created: {exc.strerror}") from None
    return Path(plots)


def _evaluate_kept(args: argparse.Namespace) -> str:
    return ("no metrics were written" + (f" (recordings so far in {args.record})"
                                         if args.record else "")
            + "; run the command again" + (" with --force" if args.record else ""))


@one_line_failures(_evaluate_kept)
def run_evaluate(args: argparse.Namespace) -> int:
    """Run ``tlp evaluate``: the metrics table of passive, the controllers and the agent;
    status 130 if interrupted, 4 if an output could not be written."""
    import gymnasium  # noqa: F401  optional extra: rl

    from agents.evaluate import compare, resolve_policy  # optional extra: rl (gymnasium)
    from agents.metrics import format_table, results_to_json
    from agents.policy_sets import is_deployable, policy_set

    agent = not (args.no_agent or args.model in _NO_AGENT)
    if args.env is not None:
        check_env_id(args.env)
    recorded: dict[str, Any] = {}  # the env kwargs the model was trained with
    if agent and args.model != "default":  # the id the model was trained on (its run.json)
        args.env, recorded = model_env(args.model, args.env)
    env_id = args.env = args.env or DEFAULT_ENV_ID
    if not 1 <= args.episodes <= MAX_EPISODES:
        raise UsageError(f"--episodes must be in [1, {MAX_EPISODES}], got {args.episodes}")
    from tlp_env.campaign.backends import check_worker_count, default_workers

    try:
        check_worker_count("--workers", args.workers)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0 (test sea states from {TEST_SEED_START}), got "
                         f"{args.seed}")
    given = parse_env_kwargs(args.env_kwargs, values=False)  # the names; values below
    plots = _check_outputs(args)
    model = _model_path(args.model, env_id) if agent else None
    if model is not None and not model.exists():
        raise UsageError(f"MODEL {args.model!r} does not exist (a .zip or run directory of "
                         "tlp train, or default, none, passive, baseline)")
    if args.model == "default" and model is not None:  # the committed model of --env
        recorded = model_env(model, env_id)[1]
    env_kwargs = {**recorded, **given}
    settings = env_settings(env_id, env_kwargs)  # the values, once: no env is built
    control_dt = settings.control_dt
    policies: dict[str, Any] = policy_set(env_id, control_dt)
    if args.residual_filter is not None:
        if model is None:
            raise UsageError("--residual-filter applies to a residual MODEL (trained with "
                             "--residual); none is evaluated")
        why = residual_filter_error(args.residual_filter)
        if why:
            raise UsageError(f"--residual-filter {why}")
    if model is not None:
        policies["agent"] = resolve_policy(str(model), env_kwargs=env_kwargs, env_id=env_id)
        if args.residual_filter is not None:
            _set_residual_filter(policies["agent"], args.residual_filter, control_dt,
                                 args.model)
    policies = _selected(policies, args.policies)
    sets = {seed_set(args.seed), seed_set(args.seed + args.episodes - 1)}
    on = f" of {env_id}"
    print(f"tlp evaluate: {', '.join(policies)} on {args.episodes} sea states{on}, seeds "
          f"{args.seed}..{args.seed + args.episodes - 1} ({'/'.join(sorted(sets))} set)")
    if sets != {"test"}:
        print("  note: not the held-out test set (seeds from 10,000,000; agents/sea_states.py)")
    t0 = time.perf_counter()
    samples: dict[str, Any] | None = {} if plots is not None else None
    workers = min(args.workers or default_workers(), len(policies) * args.episodes)
    results = compare(policies, episodes=args.episodes, seed=args.seed, env_kwargs=env_kwargs,
                      record=args.record, env_id=env_id, samples=samples,
                      progress=args.progress, workers=workers, settings=settings)
    hidden = [n for n, p in policies.items() if not is_deployable(p)]
    print()
    print(format_table(results, seed=args.seed, not_deployable=hidden))
    print()
    print(f"({time.perf_counter() - t0:.1f} s; excursion = rms of (T_top - T0) / T0, "
          f"T0 the still-water top tension; outside = beyond the watch circle"
          + (f"; recordings in {args.record}" if args.record else "") + ")")
    if plots is not None:
        for path in _plots(samples or {}, plots, env_id, settings, args, hidden):
            print(f"wrote {path}")
    if args.json:
        from agents.evaluate import evaluation_card

        data = {"policies": results_to_json(results),
                **evaluation_card(results, env_id=env_id, env_kwargs=env_kwargs,
                                  not_deployable=hidden,
                                  static="static" if "static" in results else None)}
        with atomic_write(args.json, "w", encoding="utf-8") as f:
            f.write(json.dumps(data, indent=1, allow_nan=False) + "\n")
        print(f"wrote {args.json}")
    return 0


def _selected(policies: dict[str, Any], text: str | None) -> dict[str, Any]:
    """The policies named in ``--policies`` (in the table's order), all without it."""
    if text is None:
        return policies
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise UsageError("--policies must name at least one policy, e.g. lqg,agent")
    unknown = [n for n in names if n not in policies]
    if unknown:
        raise UsageError(f"--policies: unknown {', '.join(unknown)}; this evaluation has "
                         f"{', '.join(policies)}")
    return {n: p for n, p in policies.items() if n in names}


def _set_residual_filter(policy: Any, tau: float, control_dt: float, model: str) -> None:
    """``--residual-filter``: the residual model's filter time constant [s], replaced."""
    from agents.residual import ResidualFilter, ResidualPolicy

    if not isinstance(policy, ResidualPolicy):
        raise UsageError(f"--residual-filter: MODEL {model!r} is not a residual model "
                         "(trained with --residual)")
    policy.filter = ResidualFilter(tau, control_dt)


def _plots(samples: dict[str, Any], out: Path, env_id: str, settings: Any,
           args: argparse.Namespace, hidden: list[str]) -> list[Path]:
    from agents.plots import plot_distributions

    return plot_distributions(
        samples, out, watch_circle=float(settings.watch_circle),
        tension_still=float(settings.tension_top_still),
        labels={n: f"{n} (not deployable)" for n in hidden},
        title=f"{env_id}: {args.episodes} sea states, seeds {args.seed}.."
              f"{args.seed + args.episodes - 1}")


def build_evaluate(sub: Any) -> None:
    """Add ``tlp evaluate`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "evaluate", help="compare passive, the classical controllers and an agent on "
                         "held-out sea states",
        formatter_class=HelpFormatter,
        description="Run passive (tensioner locked), the classical baseline (stroke "
                    "scheduled on the measured current) and the agent on the same sea states "
                    "drawn from the env's site distribution with seeds SEED..SEED+N-1 (the "
                    "test set starts at 10,000,000) and print their metrics: offsets [m], "
                    "time beyond the watch circle [%], top tension [MN] and its rms "
                    "excursion from the pretension [%], actuator travel [m], cost, reward. "
                    f"On {DEFAULT_ENV_ID} (the default) and v1 also the surge damping and "
                    "LQG controllers, the surge std and the seconds outside the watch circle, "
                    "a table of the hard episodes (storm or eddy) and plots of the "
                    "distributions; on v1 also the preview oracle (not deployable: it reads "
                    "the future wind and current). "
                    f"{_TRUST} Needs the rl extra.",
    )
    p.add_argument("model", metavar="MODEL",
                   help="a model .zip or run directory of tlp train (trusted files only: "
                        "loading runs their code), 'default' (the committed model of --env), "
                        "'none' (only the controllers; also 'passive' or 'baseline')")
    p.add_argument("--env", default=None, metavar="ID",
                   help=f"environment, one of {', '.join(ACTIVE_IDS)} (default: the one "
                        f"MODEL was trained on, from its run.json, else {DEFAULT_ENV_ID}; v0 "
                        "and v1 are legacy; a MODEL trained on another id is refused; "
                        "passive runs in its Passive twin)")
    p.add_argument("--no-agent", action="store_true",
                   help="evaluate only passive and the controllers (as MODEL none)")
    p.add_argument("--policies", default=None, metavar="NAMES",
                   help="evaluate only these, comma-separated (e.g. lqg,agent; default: all)")
    p.add_argument("--residual-filter", type=float, default=None, metavar="TAU",
                   help="for a residual MODEL: the time constant [s] of its residual's "
                        f"low-pass, in [0, {RESIDUAL_FILTER_MAX:g}] (default: the one it was "
                        "trained or committed with)")
    p.add_argument("--episodes", type=int, default=20, help="sea states")
    p.add_argument("--seed", type=int, default=TEST_SEED_START,
                   help="seed of the first sea state")
    p.add_argument("--record", default=None, metavar="DIR",
                   help="write an MCAP recording of every episode to DIR "
                        "(<policy>-epNNNNN.mcap; needs the telemetry extra)")
    p.add_argument("--env-kwargs", default=None, metavar="JSON",
                   help="keyword arguments of the env, a JSON object (default: those the "
                        "model was trained with, from its run.json)")
    p.add_argument("--json", default=None, metavar="FILE",
                   help="also write to FILE the per-episode metrics, the scorecard (scores "
                        "per regime with paired stratified bootstrap 95 %% intervals, "
                        "site-weighted, cost against its limit) and the metadata (commit, "
                        "versions, env id, kwargs, seeds)")
    p.add_argument("--plots", default=None, metavar="DIR",
                   help="write PNGs of the distributions of |offset| and of the top tension "
                        "per policy to DIR (v1 default: beside --json, when given)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True,
                   help="episodes done on stderr: a bar on a terminal, a line every 10 s "
                        "elsewhere")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes running the episodes (default: all cores; 1: in this "
                        "process; with --record: in this process). The metrics are the same "
                        "for any N")
    p.add_argument("--force", action="store_true",
                   help="overwrite an existing --json file, --plots PNGs or --record "
                        "recordings (refused without it)")
    p.set_defaults(func=run_evaluate)
    p.set_defaults(_parser=p)
