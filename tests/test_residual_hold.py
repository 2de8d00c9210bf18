"""The residual agent's decision interval (``residual_hold``): the training wrapper and the
evaluation policy hold the agent's action alike, while the controller acts at every step;
its reward and cost are the sums of the interval's (agents/residual.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("stable_baselines3")
pytest.importorskip("pydantic")

import tlp_env  # noqa: E402, F401 - registers the ids
from agents import evaluate, residual  # noqa: E402
from agents.config import TrainConfig, hold_steps  # noqa: E402
from agents.policy_sets import controller  # noqa: E402
from tlp_env.cli import main  # noqa: E402

V2 = "tlp_env/StationKeeping-v2"


class _Counting:
    """An agent that answers k / 10 at its k-th call (k from 0) and counts its calls."""

    def __init__(self) -> None:
        self.calls = 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        a = np.array([self.calls / 10.0], dtype=np.float32)
        self.calls += 1
        return a, state


class _Zero:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(1, dtype=np.float32), state


def _run_controller(env, ctrl, seed):
    """Return, cost and steps of ``ctrl`` alone on ``env`` (an independent loop)."""
    obs, _ = env.reset(seed=seed)
    ctrl.reset(env.unwrapped)
    total = cost = 0.0
    steps, state, start = 0, None, True
    while True:
        a, state = ctrl.predict(obs, state=state, episode_start=np.array([start]))
        start = False
        obs, r, term, trunc, info = env.step(a)
        total, cost, steps = total + r, cost + info["cost"], steps + 1
        if term or trunc:
            return total, cost, steps


def test_held_zero_residual_is_the_controller_and_sums_the_interval():
    # a zero residual held for 7 steps is the schedule alone: the same episode, so the
    # summed rewards agree to the rounding of a different summation order (1e-12 relative)
    # and the interval's costs add up; 300 steps = 42 intervals of 7 and one of 6
    kw = {"episode_seconds": 300.0}
    ref = _run_controller(gym.make(V2, **kw), controller("baseline", 1.0, V2), seed=9_000_003)
    env = residual.ResidualWrapper(gym.make(V2, **kw), controller("baseline", 1.0, V2),
                                   scale=0.5, hold=7)
    env.reset(seed=9_000_003)
    total = cost = 0.0
    sizes = []
    while True:
        _, r, term, trunc, info = env.step(np.zeros(1, dtype=np.float32))
        total, cost = total + r, cost + info["cost"]
        sizes.append(info["decision_steps"])
        if term or trunc:
            break
    assert sizes == [7] * 42 + [6] and sum(sizes) == ref[2] == 300
    np.testing.assert_allclose(total, ref[0], rtol=1e-12)
    np.testing.assert_allclose(cost, ref[1], rtol=1e-12, atol=1e-12)


def test_policy_and_wrapper_hold_the_agent_alike():
    # the evaluation policy asks its agent at calls 0, 3, 6, ... of each episode and holds
    # the answer; the wrapper applies one action for 3 steps: the env sees the same stroke
    # commands (the controller here is a zero constant, so the command is 0.5 * residual)
    sent = []

    class Probe(gym.Wrapper):
        def step(self, action):
            sent.append(float(np.asarray(action).reshape(-1)[0]))
            return self.env.step(action)

    agent = _Counting()
    pol = residual.ResidualPolicy(agent, _Zero(), 0.5, hold=3)
    env = residual.ResidualWrapper(Probe(gym.make(V2, episode_seconds=30.0)), _Zero(),
                                   scale=0.5, hold=3)
    for episode in range(2):
        obs, _ = env.reset(seed=9_000_000 + episode)
        pol.reset(env.unwrapped)
        got = []
        for k in range(9):
            a, _ = pol.predict(obs, episode_start=np.array([k == 0]))
            got.append(float(a[0]))
        first = 0.3 * episode  # the counting agent has answered 3 times per episode
        expect = [0.5 * (first + 0.1 * (k // 3)) for k in range(9)]
        np.testing.assert_allclose(got, expect, rtol=1e-6)
        sent.clear()
        for j in range(3):
            env.step(np.array([expect[3 * j] / 0.5], dtype=np.float32))
        np.testing.assert_allclose(sent, expect, rtol=1e-6)
    assert agent.calls == 6
    for bad in (0, 2.5, -1):
        with pytest.raises(ValueError, match="decision interval"):
            residual.ResidualPolicy(_Zero(), _Zero(), 0.5, hold=bad)
        with pytest.raises(ValueError, match="decision interval"):
            residual.ResidualWrapper(gym.make(V2, episode_seconds=30.0), _Zero(), hold=bad)


def test_hold_in_seconds_must_be_whole_control_steps():
    assert hold_steps(0.0, 1.0) == 1 and hold_steps(60.0, 1.0) == 60
    assert hold_steps(60.0, 0.5) == 120
    with pytest.raises(ValueError, match=r"TrainConfig\.residual_hold.*whole number"):
        hold_steps(2.5, 1.0)
    with pytest.raises(ValueError, match="residual_hold"):
        TrainConfig(residual_hold=901.0)
    with pytest.raises(ValueError, match="residual_hold"):
        TrainConfig(residual_hold=-1.0)


def test_cli_train_with_a_hold_records_it_and_evaluation_rebuilds_it(tmp_path, capsys):
    conf = tmp_path / "short.json"
    conf.write_text(json.dumps({"env_kwargs": {"episode_seconds": 120.0}}))
    run = tmp_path / "run"
    code = main(["train", "--algo", "sac", "--timesteps", "24", "--residual", "baseline",
                 "--residual-hold", "10", "--eval-freq", "12", "--eval-episodes", "1",
                 "--checkpoint-freq", "0", "--no-progress", "--config", str(conf),
                 "--algo-kwarg", "learning_starts=8", "--algo-kwarg", "batch_size=8",
                 "--out", str(run)])
    assert code == 0
    assert "decision every 10 s" in capsys.readouterr().out
    record = json.loads((run / "run.json").read_text())
    assert record["config"]["residual_hold"] == 10.0
    agent = evaluate.load_agent(run)
    assert isinstance(agent, residual.ResidualPolicy) and agent.hold == 10
    res = evaluate.compare({"agent": agent}, episodes=1, seed=10_000_000, env_id=V2,
                           env_kwargs={"episode_seconds": 120.0})
    assert res["agent"][0].steps == 120
    # a hold that is not whole control steps is one line naming the flag, exit 2
    code = main(["train", "--residual", "baseline", "--residual-hold", "2.5", "--timesteps",
                 "10", "--no-progress", "--out", str(tmp_path / "bad")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--residual-hold" in err[0], err
    assert not (tmp_path / "bad").exists()
