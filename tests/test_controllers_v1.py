"""The v1 controllers (agents.controllers, agents.lqg) and the preview oracle (agents.oracle)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tlp_env  # noqa: F401 - registers the ids
from agents.controllers import V1_CONTROLLERS, DampingController, PassiveV1, v1_policies
from agents.evaluate import EpisodeMetrics, run_episode, summarise
from agents.oracle import PreviewOracle
from agents.sea_states import draw_episodes
from agents.surge_model import identify_surge_model

V1, PASSIVE_V1 = "tlp_env/StationKeeping-v1", "tlp_env/Passive-v1"
#: A training seed whose v1 sea state is a winter storm (gusty 15-22 m/s wind).
STORM_SEED = 2


def _episode(env: gym.Env, policy, seed: int = STORM_SEED) -> EpisodeMetrics:
    """One episode of ``policy`` on the sea state of ``seed`` (as ``env.reset(seed)``)."""
    sea, regime = draw_episodes(1, seed, env.unwrapped.sea_distribution)[0]
    return run_episode(env, policy, sea, seed, regime=regime)


def test_registry_order():
    assert list(V1_CONTROLLERS) == ["passive", "baseline", "damping", "lqg"]
    assert all(p.deployable for p in v1_policies().values())
    assert PreviewOracle.deployable is False


def test_actions_single_and_batch():
    env = gym.make(V1, episode_seconds=20.0)
    obs, _ = env.reset(seed=STORM_SEED)
    policies = [*v1_policies().values(), PreviewOracle()]
    for policy in policies:
        policy.reset(env.unwrapped)
        a, state = policy.predict(obs, episode_start=np.array([True]))
        assert a.shape == (1,) and np.all(np.abs(a) <= 1.0), policy.name
        a, state = policy.predict(obs, state=state, episode_start=np.array([False]))
        assert a.shape == (1,) and np.all(np.isfinite(a)), policy.name
        if policy.deployable:
            batch = np.stack([obs, obs * 0.5, obs * 0.0])
            a, state = policy.predict(batch, episode_start=np.ones(3, bool))
            assert a.shape == (3, 1) and np.all(np.abs(a) <= 1.0), policy.name
            a, _ = policy.predict(batch, state=state, episode_start=np.zeros(3, bool))
            assert a.shape == (3, 1) and np.all(np.isfinite(a)), policy.name
    env.close()


def test_lqg_model_matches_simulator_surge_period():
    """The model's period is the linearised simulator's in still water by construction; in a
    storm with a 1.5 m/s current (which offsets the hull) the simulator's period stays within
    5 % of it."""
    from tlp_env.physics.linear import linear_modes
    from tlp_env.waves import SeaState

    env = gym.make(V1)
    model = identify_surge_model(env)
    cfg = env.unwrapped.config
    assert model.period == pytest.approx(linear_modes(cfg).surge_period(), rel=1e-9)
    loaded = linear_modes(cfg, SeaState(hs=4.0, tp=9.0, current_tidal=1.5)).surge_period()
    assert model.period == pytest.approx(loaded, rel=0.05)
    assert model.stroke_gain == pytest.approx(2.25e6, rel=0.01)
    env.close()


def test_damping_lowers_surge_std_in_gusty_wind():
    passive = _episode(gym.make(PASSIVE_V1, episode_seconds=600.0), PassiveV1())
    damped = _episode(gym.make(V1, episode_seconds=600.0), DampingController())
    assert damped.regime["storm"]
    assert summarise([damped])["surge_std"] < 0.9 * summarise([passive])["surge_std"]


@pytest.mark.slow
def test_oracle_beats_deployable_controllers():
    env = gym.make(V1, episode_seconds=900.0)
    oracle = _episode(env, PreviewOracle())
    for name, policy in v1_policies().items():
        if name == "passive":
            other = _episode(gym.make(PASSIVE_V1, episode_seconds=900.0), policy)
        else:
            other = _episode(env, policy)
        assert oracle.reward >= other.reward, name
