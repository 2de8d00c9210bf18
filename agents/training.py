"""Training station-keeping agents with stable-baselines3: :func:`train`.

``tlp train --algo sac --timesteps 60000 --seed 0 --out runs/sac`` writes to ``OUT``
``model.zip`` + ``vecnormalize.pkl``, ``best/``, ``checkpoints/``, ``eval/evaluations.npz``,
``log/progress.csv``, ``run.json`` (config, command, wall time, versions, ``interrupted``,
``digests``, ``lagrangian``, ``validation_references``), ``tb/`` and (v1, v2)
``learning_curve.png``: ``docs/agents.md``, "Training".

``TrainConfig()`` trains on ``tlp_env/StationKeeping-v2`` (the default);
``TrainConfig(env_id="tlp_env/StationKeeping-v1")`` on the legacy v1 benchmark;
``residual="baseline"`` (or another controller of :mod:`agents.policy_sets`) trains a
residual on top of it (:class:`agents.residual.ResidualWrapper`), recorded in ``run.json``
so that :func:`agents.evaluate.load_agent` rebuilds the same combination. ``algo`` may be
an sb3-contrib algorithm (``"tqc"``, ``"recurrent_ppo"``: :mod:`agents.algorithms`).

Nothing is written outside ``OUT``: SB3's logger is configured with folders under it (its
default makes a folder ``SB3-<date>`` in the system temp directory). A used ``OUT`` is
refused unless ``force=True`` (:func:`agents.validation.check_train_out`).

Models are code (:data:`agents.trust.TRUST_NOTE`): the digests in ``run.json`` are what
:func:`agents.evaluate.load_agent` checks before it unpickles anything.

Ctrl-C (``KeyboardInterrupt``) stops the training cleanly: the model and the normalisation
are saved as above and ``run.json`` says ``"interrupted": true``.

Every file of the table (SB3's checkpoints and best model too) is written through
:mod:`tlp_env.base.files`: a full disk or a file-size limit raises a one-line
:class:`~tlp_env.base.files.WriteError` and leaves no truncated ``model.zip``.

stable-baselines3 and torch are imported when :func:`train` runs (``pip install
'tlp-env[rl]'``, torch first).
"""

from __future__ import annotations

import functools
import inspect
import json
import os
import platform
import signal
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from tlp_env.base.files import atomic_path, atomic_write
from tlp_env.base.progress import Progress

from .algorithms import ON_POLICY, action_noise, algorithm_class, policy_name
from .config import NOISE_KWARGS, TrainConfig, hold_steps
from .env_ids import DEFAULT_ENV_ID, check_env_id, has_regimes
from .learning_curve import CURVE_FILE, validation_references
from .plots import write_learning_curve
from .sea_states import VALIDATION_SEED_START, draw_sea_states
from .trust import DIGESTS_KEY, digest_table
from .validation import check_env_kwargs, check_residual, check_train_out

__all__ = ["SeaStateCycle", "TrainResult", "make_env", "train"]

MODEL_FILE = "model.zip"
VECNORMALIZE_FILE = "vecnormalize.pkl"
RUN_FILE = "run.json"
LOG_DIR = "log"
TENSORBOARD_DIR = "tb"

# What a run writes (relative to OUT); with force=True these are removed before training so
# that no file of an earlier run is left among the new ones.
_OUTPUT_GLOBS = (MODEL_FILE, VECNORMALIZE_FILE, RUN_FILE, "best/best_model.zip",
                 f"best/{VECNORMALIZE_FILE}", "checkpoints/model_*_steps.zip",
                 "checkpoints/model_vecnormalize_*_steps.pkl", "eval/evaluations.npz",
                 f"{LOG_DIR}/progress.csv", CURVE_FILE)


class SeaStateCycle(gym.Wrapper):
    """Pin the sea state of every reset to the next of a fixed list (cycling).

    Used for evaluation on held-out sea states inside SB3's vector envs, which reset without
    options. :meth:`rewind` starts the list again (before each evaluation).

    Parameters
    ----------
    env : gymnasium.Env
        A :class:`tlp_env.TLPEnv` (possibly wrapped).
    sea_states : sequence of SeaState
        The sea states, in order (at least one).
    """

    def __init__(self, env: gym.Env, sea_states: Sequence[Any]) -> None:
        super().__init__(env)
        if not sea_states:
            raise ValueError("SeaStateCycle needs at least one sea state")
        self.sea_states = list(sea_states)
        self._next = 0

    def rewind(self) -> None:
        """The next reset uses the first sea state again."""
        self._next = 0

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        options = dict(options or {})
        if options.get("sea_state") is None:
            options["sea_state"] = self.sea_states[self._next % len(self.sea_states)]
            self._next += 1
        return self.env.reset(seed=seed, options=options)


def _make_env(env_id: str, env_kwargs: dict[str, Any], sea_states: Sequence[Any] | None,
              subprocess: bool, residual: tuple[str, float, float, int] | None = None
              ) -> gym.Env:
    if subprocess:  # a worker: Ctrl-C is the parent's business, and one torch thread
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            import torch

            torch.set_num_threads(1)
        except ImportError:  # pragma: no cover - SB3 always brings torch
            pass
    import tlp_env  # noqa: F401 - registers the ids (also in spawned workers)

    env = gym.make(env_id, **env_kwargs)
    if residual is not None:
        from .policy_sets import controller
        from .residual import ResidualWrapper

        name, scale, tau, hold = residual
        control_dt = float(env_kwargs.get("control_dt", 1.0))
        env = ResidualWrapper(env, controller(name, control_dt, env_id), scale,
                              filter_tau=tau, hold=hold)
    if sea_states is not None:
        env = SeaStateCycle(env, sea_states)
    return env


def make_env(env_id: str = DEFAULT_ENV_ID, env_kwargs: dict[str, Any] | None = None,
             sea_states: Sequence[Any] | None = None, subprocess: bool = False,
             residual: tuple[Any, ...] | None = None) -> Any:
    """A picklable factory of the environment (for ``make_vec_env``).

    :param env_id: Gymnasium id.
    :param env_kwargs: keyword arguments of ``gymnasium.make``.
    :param sea_states: if given, every reset pins the next of these (:class:`SeaStateCycle`).
    :param subprocess: the factory runs in a ``SubprocVecEnv`` worker (ignore SIGINT, one
        torch thread).
    :param residual: ``(controller name, scale[, filter time constant [s][, decision
        interval in control steps]])``: the agent's action is a residual on top of that
        controller (:class:`agents.residual.ResidualWrapper`).
    """
    return functools.partial(_make_env, env_id, dict(env_kwargs or {}),
                             None if sea_states is None else list(sea_states), subprocess,
                             None if residual is None else (
                                 str(residual[0]), float(residual[1]),
                                 float(residual[2]) if len(residual) > 2 else 0.0,
                                 int(residual[3]) if len(residual) > 3 else 1))


@dataclass(frozen=True)
class TrainResult:
    """What :func:`train` produced.

    Attributes
    ----------
    out : Path
        The run directory.
    model_path, vecnormalize_path : Path
        The final model and its normalisation (``vecnormalize_path`` is None without
        normalisation).
    best_model_path : Path or None
        The best model on the validation sea states (None without evaluation).
    timesteps : int
        Environment steps trained.
    wall_time : float
        Wall time of the training [s] (model construction to saving).
    interrupted : bool
        Training stopped by Ctrl-C (KeyboardInterrupt).
    """

    out: Path
    model_path: Path
    vecnormalize_path: Path | None
    best_model_path: Path | None
    timesteps: int
    wall_time: float
    interrupted: bool


def _versions() -> dict[str, str]:
    from importlib import metadata

    out = {"python": platform.python_version(), "platform": platform.platform(),
           "cpu_count": str(os.cpu_count())}
    for name in ("tlp-env", "stable-baselines3", "torch", "gymnasium", "numpy", "numba"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _check_constructor(config: TrainConfig) -> None:
    """Every ``algo_kwargs`` key (the TD3 noise keys excepted) is a parameter of the SB3
    constructor: checked before anything is created."""
    params = inspect.signature(algorithm_class(config.algo)).parameters
    bad = sorted(k for k in config.algorithm_kwargs() if k not in params
                 and not (config.algo == "td3" and k in NOISE_KWARGS))
    if bad:
        raise ValueError(f"TrainConfig.algo_kwargs: {bad} are not keywords of "
                         f"stable-baselines3's {config.algo.upper()}")


def _logger(config: TrainConfig, out: Path) -> Any:
    """SB3's logger with its outputs under ``out``: ``log/progress.csv``, ``tb/``
    (``--tensorboard``) and the standard output (``verbose >= 1``)."""
    from stable_baselines3.common.logger import Logger, make_output_format

    formats = []
    if config.verbose >= 1:
        formats.append(make_output_format("stdout", str(out / LOG_DIR)))
    (out / LOG_DIR).mkdir(exist_ok=True)
    formats.append(make_output_format("csv", str(out / LOG_DIR)))
    if config.tensorboard:
        (out / TENSORBOARD_DIR).mkdir(exist_ok=True)
        formats.append(make_output_format("tensorboard", str(out / TENSORBOARD_DIR)))
    return Logger(folder=str(out / LOG_DIR), output_formats=formats)


def _build_model(config: TrainConfig, venv: Any, tensorboard_log: str | None) -> Any:
    kwargs = config.algorithm_kwargs()
    policy_kwargs: dict[str, Any] = {**config.policy_kwargs, "net_arch": list(config.net_arch)}
    if config.algo == "td3":
        kwargs["action_noise"] = action_noise(kwargs.pop("action_noise", "normal"),
                                               float(kwargs.pop("action_noise_sigma", 0.2)),
                                               float(kwargs.pop("action_noise_steps", 1.0)),
                                               venv.action_space.shape[0])
    if config.algo in ON_POLICY:
        policy_kwargs["net_arch"] = {"pi": list(config.net_arch), "vf": list(config.net_arch)}
    cls = algorithm_class(config.algo)
    return cls(policy_name(config.algo), venv, seed=config.seed, device=config.device,
               tensorboard_log=tensorboard_log, policy_kwargs=policy_kwargs,
               verbose=config.verbose, **kwargs)


def save_model(model: Any, path: Path) -> Path:
    """``model.save`` through :func:`tlp_env.base.files.atomic_path`: a full disk or a file-size
    limit leaves no truncated ``.zip`` under ``path``, a link there is replaced."""
    with atomic_path(path, suffix=".zip") as tmp:
        model.save(str(tmp))
    return path


def save_normalization(vn: Any, path: Path) -> Path:
    """``VecNormalize.save`` through :func:`tlp_env.base.files.atomic_path`."""
    with atomic_path(path, suffix=".pkl") as tmp:
        vn.save(str(tmp))
    return path


def train(config: TrainConfig, out: str | os.PathLike[str], *,
          callbacks: Sequence[Any] = (), command: str | None = None,
          force: bool = False) -> TrainResult:
    """Train an agent on the station-keeping environment and save it with its normalisation.

    :param config: what to train (:class:`~agents.config.TrainConfig`).
    :param out: run directory (created); everything the run writes goes under it.
    :param callbacks: extra SB3 callbacks (appended after evaluation and checkpoints).
    :param command: the command line to record in ``run.json`` (default ``sys.argv``).
    :param force: train into a directory that already holds files: the outputs of an
        earlier run there (the files of the table above) are removed first.
    :return: the paths and statistics of the run (:class:`TrainResult`).
    :raises ValueError: ``out`` is a file, or holds files and ``force`` is False; an
        ``algo_kwargs`` key is not an SB3 keyword; an ``env_kwargs`` name or value the env
        refuses (all checked before anything is created).
    """
    import torch
    from stable_baselines3.common.callbacks import (
        BaseCallback,
        CallbackList,
        CheckpointCallback,
        EvalCallback,
    )
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    out = check_train_out(out, force=force)
    _check_constructor(config)
    check_env_id(config.env_id, flag="TrainConfig.env_id")  # TrainConfig checked it too
    check_env_kwargs(config.env_kwargs, flag="TrainConfig.env_kwargs", env_id=config.env_id)
    residual = None
    if config.residual is not None:
        residual = (check_residual(config.residual, flag="TrainConfig.residual"),
                    config.residual_scale, config.residual_filter,
                    hold_steps(config.residual_hold,
                               float(config.env_kwargs.get("control_dt", 1.0))))
    out.mkdir(parents=True, exist_ok=True)
    if force:
        for pattern in _OUTPUT_GLOBS:
            for stale in out.glob(pattern):
                stale.unlink()
    torch.set_num_threads(config.torch_threads)
    subproc = config.vec_env == "subproc" and config.n_envs > 1
    t_start = time.perf_counter()
    if config.progress_bar:
        print(f"tlp train: setting up {config.n_envs} env(s) and the {config.algo} model "
              "(the first run also compiles the simulator)", file=sys.stderr, flush=True)

    venv = make_vec_env(make_env(config.env_id, config.env_kwargs, subprocess=subproc,
                                 residual=residual),
                        n_envs=config.n_envs, seed=config.seed,
                        vec_env_cls=SubprocVecEnv if subproc else DummyVecEnv)
    dual = None
    if config.lagrangian:  # r - lambda c below VecNormalize (agents.lagrangian)
        from .lagrangian import lagrangian_callback

        dual = lagrangian_callback(venv, config)
        venv = dual.shaping
    if config.normalize_obs or config.normalize_reward:
        venv = VecNormalize(venv, norm_obs=config.normalize_obs,
                            norm_reward=config.normalize_reward, clip_obs=config.clip_obs,
                            gamma=float(config.algorithm_kwargs().get("gamma", 0.99)))
    model = _build_model(config, venv, None)
    logger = _logger(config, out)
    model.set_logger(logger)

    class _SaveBest(BaseCallback):
        """On a new best evaluation: the model and its normalisation in ``best/``
        (written atomically; SB3's own saving is not)."""

        def _on_step(self) -> bool:
            save_model(self.model, out / "best" / "best_model.zip")
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                save_normalization(vn, out / "best" / VECNORMALIZE_FILE)
            return True

    class _Checkpoint(CheckpointCallback):
        """SB3's checkpoints (``model_<N>_steps.zip`` and the normalisation), written
        atomically."""

        def _on_step(self) -> bool:
            if self.n_calls % self.save_freq == 0:
                save_model(self.model, Path(self._checkpoint_path(extension="zip")))
                vn = self.model.get_vec_normalize_env()
                if vn is not None:
                    save_normalization(vn, Path(self._checkpoint_path("vecnormalize_",
                                                                      extension="pkl")))
            return True

    class _Progress(BaseCallback):
        """Timesteps done on stderr (:class:`tlp_env.base.progress.Progress`: a bar on a
        terminal, a line every 10 s elsewhere), in place of SB3's rich bar."""

        def __init__(self, total: int) -> None:
            super().__init__()
            self.total = total
            self.bar: Progress | None = None

        def _on_training_start(self) -> None:
            self.bar = Progress("tlp train", self.total, "step", done=self.num_timesteps)

        def _on_step(self) -> bool:
            if self.bar is not None:
                self.bar.update(self.training_env.num_envs)
            return True

        def _on_training_end(self) -> None:
            if self.bar is not None:
                self.bar.close()

    class _HeldOutEval(EvalCallback):
        """EvalCallback that starts the validation sea states afresh at each evaluation."""

        def _on_step(self) -> bool:
            if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
                self.eval_env.env_method("rewind")
            return super()._on_step()

    cbs: list[Any] = []
    eval_env = None
    references: dict[str, float] | None = None
    if config.eval_freq > 0:
        probe = gym.make(config.env_id, **config.env_kwargs)
        dist = probe.unwrapped.sea_distribution
        probe.close()
        seas = draw_sea_states(config.eval_episodes, VALIDATION_SEED_START, dist)
        if has_regimes(config.env_id):
            references = validation_references(config, progress=config.progress_bar)
        factory = make_env(config.env_id, config.env_kwargs, sea_states=seas, residual=residual)
        eval_env = DummyVecEnv([lambda: Monitor(factory())])
        if dual is not None:
            from .lagrangian import Unshaped

            eval_env = Unshaped(eval_env)
        if isinstance(venv, VecNormalize):
            eval_env = VecNormalize(eval_env, training=False, norm_obs=config.normalize_obs,
                                    norm_reward=False, clip_obs=config.clip_obs)
        (out / "best").mkdir(exist_ok=True)
        eval_cb = _HeldOutEval(
            eval_env, n_eval_episodes=config.eval_episodes,
            eval_freq=max(config.eval_freq // config.n_envs, 1),
            best_model_save_path=None, log_path=str(out / "eval"),
            deterministic=True, verbose=config.verbose,
            callback_on_new_best=_SaveBest())
        cbs.append(eval_cb)
    if config.checkpoint_freq > 0:
        (out / "checkpoints").mkdir(exist_ok=True)
        cbs.append(_Checkpoint(
            save_freq=max(config.checkpoint_freq // config.n_envs, 1),
            save_path=str(out / "checkpoints"), name_prefix="model",
            save_vecnormalize=True))
    if config.progress_bar:
        cbs.append(_Progress(config.timesteps))
    cbs.extend([*([dual] if dual is not None else []), *callbacks])

    interrupted = False
    try:
        model.learn(total_timesteps=config.timesteps, callback=CallbackList(cbs),
                    tb_log_name=config.algo)
    except KeyboardInterrupt:
        interrupted = True
        print(f"\ntlp: interrupted: at {model.num_timesteps} steps; the model and its "
              f"normalisation are saved in {out} (evaluate them with tlp evaluate {out}; "
              "training again starts afresh)", file=sys.stderr)
    finally:
        # Save even when interrupted; a second Ctrl-C while saving is not caught.
        model_path = out / MODEL_FILE
        save_model(model, model_path)
        vn = model.get_vec_normalize_env()
        vn_path = None
        if vn is not None:
            vn_path = out / VECNORMALIZE_FILE
            save_normalization(vn, vn_path)
        wall = time.perf_counter() - t_start
        best = out / "best" / "best_model.zip"
        best_path = best if best.exists() else None
        saved = [model_path, *([vn_path] if vn_path is not None else []),
                 *(f for f in (best, out / "best" / VECNORMALIZE_FILE) if f.is_file()),
                 *sorted((out / "checkpoints").glob("model_*_steps.*"))]
        best_reward = None
        if eval_env is not None:
            best_reward = float(eval_cb.best_mean_reward)
            if not np.isfinite(best_reward):
                best_reward = None
        record = {
            "algo": config.algo,
            "config": config.to_dict(),
            "command": command if command is not None else " ".join(sys.argv),
            "timesteps": int(model.num_timesteps),
            "wall_time_s": round(wall, 1),
            "interrupted": interrupted,
            "best_validation_return": best_reward,
            "validation_seeds": [VALIDATION_SEED_START,
                                 VALIDATION_SEED_START + config.eval_episodes - 1],
            "training_seeds": [config.seed, config.seed + config.n_envs - 1],
            "versions": _versions(),
            DIGESTS_KEY: digest_table(out, saved),
        }
        if dual is not None:
            record["lagrangian"] = dual.summary()
        if references is not None:
            record["validation_references"] = references
            record["learning_curve"] = write_learning_curve(config, out, references)
        with atomic_write(out / RUN_FILE, "w", encoding="utf-8") as f:
            f.write(json.dumps(record, indent=2) + "\n")
        logger.close()  # its files (progress.csv, TensorBoard events)
        for env in (venv, eval_env):
            if env is not None:
                try:
                    env.close()
                except (EOFError, BrokenPipeError, ConnectionResetError):  # dead workers
                    pass
    return TrainResult(out=out, model_path=model_path, vecnormalize_path=vn_path,
                       best_model_path=best_path, timesteps=int(model.num_timesteps),
                       wall_time=wall, interrupted=interrupted)
