"""Station-keeping agents: baselines, training (save/load with normalisation), evaluation,
the committed model (agents/)."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("stable_baselines3")

import tlp_env  # noqa: E402, F401 - registers the ids
from agents import baselines, evaluate, sea_states  # noqa: E402
from agents.config import TrainConfig, load_config  # noqa: E402
from tlp_env import SeaState  # noqa: E402
from tlp_env.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SHORT = {"episode_seconds": 120.0}  # 120-step episodes keep the tests short
V0 = "tlp_env/StationKeeping-v0"  # the legacy id these v0 baselines read
#: making a legacy id on purpose: gymnasium's "out of date" warning is expected there
LEGACY = r".*tlp_env/StationKeeping-v[01] is out of date"
STEADY = SeaState(hs=1.0, tp=7.0, spectrum="jonswap", gamma=2.0, current_tidal=1.6, seed=5)


# ---------------------------------------------------------------------------- sea states
def test_seeds_name_the_sea_states_of_env_resets():
    env = gym.make("tlp_env/StationKeeping-v0")
    for seed in (0, sea_states.TEST_SEED_START + 3):
        _, info = env.reset(seed=seed)
        assert info["sea_state"] == sea_states.draw_sea_states(1, seed)[0].to_dict()
    assert sea_states.seed_set(0) == "training"
    assert sea_states.seed_set(9_000_000) == "validation"
    assert sea_states.seed_set(10_000_000) == "test"
    with pytest.raises(ValueError, match="seed"):
        sea_states.draw_sea_states(1, -1)


# ---------------------------------------------------------------------------- baselines
def test_baselines_have_the_sb3_predict_interface():
    env = gym.make("tlp_env/StationKeeping-v0")
    obs, _ = env.reset(options={"sea_state": STEADY})
    # the controller's physical reading of the current meter matches the env's scaling
    assert obs[11] * baselines.CURRENT_SCALE == pytest.approx(
        env.unwrapped.model.current_hull, rel=1e-6)
    a, state = baselines.PassiveController().predict(obs)
    assert a.shape == (1,) and a[0] == 0.0 and state is None
    ctrl = baselines.ScheduledController()
    a, state = ctrl.predict(obs)
    assert a.shape == (1,) and -1.0 <= a[0] <= 1.0 and state.shape == (1,)
    batch = np.stack([obs, obs * 0.0])
    a, state = ctrl.predict(batch, state=np.zeros(2), episode_start=np.array([True, False]))
    assert a.shape == (2, 1) and a.dtype == np.float32
    assert a[1, 0] == 0.0  # no current, no motion: neutral stroke
    # the schedule: nothing below u0, full pull-in above u1, linear between
    g = ctrl.gains
    assert ctrl.schedule([0.0, g.current_start, g.current_full, -3.0]).tolist() == [0, 0, 1, 1]
    with pytest.raises(ValueError, match="current_start"):
        baselines.ScheduledGains(current_start=1.5, current_full=1.0)


def test_scheduled_controller_reads_the_env_observation_by_name():
    """The controller's action from the env's observation equals the control law computed
    from the env's own physical state (telemetry, SI units): a wrong index or a current
    scale that differs from the env's scaling fails (gains chosen so that the schedule is
    linear in the current and the feedback is on: nothing saturates)."""
    env = gym.make("tlp_env/StationKeeping-v0")
    obs, _ = env.reset(options={"sea_state": STEADY})
    for _ in range(20):  # let the current push the hull off: surge and velocity non-zero
        obs, *_ = env.step(np.zeros(1, dtype=np.float32))
    state = env.unwrapped.telemetry()
    u, y, v = state["current_hull"], state["surge"], state["surge_velocity"]
    assert u > 1.0 and abs(y) > 1.0 and abs(v) > 1e-3
    gains = baselines.ScheduledGains(current_start=0.5, current_full=2.5, velocity_gain=0.3)
    a, vf = baselines.ScheduledController(gains).predict(obs)  # no state: vf = velocity
    expected = (abs(u) - 0.5) / 2.0 + 0.3 * np.sign(y) * v
    assert -1.0 < expected < 1.0
    # float32 observations: relative rounding 6e-8 of each entry; 1e-6 is ample and a scale
    # or index error changes the action by far more (2 % for a 1 % scale error)
    assert a[0] == pytest.approx(expected, rel=1e-6, abs=1e-6)
    assert vf[0] == pytest.approx(v, rel=1e-6, abs=1e-7)


def test_baseline_reduces_the_mean_offset_under_a_steady_current():
    res = evaluate.compare({"passive": baselines.PassiveController(),
                            "baseline": baselines.ScheduledController()},
                           episodes=1, seed=0, sea_states=[STEADY],
                           env_kwargs={"episode_seconds": 300.0}, env_id=V0)
    passive, base = (evaluate.summarise(res[k]) for k in ("passive", "baseline"))
    # 1.6 m/s: passive sits about 13.5 m off; the full +3 m stroke (+20 % tension) cuts
    # the mean offset by ~14 % after the 15 s stroke ramp and the surge transient
    assert base["mean_abs_offset"] < 0.92 * passive["mean_abs_offset"]
    assert base["excursion_rms_pct"] > passive["excursion_rms_pct"]  # the price: tension
    assert base["failures"] == passive["failures"] == 0


# ---------------------------------------------------------------------------- config
def test_config_files_toml_and_json(tmp_path):
    toml = tmp_path / "c.toml"
    toml.write_text('algo = "td3"\ntimesteps = 500\n[algo_kwargs]\nlearning_rate = 1e-3\n'
                    '[env_kwargs]\nepisode_seconds = 60.0\n')
    cfg = load_config(toml)
    assert (cfg.algo, cfg.timesteps, cfg.env_kwargs) == ("td3", 500, {"episode_seconds": 60.0})
    assert cfg.algorithm_kwargs()["learning_rate"] == 1e-3
    js = tmp_path / "c.json"
    js.write_text(json.dumps(cfg.to_dict()))
    assert load_config(js) == cfg
    assert cfg.replace(seed=3, timesteps=None).seed == 3
    js.write_text('{"timestep": 5}')
    with pytest.raises(ValueError, match="timestep"):
        load_config(js)
    with pytest.raises(ValueError, match="n_steps"):
        TrainConfig(algo="sac", algo_kwargs={"n_steps": 5})


# ---------------------------------------------------------------------------- training
class _Interrupt:
    """An SB3 callback that presses Ctrl-C after ``after`` steps."""

    def __new__(cls, after: int):
        from stable_baselines3.common.callbacks import BaseCallback

        class Interrupt(BaseCallback):
            def _on_step(self) -> bool:
                if self.num_timesteps >= after:
                    raise KeyboardInterrupt
                return True

        return Interrupt()


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_train_saves_and_loads_with_normalisation(tmp_path, algo):
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.training import train

    cfg = TrainConfig(algo=algo, timesteps=300, env_kwargs=SHORT, eval_freq=150,
                      eval_episodes=1, checkpoint_freq=150, progress_bar=False,
                      algo_kwargs={"learning_starts": 100, "batch_size": 32})
    res = train(cfg, tmp_path / "run", command="test")
    assert not res.interrupted and res.timesteps == 300
    for f in ("model.zip", "vecnormalize.pkl", "run.json", "best/best_model.zip",
              "best/vecnormalize.pkl", "checkpoints/model_300_steps.zip",
              "checkpoints/model_vecnormalize_300_steps.pkl", "eval/evaluations.npz"):
        assert (tmp_path / "run" / f).is_file(), f
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert run["algo"] == algo and run["timesteps"] == 300 and run["command"] == "test"

    # every model and normalisation file is in run.json's digests (what load_agent checks)
    from agents.trust import sha256_file

    saved_files = sorted(str(f.relative_to(tmp_path / "run").as_posix())
                         for f in (tmp_path / "run").rglob("*") if f.suffix in (".zip", ".pkl"))
    assert sorted(run["digests"]) == saved_files
    for rel, digest in run["digests"].items():
        assert sha256_file(tmp_path / "run" / rel) == digest

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a model of a run with its digests: no warning
        agent = evaluate.load_agent(tmp_path / "run")  # trained on the default v2
    saved = VecNormalize.load(str(tmp_path / "run" / "vecnormalize.pkl"),
                              agent.vecnormalize.venv)
    assert saved.obs_rms.count > 300  # the statistics of training, not a fresh start
    np.testing.assert_array_equal(agent.vecnormalize.obs_rms.mean, saved.obs_rms.mean)
    assert agent.vecnormalize.training is False and agent.vecnormalize.norm_reward is False
    assert run["config"]["env_id"] == "tlp_env/StationKeeping-v2"
    env = gym.make("tlp_env/StationKeeping-v2", **SHORT)
    obs, _ = env.reset(seed=1)
    a, _ = agent.predict(obs)
    expected, _ = agent.model.predict(saved.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(a, expected)
    assert a.shape == (1,) and np.all(np.abs(a) <= 1.0)
    # a checkpoint loads with its own statistics
    ck = evaluate.load_agent(tmp_path / "run" / "checkpoints" / "model_150_steps.zip")
    assert ck.vecnormalize.obs_rms.count < saved.obs_rms.count
    # a changed normalisation file is refused, naming it
    with open(tmp_path / "run" / "vecnormalize.pkl", "ab") as f:
        f.write(b"\0")
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl: SHA-256"):
        evaluate.load_agent(tmp_path / "run")


def test_ctrl_c_saves_the_model_and_the_normalisation(tmp_path):
    from agents.training import train

    cfg = TrainConfig(algo="ppo", timesteps=10_000, env_kwargs=SHORT, eval_freq=0,
                      checkpoint_freq=0, progress_bar=False,
                      algo_kwargs={"n_steps": 64, "batch_size": 32, "n_epochs": 1})
    res = train(cfg, tmp_path / "run", callbacks=[_Interrupt(after=100)])
    assert res.interrupted and 100 <= res.timesteps < 10_000
    assert res.model_path.is_file() and res.vecnormalize_path.is_file()
    assert json.loads((tmp_path / "run" / "run.json").read_text())["interrupted"] is True
    evaluate.load_agent(tmp_path / "run")


def test_cli_train_with_a_config_file(tmp_path, capsys):
    conf = tmp_path / "ppo.json"
    conf.write_text(json.dumps({"env_kwargs": SHORT, "eval_episodes": 1,
                                "algo_kwargs": {"n_steps": 64, "batch_size": 32,
                                                "n_epochs": 1}}))
    out = tmp_path / "run"
    code = main(["train", "--algo", "ppo", "--timesteps", "128", "--seed", "3", "--n-envs",
                 "2", "--out", str(out), "--config", str(conf), "--eval-freq", "128",
                 "--no-progress"])
    assert code == 0
    assert "done after 128 steps" in capsys.readouterr().out
    run = json.loads((out / "run.json").read_text())
    assert run["config"]["seed"] == 3 and run["config"]["n_envs"] == 2
    assert run["training_seeds"] == [3, 4]
    assert main(["train", "--seed", "8999999", "--n-envs", "2", "--out", str(out)]) == 2


# ---------------------------------------------------------------------------- evaluation
def test_cli_evaluate_prints_the_table(capsys):
    code = main(["evaluate", "baseline", "--episodes", "2", "--seed", "10000000",
                 "--env-kwargs", json.dumps({"episode_seconds": 60.0})])
    assert code == 0
    out = capsys.readouterr().out
    for col in ("mean abs offset", "max offset", "outside", "T_top min", "T_top max",
                "excursion", "travel", "cost", "reward"):
        assert col in out
    assert re.search(r"^\| passive ", out, re.M) and re.search(r"^\| baseline ", out, re.M)


def test_evaluate_records_mcap(tmp_path):
    pytest.importorskip("mcap")
    from logging_tools import read_recording

    res = evaluate.compare({"passive": baselines.PassiveController(),
                            "baseline": baselines.ScheduledController()},
                           episodes=1, seed=10_000_000, env_kwargs={"episode_seconds": 20.0},
                           record=tmp_path, env_id=V0)  # (the controller's v0 layout)
    files = sorted(p.name for p in tmp_path.glob("*.mcap"))
    assert files == ["baseline-ep00000.mcap", "passive-ep00000.mcap"]
    rec = read_recording(tmp_path / "baseline-ep00000.mcap")
    assert len(rec.telemetry["surge"]) == res["baseline"][0].steps + 1  # reset + steps


# ---------------------------------------------------------------------------- the model
def test_committed_model_loads_and_acts():
    files = sorted(evaluate.DEFAULT_MODEL.parent.glob("*"))
    assert evaluate.DEFAULT_MODEL in files
    assert sum(f.stat().st_size for f in files) < 5e6
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # its digests are in the repository: no warning
        warnings.filterwarnings("ignore", LEGACY, DeprecationWarning)  # but a v0 model
        agent = evaluate.load_agent(evaluate.DEFAULT_MODEL)
    assert agent.vecnormalize is not None
    env = gym.make("tlp_env/StationKeeping-v0", episode_seconds=60.0)
    obs, _ = env.reset(options={"sea_state": STEADY})
    actions = []
    for _ in range(60):
        a, _ = agent.predict(obs)
        assert a.shape == (1,) and -1.0 <= a[0] <= 1.0
        actions.append(float(a[0]))
        obs, _, terminated, _, _ = env.step(a)
        assert not terminated
    assert np.mean(actions[30:]) > 0.3  # a 1.6 m/s current: it pulls in


def _doc_table(text: str, policy: str) -> list[float]:
    line = re.search(rf"^\| {policy} +\|(.+)\|$", text, re.M)
    assert line, policy
    return [float(x) for x in line[1].split("|")]


@pytest.mark.slow
def test_docs_table_is_reproduced_by_its_command(capsys):
    """docs/agents.md's evaluation table comes out of the command it shows."""
    doc = (ROOT / "docs" / "agents.md").read_text()
    cmd = re.search(r"<!-- evaluation-command -->\n```\ntlp (evaluate .+)\n```", doc)
    assert cmd
    table = doc[cmd.end():]
    assert main(cmd[1].split()) == 0
    out = capsys.readouterr().out
    for policy in ("passive", "baseline", "agent"):
        np.testing.assert_allclose(_doc_table(out, policy), _doc_table(table, policy),
                                   rtol=2e-3, atol=2e-3, err_msg=policy)


def test_tlp_run_with_the_baseline_controller(tmp_path, capsys):
    """`tlp run --agent baseline` records an episode of the actuated platform (v2 by
    default) driven by the current-scheduled controller: in a strong current it pulls the
    tendon in."""
    pytest.importorskip("mcap")
    from logging_tools import read_recording
    from tlp_env import cli

    code = cli.main(["run", "--agent", "baseline", "--current", "1.6", "--duration", "120",
                     "--no-rrd", "--out-dir", str(tmp_path), "--name", "base"])
    assert code == 0
    assert "tlp_env/StationKeeping-v2" in capsys.readouterr().out
    rec = read_recording(tmp_path / "base.mcap")
    assert rec.telemetry["stroke"][-1] > 1.0
