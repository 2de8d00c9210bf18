"""The agents' constants that ``tlp train --help`` and ``tlp evaluate --help`` state: this
module imports nothing, so that building those parsers loads no numpy or pydantic
(``tests/test_imports.py``). The modules that use them re-export them:
:mod:`agents.algorithms`, :mod:`agents.residual_limits`, :mod:`agents.sea_states`."""

from __future__ import annotations

__all__ = ["ALGORITHMS", "ALL_ALGORITHMS", "CONTRIB_ALGORITHMS", "RESIDUAL_FILTER_MAX",
           "RESIDUAL_HOLD_MAX", "TEST_SEED_START", "TRAIN_SEED_END", "VALIDATION_SEED_START"]

ALGORITHMS = ("sac", "td3", "ppo")
"""Supported stable-baselines3 algorithms."""
CONTRIB_ALGORITHMS = ("tqc", "recurrent_ppo")
"""Supported sb3-contrib algorithms: TQC and RecurrentPPO (an LSTM policy)."""
ALL_ALGORITHMS = ALGORITHMS + CONTRIB_ALGORITHMS
"""Every ``--algo`` choice."""

RESIDUAL_FILTER_MAX = 600.0
"""Largest time constant of the residual filter [s] (``residual_filter``,
``--residual-filter``): 600 s is five surge periods of 117 s and a sixth of a v1 episode;
a longer low-pass leaves the residual a constant offset."""
RESIDUAL_HOLD_MAX = 900.0
"""Longest decision interval of a residual agent [s] (``residual_hold``, ``--residual-hold``):
a quarter of an hour, four decisions per v2 episode."""

TRAIN_SEED_END = 9_000_000
"""Training seeds are ``[0, TRAIN_SEED_END)``."""
VALIDATION_SEED_START = 9_000_000
"""Validation seeds (evaluation during training) are ``[9_000_000, 10_000_000)``."""
TEST_SEED_START = 10_000_000
"""Held-out test seeds (``tlp evaluate``) start here."""
