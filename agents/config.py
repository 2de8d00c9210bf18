"""Training configuration: a frozen dataclass, read from TOML or JSON, validated.

A file holds any subset of the fields of :class:`TrainConfig` (unknown keys are errors that
name them: a typo never fails silently)::

    # runs/sac.toml
    algo = "sac"
    timesteps = 60_000
    seed = 0

    [algo_kwargs]           # overrides of ALGO_DEFAULTS["sac"] (SB3 constructor keywords)
    learning_rate = 3e-4

    [env_kwargs]            # keyword arguments of gymnasium.make(env_id)
    control_dt = 1.0

``env_id`` must be one of the project's ids (:data:`agents.env_ids.ACTIVE_IDS`): a file
never names a module to import (gymnasium imports ``module`` of ``"module:Id-v0"``). The
memory the config implies (replay or rollout buffer, networks, a batch) is checked against
:data:`agents.budget.MAX_TRAINING_BYTES` before anything is allocated; a file is read only
if it is at most :data:`MAX_CONFIG_BYTES` and nests at most
:data:`tlp_env.base.validation.MAX_NESTING` levels.

This module imports only the standard library, :mod:`tlp_env.base.validation` (the project's
one wording of number and choice checks), :mod:`.env_ids` and :mod:`.budget`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tlp_env.base.validation import ValidationError, check_bool, check_choice, check_int, check_real

from .budget import check_training_memory
from .config_file import MAX_CONFIG_BYTES, read_config_file
from .env_ids import DEFAULT_ENV_ID, check_env_id

__all__ = [
    "ALGORITHMS",
    "ALGO_DEFAULTS",
    "ALL_ALGORITHMS",
    "CONTRIB_ALGORITHMS",
    "MAX_CONFIG_BYTES",
    "NOISE_KWARGS",
    "RESIDUAL_FILTER_MAX",
    "TrainConfig",
    "algo_kwarg_keys",
    "check_algo_kwargs",
    "load_config",
    "read_config_file",
]



ALGORITHMS = ("sac", "td3", "ppo")
"""Supported stable-baselines3 algorithms."""
CONTRIB_ALGORITHMS = ("tqc", "recurrent_ppo")
"""Supported sb3-contrib algorithms: TQC and RecurrentPPO (an LSTM policy)."""
ALL_ALGORITHMS = ALGORITHMS + CONTRIB_ALGORITHMS
"""Every ``--algo`` choice."""

ALGO_DEFAULTS: Mapping[str, Mapping[str, Any]] = {
    # Off-policy: the action's effect on the offset builds up over the 117 s surge period
    # (gamma 0.99 is a 100 s horizon); episodes are 600 steps, so 1000 random steps fill
    # the buffer with a couple of sea states before learning starts.
    "sac": {
        "learning_rate": 3e-4, "buffer_size": 200_000, "learning_starts": 1_000,
        "batch_size": 256, "tau": 0.005, "gamma": 0.99, "train_freq": 1,
        "gradient_steps": 1, "ent_coef": "auto",
    },
    # Not SB3 keywords: the exploration noise, "normal" (white) or "ou" (Ornstein-Uhlenbeck,
    # correlated over action_noise_steps steps: white noise is filtered out by the 2 s
    # tensioner lag and the 117 s surge mode), of standard deviation action_noise_sigma.
    "td3": {
        "learning_rate": 1e-3, "buffer_size": 200_000, "learning_starts": 1_000,
        "batch_size": 256, "tau": 0.005, "gamma": 0.99, "train_freq": 1,
        "gradient_steps": 1, "action_noise": "ou", "action_noise_sigma": 0.3,
        "action_noise_steps": 60,
    },
    # On-policy: rollouts of n_steps per env (PPO is fast per step but needs more of them).
    "ppo": {
        "learning_rate": 3e-4, "n_steps": 1024, "batch_size": 256, "n_epochs": 10,
        "gamma": 0.99, "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0,
    },
    # sb3-contrib: TQC (SAC with quantile critics, dropping the top quantiles) and
    # RecurrentPPO (PPO with an LSTM: memory of the surge cycle and of the current's trend).
    "tqc": {
        "learning_rate": 3e-4, "buffer_size": 200_000, "learning_starts": 1_000,
        "batch_size": 256, "tau": 0.005, "gamma": 0.99, "train_freq": 1,
        "gradient_steps": 1, "ent_coef": "auto", "top_quantiles_to_drop_per_net": 2,
    },
    "recurrent_ppo": {
        "learning_rate": 3e-4, "n_steps": 1024, "batch_size": 256, "n_epochs": 10,
        "gamma": 0.99, "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0,
    },
}
"""Default SB3 constructor keywords per algorithm (``TrainConfig.algo_kwargs`` overrides)."""

_VEC_ENVS = ("dummy", "subproc")

RESIDUAL_FILTER_MAX = 600.0
"""Largest time constant of the residual filter [s] (``residual_filter``,
``--residual-filter``): 600 s is five surge periods of 117 s and a sixth of a v1 episode;
a longer low-pass leaves the residual a constant offset."""


def residual_filter_error(tau: Any) -> str | None:
    """Why ``tau`` is not a residual filter time constant (None: it is one): a real number
    of seconds in ``[0, RESIDUAL_FILTER_MAX]``."""
    if (isinstance(tau, (int, float)) and not isinstance(tau, bool) and math.isfinite(tau)
            and 0.0 <= tau <= RESIDUAL_FILTER_MAX):
        return None
    return f"must be in [0, {RESIDUAL_FILTER_MAX:g}] s, got {tau!r}"


#: Most sea states drawn at once (an evaluation's episodes) [-]: at some 0.3 s per
#: episode and policy, 100,000 episodes of the six v1 policies are two days of one core;
#: more is a campaign (``tlp campaign``), not one evaluation (1e8 ran for ever before).
MAX_EPISODES = 100_000

#: Upper bounds of TrainConfig's counts, refused up front (a typo's extra zeros would
#: otherwise start a training that cannot end or fit): ``timesteps`` 1e9 (some 400 steps/s
#: here: a month); ``n_envs`` 256 environments (each holds its model and buffers, and SB3
#: steps them in one process or one process each); ``eval_episodes`` as many sea states as
#: one evaluation draws (:data:`MAX_EPISODES`); ``torch_threads`` 256.
_INT_MAX = {"timesteps": 1_000_000_000, "n_envs": 256, "eval_episodes": MAX_EPISODES,
            "torch_threads": 256}


@dataclass(frozen=True, kw_only=True)
class TrainConfig:
    """What ``tlp train`` trains (every field has a default).

    Attributes
    ----------
    algo : {"sac", "td3", "ppo", "tqc", "recurrent_ppo"}
        The stable-baselines3 algorithm (default TD3 with correlated exploration noise, the
        best of those tried on v0; ``docs/agents.md``), or TQC / RecurrentPPO of
        sb3-contrib.
    timesteps : int
        Environment steps to train for (all sub-envs together), >= 1.
    seed : int
        Seed of the algorithm and of the training sea states: sub-env ``i`` is reset with
        ``seed + i`` (training range ``[0, 9_000_000)``, :mod:`agents.sea_states`).
    n_envs : int
        Parallel sub-environments, >= 1.
    vec_env : {"dummy", "subproc"}
        ``DummyVecEnv`` (one process; the default: a 1 s control step is ~0.1 ms of
        physics, less than an inter-process round trip) or ``SubprocVecEnv``.
    env_id : str
        Gymnasium id, one of :data:`agents.env_ids.ACTIVE_IDS` (default
        ``"tlp_env/StationKeeping-v2"``; v0 and v1 are legacy).
    env_kwargs : dict
        Keyword arguments of ``gymnasium.make(env_id)`` (e.g. ``control_dt``,
        ``reward_weights``); the evaluation uses the same.
    net_arch : list of int
        Hidden layer sizes of the actor and the critic(s).
    policy_kwargs : dict
        Further keywords of the SB3 policy (e.g. ``log_std_init``, ``activation_fn`` is not
        supported from a file).
    normalize_obs, normalize_reward : bool
        ``VecNormalize`` of observations and rewards (saved with the model).
    clip_obs : float
        Bound of the normalised observations (> 0).
    algo_kwargs : dict
        Overrides of :data:`ALGO_DEFAULTS` ``[algo]`` (SB3 constructor keywords).
    eval_freq : int
        Environment steps between evaluations on the validation sea states (0: none).
    eval_episodes : int
        Validation sea states (seeds ``9_000_000 + k``), each one episode per evaluation.
    checkpoint_freq : int
        Environment steps between checkpoints (model + normalisation; 0: none).
    tensorboard : bool
        Write TensorBoard logs to ``OUT/tb``.
    progress_bar : bool
        Report progress on stderr: the set-up, the validation references and the
        timesteps (a bar on a terminal, a line every 10 s elsewhere; tqdm).
    torch_threads : int
        ``torch.set_num_threads`` of the training process (>= 1).
    device : str
        Torch device (``"cpu"``; ``"auto"`` picks a GPU if there is one).
    verbose : int
        SB3 verbosity (0, 1 or 2).
    residual : str or None
        Train a residual on top of this controller of ``env_id``'s version
        (``agents.policy_sets.controller``: ``"baseline"``, ``"damping"``, ``"lqg"``; v0:
        ``"baseline"``): the env's action is
        ``clip(a_ctrl + residual_scale a_agent, -1, 1)`` (:mod:`agents.residual`). None: the
        agent acts alone.
    residual_scale : float
        Weight of the agent's residual, in (0, 2].
    residual_filter : float
        Time constant of the residual's first-order low-pass [s], in
        ``[0, RESIDUAL_FILTER_MAX]`` = [0, 600] (0: none; :class:`agents.residual.ResidualFilter`).
    """

    algo: str = "td3"
    timesteps: int = 100_000
    seed: int = 0
    n_envs: int = 1
    vec_env: str = "dummy"
    env_id: str = DEFAULT_ENV_ID
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    net_arch: list[int] = field(default_factory=lambda: [64, 64])
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    normalize_obs: bool = True
    normalize_reward: bool = True
    clip_obs: float = 10.0
    algo_kwargs: dict[str, Any] = field(default_factory=dict)
    eval_freq: int = 10_000
    eval_episodes: int = 32
    checkpoint_freq: int = 20_000
    tensorboard: bool = False
    progress_bar: bool = True
    torch_threads: int = 1
    device: str = "cpu"
    verbose: int = 0
    residual: str | None = None
    residual_scale: float = 0.5
    residual_filter: float = 0.0

    def __post_init__(self) -> None:
        if self.algo not in ALL_ALGORITHMS:
            raise ValueError(f"TrainConfig.algo must be one of {ALL_ALGORITHMS}, "
                             f"got {self.algo!r}")
        if not isinstance(self.env_id, str):
            raise ValueError(f"TrainConfig.env_id must be a string, got {self.env_id!r}")
        check_env_id(self.env_id, flag="TrainConfig.env_id")  # never a "module:" to import
        if self.residual is not None and not (isinstance(self.residual, str) and self.residual):
            raise ValueError(f"TrainConfig.residual must be a controller name or None, "
                             f"got {self.residual!r}")
        if not (isinstance(self.residual_scale, (int, float))
                and not isinstance(self.residual_scale, bool)
                and math.isfinite(self.residual_scale) and 0.0 < self.residual_scale <= 2.0):
            raise ValueError(f"TrainConfig.residual_scale must be in (0, 2], "
                             f"got {self.residual_scale!r}")
        why = residual_filter_error(self.residual_filter)
        if why:
            raise ValueError(f"TrainConfig.residual_filter {why}")
        if self.vec_env not in _VEC_ENVS:
            raise ValueError(f"TrainConfig.vec_env must be one of {_VEC_ENVS}, "
                             f"got {self.vec_env!r}")
        for name, lo in (("timesteps", 1), ("seed", 0), ("n_envs", 1), ("eval_freq", 0),
                         ("eval_episodes", 1), ("checkpoint_freq", 0), ("torch_threads", 1),
                         ("verbose", 0)):
            v = getattr(self, name)
            hi = _INT_MAX.get(name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo or (hi and v > hi):
                allowed = f"in [{lo}, {hi:_}]" if hi else f">= {lo}"
                raise ValueError(f"TrainConfig.{name} must be an int {allowed}, got {v!r}")
        for name in ("normalize_obs", "normalize_reward", "tensorboard", "progress_bar"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"TrainConfig.{name} must be true or false, "
                                 f"got {getattr(self, name)!r}")
        if not (isinstance(self.clip_obs, (int, float)) and math.isfinite(self.clip_obs)
                and self.clip_obs > 0):
            raise ValueError(f"TrainConfig.clip_obs must be > 0, got {self.clip_obs!r}")
        for name in ("env_kwargs", "algo_kwargs", "policy_kwargs"):
            v = getattr(self, name)
            if not isinstance(v, Mapping):
                raise ValueError(f"TrainConfig.{name} must be a table/dict, got {v!r}")
            object.__setattr__(self, name, dict(v))
        check_algo_kwargs(self.algo, self.algo_kwargs)
        bad = sorted(set(self.policy_kwargs) - _POLICY_KEYS)
        if bad:
            raise ValueError(f"TrainConfig.policy_kwargs has key(s) {bad}; known: "
                             f"{sorted(_POLICY_KEYS)}")
        for key, value in self.policy_kwargs.items():
            _POLICY_CHECKS[key](f"TrainConfig.policy_kwargs.{key}", value)
        arch = self.net_arch
        if not (isinstance(arch, (list, tuple)) and arch and
                all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in arch)):
            raise ValueError(f"TrainConfig.net_arch must be a list of layer sizes > 0, "
                             f"got {arch!r}")
        object.__setattr__(self, "net_arch", [int(n) for n in arch])
        if len(self.net_arch) > _MAX_LAYERS:
            raise ValueError(f"TrainConfig.net_arch has {len(self.net_arch)} layers; at most "
                             f"{_MAX_LAYERS}")
        check_training_memory(self.algo, self.algorithm_kwargs(), self.net_arch, self.n_envs,
                              self.policy_kwargs, self.env_id)

    # ------------------------------------------------------------------ helpers
    def algorithm_kwargs(self) -> dict[str, Any]:
        """``ALGO_DEFAULTS[algo]`` updated with ``algo_kwargs``."""
        return {**ALGO_DEFAULTS[self.algo], **self.algo_kwargs}

    def replace(self, **changes: Any) -> TrainConfig:
        """A copy with ``changes`` (validated); ``None`` values are ignored (unset flags)."""
        changes = {k: v for k, v in changes.items() if v is not None}
        unknown = sorted(set(changes) - _FIELDS)
        if unknown:
            raise ValueError(f"TrainConfig has no field(s) {unknown}; fields are "
                             f"{sorted(_FIELDS)}")
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict of the fields."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> TrainConfig:
        """Inverse of :meth:`to_dict`; unknown keys are errors naming them."""
        if not isinstance(d, Mapping):
            raise ValueError(f"a training config must be a table/dict, got {type(d).__name__}")
        unknown = sorted(set(d) - _FIELDS)
        if unknown:
            raise ValueError(f"unknown training config key(s) {unknown}; keys are "
                             f"{sorted(_FIELDS)}")
        return cls(**d)


_FIELDS = frozenset(f.name for f in dataclasses.fields(TrainConfig))
#: SB3 keywords accepted in ``algo_kwargs`` beyond the defaults' keys.
_OTHER_ALGO_KEYS: Mapping[str, frozenset[str]] = {
    "sac": frozenset({"use_sde", "sde_sample_freq", "target_update_interval",
                      "target_entropy", "learning_starts", "optimize_memory_usage"}),
    "td3": frozenset({"policy_delay", "target_policy_noise", "target_noise_clip"}),
    "ppo": frozenset({"use_sde", "sde_sample_freq", "vf_coef", "max_grad_norm",
                      "clip_range_vf", "normalize_advantage", "target_kl"}),
    "tqc": frozenset({"use_sde", "sde_sample_freq", "target_update_interval",
                      "target_entropy", "optimize_memory_usage"}),
    "recurrent_ppo": frozenset({"use_sde", "sde_sample_freq", "vf_coef", "max_grad_norm",
                                "clip_range_vf", "normalize_advantage", "target_kl"}),
}


NOISE_KWARGS = frozenset({"action_noise", "action_noise_sigma", "action_noise_steps"})
"""Keys of TD3's ``algo_kwargs`` that are not SB3 keywords (the exploration noise)."""


def _real(**bounds: Any) -> Any:
    return lambda name, v: check_real(name, v, **bounds)


def _int(**bounds: Any) -> Any:
    return lambda name, v: check_int(name, v, **bounds)


def _bool(name: str, v: Any) -> Any:
    return check_bool(name, v)


def _ent_coef_sac(name: str, v: Any) -> Any:
    if isinstance(v, str):  # "auto" or "auto_<initial value>"
        head, _, init = v.partition("_")
        if head == "auto" and (not init or _is_float(init)):
            return v
        raise ValidationError(name, f"{name} must be 'auto', 'auto_<initial value>' or a "
                              f"number >= 0, got {v!r}")
    return check_real(name, v, ge=0.0)


def _target_entropy(name: str, v: Any) -> Any:
    if v == "auto":
        return v
    return check_real(name, v, rule="'auto' or a finite number")


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


#: The check of every accepted ``algo_kwargs`` key: its type and range in SB3's constructor
#: (``tests/test_agents_validation.py`` checks that every key is a parameter of the
#: constructor of its algorithm, the noise keys of TD3 excepted).
_KWARG_CHECKS: Mapping[str, Any] = {
    "learning_rate": _real(gt=0.0),
    "buffer_size": _int(lo=1),
    "learning_starts": _int(lo=0),
    "batch_size": _int(lo=1),
    "tau": _real(ge=0.0, le=1.0),
    "gamma": _real(ge=0.0, le=1.0),
    "train_freq": _int(lo=1),
    "gradient_steps": _int(lo=-1),
    "use_sde": _bool,
    "sde_sample_freq": _int(lo=-1),
    "target_update_interval": _int(lo=1),
    "target_entropy": _target_entropy,
    "optimize_memory_usage": _bool,
    "action_noise": lambda name, v: check_choice(name, v, ("normal", "ou")),
    "action_noise_sigma": _real(ge=0.0),
    "action_noise_steps": _real(ge=1.0),
    "policy_delay": _int(lo=1),
    "target_policy_noise": _real(ge=0.0),
    "target_noise_clip": _real(ge=0.0),
    "n_steps": _int(lo=1),
    "n_epochs": _int(lo=1),
    "gae_lambda": _real(ge=0.0, le=1.0),
    "clip_range": _real(gt=0.0),
    "vf_coef": _real(ge=0.0),
    "max_grad_norm": _real(gt=0.0),
    "clip_range_vf": _real(gt=0.0, allow_none=True),
    "normalize_advantage": _bool,
    "target_kl": _real(gt=0.0, allow_none=True),
    "top_quantiles_to_drop_per_net": _int(lo=0),
}
_ALGO_KWARG_CHECKS = {("sac", "ent_coef"): _ent_coef_sac, ("ppo", "ent_coef"): _real(ge=0.0),
                      ("tqc", "ent_coef"): _ent_coef_sac,
                      ("recurrent_ppo", "ent_coef"): _real(ge=0.0)}


def algo_kwarg_keys(algo: str) -> frozenset[str]:
    """The ``algo_kwargs`` keys accepted for ``algo`` (SB3 constructor keywords, and the
    exploration-noise keys of TD3)."""
    return frozenset(ALGO_DEFAULTS[algo]) | _OTHER_ALGO_KEYS[algo]


def check_algo_kwargs(algo: str, kwargs: Mapping[str, Any], *,
                      name: str = "TrainConfig.algo_kwargs") -> None:
    """Check the keys and the value types and ranges of ``algo_kwargs`` for ``algo``.

    :param algo: one of :data:`ALL_ALGORITHMS`.
    :param kwargs: the keywords (values as read from a file or a flag).
    :param name: how the message names them: ``"TrainConfig.algo_kwargs"`` gives
        ``TrainConfig.algo_kwargs.learning_rate must be > 0, got ...``; a flag such as
        ``"--algo-kwarg"`` gives ``--algo-kwarg learning_rate must be > 0, got ...``.
    :raises ValueError: one line naming ``name``, the key and its allowed values.
    """
    algo = check_choice("algo", algo, ALL_ALGORITHMS)
    known = algo_kwarg_keys(algo)
    unknown = sorted(set(kwargs) - known)
    if unknown:
        raise ValidationError(name, f"{name} has key(s) {unknown} that {algo} does not take "
                              f"here; known: {sorted(known)}")
    sep = " " if name.startswith("-") else "."
    for key, value in kwargs.items():
        check = _ALGO_KWARG_CHECKS.get((algo, key), _KWARG_CHECKS.get(key))
        check(f"{name}{sep}{key}", value)


#: The check of every accepted ``policy_kwargs`` key (the counts bounded: each multiplies
#: the networks' memory, which :mod:`.budget` then checks as a whole).
_POLICY_CHECKS: Mapping[str, Any] = {
    "log_std_init": _real(), "ortho_init": _bool, "squash_output": _bool,
    "use_expln": _bool, "full_std": _bool, "n_critics": _int(lo=1, hi=16),
    "share_features_extractor": _bool, "n_quantiles": _int(lo=1, hi=1000),
    "lstm_hidden_size": _int(lo=1, hi=65536), "n_lstm_layers": _int(lo=1, hi=16),
    "shared_lstm": _bool, "enable_critic_lstm": _bool,
}
_POLICY_KEYS = frozenset(_POLICY_CHECKS)
#: Most hidden layers of ``net_arch``.
_MAX_LAYERS = 64


def load_config(path: str | Path, **overrides: Any) -> TrainConfig:
    """Read a :class:`TrainConfig` from a ``.toml`` or ``.json`` file.

    :param path: the file.
    :param overrides: fields replacing the file's (``None`` values are ignored), applied
        before validation (so ``algo="ppo"`` with the file's PPO ``algo_kwargs`` is fine).
    """
    p = Path(path)
    data = read_config_file(p)
    data.update({k: v for k, v in overrides.items() if v is not None})
    try:
        return TrainConfig.from_dict(data)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{p}: {exc}") from None
