"""The learning algorithms by name: stable-baselines3 (SAC, TD3, PPO) and sb3-contrib (TQC,
RecurrentPPO). Their packages are imported when a class is asked for.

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

from importlib import import_module
from typing import Any

ALGORITHMS = ("sac", "td3", "ppo")
"""Supported stable-baselines3 algorithms."""
CONTRIB_ALGORITHMS = ("tqc", "recurrent_ppo")
"""Supported sb3-contrib algorithms: TQC and RecurrentPPO (an LSTM policy)."""
ALL_ALGORITHMS = ALGORITHMS + CONTRIB_ALGORITHMS
"""Every ``--algo`` choice."""

__all__ = ["ALGORITHMS", "ALL_ALGORITHMS", "CONTRIB_ALGORITHMS", "ON_POLICY",
           "algo_of_policy_module", "algorithm_class", "policy_name"]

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
