"""The v1 controllers (agents.controllers, agents.lqg) and the preview oracle (agents.oracle)."""

from __future__ import annotations

import numpy as np
import pytest

from agents.controllers import V1_CONTROLLERS, DampingController, PassiveV1, v1_policies
from agents.oracle import PreviewOracle
from agents.rollout_v1 import make_v1_env, run_v1_episode
from agents.surge_model import identify_surge_model

#: A training seed whose v1 sea state is a winter storm (gusty 15-22 m/s wind).
STORM_SEED = 2


def test_registry_order():
    assert list(V1_CONTROLLERS) == ["passive", "baseline", "damping", "lqg"]
    assert all(p.deployable for p in v1_policies().values())
    assert PreviewOracle.deployable is False


def test_actions_single_and_batch():
    env = make_v1_env(episode_seconds=20.0)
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

    env = make_v1_env()
    model = identify_surge_model(env)
    cfg = env.unwrapped.config
    assert model.period == pytest.approx(linear_modes(cfg).surge_period(), rel=1e-9)
    loaded = linear_modes(cfg, SeaState(hs=4.0, tp=9.0, current_tidal=1.5)).surge_period()
    assert model.period == pytest.approx(loaded, rel=0.05)
    assert model.stroke_gain == pytest.approx(2.25e6, rel=0.01)
    env.close()


def test_damping_lowers_surge_std_in_gusty_wind():
    passive = run_v1_episode(make_v1_env(passive=True, episode_seconds=600.0), PassiveV1(),
                             seed=STORM_SEED)
    damped = run_v1_episode(make_v1_env(episode_seconds=600.0), DampingController(),
                            seed=STORM_SEED)
    assert damped["regime"]["storm"]
    assert damped["surge_std"] < 0.9 * passive["surge_std"]


@pytest.mark.slow
def test_oracle_beats_deployable_controllers():
    env = make_v1_env(episode_seconds=900.0)
    oracle = run_v1_episode(env, PreviewOracle(), seed=STORM_SEED)
    assert oracle["wall"] < 60.0
    for name, policy in v1_policies().items():
        if name == "passive":
            other = run_v1_episode(make_v1_env(passive=True, episode_seconds=900.0), policy,
                                   seed=STORM_SEED)
        else:
            other = run_v1_episode(env, policy, seed=STORM_SEED)
        assert oracle["return"] >= other["return"], name
