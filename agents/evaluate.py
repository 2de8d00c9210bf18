"""Evaluation of station-keeping policies on the same held-out sea states.

:func:`compare` runs each policy (passive, the classical baseline, a trained agent) through
the same pinned sea states (``reset(options={"sea_state": ...})``) and returns the
per-episode :class:`EpisodeMetrics`; :func:`format_table` prints them side by side.
``tlp evaluate MODEL --env ID --episodes N --seed S [--record DIR]`` is the command line.

``compare`` evaluates on ``tlp_env/StationKeeping-v2`` by default (``env_id=`` another,
v1 or v0, legacy). On v2 and v1 the episodes carry their regime (storm, eddy), two more
metrics (``surge std``, the seconds ``outside`` the watch circle) and :func:`format_table`
shows the hard episodes (a storm or an eddy) instead of the strong-current ones. Policies may have a
``reset(env)`` method (called with ``env.unwrapped`` right after every reset: the preview
oracle reads the coming wind and current there) and a ``deployable`` attribute (False:
marked "(not deployable)" in the tables).

The metrics, their summaries and the tables are :mod:`agents.metrics` (re-exported here).

:func:`load_agent` loads an SB3 model with its ``VecNormalize`` statistics
(``training=False, norm_reward=False``); stable-baselines3 is imported only then. Models
are code (:data:`agents.trust.TRUST_NOTE`): their SHA-256 digests are checked first.
"""

from __future__ import annotations

import io
import json
import pickle
import re
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from tlp_env.base.progress import Progress

from .algorithms import ALL_ALGORITHMS, ON_POLICY, algo_of_policy_module, algorithm_class
from .env_ids import DEFAULT_ENV_ID, check_env_id, passive_id
from .episodes import compare_in_pool, run_episode
from .metrics import (  # noqa: F401 - re-exported: the evaluation's metrics and tables
    EDDY_CURRENT,
    EpisodeMetrics,
    describe_regime,
    format_table,
    is_hard,
    results_to_json,
    summarise,
)
from .sea_states import draw_episodes
from .trust import Records, read_records, run_record, verify_model_files
from .validation import check_output_dir

__all__ = [
    "DEFAULT_MODEL",
    "DEFAULT_MODELS",
    "DEFAULT_MODEL_V1",
    "DEFAULT_MODEL_V2",
    "EpisodeMetrics",
    "SB3Agent",
    "compare",
    "env_of_model",
    "format_table",
    "load_agent",
    "model_env",
    "model_env_id",
    "resolve_policy",
    "run_episode",
    "summarise",
]

DEFAULT_MODEL = Path(__file__).resolve().parent / "models" / "station_keeping_td3.zip"
"""The committed trained model of v0 (``tlp evaluate default`` uses it)."""
DEFAULT_MODEL_V1 = Path(__file__).resolve().parent / "models" / "station_keeping_v1.zip"
"""The committed trained model of v1 (``tlp evaluate default --env tlp_env/StationKeeping-v1``;
an error until it is committed)."""
DEFAULT_MODEL_V2 = Path(__file__).resolve().parent / "models" / "station_keeping_v2.zip"
"""The committed trained model of v2 (``tlp evaluate default``): a SAC residual on the tuned
LQG, chosen on validation (docs/agents.md, v2 agents)."""
DEFAULT_MODELS: dict[str, Path] = {"tlp_env/StationKeeping-v0": DEFAULT_MODEL,
                                   "tlp_env/StationKeeping-v1": DEFAULT_MODEL_V1,
                                   "tlp_env/StationKeeping-v2": DEFAULT_MODEL_V2}
"""The committed model of each env id (``MODEL default``)."""


# ---------------------------------------------------------------------------- agents
class SB3Agent:
    """A stable-baselines3 model with its observation normalisation, as a policy.

    Recurrent models (RecurrentPPO) get their LSTM state back through ``state`` and are
    restarted by ``episode_start`` (True at the first step of an episode), as SB3's
    ``predict``; :func:`run_episode` passes both.

    Parameters
    ----------
    model : stable_baselines3.common.base_class.BaseAlgorithm
        The trained model.
    vecnormalize : stable_baselines3.common.vec_env.VecNormalize, optional
        Its normalisation statistics (used frozen: ``training=False``).
    name : str
        Name in tables and recordings.
    """

    def __init__(self, model: Any, vecnormalize: Any = None, name: str = "agent") -> None:
        self.model = model
        self.vecnormalize = vecnormalize
        self.name = name
        self.source: tuple[str, dict[str, Any]] | None = None
        """``(model file, env_kwargs)`` it was loaded from (:func:`load_agent`): a pickled
        agent (an evaluation's worker process) loads it again, digests checked."""
        if vecnormalize is not None:
            vecnormalize.training = False
            vecnormalize.norm_reward = False

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """The model's action for raw (env) observation(s): normalise, then predict.

        :param observation: one observation ``(12,)`` or a batch ``(n, 12)``.
        :param state: recurrent state (None for MLP policies).
        :param episode_start: episode starts (SB3 convention).
        :param deterministic: the mean action (True) or a sample.
        :return: ``(action, state)`` as ``BaseAlgorithm.predict``.
        """
        obs = np.asarray(observation, dtype=np.float32)
        if self.vecnormalize is not None and self.vecnormalize.norm_obs:
            obs = self.vecnormalize.normalize_obs(obs).astype(np.float32)
        if state is not None or episode_start is not None:
            n = 1 if obs.ndim == 1 else obs.shape[0]
            episode_start = (np.ones(n, dtype=bool) if episode_start is None
                             else np.asarray(episode_start, dtype=bool).reshape(n))
        return self.model.predict(obs, state=state, episode_start=episode_start,
                                  deterministic=deterministic)

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        """Pickled as its source: the model is loaded again (SB3 models hold lambdas and
        torch state that do not pickle portably)."""
        if self.source is None:
            raise TypeError("an SB3Agent not loaded by load_agent cannot be sent to a "
                            "worker process; evaluate it with workers=1")
        return _load_sb3_agent, (Path(self.source[0]), self.source[1], self.name)


def _algo_of(zip_path: Path, record: Mapping[str, Any]) -> str:
    """The algorithm (``"sac"``, ``"td3"``, ``"ppo"``, ``"tqc"``, ``"recurrent_ppo"``) from
    the model's ``record`` (:func:`agents.trust.run_record`) or the zip's policy class."""
    algo = record.get("algo")
    if algo in ALL_ALGORITHMS:
        return algo
    try:
        with zipfile.ZipFile(zip_path) as z:
            module = json.loads(z.read("data"))["policy_class"]["__module__"]
    except (KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{zip_path} is not a stable-baselines3 model ({exc})") from None
    algo = algo_of_policy_module(module)
    if algo is None:
        raise ValueError(f"{zip_path}: cannot tell the algorithm from policy module {module!r}")
    return algo


def _config_of(record: Mapping[str, Any]) -> dict[str, Any]:
    """The ``config`` of a model's record (``{}`` if it has none)."""
    config = record.get("config")
    return config if isinstance(config, dict) else {}


def model_env_id(path: str | Path) -> str | None:
    """The env id a model was trained on (its run.json's ``config.env_id``), if recorded."""
    env_id = _config_of(run_record(path)).get("env_id")
    return env_id if isinstance(env_id, str) else None


def model_env(model: str | Path | None, given: str | None = None, *,
              what: str = "MODEL") -> tuple[str, dict[str, Any]]:
    """The env id a model runs in and the env keyword arguments it was trained with, from
    one look-up of its record (:func:`agents.trust.run_record`): ``given`` (``--env``) if not
    None, else the id the model was trained on (``config.env_id``), else
    :data:`agents.env_ids.DEFAULT_ENV_ID`; its ``config.env_kwargs`` (``{}`` if none).

    :param model: the model (a ``.zip`` or run directory; None or a missing path: none).
    :param given: the id asked for, or None.
    :param what: how the model is named in the error (``"MODEL"``, ``"--agent"``).
    :raises ValueError: ``given`` is not an active id, or the model was trained on another
        id than ``given`` (one line naming both).
    """
    env_id = check_env_id(given) if given is not None else None
    config = (_config_of(run_record(model)) if model is not None and Path(model).exists()
              else {})
    trained_on = config.get("env_id") if isinstance(config.get("env_id"), str) else None
    if env_id is not None and trained_on is not None and trained_on != env_id:
        raise ValueError(f"{what} {str(model)!r} was trained on {trained_on}, not --env "
                         f"{env_id}; pass --env {trained_on} or leave --env out")
    kwargs = config.get("env_kwargs")
    return env_id or trained_on or DEFAULT_ENV_ID, dict(kwargs) if isinstance(kwargs,
                                                                              dict) else {}


def env_of_model(model: str | Path | None, given: str | None = None, *,
                 what: str = "MODEL") -> str:
    """The env id a model runs in (:func:`model_env`)."""
    return model_env(model, given, what=what)[0]


def _vecnormalize_of(zip_path: Path) -> Path | None:
    """The normalisation file that belongs to ``zip_path`` (None if there is none)."""
    stem = zip_path.stem
    candidates = [zip_path.with_name(f"{stem}_vecnormalize.pkl"),
                  zip_path.with_name("vecnormalize.pkl")]
    m = re.fullmatch(r"(.*)_(\d+)_steps", stem)  # CheckpointCallback naming
    if m:
        candidates.insert(0, zip_path.with_name(f"{m[1]}_vecnormalize_{m[2]}_steps.pkl"))
    return next((c for c in candidates if c.is_file()), None)


def _env_of_size(shape: tuple[int, ...]) -> str:
    """The station-keeping id whose observation has ``shape`` (v0 12, v1 14, v2 13 entries:
    unique), else :data:`agents.env_ids.DEFAULT_ENV_ID`."""
    from .budget import OBSERVATION_SIZES

    same = [k for k, n in OBSERVATION_SIZES.items() if tuple(shape) == (n,)]
    return same[0] if len(same) == 1 else DEFAULT_ENV_ID


def load_agent(path: str | Path, *, env_kwargs: Mapping[str, Any] | None = None,
               name: str = "agent") -> Any:
    """Load a trained model and its ``VecNormalize`` statistics, after checking their digests.

    Models are code (:data:`agents.trust.TRUST_NOTE`): the bytes of the ``.zip`` and of
    the ``.pkl`` are read once and checked against the SHA-256 digests recorded in the
    model's sidecar ``<stem>.json`` or its run's ``run.json`` before anything is unpickled.

    :param path: a model ``.zip``, or a run directory of ``tlp train`` (its ``model.zip``).
        The normalisation is ``<stem>_vecnormalize.pkl`` or ``vecnormalize.pkl`` beside it
        (or the checkpoint's); without one the observations are passed raw.
    :param env_kwargs: keyword arguments of the env the statistics are attached to.
    :param name: name in tables and recordings.
    :return: an :class:`SB3Agent`; for a model trained with ``--residual`` (its run.json's
        ``config.residual``) an :class:`agents.residual.ResidualPolicy` of that controller
        and the agent.
    :raises agents.trust.ModelDigestError: (a ``ValueError``) a file's digest differs from
        its record, or the committed model (:data:`DEFAULT_MODEL`) has no recorded digest.
    :warns agents.trust.UntrustedModelWarning: once, if a file has no recorded digest.
    """
    p = Path(path)
    if p.is_dir():
        p = p / "model.zip"
    if not p.is_file():
        raise ValueError(f"no model at {str(path)!r} (a .zip of stable-baselines3, a run "
                         "directory of tlp train, 'passive', 'baseline' or 'default')")
    records = read_records(p)  # read once: the record and the digests
    record = run_record(p, records)
    agent = _load_sb3_agent(p, dict(env_kwargs or {}), name, records)
    config = _config_of(record)
    env_id = config.get("env_id") or _env_of_size(agent.model.observation_space.shape)
    if config.get("residual"):
        from .config import hold_steps
        from .policy_sets import controller
        from .residual import ResidualPolicy

        control_dt = float({**config.get("env_kwargs", {}), **(env_kwargs or {})}
                           .get("control_dt", 1.0))
        return ResidualPolicy(agent, controller(config["residual"], control_dt, env_id),
                              float(config.get("residual_scale", 0.5)), name=name,
                              filter_tau=float(config.get("residual_filter", 0.0)),
                              control_dt=control_dt,
                              hold=hold_steps(float(config.get("residual_hold", 0.0)),
                                              control_dt))
    return agent


def _load_sb3_agent(p: Path, env_kwargs: dict[str, Any], name: str,
                    records: Records | None = None) -> SB3Agent:
    """The :class:`SB3Agent` of the model file ``p`` (digests checked first; ``records``:
    its :func:`agents.trust.read_records`, read if not given)."""
    if records is None:
        records = read_records(p)
    vn_path = _vecnormalize_of(p)
    contents = {p: p.read_bytes()}
    if vn_path is not None:
        contents[vn_path] = vn_path.read_bytes()
    verify_model_files(contents, model=p, records=records,
                       require_record=p.resolve() in (DEFAULT_MODEL, DEFAULT_MODEL_V1,
                                                       DEFAULT_MODEL_V2))

    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import DummyVecEnv

    import tlp_env  # noqa: F401 - registers the ids

    record = run_record(p, records)
    algo = _algo_of(p, record)
    cls = algorithm_class(algo)
    env_id = _config_of(record).get("env_id")
    # schedules are pickled functions: replace them, inference does not need them
    custom = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0}
    if algo in ON_POLICY:
        custom["clip_range"] = lambda _: 0.0
    model = cls.load(io.BytesIO(contents[p]), device="cpu", custom_objects=custom)
    # a logger without outputs: SB3's default one makes a folder in the temp directory
    model.set_logger(Logger(folder=None, output_formats=[]))
    if not env_id:  # no record of its env: the id whose observation has the model's size
        env_id = _env_of_size(model.observation_space.shape)
    vn = None
    if vn_path is not None:
        kwargs = dict(env_kwargs or {})
        venv = DummyVecEnv([lambda: gym.make(env_id, **kwargs)])
        vn = pickle.loads(contents[vn_path])  # VecNormalize.load, from the checked bytes
        vn.set_venv(venv)
    agent = SB3Agent(model, vn, name=name)
    agent.source = (str(p), dict(env_kwargs))
    return agent


def resolve_policy(spec: str, *, env_kwargs: Mapping[str, Any] | None = None,
                   env_id: str = DEFAULT_ENV_ID) -> Any:
    """A controller of ``env_id`` by name (``"passive"``, ``"baseline"``, ``"damping"``,
    ``"lqg"``: :func:`agents.policy_sets.controller`), ``"default"`` (the committed model of
    ``env_id``, :data:`DEFAULT_MODELS`) or a model path.

    :raises ValueError: ``"default"`` for an id without a committed model.
    """
    from .policy_sets import controller, controller_names

    if spec in controller_names():
        return controller(spec, float((env_kwargs or {}).get("control_dt", 1.0)), env_id)
    if spec == "default":
        if env_id not in DEFAULT_MODELS:
            raise ValueError(f"no committed model for {env_id} yet; committed: "
                             f"{', '.join(DEFAULT_MODELS)}")
        return load_agent(DEFAULT_MODELS[env_id], env_kwargs=env_kwargs)
    return load_agent(spec, env_kwargs=env_kwargs)


def compare(policies: Mapping[str, Any], *, episodes: int, seed: int,
            env_kwargs: Mapping[str, Any] | None = None, record: str | Path | None = None,
            sea_states: Sequence[Any] | None = None, env_id: str = DEFAULT_ENV_ID,
            samples: dict[str, list[tuple[np.ndarray, np.ndarray]]] | None = None,
            progress: bool = False, label: str = "tlp evaluate", workers: int = 1,
            backend: Any = None, settings: Any = None) -> dict[str, list[EpisodeMetrics]]:
    """Run every policy on the same sea states (seeds ``seed .. seed + episodes - 1``).

    :param policies: name -> policy; the name ``"passive"`` runs in the passive twin of
        ``env_id`` (``"tlp_env/Passive-vN"``, tensioner locked), the others in ``env_id``.
    :param episodes: number of sea states, >= 1.
    :param seed: seed of the first (test range from 10_000_000, ``agents.sea_states``).
    :param env_kwargs: keyword arguments of ``gymnasium.make`` (both ids).
    :param record: a directory: MCAP recordings ``DIR/<name>-epNNNNN.mcap`` of every episode
        (``logging_tools.McapRecorder``; needs the telemetry extra).
    :param sea_states: explicit sea states instead of drawing them (then ``episodes`` must
        match their number; no regimes then).
    :param env_id: ``"tlp_env/StationKeeping-v2"`` (default), ``-v1`` or ``-v0`` (legacy);
        the sea states are drawn from its ``sea_distribution`` (v1, v2: with their regimes).
    :param samples: a dict filled with name -> per-episode ``(|surge|, T_top)`` arrays of
        every step (the distributions of :mod:`agents.plots`).
    :param progress: report the episodes done on stderr (:class:`tlp_env.base.progress.Progress`:
        a bar on a terminal, a line every 10 s elsewhere), headed ``label``.
    :param settings: the settings of ``env_id`` with ``env_kwargs``
        (:func:`tlp_env.env.settings_of`: their sea distribution), if the caller has them;
        else made here (no environment is built for them).
    :return: name -> per-episode metrics, in the order of the sea states.
    """
    import tlp_env  # noqa: F401 - registers the ids

    if record is not None:
        check_output_dir(record, "--record")
    kwargs = dict(env_kwargs or {})
    passive = passive_id(env_id)
    if settings is None and sea_states is None:
        from tlp_env.env import settings_of

        settings = settings_of(env_id, kwargs)
    drawn = ([(sea, None) for sea in sea_states] if sea_states is not None
             else draw_episodes(episodes, seed, settings.sea_distribution))
    seas = [sea for sea, _ in drawn]
    if len(seas) != episodes:
        raise ValueError(f"{len(seas)} sea states for {episodes} episodes")
    if record is not None:
        try:
            from logging_tools import McapRecorder
        except ImportError as exc:  # pragma: no cover - depends on the extras
            raise ValueError(f"--record needs the telemetry extra (pip install "
                             f"'tlp-env[telemetry]'): {exc}") from None
        Path(record).mkdir(parents=True, exist_ok=True)
    results: dict[str, list[EpisodeMetrics]] = {}
    with Progress(label, len(policies) * episodes, "episode", enabled=progress) as bar:
        if record is None and (backend is not None or workers > 1):
            if backend is not None:
                return compare_in_pool(policies, drawn, seed, env_id, kwargs, samples, bar,
                                       backend)
            from tlp_env.campaign.backends import ProcessBackend

            with ProcessBackend(workers) as pool:
                return compare_in_pool(policies, drawn, seed, env_id, kwargs, samples, bar,
                                       pool)
        for name, policy in policies.items():
            env = gym.make(passive if name == "passive" else env_id, **kwargs)
            if record is not None:
                env = McapRecorder(env, record, name=name)
            trace = samples.setdefault(name, []) if samples is not None else None
            results[name] = []
            try:
                for k, (sea, regime) in enumerate(drawn):
                    results[name].append(run_episode(env, policy, sea, seed + k,
                                                     regime=regime, samples=trace))
                    bar.update(1, policy=name)
            finally:
                env.close()
    return results



def evaluation_card(results: Mapping[str, Sequence[EpisodeMetrics]], *, env_id: str,
                    env_kwargs: Mapping[str, Any], not_deployable: Sequence[str] = (),
                    static: str | None = None) -> dict[str, Any]:
    """What ``tlp evaluate --json`` writes of an evaluation by :func:`compare`: the
    per-episode metrics and their summaries (``"policies"``,
    :func:`agents.metrics.results_to_json`), the scorecard (``"scorecard"``,
    :func:`agents.scorecard.scorecard`) and the metadata (``"metadata"``).

    The top reference is the per-episode best of all policies ("best known"); the paired
    differences are against the best deployable controller (the highest mean return among
    the policies other than passive, the agent and ``not_deployable``). v2's episodes are
    weighted back to the site climate (``tlp_env.env.v2.regime_weight``, unless the
    ``sea_distribution`` was changed) and its cost compared with ``cost_limit``
    (``COST_LIMIT_FRACTION`` of the episode) [s].
    """
    from tlp_env.env.ids import V2_EPISODE_SECONDS

    from .env_ids import version_of
    from .scorecard import regime_label, run_metadata, scorecard

    names = list(results)
    episodes = results[names[0]]
    regimes = [regime_label(e.regime) for e in episodes]
    weights = cost_limit = None
    if version_of(env_id) == "v2":
        from tlp_env.env.v2 import COST_LIMIT_FRACTION, regime_weight
        from tlp_env.sea.climate import SiteClimate

        if "sea_distribution" not in env_kwargs:
            weights = [regime_weight(SiteClimate(), e.regime) for e in episodes]
        cost_limit = COST_LIMIT_FRACTION * float(env_kwargs.get("episode_seconds",
                                                                V2_EPISODE_SECONDS))
    mean = {n: float(np.mean([e.reward for e in results[n]])) for n in names}
    controllers = [n for n in names if n not in ("passive", "agent", static)
                   and n not in not_deployable]
    baseline = max(controllers, key=mean.__getitem__) if controllers else None
    card = scorecard({n: [e.reward for e in results[n]] for n in names}, regimes=regimes,
                     passive="passive" if "passive" in results else names[0],
                     static=static, baseline=baseline, weights=weights,
                     costs={n: [e.cost for e in results[n]] for n in names},
                     cost_limit=cost_limit)
    card["baseline"] = baseline
    meta = run_metadata(env_id=env_id, env_kwargs=env_kwargs,
                        seeds=[e.seed for e in episodes],
                        extra={"policies": names, "not_deployable": list(not_deployable)})
    return {"policies": results_to_json(results), "scorecard": card, "metadata": meta}
