"""The learning algorithms by name: stable-baselines3 (SAC, TD3, PPO) and sb3-contrib (TQC,
RecurrentPPO), and TD3's exploration noise (:func:`action_noise`). Their packages are
imported when a class or a noise is asked for.

=================  ==================================  ==================
``algo``           class                               policy
=================  ==================================  ==================
``sac``            ``stable_baselines3.SAC``           ``MlpPolicy``
``td3``            ``stable_baselines3.TD3``           ``MlpPolicy``
``ppo``            ``stable_baselines3.PPO``           ``MlpPolicy``
``tqc``            ``sb3_contrib.TQC``                 ``MlpPolicy``
``recurrent_ppo``  ``sb3_contrib.RecurrentPPO``        ``MlpLstmPolicy``
=================  ==================================  ==================
"""

from __future__ import annotations

import math
from importlib import import_module
from typing import Any

import numpy as np

from .constants import ALGORITHMS, ALL_ALGORITHMS, CONTRIB_ALGORITHMS

__all__ = ["ALGORITHMS", "ALL_ALGORITHMS", "CONTRIB_ALGORITHMS", "ON_POLICY",
           "action_noise", "algo_of_policy_module", "algorithm_class", "policy_name"]

_CLASSES = {"sac": ("stable_baselines3", "SAC"), "td3": ("stable_baselines3", "TD3"),
            "ppo": ("stable_baselines3", "PPO"), "tqc": ("sb3_contrib", "TQC"),
            "recurrent_ppo": ("sb3_contrib", "RecurrentPPO")}
ON_POLICY = frozenset({"ppo", "recurrent_ppo"})
"""Algorithms with a clip-range schedule and separate actor/critic networks (``net_arch``
as ``{"pi": ..., "vf": ...}``)."""


def algorithm_class(algo: str) -> Any:
    """The SB3 / sb3-contrib class of ``algo`` (one of :data:`ALL_ALGORITHMS`).

    :raises ValueError: an unknown name, or sb3-contrib is missing (install the rl extra).
    """
    if algo not in _CLASSES:
        raise ValueError(f"algo must be one of {ALL_ALGORITHMS}, got {algo!r}")
    package, name = _CLASSES[algo]
    try:
        return getattr(import_module(package), name)
    except ImportError as exc:
        raise ValueError(f"algo {algo!r} needs {package} (pip install 'tlp-env[rl]'): "
                         f"{exc}") from None


def policy_name(algo: str) -> str:
    """The policy of ``algo`` (``"MlpLstmPolicy"`` for RecurrentPPO, else ``"MlpPolicy"``)."""
    return "MlpLstmPolicy" if algo == "recurrent_ppo" else "MlpPolicy"


def algo_of_policy_module(module: str) -> str | None:
    """``algo`` from the module of a saved model's policy class (None if unknown)."""
    if ".recurrent." in module or module.endswith(".recurrent.policies"):
        return "recurrent_ppo"
    for algo in ("tqc", "sac", "td3"):
        if f".{algo}." in module:
            return algo
    if module.endswith("common.policies"):
        return "ppo"
    return None


def action_noise(kind: str, sigma: float, steps: float, n_act: int) -> Any:
    """Exploration noise of TD3: white (``"normal"``) or Ornstein-Uhlenbeck (``"ou"``) of
    standard deviation ``sigma`` and correlation time ``steps`` control steps."""
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    if sigma <= 0.0:
        return None
    mean, ones = np.zeros(n_act), np.ones(n_act)
    if kind == "normal":
        return NormalActionNoise(mean, sigma * ones)
    if kind == "ou":
        if steps < 1.0:
            raise ValueError(f"action_noise_steps must be >= 1, got {steps}")
        theta = 1.0 / steps  # x' = x - theta x + s e: stationary std s / sqrt(1 - (1-theta)^2)
        return OrnsteinUhlenbeckActionNoise(mean, sigma * math.sqrt(1.0 - (1.0 - theta) ** 2)
                                            * ones, theta=theta, dt=1.0)
    raise ValueError(f"action_noise must be 'normal' or 'ou', got {kind!r}")
