"""Evaluation of station-keeping policies on the same held-out sea states.

:func:`compare` runs each policy (passive, the classical baseline, a trained agent) through
the same pinned sea states (``reset(options={"sea_state": ...})``) and returns the
per-episode :class:`EpisodeMetrics`; :func:`format_table` prints them side by side.
``tlp evaluate MODEL --env ID --episodes N --seed S [--record DIR]`` is the command line.

``compare(..., env_id="tlp_env/StationKeeping-v1")`` evaluates on the v1 benchmark: the
episodes then carry their regime (storm, eddy), two more metrics (``surge std``, the
seconds ``outside`` the watch circle) and :func:`format_table` shows the hard episodes
(a storm or an eddy) instead of the strong-current ones. Policies may have a
``reset(env)`` method (called with ``env.unwrapped`` right after every reset: the preview
oracle reads the coming wind and current there) and a ``deployable`` attribute (False:
marked "(not deployable)" in the tables).

Metrics (per policy, over all episodes):

=====================  ==========================================================================
``mean abs offset``    mean of ``|surge|`` over all control steps [m]
``max offset``         largest ``|surge|`` [m]
``outside``            share of the control steps with ``|surge|`` > watch circle [%]
``T_top min / max``    extremes of the top tension sampled at the control steps [MN]
``excursion``          RMS of ``(T_top - T0) / T0`` over the steps [%] (the reward's fatigue term)
``travel``             actuator travel ``sum |d stroke|`` per episode [m]
``cost``               ``sum info["cost"]`` per episode (tension outside the allowable band)
``reward``             return per episode (the env's reward)
``fail``               terminated episodes
``surge std``          (v1) standard deviation of the surge over all steps [m]
``outside s``          (v1) seconds beyond the watch circle per episode
=====================  ==========================================================================

:func:`load_agent` loads an SB3 model with its ``VecNormalize`` statistics
(``training=False, norm_reward=False``); stable-baselines3 is imported only then. Models
are code (:data:`agents.trust.TRUST_NOTE`): their SHA-256 digests are checked first.
"""

from __future__ import annotations

import io
import json
import math
import pickle
import re
import warnings
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from .algorithms import ON_POLICY, algo_of_policy_module, algorithm_class
from .baselines import PassiveController, ScheduledController
from .env_ids import DEFAULT_ENV_ID, passive_id
from .sea_states import draw_episodes
from .trust import verify_model_files
from .validation import check_record_dir

__all__ = [
    "DEFAULT_MODEL",
    "DEFAULT_MODEL_V1",
    "EpisodeMetrics",
    "SB3Agent",
    "compare",
    "format_table",
    "load_agent",
    "resolve_policy",
    "run_episode",
    "summarise",
]

DEFAULT_MODEL = Path(__file__).resolve().parent / "models" / "station_keeping_td3.zip"
"""The committed trained model of v0 (``tlp evaluate default`` uses it)."""
DEFAULT_MODEL_V1 = Path(__file__).resolve().parent / "models" / "station_keeping_v1.zip"
"""The committed trained model of v1 (``tlp evaluate default --env tlp_env/StationKeeping-v1``;
an error until it is committed)."""

EDDY_CURRENT = 0.5
"""Episodes whose power-law current speed is at least this [m/s] (the Loop-Current eddy
draws of the default site) get their own table: control matters there."""

_ENV_ACTIVE = DEFAULT_ENV_ID
_V1_ONLY = ("surge_sum", "surge_sq_sum", "outside_s", "regime")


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


def _run_record(zip_path: Path) -> dict[str, Any]:
    """The model's sidecar ``<stem>.json`` or its run's ``run.json`` ({} if none)."""
    for side in (zip_path.with_suffix(".json"), zip_path.parent / "run.json",
                 zip_path.parent.parent / "run.json"):
        if side.is_file():
            try:
                data = json.loads(side.read_text())
            except json.JSONDecodeError:
                continue
            if isinstance(data, dict):
                return data
    return {}


def _algo_of(zip_path: Path) -> str:
    """The algorithm (``"sac"``, ``"td3"``, ``"ppo"``, ``"tqc"``, ``"recurrent_ppo"``) from
    the sidecar JSON or the zip's policy class."""
    algo = _run_record(zip_path).get("algo")
    if algo in ("sac", "td3", "ppo", "tqc", "recurrent_ppo"):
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


def model_env_id(path: str | Path) -> str | None:
    """The env id a model was trained on (its run.json's ``config.env_id``), if recorded."""
    p = Path(path)
    record = _run_record(p / "model.zip" if p.is_dir() else p)
    env_id = record.get("config", {}).get("env_id") if isinstance(record.get("config"),
                                                                   dict) else None
    return env_id if isinstance(env_id, str) else None


def _vecnormalize_of(zip_path: Path) -> Path | None:
    """The normalisation file that belongs to ``zip_path`` (None if there is none)."""
    stem = zip_path.stem
    candidates = [zip_path.with_name(f"{stem}_vecnormalize.pkl"),
                  zip_path.with_name("vecnormalize.pkl")]
    m = re.fullmatch(r"(.*)_(\d+)_steps", stem)  # CheckpointCallback naming
    if m:
        candidates.insert(0, zip_path.with_name(f"{m[1]}_vecnormalize_{m[2]}_steps.pkl"))
    return next((c for c in candidates if c.is_file()), None)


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
    vn_path = _vecnormalize_of(p)
    contents = {p: p.read_bytes()}
    if vn_path is not None:
        contents[vn_path] = vn_path.read_bytes()
    verify_model_files(contents, model=p,
                       require_record=p.resolve() in (DEFAULT_MODEL, DEFAULT_MODEL_V1))

    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import DummyVecEnv

    import tlp_env  # noqa: F401 - registers the ids

    algo = _algo_of(p)
    cls = algorithm_class(algo)
    record = _run_record(p)
    config = record.get("config") if isinstance(record.get("config"), dict) else {}
    env_id = config.get("env_id") or _ENV_ACTIVE
    # schedules are pickled functions: replace them, inference does not need them
    custom = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0}
    if algo in ON_POLICY:
        custom["clip_range"] = lambda _: 0.0
    model = cls.load(io.BytesIO(contents[p]), device="cpu", custom_objects=custom)
    # a logger without outputs: SB3's default one makes a folder in the temp directory
    model.set_logger(Logger(folder=None, output_formats=[]))
    vn = None
    if vn_path is not None:
        kwargs = dict(env_kwargs or {})
        with warnings.catch_warnings():  # gymnasium: "v0 is out of date" (v1 is registered)
            warnings.filterwarnings("ignore", message=".*is out of date",
                                    category=DeprecationWarning)
            venv = DummyVecEnv([lambda: gym.make(env_id, **kwargs)])
        vn = pickle.loads(contents[vn_path])  # VecNormalize.load, from the checked bytes
        vn.set_venv(venv)
    agent = SB3Agent(model, vn, name=name)
    if config.get("residual"):
        from .policy_sets import controller
        from .residual import ResidualPolicy

        control_dt = float({**config.get("env_kwargs", {}), **(env_kwargs or {})}
                           .get("control_dt", 1.0))
        return ResidualPolicy(agent, controller(config["residual"], control_dt),
                              float(config.get("residual_scale", 0.5)), name=name,
                              filter_tau=float(config.get("residual_filter", 0.0)),
                              control_dt=control_dt)
    return agent


def resolve_policy(spec: str, *, env_kwargs: Mapping[str, Any] | None = None) -> Any:
    """``"passive"``, ``"baseline"``, ``"default"`` (the committed model) or a model path."""
    if spec == "passive":
        return PassiveController()
    if spec == "baseline":
        control_dt = float((env_kwargs or {}).get("control_dt", 1.0))
        return ScheduledController(control_dt=control_dt)
    if spec == "default":
        return load_agent(DEFAULT_MODEL, env_kwargs=env_kwargs)
    return load_agent(spec, env_kwargs=env_kwargs)


# ---------------------------------------------------------------------------- metrics
@dataclass(frozen=True)
class EpisodeMetrics:
    """One episode of one policy (SI units unless stated).

    Attributes
    ----------
    seed : int
        Seed of the sea state (``agents.sea_states``).
    hs, current : float
        Significant wave height [m] and power-law surface current [m/s] of the sea state.
    steps : int
        Control steps run.
    offset_abs_sum, offset_max : float
        Sum over the steps of ``|surge|`` [m s / control_dt] and its largest value [m].
    outside_steps : int
        Steps with ``|surge|`` beyond the watch circle.
    tension_min, tension_max : float
        Extremes of the sampled top tension [N].
    excursion_sq_sum : float
        Sum over the steps of ``((T_top - T0) / T0)^2`` [-].
    travel : float
        Actuator travel ``sum |d stroke|`` [m].
    cost, reward : float
        Sums of ``info["cost"]`` and of the reward.
    failure : str
        ``info["failure"]`` of the last step (``""``: none).
    surge_sum, surge_sq_sum : float
        Sums over the steps of the surge [m] and of its square [m^2] (v1: ``surge std``).
    outside_s : float or None
        Seconds beyond the watch circle (v1; None in v0).
    regime : dict or None
        The episode's regime ``{"storm": bool, "eddy": str}`` (v1; None in v0).
    """

    seed: int
    hs: float
    current: float
    steps: int
    offset_abs_sum: float
    offset_max: float
    outside_steps: int
    tension_min: float
    tension_max: float
    excursion_sq_sum: float
    travel: float
    cost: float
    reward: float
    failure: str
    surge_sum: float = 0.0
    surge_sq_sum: float = 0.0
    outside_s: float | None = None
    regime: dict[str, Any] | None = None


def run_episode(env: gym.Env, policy: Any, sea_state: Any, seed: int, *,
                regime: Mapping[str, Any] | None = None,
                samples: list[tuple[np.ndarray, np.ndarray]] | None = None
                ) -> EpisodeMetrics:
    """Run one episode of ``policy`` in ``env`` with the pinned ``sea_state``.

    :param env: the (time-limited) environment, possibly wrapped (e.g. a recorder).
    :param policy: anything with SB3's ``predict(obs, state, episode_start, deterministic)``;
        its ``reset(env.unwrapped)``, if it has one, is called right after the reset.
    :param sea_state: the :class:`~tlp_env.waves.SeaState` to pin.
    :param seed: its seed (passed to ``reset`` for the episode's metadata).
    :param regime: the episode's regime (v1, :func:`agents.sea_states.draw_episodes`):
        recorded, with the v1 metrics (``outside_s``).
    :param samples: if given, ``(|surge| [m], T_top [N])`` arrays of the steps are appended.
    """
    base = env.unwrapped
    t0 = base.config.tension_top_still
    circle = base.watch_circle
    obs, info = env.reset(seed=int(seed), options={"sea_state": sea_state})
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset(base)
    state, start = None, np.ones(1, dtype=bool)
    steps = outside = 0
    off_sum = off_max = exc_sq = travel = cost = total = 0.0
    y_sum = y_sq = 0.0
    offs: list[float] = []
    tens: list[float] = []
    t_min, t_max = math.inf, -math.inf
    stroke = float(info["stroke"])
    failure = ""
    while True:
        action, state = policy.predict(obs, state=state, episode_start=start,
                                       deterministic=True)
        start = np.zeros(1, dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        y = float(info["surge"])
        y_sum += y
        y_sq += y * y
        off = abs(y)
        off_sum += off
        off_max = max(off_max, off)
        outside += off > circle
        t = float(info["tension_top"])
        if samples is not None:
            offs.append(off)
            tens.append(t)
        t_min, t_max = min(t_min, t), max(t_max, t)
        exc_sq += ((t - t0) / t0) ** 2
        travel += abs(float(info["stroke"]) - stroke)
        stroke = float(info["stroke"])
        cost += float(info["cost"])
        total += float(reward)
        if terminated or truncated:
            failure = str(info["failure"])
            break
    metrics = EpisodeMetrics(seed=int(seed), hs=float(sea_state.hs),
                          current=float(sea_state.current_tidal), steps=steps,
                          offset_abs_sum=off_sum, offset_max=off_max, outside_steps=int(outside),
                          tension_min=t_min, tension_max=t_max, excursion_sq_sum=exc_sq,
                          travel=travel, cost=cost, reward=total, failure=failure,
                          surge_sum=y_sum, surge_sq_sum=y_sq,
                          outside_s=(None if regime is None
                                     else float(outside) * float(base.control_dt)),
                          regime=None if regime is None else dict(regime))
    if samples is not None:
        samples.append((np.asarray(offs), np.asarray(tens)))
    return metrics


def summarise(episodes: Sequence[EpisodeMetrics]) -> dict[str, float]:
    """The table's metrics over ``episodes`` (see the module docstring)."""
    if not episodes:
        raise ValueError("no episodes to summarise")
    steps = sum(e.steps for e in episodes)
    n = len(episodes)
    out = {
        "episodes": n,
        "mean_abs_offset": sum(e.offset_abs_sum for e in episodes) / steps,
        "max_offset": max(e.offset_max for e in episodes),
        "outside_pct": 100.0 * sum(e.outside_steps for e in episodes) / steps,
        "tension_min_MN": min(e.tension_min for e in episodes) / 1e6,
        "tension_max_MN": max(e.tension_max for e in episodes) / 1e6,
        "excursion_rms_pct": 100.0 * math.sqrt(sum(e.excursion_sq_sum for e in episodes) / steps),
        "travel_m": sum(e.travel for e in episodes) / n,
        "cost": sum(e.cost for e in episodes) / n,
        "reward": sum(e.reward for e in episodes) / n,
        "failures": sum(1 for e in episodes if e.failure),
    }
    if all(e.regime is not None for e in episodes):  # v1
        # within-episode variance (about each episode's own mean offset), step-weighted:
        # the motion a controller can damp, not the spread of the sea states' mean offsets
        var = sum(max(e.surge_sq_sum - e.surge_sum**2 / e.steps, 0.0)
                  for e in episodes if e.steps) / steps
        out["surge_std"] = math.sqrt(var)
        out["outside_s"] = sum(float(e.outside_s or 0.0) for e in episodes) / n
    return out


def compare(policies: Mapping[str, Any], *, episodes: int, seed: int,
            env_kwargs: Mapping[str, Any] | None = None, record: str | Path | None = None,
            sea_states: Sequence[Any] | None = None, env_id: str = DEFAULT_ENV_ID,
            samples: dict[str, list[tuple[np.ndarray, np.ndarray]]] | None = None
            ) -> dict[str, list[EpisodeMetrics]]:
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
    :param env_id: ``"tlp_env/StationKeeping-v0"`` (default) or ``"tlp_env/StationKeeping-v1"``;
        the sea states are drawn from its ``sea_distribution`` (v1: with their regimes).
    :param samples: a dict filled with name -> per-episode ``(|surge|, T_top)`` arrays of
        every step (the distributions of :mod:`agents.plots`).
    :return: name -> per-episode metrics, in the order of the sea states.
    """
    import tlp_env  # noqa: F401 - registers the ids

    if record is not None:
        check_record_dir(record)
    kwargs = dict(env_kwargs or {})
    passive = passive_id(env_id)
    probe = gym.make(env_id, **kwargs)
    dist = probe.unwrapped.sea_distribution
    probe.close()
    drawn = ([(sea, None) for sea in sea_states] if sea_states is not None
             else draw_episodes(episodes, seed, dist))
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
    for name, policy in policies.items():
        env = gym.make(passive if name == "passive" else env_id, **kwargs)
        if record is not None:
            env = McapRecorder(env, record, name=name)
        trace = samples.setdefault(name, []) if samples is not None else None
        try:
            results[name] = [run_episode(env, policy, sea, seed + k, regime=regime,
                                         samples=trace)
                             for k, (sea, regime) in enumerate(drawn)]
        finally:
            env.close()
    return results


_COLUMNS = (
    ("mean abs offset", "mean_abs_offset", "m", "{:.3f}"),
    ("max offset", "max_offset", "m", "{:.2f}"),
    ("outside", "outside_pct", "%", "{:.2f}"),
    ("T_top min", "tension_min_MN", "MN", "{:.2f}"),
    ("T_top max", "tension_max_MN", "MN", "{:.2f}"),
    ("excursion", "excursion_rms_pct", "% rms", "{:.2f}"),
    ("travel", "travel_m", "m/ep", "{:.2f}"),
    ("cost", "cost", "/ep", "{:.3f}"),
    ("reward", "reward", "/ep", "{:.2f}"),
    ("fail", "failures", "", "{:d}"),
)


_COLUMNS_V1 = (
    *_COLUMNS[:3],
    ("outside time", "outside_s", "s/ep", "{:.1f}"),
    ("surge std", "surge_std", "m", "{:.3f}"),
    *_COLUMNS[3:],
)


def _table(summaries: Mapping[str, Mapping[str, float]],
           labels: Mapping[str, str] | None = None) -> list[str]:
    columns = _COLUMNS_V1 if all("surge_std" in s for s in summaries.values()) else _COLUMNS
    labels = labels or {}
    head = ["policy", *(c[0] for c in columns)]
    units = ["", *(c[2] for c in columns)]
    rows = [[labels.get(name, name), *(fmt.format(s[key]) for _, key, _, fmt in columns)]
            for name, s in summaries.items()]
    widths = [max(len(r[i]) for r in [head, units, *rows]) for i in range(len(head))]

    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.ljust(w) if i == 0 else c.rjust(w)
                                 for i, (c, w) in enumerate(zip(cells, widths, strict=True))
                                 ) + " |"

    sep = "|" + "|".join("-" * (w + 1) + ("-" if i == 0 else ":")
                         for i, w in enumerate(widths)) + "|"
    return [line(head), line(units), sep, *(line(r) for r in rows)]


def format_table(results: Mapping[str, Sequence[EpisodeMetrics]], *, seed: int | None = None,
                 eddy_current: float = EDDY_CURRENT,
                 not_deployable: Sequence[str] = ()) -> str:
    """Markdown tables of :func:`compare`'s results: all episodes, then the eddy ones
    (``|current| >= eddy_current`` m/s), where the tensioner has something to do; for v1
    results (episodes with a regime) the hard ones instead: a storm or an eddy.

    :param not_deployable: names marked "(not deployable)" (e.g. the preview oracle).
    """
    first = next(iter(results.values()))
    n = len(first)
    labels = {name: f"{name} (not deployable)" for name in not_deployable}
    title = f"{n} held-out sea states" + (f" (seeds {seed}..{seed + n - 1})"
                                          if seed is not None else "")
    lines = [f"All {title}:", ""]
    lines += _table({name: summarise(eps) for name, eps in results.items()}, labels)
    if all(e.regime is not None for e in first):
        return "\n".join(lines + _hard_table(results, first, labels))
    idx = [i for i, e in enumerate(first) if abs(e.current) >= eddy_current]
    if idx:
        lines += ["", f"The {len(idx)} of them with a current of {eddy_current:g} m/s or more "
                      f"(seeds {', '.join(str(first[i].seed) for i in idx)}):", ""]
        lines += _table({name: summarise([eps[i] for i in idx])
                         for name, eps in results.items()})
    else:
        lines += ["", f"(none of them has a current of {eddy_current:g} m/s or more)"]
    return "\n".join(lines)


def _hard_table(results: Mapping[str, Sequence[EpisodeMetrics]],
                first: Sequence[EpisodeMetrics], labels: Mapping[str, str]) -> list[str]:
    idx = [i for i, e in enumerate(first) if is_hard(e.regime)]
    if not idx:
        return ["", "(none of them is hard: no storm, no eddy)"]
    what = ", ".join(f"{first[i].seed} ({describe_regime(first[i].regime)})" for i in idx)
    return ["", f"The {len(idx)} hard ones (a storm or an eddy; seeds {what}):", "",
            *_table({name: summarise([eps[i] for i in idx]) for name, eps in results.items()},
                    labels)]


def is_hard(regime: Mapping[str, Any] | None) -> bool:
    """A v1 episode with a storm or an eddy (inside, onset or decay)."""
    return bool(regime) and (bool(regime.get("storm")) or regime.get("eddy", "none") != "none")


def describe_regime(regime: Mapping[str, Any] | None) -> str:
    """``"storm, eddy onset"``, ``"eddy inside"``, ``"storm"``, ``"calm"``."""
    if not regime:
        return "calm"
    parts = (["storm"] if regime.get("storm") else []) + (
        [f"eddy {regime['eddy']}"] if regime.get("eddy", "none") != "none" else [])
    return ", ".join(parts) or "calm"


def results_to_json(results: Mapping[str, Sequence[EpisodeMetrics]]) -> dict[str, Any]:
    """JSON-safe per-episode metrics and summaries (v0 episodes without the v1 fields)."""
    def episode(e: EpisodeMetrics) -> dict[str, Any]:
        d = asdict(e)
        if e.regime is None:
            for key in _V1_ONLY:
                d.pop(key)
        return d

    return {name: {"summary": summarise(eps), "episodes": [episode(e) for e in eps]}
            for name, eps in results.items()}
