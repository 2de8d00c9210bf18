"""TrainConfig on its declared schema (agents/config.py, agents/config_schema.py): every
mistake is one line naming the field and what it allows; unknown keys are refused; the
public API (TrainConfig(...), replace, to_dict, from_dict, load_config) round-trips."""

from __future__ import annotations

import json
import re

import pytest

pytest.importorskip("pydantic")

from agents.config import TrainConfig, check_algo_kwargs, load_config


@pytest.mark.parametrize(("fields", "message"), [
    ({"timesteps": 0}, "TrainConfig.timesteps must be an int in [1, 1_000_000_000], got 0"),
    ({"timesteps": True}, "TrainConfig.timesteps must be an int in [1, 1_000_000_000], "
                          "got True of type bool"),
    ({"seed": -1}, "TrainConfig.seed must be an int >= 0, got -1"),
    ({"n_envs": 1000}, "TrainConfig.n_envs must be an int in [1, 256], got 1000"),
    ({"algo": "a2c"}, "TrainConfig.algo must be one of ['sac', 'td3', 'ppo', 'tqc', "
                      "'recurrent_ppo'], got 'a2c'"),
    ({"vec_env": "ray"}, "TrainConfig.vec_env must be one of ['dummy', 'subproc'], got 'ray'"),
    ({"clip_obs": float("nan")}, "TrainConfig.clip_obs must be > 0, got nan"),
    ({"clip_obs": "5"}, "TrainConfig.clip_obs must be > 0, got '5' of type str"),
    ({"normalize_obs": 1}, "TrainConfig.normalize_obs must be true or false, got 1"),
    ({"env_kwargs": [1]}, "TrainConfig.env_kwargs must be a table/dict, got [1]"),
    ({"residual_scale": 3}, "TrainConfig.residual_scale must be in (0, 2], got 3"),
    ({"residual_filter": 700.0}, "TrainConfig.residual_filter must be in [0, 600] s, "
                                 "got 700.0"),
    ({"residual": ""}, "TrainConfig.residual must be a controller name or None, got ''"),
    ({"env_id": "mod:Evil-v0"}, "TrainConfig.env_id must be one of ["),
    ({"net_arch": []}, "TrainConfig.net_arch must be a list of layer sizes > 0, got []"),
    ({"net_arch": [64, 0]}, "TrainConfig.net_arch must be a list of layer sizes > 0, "
                            "got [64, 0]"),
    ({"net_arch": [8] * 65}, "TrainConfig.net_arch has 65 layers; at most 64"),
    ({"algo": "ppo", "algo_kwargs": {"gamma": 1.5}},
     "TrainConfig.algo_kwargs.gamma must be in [0, 1], got 1.5"),
    ({"algo": "ppo", "algo_kwargs": {"target_kl": "x"}},
     "TrainConfig.algo_kwargs.target_kl must be > 0 or None, got 'x' of type str"),
    ({"algo": "sac", "algo_kwargs": {"ent_coef": "autox"}},
     "TrainConfig.algo_kwargs.ent_coef must be 'auto', 'auto_<initial value>' or a number "
     ">= 0, got 'autox'"),
    ({"algo": "sac", "algo_kwargs": {"n_steps": 5}},
     "TrainConfig.algo_kwargs has key(s) ['n_steps'] that sac does not take here; known: "),
    ({"policy_kwargs": {"n_critics": 100}},
     "TrainConfig.policy_kwargs.n_critics must be an int in [1, 16], got 100"),
    ({"policy_kwargs": {"activation_fn": "relu"}},
     "TrainConfig.policy_kwargs has key(s) ['activation_fn']; known: "),
    ({"timestep": 5}, "TrainConfig has no field(s) ['timestep']; fields are ['algo', "),
    # the memory budget (agents/budget.py): 1e10 transitions of the replay buffer
    ({"algo": "sac", "algo_kwargs": {"buffer_size": 10_000_000_000}},
     "TrainConfig.algo_kwargs.buffer_size: this training would need "),
])
def test_each_mistake_is_one_line_naming_the_field(fields, message):
    with pytest.raises(ValueError) as err:
        TrainConfig(**fields)
    text = str(err.value)
    assert text.startswith(message) and "\n" not in text, text


def test_a_flag_is_named_as_given():
    with pytest.raises(ValueError, match=re.escape("--algo-kwarg tau must be in [0, 1], "
                                                   "got -1")):
        check_algo_kwargs("td3", {"tau": -1}, name="--algo-kwarg")


def test_public_api_round_trips(tmp_path):
    cfg = TrainConfig(algo="ppo", timesteps=64, net_arch=(32, 16), clip_obs=5,
                      algo_kwargs={"n_steps": 32, "batch_size": 16})
    assert cfg.net_arch == [32, 16] and cfg.clip_obs == 5.0  # normalised types
    data = cfg.to_dict()
    assert json.loads(json.dumps(data)) == data  # JSON-safe
    assert TrainConfig.from_dict(data) == cfg
    assert cfg.replace(seed=3, timesteps=None) == TrainConfig.from_dict({**data, "seed": 3})
    with pytest.raises(ValueError, match="frozen"):
        cfg.seed = 4  # type: ignore[misc]
    with pytest.raises(ValueError, match=r"unknown training config key\(s\) \['algos'\]"):
        TrainConfig.from_dict({"algos": "sac"})
    path = tmp_path / "c.toml"
    path.write_text('algo = "sac"\n[algo_kwargs]\nlearning_rate = 0\n')
    with pytest.raises(ValueError, match=re.escape(
            f"{path}: TrainConfig.algo_kwargs.learning_rate must be > 0, got 0")):
        load_config(path)
    # an override applied before validation: PPO's keywords with algo="ppo"
    path.write_text('algo = "sac"\n[algo_kwargs]\nn_steps = 64\n')
    assert load_config(path, algo="ppo").algorithm_kwargs()["n_steps"] == 64
