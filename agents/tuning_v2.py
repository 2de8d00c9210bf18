"""Tuning of the v2 controllers with optuna on training seeds, re-scored on validation seeds.

    PYTHONPATH=. python -m agents.tuning_v2 --controller {baseline,damping,lqg} \\
        --trials N (--episodes M | --per-regime K)

Procedure (:func:`tune`): the same training episodes for every trial (``--episodes M`` seeds
from ``seed``, or ``--per-regime K`` seeds of each scorecard regime, :func:`regime_seeds`);
objective the mean v2 return; optuna's TPE seeded with ``sampler_seed``, trial 0 the
untuned :data:`UNTUNED`; the best and the untuned re-scored on validation seeds with
standard errors; the record ``agents/tuned/v2_<controller>.json`` written with
:func:`tlp_env.base.files.atomic_write`. Details and results: ``docs/agents.md``, "v2
references" (**The tuning**); why each range: :data:`SEARCH_SPACES`.

This module imports numpy, gymnasium, optuna (in :func:`tune`), :mod:`tlp_env` and the
controllers.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .sea_states import TEST_SEED_START, TRAIN_SEED_END, VALIDATION_SEED_START
from .tuned_params import TUNED_NAMES, tuned_path

__all__ = ["SEARCH_SPACES", "UNTUNED", "VALIDATION_SEED", "Dimension", "main",
           "make_controller", "parameters_of", "regime_seeds", "score", "tune"]

ENV_ID = "tlp_env/StationKeeping-v2"
VALIDATION_SEED = VALIDATION_SEED_START + 100_000
"""First validation seed of the re-scoring (9_100_000)."""
SAMPLER_SEED = 21
"""Default seed of the TPE sampler (issue 21)."""


@dataclass(frozen=True)
class Dimension:
    """One searched parameter: uniform in ``[low, high]`` (log-uniform if ``log``)."""

    name: str
    low: float
    high: float
    log: bool
    unit: str
    why: str


SEARCH_SPACES: dict[str, tuple[Dimension, ...]] = {
    "baseline": (
        Dimension("current_start", 0.0, 0.8, False, "m/s",
                  "u_0: the derived 0.3 m/s is where the hull with the largest C_D (2.0) "
                  "reaches the 0.88 m pay-back offset; 0-0.8 m/s spans every C_D of the "
                  "drawn range and the ADCP's 2-minute mean of weak tidal currents"),
        Dimension("current_span", 0.02, 1.0, True, "m/s",
                  "u_1 - u_0: from a near step (0.02 m/s, twice the ADCP noise) to a ramp "
                  "over the whole tidal range; log: the step's sharpness matters in ratio"),
        Dimension("velocity_gain", 0.0, 1.0, False, "1/(m/s)",
                  "k_v: 0 (v1's tuned value) to 1; a first search to 4 (the end of the "
                  "hindsight feedback's grid, benchmarks/headroom_v2.py) lost 80 to 670 per "
                  "episode with every k_v >= 1.2 (fatigue of the modulation)"),
    ),
    "damping": (
        Dimension("bias_start", 0.0, 0.1, False, "-",
                  "b_0 (fraction of R = 22.5 m): 0-2.25 m of filtered offset, around the "
                  "0.88 m (3.9 % of R) at which a full pull-in pays back in an hour"),
        Dimension("bias_span", 0.005, 0.2, True, "-",
                  "b_1 - b_0: from a near step (0.11 m, the GNSS noise) to a ramp over "
                  "4.5 m; log: sharpness matters in ratio"),
        Dimension("damping_gain", 0.0, 10.0, False, "1/(m/s)",
                  "k_d: 0 (no damping: v1's return-optimal) to 10 (v1's grid lost from 5 "
                  "on); the derived 2 inside"),
    ),
    "lqg": (
        Dimension("force_noise", 1e3, 1e5, True, "N",
                  "the Kalman filter's force random walk per step: a decade either side of "
                  "the untuned 2e4 N (the v1 audit found 5e3 N better: storm waves leak "
                  "into the force estimate at large values)"),
        Dimension("q_y", 0.1, 10.0, True, "-",
                  "LQR weight of ((y - y_ss) / (R / 2))^2 against the tension change "
                  "(weight 1): a decade either side of the untuned 1"),
        Dimension("r_u", 1e-3, 1.0, True, "1/m^2",
                  "LQR weight of the stroke command: from the untuned 0.01 a decade "
                  "cheaper to 100 times dearer (less stroke chatter)"),
        Dimension("offset_margin", 0.0, 0.1, False, "-",
                  "e_0 of the target (fraction of R): 0 (v2's offset term, untuned) to "
                  "2.25 m of dead zone before the target pulls in"),
        Dimension("target_time", 60.0, 3600.0, True, "s",
                  "time constant of the target's slow force estimate: from half the 117 s "
                  "surge period (the target follows gusts) to the episode (a mean); the "
                  "untuned 600 s lies between the gusts and the 10-40 min eddy ramps"),
    ),
}
"""The searched parameters of each controller, with their ranges and the reasons."""

UNTUNED: dict[str, dict[str, float]] = {
    "baseline": {"current_start": 0.3, "current_span": 0.2, "velocity_gain": 0.0},
    "damping": {"bias_start": 0.02, "bias_span": 0.03, "damping_gain": 2.0},
    "lqg": {"force_noise": 2e4, "q_y": 1.0, "r_u": 0.01, "offset_margin": 0.0,
            "target_time": 600.0},
}
"""The derived (untuned) values of the searched parameters (:mod:`agents.controllers`,
"v2"; :class:`agents.lqg.LQGController` with ``layout="v2"``)."""


def parameters_of(controller: str, sampled: dict[str, float]) -> dict[str, float]:
    """The controller's keyword arguments (those :mod:`agents.tuned_params` records) from
    the searched values ``sampled`` (:data:`SEARCH_SPACES`; the fixed ones added)."""
    s = {k: float(v) for k, v in sampled.items()}
    if controller == "baseline":
        return {"current_start": s["current_start"],
                "current_full": s["current_start"] + s["current_span"],
                "velocity_gain": s["velocity_gain"], "velocity_filter": 10.0}
    if controller == "damping":
        return {"bias_start": s["bias_start"], "bias_full": s["bias_start"] + s["bias_span"],
                "damping_gain": s["damping_gain"], "filter_time": 8.0}
    if controller == "lqg":
        return {k: s[k] for k in ("force_noise", "q_y", "r_u", "offset_margin", "target_time")}
    raise ValueError(f"controller must be one of {list(TUNED_NAMES)}, got {controller!r}")


def make_controller(controller: str, params: dict[str, float], control_dt: float = 1.0,
                    model: Any = None) -> Any:
    """The v2 ``controller`` with the keyword arguments ``params`` (:func:`parameters_of`);
    ``model``: the LQG's identified :class:`~agents.surge_model.SurgeModel` (None: on
    reset)."""
    from .baselines import ScheduledGains
    from .controllers import BaselineV1, DampingController, DampingGains

    if controller == "baseline":
        return BaselineV1(ScheduledGains(**params), control_dt=control_dt, layout="v2")
    if controller == "damping":
        return DampingController(DampingGains(**params), control_dt=control_dt, layout="v2")
    if controller == "lqg":
        from .lqg import LQGController

        return LQGController(model, control_dt=control_dt, layout="v2", **params)
    raise ValueError(f"controller must be one of {list(TUNED_NAMES)}, got {controller!r}")


def score(policy: Any, episodes: Sequence[tuple[int, Any, Any]], env: Any) -> list[float]:
    """Returns of ``policy`` on ``episodes`` ``(seed, sea_state, regime)`` in ``env``."""
    from .episodes import run_episode

    return [float(run_episode(env, policy, sea, s, regime=regime).reward)
            for s, sea, regime in episodes]


def _stats(values: Sequence[float]) -> dict[str, Any]:
    """Mean and standard error of the mean (ddof 1; 0 for one value) of ``values``."""
    v = np.asarray(values, dtype=float)
    se = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else 0.0
    return {"mean": float(v.mean()), "se": se, "returns": [float(x) for x in v]}


def _draw(n: int, start: int, env: Any) -> list[tuple[int, Any, Any]]:
    from .sea_states import draw_episodes

    dist = env.unwrapped.sea_distribution
    return [(start + k, sea, regime)
            for k, (sea, regime) in enumerate(draw_episodes(n, start, dist))]


def regime_seeds(per_regime: int, env: Any, start: int = 0, scan: int = 10_000
                 ) -> list[int]:
    """The first ``per_regime`` training seeds from ``start`` of each of the scorecard's
    regimes (:data:`agents.scorecard.REGIMES`: calm, storm, eddy inside, onset, decay, storm
    + strong current), in that order: a training set that holds every regime, reproducible
    from ``(per_regime, start)`` (the regime of a seed is the one ``env.reset(seed=...)``
    draws from ``env``'s site climate).

    :raises ValueError: a regime without ``per_regime`` seeds among ``scan`` seeds.
    """
    from .scorecard import REGIMES, regime_label
    from .sea_states import draw_episodes

    dist = env.unwrapped.sea_distribution
    found: dict[str, list[int]] = {g: [] for g in REGIMES}
    for s in range(start, min(start + scan, TRAIN_SEED_END)):
        label = regime_label(draw_episodes(1, s, dist)[0][1])
        if label in found and len(found[label]) < per_regime:
            found[label].append(s)
            if all(len(v) == per_regime for v in found.values()):
                return [s for g in REGIMES for s in found[g]]
    missing = [g for g, v in found.items() if len(v) < per_regime]
    raise ValueError(f"per_regime: fewer than {per_regime} training seeds of {missing} "
                     f"among seeds {start}..{start + scan - 1}")


def _draw_seeds(seeds: Sequence[int], env: Any) -> list[tuple[int, Any, Any]]:
    from .sea_states import draw_episodes

    dist = env.unwrapped.sea_distribution
    return [(s, *draw_episodes(1, s, dist)[0]) for s in seeds]


def _check_seeds(seed: int, episodes: int, validation_seed: int,
                 validation_episodes: int) -> None:
    if seed < 0 or seed + episodes > TRAIN_SEED_END:
        raise ValueError(f"seed: the training episodes {seed}..{seed + episodes - 1} must lie "
                         f"in the training range [0, {TRAIN_SEED_END})")
    if (validation_seed < VALIDATION_SEED_START
            or validation_seed + validation_episodes > TEST_SEED_START):
        raise ValueError(f"validation_seed: the validation episodes must lie in "
                         f"[{VALIDATION_SEED_START}, {TEST_SEED_START}), got "
                         f"{validation_seed}..{validation_seed + validation_episodes - 1}")


def tune(controller: str, *, trials: int, episodes: int, seed: int = 0,
         validation_episodes: int = 20, validation_seed: int = VALIDATION_SEED,
         episode_seconds: float | None = None, sampler_seed: int = SAMPLER_SEED,
         out: str | Path | None = None, verbose: bool = True,
         command: str | None = None, per_regime: int | None = None) -> dict[str, Any]:
    """Tune ``controller`` (module docstring) and write its record to ``out`` (default
    :func:`agents.tuned_params.tuned_path`); returns the record.

    :param trials: optuna trials, >= 1 (trial 0: the untuned parameters).
    :param episodes: training episodes per trial, >= 1 (seeds ``seed ..``).
    :param validation_episodes: validation episodes of the re-scoring, >= 1.
    :param episode_seconds: episode length [s] (None: the env's 3600 s).
    :param sampler_seed: seed of the TPE sampler.
    :param per_regime: if given (>= 1), the training episodes are instead the first
        ``per_regime`` seeds from ``seed`` of each of the six regimes
        (:func:`regime_seeds`; ``episodes`` is then ``6 per_regime``).
    """
    import gymnasium as gym
    import optuna

    import tlp_env  # noqa: F401 - registers the ids

    from .scorecard import run_metadata

    if controller not in TUNED_NAMES:
        raise ValueError(f"controller must be one of {list(TUNED_NAMES)}, got {controller!r}")
    for name, value in (("trials", trials), ("episodes", episodes),
                        ("validation_episodes", validation_episodes)):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 10_000:
            raise ValueError(f"{name} must be an int in [1, 10000], got {value!r}")
    if per_regime is not None and (isinstance(per_regime, bool)
                                   or not isinstance(per_regime, int)
                                   or not 1 <= per_regime <= 100):
        raise ValueError(f"per_regime must be None or an int in [1, 100], got {per_regime!r}")
    _check_seeds(seed, episodes, validation_seed, validation_episodes)
    kwargs = {} if episode_seconds is None else {"episode_seconds": float(episode_seconds)}
    env = gym.make(ENV_ID, **kwargs)
    if per_regime is None:
        train_seeds = list(range(seed, seed + episodes))
    else:
        try:
            train_seeds = regime_seeds(per_regime, env, seed)
        except ValueError:
            env.close()
            raise
        episodes = len(train_seeds)
    valid_seeds = list(range(validation_seed, validation_seed + validation_episodes))
    # the commit and versions the run starts from (the code that computes the record)
    meta = run_metadata(env_id=ENV_ID, env_kwargs=kwargs, seeds=train_seeds + valid_seeds,
                        extra={"optuna": optuna.__version__})
    start = time.perf_counter()
    try:
        dt = float(env.unwrapped.control_dt)
        model = None
        if controller == "lqg":
            from .surge_model import identify_surge_model

            model = identify_surge_model(env.unwrapped, env_id=ENV_ID)
        train = _draw_seeds(train_seeds, env)
        space = SEARCH_SPACES[controller]

        def objective(trial: Any) -> float:
            sampled = {d.name: trial.suggest_float(d.name, d.low, d.high, log=d.log)
                       for d in space}
            params = parameters_of(controller, sampled)
            value = float(np.mean(score(make_controller(controller, params, dt, model),
                                        train, env)))
            if verbose:
                print(f"trial {trial.number}: {value:.2f} {params}", flush=True)
            return value

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        n_startup = max(2, trials // 3)
        sampler = optuna.samplers.TPESampler(seed=sampler_seed, n_startup_trials=n_startup)
        study = optuna.create_study(direction="maximize", sampler=sampler)
        study.enqueue_trial(dict(UNTUNED[controller]))
        study.optimize(objective, n_trials=trials)
        best = study.best_trial
        tuned = parameters_of(controller, best.params)
        untuned = parameters_of(controller, UNTUNED[controller])
        train_tuned = score(make_controller(controller, tuned, dt, model), train, env)
        train_untuned = study.trials[0].value
        valid = _draw(validation_episodes, validation_seed, env)
        v_tuned = score(make_controller(controller, tuned, dt, model), valid, env)
        v_untuned = score(make_controller(controller, untuned, dt, model), valid, env)
    finally:
        env.close()
    diff = _stats(np.subtract(v_tuned, v_untuned))
    record = {
        "controller": controller, "env_id": ENV_ID, "env_kwargs": kwargs,
        "parameters": tuned, "untuned_parameters": untuned,
        "search_space": [asdict(d) for d in space],
        "budget": {"trials": trials, "episodes": episodes,
                   "episode_seconds": float(env.unwrapped.episode_seconds),
                   "validation_episodes": validation_episodes,
                   "per_regime": per_regime},
        "sampler": {"name": "optuna.samplers.TPESampler", "seed": sampler_seed,
                    "n_startup_trials": n_startup, "pruning": None,
                    "first_trial": "untuned parameters"},
        "objective": "mean v2 return per episode over the training episodes (maximised)",
        "best_trial": best.number,
        "training": {"seeds": [s for s, _, _ in train],
                     "regimes": [r for _, _, r in train],
                     "tuned": _stats(train_tuned), "untuned_mean": train_untuned},
        "validation": {"seeds": [s for s, _, _ in valid], "tuned": _stats(v_tuned),
                       "untuned": _stats(v_untuned),
                       "difference": {"mean": diff["mean"], "se": diff["se"]}},
        "trials": [{"number": t.number, "value": t.value, "params": t.params}
                   for t in study.trials],
        "command": command, "wall_seconds": round(time.perf_counter() - start, 1),
        "metadata": meta,
    }
    _write(record, tuned_path(controller) if out is None else Path(out))
    return record


def _write(record: dict[str, Any], path: Path) -> None:
    from tlp_env.base.files import atomic_write

    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w", encoding="utf-8") as f:
        f.write(json.dumps(record, indent=1, allow_nan=False) + "\n")


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.tuning_v2 --controller NAME --trials N --episodes M [...]``."""
    p = argparse.ArgumentParser(prog="python -m agents.tuning_v2",
                                description=__doc__.splitlines()[0])
    p.add_argument("--controller", required=True, choices=TUNED_NAMES)
    p.add_argument("--trials", type=int, default=30, help="optuna trials (default 30)")
    p.add_argument("--episodes", type=int, default=8,
                   help="training episodes per trial (default 8)")
    p.add_argument("--seed", type=int, default=0, help="first training seed (default 0)")
    p.add_argument("--per-regime", type=int, default=None,
                   help="train on the first K seeds from --seed of each of the six regimes "
                        "(calm, storm, eddy inside/onset/decay, storm + strong current) "
                        "instead of --episodes consecutive seeds")
    p.add_argument("--validation-episodes", type=int, default=20)
    p.add_argument("--validation-seed", type=int, default=VALIDATION_SEED)
    p.add_argument("--episode-seconds", type=float, default=None,
                   help="episode length [s] (default: the env's 3600 s)")
    p.add_argument("--sampler-seed", type=int, default=SAMPLER_SEED)
    p.add_argument("--out", default=None,
                   help="record path (default agents/tuned/v2_<controller>.json)")
    a = p.parse_args(argv)
    command = "python -m agents.tuning_v2 " + " ".join(
        sys.argv[1:] if argv is None else argv)
    try:
        record = tune(a.controller, trials=a.trials, episodes=a.episodes, seed=a.seed,
                      validation_episodes=a.validation_episodes,
                      validation_seed=a.validation_seed, episode_seconds=a.episode_seconds,
                      sampler_seed=a.sampler_seed, out=a.out, command=command,
                      per_regime=a.per_regime)
    except ValueError as exc:
        p.error(str(exc))
    v = record["validation"]
    print(f"{a.controller}: validation tuned {v['tuned']['mean']:.2f} +/- "
          f"{v['tuned']['se']:.2f}, untuned {v['untuned']['mean']:.2f} +/- "
          f"{v['untuned']['se']:.2f}, paired difference {v['difference']['mean']:+.2f} +/- "
          f"{v['difference']['se']:.2f} ({record['wall_seconds']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
