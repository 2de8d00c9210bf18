"""The static oracle (agents.static_oracle): the best constant stroke in hindsight."""

from __future__ import annotations

import json
import pickle

import gymnasium as gym
import numpy as np
import pytest

import tlp_env  # noqa: F401
from agents.episodes import run_episode
from agents.policy_sets import is_deployable, policy_set
from agents.sea_states import draw_episodes
from agents.static_oracle import StaticOracle
from tlp_env.cli import main

V2 = "tlp_env/StationKeeping-v2"
SEED = 1  # training seed, eddy inside: its best constant over 600 s is inside (about +0.74)


class Constant:
    """A constant action, run by the real episode loop (independent of the oracle)."""

    def __init__(self, level: float) -> None:
        self.level = level

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.array([self.level], dtype=np.float32), None


@pytest.fixture(scope="module")
def short():
    env = gym.make(V2, episode_seconds=600.0)
    sea, regime = draw_episodes(1, SEED, env.unwrapped.sea_distribution)[0]
    yield env, sea, regime
    env.close()


def test_static_oracle_beats_every_constant_of_a_coarse_grid(short):
    """Closed check: the oracle is a constant policy, so on the real episode it must score
    at least as much as each constant of a 1/4-spaced grid (its own bracketing grid is
    1/2-spaced, so five of these nine points are new to it). Same process, same build: the
    returns are deterministic, so the comparison needs no tolerance."""
    env, sea, regime = short
    oracle = StaticOracle()
    got = run_episode(env, oracle, sea, SEED, regime=regime).reward
    grid = {lv: run_episode(env, Constant(lv), sea, SEED, regime=regime).reward
            for lv in np.linspace(-1.0, 1.0, 9)}
    assert got >= max(grid.values()), (oracle.level, got, grid)
    assert -1.0 < oracle.level < 1.0 and oracle.level not in grid  # refined, not a grid point
    assert 5 < len(oracle.evaluations) <= 12  # the stated budget: 5 + at most 7
    # the search's prediction is the realised return (the copy replays the episode exactly)
    assert oracle.evaluations[oracle.level] == got


def test_static_oracle_holds_one_action_for_the_episode(short):
    env, sea, _ = short
    oracle = StaticOracle()
    obs, _ = env.reset(seed=SEED, options={"sea_state": sea})
    oracle.reset(env.unwrapped)
    actions, total = set(), 0.0
    for _ in range(600):
        action, _ = oracle.predict(obs)
        actions.add(float(action[0]))
        obs, reward, term, trunc, _ = env.step(action)
        total += float(reward)
        if term or trunc:
            break
    assert actions == {np.float32(oracle.level)}
    assert total == oracle.evaluations[oracle.level]
    batch, _ = oracle.predict(np.zeros((3, obs.size), np.float32))
    assert batch.shape == (3, 1) and np.all(batch == batch[0, 0])


def test_static_oracle_is_a_picklable_non_deployable_member_of_the_v2_set():
    policies = policy_set(V2)
    assert list(policies) == ["passive", "baseline", "damping", "lqg", "static"]
    assert not is_deployable(policies["static"])
    assert all(is_deployable(policies[n]) for n in ("passive", "baseline", "damping", "lqg"))
    assert "static" not in policy_set(V2, oracle=False)
    copy = pickle.loads(pickle.dumps(policies["static"]))
    assert copy.grid == (-1.0, -0.5, 0.0, 0.5, 1.0) and copy.xatol == 1.0 / 32.0
    with pytest.raises(RuntimeError, match="reset"):
        StaticOracle().predict(np.zeros(13, np.float32))


@pytest.mark.parametrize("kwargs, field", [({"grid": (0.5,)}, "grid"),
                                           ({"grid": (-2.0, 1.0)}, "grid"),
                                           ({"xatol": 0.0}, "xatol"),
                                           ({"max_refine": -1}, "max_refine")])
def test_static_oracle_rejects_bad_settings(kwargs, field):
    with pytest.raises(ValueError, match=field):
        StaticOracle(**kwargs)


def test_tlp_evaluate_json_has_the_dynamic_headroom(tmp_path, capsys):
    out = tmp_path / "card.json"
    code = main(["evaluate", "none", "--episodes", "1", "--seed", "10000000",
                 "--policies", "passive,baseline,static", "--workers", "1",
                 "--env-kwargs", json.dumps({"episode_seconds": 60.0}), "--no-progress",
                 "--json", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    card = data["scorecard"]
    assert card["headroom"]["static"] == "static"
    assert card["baseline"] == "baseline"  # the static oracle is no deployable baseline
    assert data["metadata"]["not_deployable"] == ["static"]
    capsys.readouterr()
