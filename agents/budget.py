"""The memory a training config implies, checked before anything is allocated.

A config's numbers become allocations at once when training starts: the replay buffer of
an off-policy algorithm (``algo_kwargs.buffer_size = 1e12`` asked numpy for 43.7 TiB), the
rollout buffer of an on-policy one (``n_steps`` x ``n_envs``), the networks
(``net_arch = [1000000000]`` asked torch for 48 GB) and a batch's activations. Each is
estimated here from the sizes SB3 uses (float32 everywhere) and the total is refused above
:data:`MAX_TRAINING_BYTES`, naming the key that dominates it.

================================  ==============================================================
part                              bytes (``o``, ``a``: observation and action sizes)
================================  ==============================================================
replay buffer (sac, td3, tqc)     ``buffer_size x 4 (2 o + a + 3)``: observations, next
                                  observations, actions, rewards, dones, time-outs
rollout buffer (ppo, rec. ppo)    ``n_steps x n_envs x 4 (o + a + 6)`` (+ the LSTM states of
                                  RecurrentPPO, ``4 x 4 x n_lstm_layers x lstm_hidden_size``
                                  per step and env)
networks                          parameters of the actor and every critic x 4 bytes x 8
                                  (weights, gradients, two Adam moments, target copies)
batch                             ``batch_size x (sum of the layer widths) x 4 x 3``
                                  (activations kept for the backward pass, actor and critic)
================================  ==============================================================

It imports only the standard library and :mod:`tlp_env` (the observation tables, the
validation error).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

from tlp_env.base.validation import ValidationError
from tlp_env.env import (
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    ENV_ID_STATION_KEEPING_V2,
    OBSERVATION,
    OBSERVATION_V1,
    OBSERVATION_V2,
)

__all__ = ["MAX_TRAINING_BYTES", "OBSERVATION_SIZES", "check_training_memory",
           "training_bytes"]

#: Largest memory a training may imply [bytes]: 8 GiB. Training runs in one process (its
#: envs, torch and the buffers beside it) and must fit an ordinary 16 GiB machine; the
#: defaults need some 30 MB (a 200,000-step replay buffer of v1's 14 observations).
MAX_TRAINING_BYTES = 8 * 1024**3

#: Observation sizes of the project's ids (the action is the one tensioner command).
OBSERVATION_SIZES = {ENV_ID_STATION_KEEPING: len(OBSERVATION),
                     ENV_ID_STATION_KEEPING_V1: len(OBSERVATION_V1),
                     ENV_ID_STATION_KEEPING_V2: len(OBSERVATION_V2)}
ACTION_SIZE = 1

_OFF_POLICY = ("sac", "td3", "tqc")
_GIB = 1024.0**3


def _mlp_params(n_in: int, widths: Sequence[int], n_out: int) -> int:
    sizes = [n_in, *widths, n_out]
    return sum((a + 1) * b for a, b in itertools.pairwise(sizes))


def training_bytes(algo: str, algo_kwargs: Mapping[str, Any], net_arch: Sequence[int],
                   n_envs: int, policy_kwargs: Mapping[str, Any], env_id: str
                   ) -> dict[str, int]:
    """Bytes of each part (table above) for these settings: ``{key: bytes}``, keyed by the
    config key that sets the part (``"algo_kwargs.buffer_size"``, ``"net_arch"``...)."""
    o = OBSERVATION_SIZES.get(env_id, max(OBSERVATION_SIZES.values()))
    a = ACTION_SIZE
    widths = [int(w) for w in net_arch]
    parts: dict[str, int] = {}
    if algo in _OFF_POLICY:
        parts["algo_kwargs.buffer_size"] = int(algo_kwargs.get("buffer_size", 1)) * 4 * (
            2 * o + a + 3)
        n_critics = int(policy_kwargs.get("n_critics", 2))
        out = int(policy_kwargs.get("n_quantiles", 25)) if algo == "tqc" else 1
        params = _mlp_params(o, widths, 2 * a) + n_critics * _mlp_params(o + a, widths, out)
    else:
        steps = int(algo_kwargs.get("n_steps", 1)) * n_envs
        per_step = 4 * (o + a + 6)
        params = _mlp_params(o, widths, a) + _mlp_params(o, widths, 1)
        parts["algo_kwargs.n_steps"] = steps * per_step
        if algo == "recurrent_ppo":  # the LSTM states kept per step, the LSTMs' weights
            hidden = int(policy_kwargs.get("lstm_hidden_size", 256))
            layers = int(policy_kwargs.get("n_lstm_layers", 1))
            parts["policy_kwargs.lstm_hidden_size"] = steps * 16 * layers * hidden + (
                2 * layers * 4 * (o + hidden + 1) * hidden) * 4 * 8
    parts["net_arch"] = params * 4 * 8
    batch = int(algo_kwargs.get("batch_size", 1))
    activations = batch * max(sum(widths), 1) * 4 * 3
    # a product of two keys: blamed on the one further above its default (256; 64 + 64)
    key = "algo_kwargs.batch_size" if batch / 256 >= sum(widths) / 128 else "net_arch"
    parts[key] = parts.get(key, 0) + activations
    return parts


def check_training_memory(algo: str, algo_kwargs: Mapping[str, Any],
                          net_arch: Sequence[int], n_envs: int,
                          policy_kwargs: Mapping[str, Any], env_id: str,
                          *, prefix: str = "TrainConfig.") -> int:
    """The bytes a training implies (:func:`training_bytes`), if within
    :data:`MAX_TRAINING_BYTES`.

    :raises ValidationError: one line naming the key of the largest part (``prefix`` +
        ``algo_kwargs.buffer_size``, ``net_arch``...), the memory it needs and the limit.
    """
    parts = training_bytes(algo, algo_kwargs, net_arch, n_envs, policy_kwargs, env_id)
    total = sum(parts.values())
    if total <= MAX_TRAINING_BYTES:
        return total
    key = max(parts, key=parts.__getitem__)
    name = f"{prefix}{key}"
    raise ValidationError(name, f"{name}: this training would need {total / _GIB:.3g} GiB "
                                f"of memory ({parts[key] / _GIB:.3g} GiB for {key}); the "
                                f"limit is {MAX_TRAINING_BYTES / _GIB:g} GiB (agents/budget.py)")
