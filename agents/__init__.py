"""Station-keeping agents for :class:`tlp_env.TLPEnv`: classical baselines, training and
evaluation with stable-baselines3, and a committed trained model.

* :mod:`agents.baselines`: :class:`PassiveController`, :class:`ScheduledController`
  (stroke scheduled on the measured current + surge-velocity feedback, tuned gains).
* :mod:`agents.controllers`, :mod:`agents.lqg`: the v1 and v2 controllers (schedule, surge
  damping, LQG), reading each version's observation through :mod:`agents.observations`.
* :mod:`agents.env_ids`: the ids (``tlp_env/StationKeeping-v2`` the default).
* :mod:`agents.sea_states`: the disjoint seed ranges of training, validation and test.
* :mod:`agents.config`: :class:`TrainConfig` (TOML/JSON files).
* :mod:`agents.training`: :func:`train` (``tlp train``).
* :mod:`agents.evaluate`: :func:`compare`, :func:`load_agent` (``tlp evaluate``).
* :mod:`agents.trust`: models are code; SHA-256 digests checked before loading
  (:data:`TRUST_NOTE`, :class:`UntrustedModelWarning`).
* :mod:`agents.validation`: checks of the command-line inputs, before anything is created.
* ``agents/models/``: the trained model (``load_agent(agents.evaluate.DEFAULT_MODEL)``).

Importing :mod:`agents` loads numpy only; stable-baselines3 and torch load when a model is
trained or loaded. See ``docs/agents.md``.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

__all__ = [
    "DEFAULT_MODEL",
    "TRUST_NOTE",
    "PassiveController",
    "ScheduledController",
    "ScheduledGains",
    "TrainConfig",
    "UntrustedModelWarning",
    "compare",
    "load_agent",
    "load_config",
    "train",
]

_WHERE = {
    "PassiveController": "baselines",
    "ScheduledController": "baselines",
    "ScheduledGains": "baselines",
    "TrainConfig": "config",
    "load_config": "config",
    "train": "training",
    "compare": "evaluate",
    "load_agent": "evaluate",
    "DEFAULT_MODEL": "evaluate",
    "TRUST_NOTE": "trust",
    "UntrustedModelWarning": "trust",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module 'agents' has no attribute {name!r}")
