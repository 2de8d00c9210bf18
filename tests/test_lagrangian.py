"""The Lagrangian (primal-dual) training of agents/lagrangian.py.

First against a closed form: a one-step toy problem, reward ``r(a) = a``, cost
``c(a) = a^2`` per episode, limit ``d``, whose constrained optimum is ``a* = sqrt(d)`` with
the multiplier ``lambda* = 1 / (2 sqrt(d))`` (stationarity of ``a - lambda (a^2 - d)``:
``1 = 2 lambda a``; the constraint active: ``a^2 = d``). Then the wiring on
StationKeeping-v2 (progress.csv, run.json, the model evaluates as any), then the one-line
refusals of bad values on the config and the command line.
"""

from __future__ import annotations

import csv
import json
import math

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import DummyVecEnv

from agents.config import TrainConfig
from agents.lagrangian import CostShaping, DualAscent, LagrangianCallback
from tlp_env.cli import main


class ToyEnv(gym.Env):
    """Episodes of ``length`` steps; each step's reward is ``a``, its ``info["cost"]``
    ``a^2`` (``a`` clipped to [-1, 1]); the observation is a constant."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, length: int = 1) -> None:
        self.length = length
        self._k = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._k = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        a = float(np.clip(action[0], -1.0, 1.0))
        self._k += 1
        return np.zeros(1, np.float32), a, self._k >= self.length, False, {"cost": a * a}


def best_response(lam: float) -> float:
    """argmax over a in [-1, 1] of a - lam a^2 (the primal's exact answer to lam)."""
    return 1.0 if lam <= 0.5 else 1.0 / (2.0 * lam)


# ------------------------------------------------------------------ closed form
@pytest.mark.parametrize(("limit", "lr", "iterations"), [
    (0.04, 0.5, 3000), (0.25, 0.5, 300), (0.64, 0.5, 300)])
def test_dual_ascent_driven_by_the_exact_cost_reaches_the_closed_form_multiplier(
        limit, lr, iterations):
    # Near lambda*, cost(lambda) = 1 / (4 lambda^2) has slope -1 / (2 lambda*^3): the error
    # contracts by |1 - lr / (2 lambda*^3)| per update (0.984 for d = 0.04, 0.75 for 0.25,
    # 0.024 for 0.64), so after `iterations` updates it is below 1e-15; 1e-9 leaves margin
    # for rounding.
    dual = DualAscent(limit, lr, 0.0, 100.0)
    for _ in range(iterations):
        a = best_response(dual.multiplier)
        dual.update(a * a)
    lam_star = 1.0 / (2.0 * math.sqrt(limit))
    assert dual.multiplier == pytest.approx(lam_star, abs=1e-9)
    assert best_response(dual.multiplier) == pytest.approx(math.sqrt(limit), abs=1e-9)
    assert dual.updates == iterations


def test_the_projection_keeps_lambda_in_its_box():
    dual = DualAscent(36.0, 0.01, 0.2, 1.0)
    assert dual.update(16.0) == pytest.approx(0.0)  # 0.2 + 0.01 (16 - 36) < 0: clipped
    assert dual.update(0.0) == 0.0  # under the limit at lambda = 0: stays
    assert dual.update(50.0) == pytest.approx(0.14)  # 0 + 0.01 (50 - 36)
    assert dual.update(1000.0) == 1.0  # 0.14 + 9.64: clipped at the maximum


def test_shaping_is_r_minus_lambda_c_and_the_episode_cost_is_the_sum_of_its_steps():
    # Two sub-envs of 3-step episodes, actions 0.5 and -1 at lambda 0.4: the step rewards
    # are 0.5 - 0.4 * 0.25 = 0.4 and -1 - 0.4 * 1 = -1.4 (by hand); each episode costs
    # 3 * 0.25 = 0.75 and 3 * 1 = 3 (float32 rewards: rel 1e-6).
    shaping = CostShaping(DummyVecEnv([lambda: ToyEnv(3)] * 2), DualAscent(1.0, 0.1, 0.4))
    shaping.reset()
    actions = np.array([[0.5], [-1.0]], np.float32)
    for k in range(3):
        _, rewards, dones, _ = shaping.step(actions)
        np.testing.assert_allclose(rewards, [0.4, -1.4], rtol=1e-6)
        assert list(dones) == [k == 2, k == 2]
        assert shaping.take_completed() == ([] if k < 2 else [0.75, 3.0])
    shaping.step(actions)  # the next episodes start from zero
    assert shaping.take_completed() == []


def test_shaping_refuses_an_env_without_a_cost():
    class NoCost(ToyEnv):
        def step(self, action):
            obs, r, term, trunc, _ = super().step(action)
            return obs, r, term, trunc, {}

    shaping = CostShaping(DummyVecEnv([NoCost]), DualAscent(1.0, 0.1))
    shaping.reset()
    with pytest.raises(ValueError, match=r"no 'cost'.*StationKeeping-v2"):
        shaping.step(np.zeros((1, 1), np.float32))


@pytest.mark.slow
def test_ppo_lagrangian_on_the_toy_problem_ends_at_the_constrained_optimum():
    # PPO on the one-step problem with the wiring of agents.training (shaping below a
    # reward-normalising VecNormalize, the dual update once per rollout of 4 x 64 episodes).
    # Unconstrained, PPO goes to a = 1 (cost 4 d). Measured (seed 0, 40 rollouts, about
    # 11-17 s on 2 loaded cores): lambda 1.004, a 0.506, the last rollouts' cost 0.26-0.28;
    # the dual ascent is a damped oscillation about lambda* = 1 (over the last 10 rollouts
    # lambda stayed within 9 % of it, the rollout cost within 13 % of d), hence the
    # tolerances: lambda within 20 %, the deterministic action within 10 % of sqrt(d) and
    # its cost a^2 within 20 % of d, the last rollout's episode cost within 20 % of d.
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    limit = 0.25
    shaping = CostShaping(DummyVecEnv([ToyEnv] * 4), DualAscent(limit, 0.5, 0.0, 10.0))
    venv = VecNormalize(shaping, norm_obs=False, norm_reward=True)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=10,
                learning_rate=3e-3, seed=0, policy_kwargs={"net_arch": [16]}, device="cpu")
    callback = LagrangianCallback(shaping)
    model.learn(10_240, callback=callback)
    a = float(model.predict(np.zeros(1, np.float32), deterministic=True)[0][0])
    assert shaping.dual.multiplier == pytest.approx(1.0 / (2.0 * math.sqrt(limit)), rel=0.2)
    assert a == pytest.approx(math.sqrt(limit), rel=0.1)
    assert a * a <= 1.2 * limit
    assert callback.last_episode_cost <= 1.2 * limit
    assert callback.episodes == 10_240


# ------------------------------------------------------------------ behaviour on v2
@pytest.mark.slow
def test_a_v2_run_logs_lambda_and_the_episode_costs_and_records_the_final_lambda(tmp_path):
    from agents.evaluate import load_agent
    from agents.training import train

    # 300 s episodes (limit 1 % = 3 s) complete at steps 300, 600 and 900: the rollouts
    # (256 steps) ending at 512, 768 and 1024 update lambda; lambda starts at 0.5 so that
    # it moves even when the episodes cost nothing (calm seas). One validation episode at
    # steps 512 and 1024: the evaluation env mirrors the shaping's wrapper (SB3 syncs the
    # normalisation through both stacks).
    cfg = TrainConfig(algo="ppo", timesteps=1024, lagrangian=True, lagrange_init=0.5,
                      lagrange_lr=0.01, eval_freq=512, eval_episodes=1, checkpoint_freq=0,
                      progress_bar=False,
                      env_kwargs={"episode_seconds": 300.0},
                      algo_kwargs={"n_steps": 256, "batch_size": 64, "n_epochs": 1})
    train(cfg, tmp_path / "run")
    with open(tmp_path / "run" / "log" / "progress.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["lagrangian/lambda"]]  # not eval rows
    lam = [float(r["lagrangian/lambda"]) for r in rows]
    costs = [float(r["lagrangian/episode_cost"]) if r["lagrangian/episode_cost"] else None
             for r in rows]
    assert len(rows) == 4 and costs[0] is None and lam[0] == 0.5
    assert all(c is not None and c >= 0.0 for c in costs[1:])
    for k in (1, 2, 3):  # the logged costs drove the logged lambdas (csv: rel 1e-6)
        expected = min(max(lam[k - 1] + 0.01 * (costs[k] - 3.0), 0.0), 10.0)
        assert lam[k] == pytest.approx(expected, rel=1e-6, abs=1e-9)
    record = json.loads((tmp_path / "run" / "run.json").read_text())["lagrangian"]
    assert record["lambda"] == pytest.approx(lam[-1], rel=1e-6)
    assert record["cost_limit_s"] == pytest.approx(3.0, rel=1e-12)
    assert (record["updates"], record["episodes"]) == (3, 3)
    evaluations = np.load(tmp_path / "run" / "eval" / "evaluations.npz")
    assert list(evaluations["timesteps"]) == [512, 1024]
    policy = load_agent(tmp_path / "run")  # an ordinary SB3 policy: evaluation unchanged
    env = gym.make("tlp_env/StationKeeping-v2", episode_seconds=300.0)
    obs, _ = env.reset(seed=10_000_000)
    action, _ = policy.predict(obs, deterministic=True)
    assert env.action_space.contains(np.asarray(action, np.float32).reshape(1))
    env.step(action)


# ------------------------------------------------------------------ interfaces
@pytest.mark.parametrize(("fields", "message"), [
    ({"lagrangian": True, "env_id": "tlp_env/StationKeeping-v1"},
     "TrainConfig.lagrangian needs a cost limit: tlp_env/StationKeeping-v2"),
    ({"lagrangian": True, "env_kwargs": {"cost_weight": 1.0}},
     "TrainConfig.lagrangian learns the cost's weight: leave env_kwargs.cost_weight at 0"),
    ({"lagrangian": True, "lagrange_init": 20.0},
     "TrainConfig.lagrange_init must be in [0, lagrange_max = 10] 1/s, got 20.0"),
    ({"lagrange_lr": 0.0}, "TrainConfig.lagrange_lr must be > 0 1/s^2, got 0.0"),
    ({"lagrange_max": -1.0}, "TrainConfig.lagrange_max must be > 0 1/s, got -1.0"),
    ({"cost_limit": -5.0}, "TrainConfig.cost_limit must be >= 0 s or None, got -5.0"),
    ({"lagrangian": 1}, "TrainConfig.lagrangian must be true or false, got 1"),
])
def test_bad_lagrangian_fields_are_one_line_naming_the_field(fields, message):
    with pytest.raises(ValueError) as err:
        TrainConfig(**fields)
    assert str(err.value).startswith(message), str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(("argv", "words"), [
    (["--lagrangian", "--env", "tlp_env/StationKeeping-v1"],
     ["--lagrangian needs a cost limit"]),
    (["--lagrangian", "--lagrange-lr", "-1"], ["--lagrange-lr must be > 0 1/s^2"]),
    (["--lagrangian", "--cost-limit", "nan"], ["--cost-limit must be >= 0 s"]),
])
def test_the_cli_refuses_bad_lagrangian_flags_in_one_line(capsys, tmp_path, argv, words):
    out = tmp_path / "run"
    code = main(["train", *argv, "--out", str(out), "--timesteps", "10"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("tlp: error: "), err
    for word in words:
        assert word in err[0], err[0]
    assert not out.exists()
