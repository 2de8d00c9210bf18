"""Which sea states train, tune, validate and test the agents: disjoint seed ranges.

Every episode of :class:`tlp_env.TLPEnv` is a sea state drawn from the env's
:class:`~tlp_env.sea.distribution.SeaStateDistribution` with ``self.np_random``. A reset
with ``seed=s`` draws ``distribution.sample(numpy.random.default_rng(s))`` (Gymnasium seeds
``np_random`` with ``SeedSequence(s)``, as ``default_rng`` does), so a seed names a sea
state. The ranges below keep the sets apart:

=============  =========================  ==================================================
set            seeds                      used by
=============  =========================  ==================================================
training       ``[0, 9_000_000)``         ``tlp train --seed S``: sub-env ``i`` is reset with
                                          ``S + i`` once, then continues its own stream;
                                          the baseline is tuned on seeds ``0 .. 63``
validation     ``[9_000_000, 10_000_000)`` the ``EvalCallback`` of training (best model)
test           ``[10_000_000, ...)``      ``tlp evaluate`` (default ``--seed 10_000_000``)
=============  =========================  ==================================================

This module imports only numpy and :mod:`tlp_env` (no gymnasium, no torch).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tlp_env.sea import SeaState
from tlp_env.sea.climate import SiteClimate, distribution_from
from tlp_env.sea.distribution import SeaStateDistribution

from .constants import TEST_SEED_START, TRAIN_SEED_END, VALIDATION_SEED_START

#: Most sea states drawn at once (an evaluation's episodes) [-]: at some 0.3 s per
#: episode and policy, 100,000 episodes of the six v1 policies are two days of one core;
#: more is a campaign (``tlp campaign``), not one evaluation (1e8 ran for ever before).
MAX_EPISODES = 100_000

__all__ = [
    "MAX_EPISODES",
    "TEST_SEED_START",
    "TRAIN_SEED_END",
    "TUNING_SEEDS",
    "VALIDATION_SEED_START",
    "draw_episodes",
    "draw_sea_states",
    "seed_set",
]

TUNING_SEEDS = range(0, 64)
"""Seeds of the sea states on which the classical baseline was tuned (training range)."""


def seed_set(seed: int) -> str:
    """Name of the set (``"training"``, ``"validation"`` or ``"test"``) holding ``seed``."""
    if seed < 0:
        raise ValueError(f"seeds are >= 0, got {seed}")
    if seed < TRAIN_SEED_END:
        return "training"
    if seed < TEST_SEED_START:
        return "validation"
    return "test"


Distribution = SeaStateDistribution | SiteClimate | dict[str, Any] | None


def _distribution(distribution: Distribution) -> SeaStateDistribution | SiteClimate:
    if distribution is None:
        return SeaStateDistribution()
    return distribution_from(distribution, "distribution")


def _check(n: Any, seed: Any) -> None:
    if (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1
            or n > MAX_EPISODES):
        raise ValueError(f"n must be an int in [1, {MAX_EPISODES}], got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}")


def draw_sea_states(n: int, seed: int, distribution: Distribution = None) -> list[SeaState]:
    """The sea states of seeds ``seed, seed + 1, ..., seed + n - 1``.

    Sea state ``k`` is what ``env.reset(seed=seed + k)`` draws from ``distribution``.

    Parameters
    ----------
    n : int
        Number of sea states, >= 1.
    seed : int
        First seed, >= 0 (see the module's table of ranges).
    distribution : SeaStateDistribution, SiteClimate or dict, optional
        The site distribution (default: the env's default ``SeaStateDistribution()``); a
        dict with ``"kind": "site_climate"`` is a :class:`~tlp_env.sea.climate.SiteClimate`
        (v1), any other dict a ``SeaStateDistribution``.
    """
    return [sea for sea, _ in draw_episodes(n, seed, distribution)]


def draw_episodes(n: int, seed: int, distribution: Distribution = None
                  ) -> list[tuple[SeaState, dict[str, Any] | None]]:
    """:func:`draw_sea_states` with each episode's regime: ``(sea_state, regime)`` pairs,
    ``regime`` as ``env.reset(seed=...)``'s ``info["regime"]`` for a
    :class:`~tlp_env.sea.climate.SiteClimate` (``{"storm": bool, "eddy": str}``), None for a
    ``SeaStateDistribution`` (which has no regimes)."""
    _check(n, seed)
    dist = _distribution(distribution)
    out: list[tuple[SeaState, dict[str, Any] | None]] = []
    for k in range(int(n)):
        rng = np.random.default_rng(int(seed) + k)
        sea, regime = dist.draw(rng)
        out.append((sea, None if regime is None else dict(regime)))
    return out
