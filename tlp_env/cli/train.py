"""``tlp train``: train a station-keeping agent (the rl extra).

Every input is checked before the long work: the training config and its SB3 keywords and
the run directory (an existing one is refused without ``--force``).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path
from typing import Any

from agents.env_ids import ACTIVE_IDS, DEFAULT_ENV_ID, check_env_id

from .common import HelpFormatter, check_input_file
from .errors import UsageError, one_line_failures

__all__ = ["build_train", "run_train"]


# ---------------------------------------------------------------------------- train
#: TrainConfig field -> the flag of ``tlp train`` that sets it.
_TRAIN_FLAGS = {"algo": "--algo", "timesteps": "--timesteps", "seed": "--seed",
                "n_envs": "--n-envs", "vec_env": "--vec-env", "eval_freq": "--eval-freq",
                "eval_episodes": "--eval-episodes", "checkpoint_freq": "--checkpoint-freq",
                "tensorboard": "--tensorboard", "progress_bar": "--progress",
                "env_id": "--env", "residual": "--residual",
                "residual_scale": "--residual-scale", "residual_filter": "--residual-filter",
                "residual_hold": "--residual-hold",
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

    from agents.config import TrainConfig, read_config_file  # (pydantic, numpy)
    from agents.sea_states import TRAIN_SEED_END
    from agents.training import train  # optional extra: rl (imports gymnasium)
    from agents.validation import check_residual, check_train_out, parse_algo_kwargs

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
                + (f", filter {cfg.residual_filter:g} s" if cfg.residual_filter else "")
                + (f", decision every {cfg.residual_hold:g} s" if cfg.residual_hold else "")
                + ")" if cfg.residual else "") + (", Lagrangian" if cfg.lagrangian else "")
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
    """Add ``tlp train`` to the sub-parsers ``sub`` (its bounds from
    :mod:`agents.constants`, which imports nothing)."""
    from agents.constants import ALL_ALGORITHMS, RESIDUAL_FILTER_MAX, RESIDUAL_HOLD_MAX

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
    p.add_argument("--algo", choices=ALL_ALGORITHMS,
                   default=None,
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
    p.add_argument("--residual-hold", type=float, default=None, metavar="SECONDS",
                   help="decision interval [s] of the residual agent, a whole number of "
                        f"control steps in [0, {RESIDUAL_HOLD_MAX:g}]: its action is held "
                        "while the controller acts every step; --timesteps then counts "
                        "decisions (default: 0, every step)")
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
    p.set_defaults(func=run_train, _parser=p)
