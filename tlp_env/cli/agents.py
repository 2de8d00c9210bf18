"""``tlp evaluate``: compare the classical controllers and an agent (the rl extra).

Every input is checked before the long work: the env keywords of the evaluation and the
files it writes (``tlp train`` is :mod:`tlp_env.cli.train`).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

from agents.env_ids import ACTIVE_IDS, DEFAULT_ENV_ID, check_env_id, has_regimes
from agents.trust import TRUST_NOTE
from tlp_env.base.files import atomic_write, same_file

from .common import HelpFormatter
from .errors import UsageError, one_line_failures

__all__ = ["build_evaluate", "run_evaluate"]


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
    from agents.validation import check_output_dir, check_output_file

    if args.json:
        check_output_file(args.json, flag="--json", force=args.force)
    if args.figure:
        if Path(args.figure).suffix.lower() != ".png":
            raise UsageError(f"--figure {args.figure!r} must name a .png file")
        check_output_file(args.figure, flag="--figure", force=args.force)
        if args.json and same_file(args.figure, args.json):
            raise UsageError(f"--figure {args.figure!r} is the same file as --json")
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

    from agents.config import residual_filter_error  # (pydantic)
    from agents.evaluate import compare, evaluation_card, load_agent  # optional extra: rl
    from agents.metrics import format_table
    from agents.policy_sets import is_deployable, policy_set
    from agents.sea_states import MAX_EPISODES, TEST_SEED_START, seed_set  # (numpy)
    from agents.validation import env_settings, parse_env_kwargs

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
        policies["agent"] = load_agent(model, env_kwargs=env_kwargs)  # digests checked
        if args.residual_filter is not None:
            _set_residual_filter(policies["agent"], args.residual_filter, control_dt,
                                 args.model)
    policies = _selected(policies, args.policies)
    sets = {seed_set(args.seed), seed_set(args.seed + args.episodes - 1)}
    print(f"tlp evaluate: {', '.join(policies)} on {args.episodes} sea states of {env_id}, seeds "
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
    if args.json or args.figure:
        data = evaluation_card(results, env_id=env_id, env_kwargs=env_kwargs,
                               not_deployable=hidden,
                               static="static" if "static" in results else None)
    if args.json:
        with atomic_write(args.json, "w", encoding="utf-8") as f:
            f.write(json.dumps(data, indent=1, allow_nan=False) + "\n")
        print(f"wrote {args.json}")
    if args.figure:
        from agents.plots import plot_scorecard

        print(f"wrote {plot_scorecard(data, args.figure)}")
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
    """Add ``tlp evaluate`` to the sub-parsers ``sub`` (its bound and default seed from
    :mod:`agents.constants`, which imports nothing)."""
    from agents.constants import RESIDUAL_FILTER_MAX, TEST_SEED_START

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
                    f"{TRUST_NOTE} Needs the rl extra.",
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
    p.add_argument("--figure", default=None, metavar="FILE.png",
                   help="also write the scorecard as a figure (per regime the normalised "
                        "scores with their 95 %% intervals, the paired difference from the "
                        "best deployable controller, the cost against its limit; as python "
                        "-m agents.plots scorecard does with --json's file)")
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
                   help="overwrite an existing --json or --figure file, --plots PNGs or "
                        "--record recordings (refused without it)")
    p.set_defaults(func=run_evaluate, _parser=p)
