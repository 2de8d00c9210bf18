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

Every field's type, range and choices are declared on a pydantic model
(:mod:`.config_schema`: one-line errors that name the field, e.g. ``TrainConfig.timesteps
must be an int in [1, 1_000_000_000], got 0``); ``algo_kwargs`` is checked against the model
of its algorithm's keywords, ``policy_kwargs`` against that of the policy's. This module
imports only the standard library, pydantic, :mod:`tlp_env.base.validation`,
:mod:`.config_schema`, :mod:`.env_ids` and :mod:`.budget`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, Field, StrictBool, StrictInt, StrictStr, model_validator
from pydantic import ValidationError as PydanticError

from tlp_env.base.validation import ValidationError

from .algorithms import ALGORITHMS, ALL_ALGORITHMS, CONTRIB_ALGORITHMS
from .budget import check_training_memory
from .config_file import MAX_CONFIG_BYTES, read_config_file
from .config_schema import BOOL, FROZEN, checked, choice, integer, kwargs_model, one_line, real
from .env_ids import DEFAULT_ENV_ID, check_env_id, version_of
from .residual_limits import (
    RESIDUAL_FILTER_MAX,
    RESIDUAL_HOLD_MAX,
    hold_steps,
    residual_filter_error,
)
from .sea_states import MAX_EPISODES

__all__ = [
    "ALGORITHMS",
    "ALGO_DEFAULTS",
    "ALL_ALGORITHMS",
    "CONTRIB_ALGORITHMS",
    "MAX_CONFIG_BYTES",
    "NOISE_KWARGS",
    "RESIDUAL_FILTER_MAX",
    "RESIDUAL_HOLD_MAX",
    "TrainConfig",
    "algo_kwarg_keys",
    "check_algo_kwargs",
    "hold_steps",
    "load_config",
    "read_config_file",
    "residual_filter_error",
]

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

NOISE_KWARGS = frozenset({"action_noise", "action_noise_sigma", "action_noise_steps"})
"""Keys of TD3's ``algo_kwargs`` that are not SB3 keywords (the exploration noise)."""


def _ent_coef_sac(v: Any) -> Any:
    """SAC's and TQC's ``ent_coef``: ``"auto"``, ``"auto_<initial value>"`` or a number >= 0."""
    if not isinstance(v, str):
        return _ENT_COEF.model_validate({"v": v}).v
    head, _, init = v.partition("_")
    if head != "auto":
        raise ValueError("not 'auto' or 'auto_<initial value>'")
    float(init or 0)  # a ValueError if the initial value is not a number
    return v


def _target_entropy(v: Any) -> Any:
    return v if v == "auto" else _ANY_REAL.model_validate({"v": v}).v


_ENT_COEF = kwargs_model("EntCoef", {"v": real(ge=0.0)})
_ANY_REAL = kwargs_model("Real", {"v": real()})

#: The type and range of every accepted ``algo_kwargs`` key in SB3's constructor
#: (``tests/test_agents_inputs.py`` checks that every key is a parameter of the constructor
#: of its algorithm, the noise keys of TD3 excepted, and that SB3's default passes).
_KWARG_TYPES: Mapping[str, Any] = {
    "learning_rate": real(gt=0.0),
    "buffer_size": integer(1),
    "learning_starts": integer(0),
    "batch_size": integer(1),
    "tau": real(ge=0.0, le=1.0),
    "gamma": real(ge=0.0, le=1.0),
    "train_freq": integer(1),
    "gradient_steps": integer(-1),
    "use_sde": BOOL,
    "sde_sample_freq": integer(-1),
    "target_update_interval": integer(1),
    "target_entropy": checked(_target_entropy, "'auto' or a finite number"),
    "optimize_memory_usage": BOOL,
    "action_noise": choice(("normal", "ou")),
    "action_noise_sigma": real(ge=0.0),
    "action_noise_steps": real(ge=1.0),
    "policy_delay": integer(1),
    "target_policy_noise": real(ge=0.0),
    "target_noise_clip": real(ge=0.0),
    "n_steps": integer(1),
    "n_epochs": integer(1),
    "gae_lambda": real(ge=0.0, le=1.0),
    "clip_range": real(gt=0.0),
    "vf_coef": real(ge=0.0),
    "max_grad_norm": real(gt=0.0),
    "clip_range_vf": real(gt=0.0, none=True),
    "normalize_advantage": BOOL,
    "target_kl": real(gt=0.0, none=True),
    "top_quantiles_to_drop_per_net": integer(0),
}
_SAC_ENT_COEF = checked(_ent_coef_sac, "'auto', 'auto_<initial value>' or a number >= 0")
#: ``ent_coef`` per algorithm (SAC's and TQC's may be learned: "auto").
_ENT_COEF_TYPES = {"sac": _SAC_ENT_COEF, "tqc": _SAC_ENT_COEF, "ppo": real(ge=0.0),
                   "recurrent_ppo": real(ge=0.0)}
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


def algo_kwarg_keys(algo: str) -> frozenset[str]:
    """The ``algo_kwargs`` keys accepted for ``algo`` (SB3 constructor keywords, and the
    exploration-noise keys of TD3)."""
    return frozenset(ALGO_DEFAULTS[algo]) | _OTHER_ALGO_KEYS[algo]


#: The model of each algorithm's ``algo_kwargs`` (the keys of :func:`algo_kwarg_keys`).
_ALGO_KWARGS: Mapping[str, type[BaseModel]] = {
    algo: kwargs_model(f"{algo}_kwargs", {
        key: _ENT_COEF_TYPES[algo] if key == "ent_coef" else _KWARG_TYPES[key]
        for key in sorted(algo_kwarg_keys(algo))})
    for algo in ALL_ALGORITHMS
}

#: The model of ``policy_kwargs`` (the counts bounded: each multiplies the networks'
#: memory, which :mod:`.budget` then checks as a whole).
_POLICY_KWARGS = kwargs_model("policy_kwargs", {
    "log_std_init": real(), "ortho_init": BOOL, "squash_output": BOOL,
    "use_expln": BOOL, "full_std": BOOL, "n_critics": integer(1, 16),
    "share_features_extractor": BOOL, "n_quantiles": integer(1, 1000),
    "lstm_hidden_size": integer(1, 65536), "n_lstm_layers": integer(1, 16),
    "shared_lstm": BOOL, "enable_critic_lstm": BOOL,
})
#: Most hidden layers of ``net_arch``.
_MAX_LAYERS = 64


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
    if algo not in _ALGO_KWARGS:
        raise ValidationError("algo", f"algo must be one of {list(ALL_ALGORITHMS)}, "
                                      f"got {algo!r}")
    model = _ALGO_KWARGS[algo]
    try:
        model.model_validate(dict(kwargs))
    except PydanticError as exc:
        raise one_line(exc, model, kwargs, name=name, sep=" " if name.startswith("-") else ".",
                       unknown=lambda keys: f"{name} has key(s) {keys} that {algo} does not "
                                            f"take here; known: {sorted(model.model_fields)}"
                       ) from None


def _check_residual(v: Any) -> Any:
    if v is not None and not (isinstance(v, str) and v):
        raise ValueError("must be a controller name or None")
    return v


def _check_env_id(v: Any) -> str:
    if not isinstance(v, str):
        raise ValueError(f"TrainConfig.env_id must be a string, got {v!r}")
    return check_env_id(v, flag="TrainConfig.env_id")  # never a "module:" to import


#: Upper bounds of TrainConfig's counts, refused up front (a typo's extra zeros would
#: otherwise start a training that cannot end or fit): ``timesteps`` 1e9 (some 400 steps/s
#: here: a month); ``n_envs`` 256 environments (each holds its model and buffers, and SB3
#: steps them in one process or one process each); ``eval_episodes`` as many sea states as
#: one evaluation draws (:data:`MAX_EPISODES`); ``torch_threads`` 256.
_COUNT_MAX = {"timesteps": 1_000_000_000, "n_envs": 256, "eval_episodes": MAX_EPISODES,
              "torch_threads": 256}
_TABLE = "a table/dict"
_FLAG = Annotated[StrictBool, Field(json_schema_extra={"rule": "true or false"})]


class TrainConfig(BaseModel):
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
    residual_hold : float
        Decision interval of the residual agent [s], in ``[0, RESIDUAL_HOLD_MAX]`` = [0, 900]
        and a whole number of control steps (0: every control step): the agent decides once
        per interval, its action held while the controller acts at every step
        (:class:`agents.residual.ResidualWrapper`); ``timesteps``, ``eval_freq`` and
        ``checkpoint_freq`` then count decisions, not control steps.
    lagrangian : bool
        Train on ``r - lambda c`` with ``lambda`` [1/s] >= 0 learned by dual ascent on the
        episodes' cost against ``cost_limit`` (:mod:`agents.lagrangian`); v2 only, and not
        with a fixed ``env_kwargs["cost_weight"]`` > 0.
    cost_limit : float or None
        The limit of the mean episode cost [s], >= 0 (None: the env's own ``cost_limit``, 1 %
        of the episode, 36 s an hour).
    lagrange_lr : float
        Dual step [1/s^2] > 0: ``lambda`` changes by this per second of excess mean episode
        cost, once per rollout.
    lagrange_init, lagrange_max : float
        ``lambda`` at the start [1/s], in ``[0, lagrange_max]``, and its upper bound [1/s]
        > 0 (``tlp_env.env.v2.COST_WEIGHT`` = 1/s is v2's stated fixed weight).
    """


    model_config = FROZEN

    algo: choice(ALL_ALGORITHMS) = "td3"  # type: ignore[valid-type]
    timesteps: integer(1, _COUNT_MAX["timesteps"]) = 100_000  # type: ignore[valid-type]
    seed: integer(0) = 0  # type: ignore[valid-type]
    n_envs: integer(1, _COUNT_MAX["n_envs"]) = 1  # type: ignore[valid-type]
    vec_env: choice(_VEC_ENVS) = "dummy"  # type: ignore[valid-type]
    env_id: checked(_check_env_id, "a project id") = DEFAULT_ENV_ID  # type: ignore[valid-type]
    env_kwargs: Annotated[dict[str, Any], Field(json_schema_extra={"rule": _TABLE})] = \
        Field(default_factory=dict)
    net_arch: Annotated[list[Annotated[StrictInt, Field(gt=0)]], Field(
        min_length=1, json_schema_extra={"rule": "a list of layer sizes > 0"})] = \
        Field(default_factory=lambda: [64, 64])
    policy_kwargs: Annotated[dict[str, Any], Field(json_schema_extra={"rule": _TABLE})] = \
        Field(default_factory=dict)
    normalize_obs: _FLAG = True
    normalize_reward: _FLAG = True
    clip_obs: real(gt=0.0) = 10.0  # type: ignore[valid-type]
    algo_kwargs: Annotated[dict[str, Any], Field(json_schema_extra={"rule": _TABLE})] = \
        Field(default_factory=dict)
    eval_freq: integer(0) = 10_000  # type: ignore[valid-type]
    eval_episodes: integer(1, _COUNT_MAX["eval_episodes"]) = 32  # type: ignore[valid-type]
    checkpoint_freq: integer(0) = 20_000  # type: ignore[valid-type]
    tensorboard: _FLAG = False
    progress_bar: _FLAG = True
    torch_threads: integer(1, _COUNT_MAX["torch_threads"]) = 1  # type: ignore[valid-type]
    device: Annotated[StrictStr, Field(json_schema_extra={"rule": "a string"})] = "cpu"
    verbose: integer(0) = 0  # type: ignore[valid-type]
    residual: checked(_check_residual, "a controller name or None") = None  # type: ignore[valid-type]
    residual_scale: real(gt=0.0, le=2.0) = 0.5  # type: ignore[valid-type]
    residual_filter: real(ge=0.0, le=RESIDUAL_FILTER_MAX, unit="s") = 0.0  # type: ignore[valid-type]
    residual_hold: real(ge=0.0, le=RESIDUAL_HOLD_MAX, unit="s") = 0.0  # type: ignore[valid-type]
    lagrangian: _FLAG = False
    cost_limit: real(ge=0.0, unit="s", none=True) = None  # type: ignore[valid-type]
    lagrange_lr: real(gt=0.0, unit="1/s^2") = 1e-3  # type: ignore[valid-type]
    lagrange_init: real(ge=0.0, unit="1/s") = 0.0  # type: ignore[valid-type]
    lagrange_max: real(gt=0.0, unit="1/s") = 10.0  # type: ignore[valid-type]

    def __init__(self, **fields: Any) -> None:
        try:
            super().__init__(**fields)
        except PydanticError as exc:
            raise one_line(exc, type(self), fields, name="TrainConfig",
                           unknown=lambda keys: f"TrainConfig has no field(s) {keys}; fields "
                                                f"are {sorted(_FIELDS)}") from None

    @model_validator(mode="after")
    def _across_fields(self) -> TrainConfig:
        """What depends on more than one field: ``algo_kwargs`` of ``algo``, the net's
        layers, ``policy_kwargs``, and the memory of the whole (:mod:`.budget`)."""
        check_algo_kwargs(self.algo, self.algo_kwargs)
        if len(self.net_arch) > _MAX_LAYERS:
            raise ValidationError("TrainConfig.net_arch", f"TrainConfig.net_arch has "
                                  f"{len(self.net_arch)} layers; at most {_MAX_LAYERS}")
        try:
            _POLICY_KWARGS.model_validate(self.policy_kwargs)
        except PydanticError as exc:
            name = "TrainConfig.policy_kwargs"
            raise one_line(exc, _POLICY_KWARGS, self.policy_kwargs, name=name,
                           unknown=lambda keys: f"{name} has key(s) {keys}; known: "
                                                f"{sorted(_POLICY_KWARGS.model_fields)}"
                           ) from None
        if self.lagrangian:
            self._check_lagrangian()
        check_training_memory(self.algo, self.algorithm_kwargs(), self.net_arch, self.n_envs,
                              self.policy_kwargs, self.env_id)
        return self

    def _check_lagrangian(self) -> None:
        name = "TrainConfig.lagrangian"
        if version_of(self.env_id) != "v2":
            raise ValidationError(name, f"{name} needs a cost limit: tlp_env/StationKeeping-"
                                  f"v2 (its info['cost'] and cost_limit), got {self.env_id}")
        if self.env_kwargs.get("cost_weight", 0.0) != 0.0:
            raise ValidationError(name, f"{name} learns the cost's weight: leave "
                                  "env_kwargs.cost_weight at 0, got "
                                  f"{self.env_kwargs['cost_weight']!r}")
        if self.lagrange_init > self.lagrange_max:
            raise ValidationError("TrainConfig.lagrange_init", "TrainConfig.lagrange_init "
                                  f"must be in [0, lagrange_max = {self.lagrange_max:g}] 1/s, "
                                  f"got {self.lagrange_init!r}")

    # ------------------------------------------------------------------ helpers
    def algorithm_kwargs(self) -> dict[str, Any]:
        """``ALGO_DEFAULTS[algo]`` updated with ``algo_kwargs``."""
        return {**ALGO_DEFAULTS[self.algo], **self.algo_kwargs}

    def replace(self, **changes: Any) -> TrainConfig:
        """A copy with ``changes`` (validated); ``None`` values are ignored (unset flags)."""
        return type(self)(**{**self.to_dict(),
                             **{k: v for k, v in changes.items() if v is not None}})

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict of the fields."""
        return self.model_dump()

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


_FIELDS = frozenset(TrainConfig.model_fields)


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
