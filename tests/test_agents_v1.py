"""The v1 benchmark in the agents: sea states of a SiteClimate, `tlp evaluate --env`,
`tlp train --env ... --residual`, the residual arithmetic, refusals (agents/)."""

from __future__ import annotations

import inspect
import json
import re

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("stable_baselines3")
pytest.importorskip("matplotlib")

import tlp_env  # noqa: E402, F401 - registers the ids
from agents import evaluate, residual, sea_states  # noqa: E402
from agents.baselines import PassiveController, ScheduledController  # noqa: E402
from agents.config import CONTRIB_ALGORITHMS, algo_kwarg_keys  # noqa: E402
from logging_tools.resimulation import REPRODUCE_RTOL  # noqa: E402
from tlp_env.cli import main  # noqa: E402
from tlp_env.sea.climate import SiteClimate  # noqa: E402

V1 = "tlp_env/StationKeeping-v1"
SHORT = {"episode_seconds": 60.0}


def _one_line_error(capsys, argv, *words):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("tlp: error: "), err
    for w in words:
        assert w in err[0], (w, err[0])


# ---------------------------------------------------------------------------- sea states
def test_draw_sea_states_of_a_site_climate_are_the_env_resets():
    env = gym.make(V1, **SHORT)
    climate = env.unwrapped.sea_distribution
    assert isinstance(climate, SiteClimate)
    for dist in (climate, climate.to_dict()):
        drawn = sea_states.draw_episodes(3, 10_000_000, dist)
        for k, (sea, regime) in enumerate(drawn):
            _, info = env.reset(seed=10_000_000 + k)
            assert info["sea_state"] == sea.to_dict()
            assert info["regime"] == regime
        assert [s for s, _ in drawn] == sea_states.draw_sea_states(3, 10_000_000, dist)
    env.close()


# ---------------------------------------------------------------------------- residual
class _Const:
    def __init__(self, a):
        self.a, self.calls, self.resets = a, 0, 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.calls += 1
        return np.array([self.a], dtype=np.float32), (0 if state is None else state + 1)

    def reset(self, env):
        self.resets += 1


def test_residual_arithmetic_and_controller_state():
    np.testing.assert_allclose(residual.combine([0.6], [0.5], 0.5), [0.85])
    np.testing.assert_allclose(residual.combine([0.9], [1.0], 0.5), [1.0])  # clipped
    np.testing.assert_allclose(residual.combine([-0.9], [-1.0], 0.5), [-1.0])

    class Probe(gym.Wrapper):
        def step(self, action):
            self.sent = np.asarray(action).copy()
            return self.env.step(action)

    ctrl = _Const(0.2)
    env = residual.ResidualWrapper(Probe(gym.make("tlp_env/StationKeeping-v0", **SHORT)),
                                   ctrl, scale=0.5)
    env.reset(seed=1)
    assert ctrl.resets == 1
    for _ in range(3):
        env.step(np.array([0.4], dtype=np.float32))
        np.testing.assert_allclose(env.env.sent, [0.4])  # 0.2 + 0.5 * 0.4
    assert env._state == 2  # the controller's state is kept across steps
    env.reset(seed=2)
    assert env._state is None and ctrl.resets == 2
    # the evaluation policy is the same combination, with a real (stateful) controller
    sched = ScheduledController()
    pol = residual.ResidualPolicy(_Const(-0.6), ScheduledController(), 0.5)
    obs, _ = env.reset(seed=3)
    a, _ = pol.predict(obs, episode_start=np.ones(1, dtype=bool))
    a_ctrl, _ = sched.predict(obs)
    np.testing.assert_allclose(a, np.clip(a_ctrl - 0.3, -1, 1), rtol=1e-6)
    env.close()


def test_residual_filter_is_the_first_order_low_pass():
    # closed form: the step response of r' = (a - r) / tau sampled exactly at dt,
    # r_k = 1 - exp(-(k + 1) dt / tau); 1e-12: a few roundings of the recursion
    f = residual.ResidualFilter(tau=20.0, dt=2.0)
    got = [float(f(np.array([1.0]))[0]) for _ in range(50)]
    np.testing.assert_allclose(got, 1.0 - np.exp(-2.0 * np.arange(1, 51) / 20.0), rtol=1e-12)
    f.reset()
    np.testing.assert_allclose(f(np.array([0.5])), [0.5 * -np.expm1(-0.1)], rtol=1e-15)
    # a batch of two envs: only the one that starts an episode restarts
    f.reset()
    f(np.array([[1.0], [1.0]]))
    f.restart(np.array([True, False]))
    np.testing.assert_allclose(f(np.array([[1.0], [1.0]])),
                               [[f.gain], [1.0 - (1.0 - f.gain) ** 2]], rtol=1e-15)
    same = residual.ResidualFilter(0.0, 1.0)  # tau 0: the residual passes unchanged
    assert same(np.array([0.3]))[0] == 0.3
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="time constant"):
            residual.ResidualFilter(bad)
    # the training wrapper and the evaluation policy filter alike, restarting at each reset
    class Probe(gym.Wrapper):
        def step(self, action):
            self.sent = np.asarray(action).copy()
            return self.env.step(action)

    env = residual.ResidualWrapper(Probe(gym.make("tlp_env/StationKeeping-v0", **SHORT)),
                                   _Const(0.0), scale=0.5, filter_tau=20.0)
    pol = residual.ResidualPolicy(_Const(1.0), _Const(0.0), 0.5, filter_tau=20.0,
                                  control_dt=env.unwrapped.control_dt)
    g = -np.expm1(-env.unwrapped.control_dt / 20.0)
    for episode in range(2):
        obs, _ = env.reset(seed=episode)
        pol.reset(env.unwrapped)
        for k in range(3):
            a, _ = pol.predict(obs, episode_start=np.array([k == 0]))
            env.step(np.array([1.0], dtype=np.float32))
            expect = 0.5 * (1.0 - (1.0 - g) ** (k + 1))
            np.testing.assert_allclose(env.env.sent, [expect], rtol=1e-6)
            np.testing.assert_allclose(a, [expect], rtol=1e-6)
    env.close()


@pytest.mark.parametrize("algo", CONTRIB_ALGORITHMS)
def test_contrib_algo_kwargs_are_keywords_of_their_constructor(algo):
    from agents.algorithms import algorithm_class

    params = inspect.signature(algorithm_class(algo)).parameters
    assert algo_kwarg_keys(algo) <= set(params)


# ---------------------------------------------------------------------------- evaluate
def test_cli_evaluate_v1_writes_the_json_layout_and_plots(tmp_path, capsys):
    out = tmp_path / "r.json"
    code = main(["evaluate", "none", "--env", V1, "--episodes", "1",
                 "--env-kwargs", json.dumps(SHORT), "--json", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    data = json.loads(out.read_text())
    assert list(data) == ["policies", "scorecard", "metadata"]
    assert data["metadata"]["env_id"] == V1 and data["metadata"]["env_kwargs"] == SHORT
    data = data["policies"]
    assert list(data)[:2] == ["passive", "baseline"]
    for name, entry in data.items():
        s = entry["summary"]
        for key in ("reward", "mean_abs_offset", "cost", "excursion_rms_pct", "surge_std",
                    "outside_s"):
            assert isinstance(s[key], float), (name, key)
        ep = entry["episodes"][0]
        assert set(ep["regime"]) == {"storm", "eddy"} and ep["steps"] == 60
    if "oracle" in data:
        assert re.search(r"^\| oracle \(not deployable\)", text, re.M)
    assert re.search(r"hard ones|none of them is hard", text)
    for png in ("offset_distribution.png", "tension_distribution.png"):
        assert (tmp_path / png).stat().st_size > 1000
        assert str(tmp_path / png) in text


def test_cli_refuses_passive_ids_and_unwritable_outputs(tmp_path, capsys):
    _one_line_error(capsys, ["evaluate", "none", "--env", "tlp_env/Passive-v1"],
                    "--env", "tlp_env/StationKeeping-v1")
    _one_line_error(capsys, ["train", "--env", "tlp_env/Passive-v0", "--out",
                             tmp_path / "run"], "--env", "tlp_env/StationKeeping-v0")
    assert not (tmp_path / "run").exists()
    afile = tmp_path / "afile"
    afile.write_text("x")
    _one_line_error(capsys, ["evaluate", "none", "--env", V1, "--plots", afile / "p"],
                    "--plots", "is a file")
    _one_line_error(capsys, ["evaluate", "none", "--env", V1, "--json", afile / "r.json"],
                    "--json")
    _one_line_error(capsys, ["train", "--residual", "nope", "--out", tmp_path / "run"],
                    "--residual", "baseline")
    _one_line_error(capsys, ["train", "--residual", "lqg", "--residual-filter", "-1", "--out",
                             tmp_path / "run"], "--residual-filter", "[0, 600]")
    _one_line_error(capsys, ["evaluate", "none", "--env", V1, "--policies", "lqg,nope"],
                    "--policies", "unknown nope", "lqg, oracle")
    _one_line_error(capsys, ["evaluate", "none", "--env", V1, "--residual-filter", "30"],
                    "--residual-filter", "residual MODEL")
    _one_line_error(capsys, ["evaluate", "default", "--env", V1, "--residual-filter", "-1"],
                    "--residual-filter", "[0, 600]")
    # --policies runs only those named, in the table's order
    assert main(["evaluate", "none", "--env", V1, "--episodes", "1", "--env-kwargs",
                 json.dumps(SHORT), "--policies", "lqg,passive"]) == 0
    rows = re.findall(r"^\| (\w+) +\|", capsys.readouterr().out, re.M)
    assert rows[:3] == ["policy", "passive", "lqg"] and "baseline" not in rows
    if not evaluate.DEFAULT_MODEL_V1.is_file():
        _one_line_error(capsys, ["evaluate", "default", "--env", V1], "default",
                        "no committed model")


# ---------------------------------------------------------------------------- train
def test_cli_train_v1_residual_writes_the_curve_and_a_model_that_acts(tmp_path, capsys):
    conf = tmp_path / "short.json"
    conf.write_text(json.dumps({"env_kwargs": SHORT}))
    run = tmp_path / "run"
    code = main(["train", "--env", V1, "--algo", "sac", "--timesteps", "120", "--residual",
                 "baseline", "--residual-filter", "10", "--eval-freq", "60", "--eval-episodes", "1",
                 "--checkpoint-freq", "0", "--no-progress", "--config", str(conf),
                 "--algo-kwarg", "learning_starts=30", "--algo-kwarg", "batch_size=16",
                 "--out", str(run)])
    assert code == 0
    assert (run / "learning_curve.png").stat().st_size > 1000
    record = json.loads((run / "run.json").read_text())
    assert record["config"]["residual"] == "baseline"
    assert record["config"]["residual_scale"] == 0.5
    assert record["config"]["residual_filter"] == 10.0
    assert {"passive", "baseline"} <= set(record["validation_references"])
    agent = evaluate.load_agent(run)
    assert isinstance(agent, residual.ResidualPolicy) and agent.filter.tau == 10.0
    res = evaluate.compare({"passive": PassiveController(), "agent": agent}, episodes=1,
                           seed=10_000_000, env_id=V1, env_kwargs=SHORT)
    assert res["agent"][0].steps == 60 and res["agent"][0].regime is not None
    capsys.readouterr()
    # a model carries its env id: without --env it runs on v1, with another it is refused
    assert main(["evaluate", str(run), "--episodes", "1", "--policies", "agent",
                 "--no-progress"]) == 0
    assert "of tlp_env/StationKeeping-v1" in capsys.readouterr().out
    assert main(["evaluate", str(run), "--episodes", "1", "--env",
                 "tlp_env/StationKeeping-v2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "tlp: error:" in err, err
    assert "trained on tlp_env/StationKeeping-v1, not --env tlp_env/StationKeeping-v2" in err


def test_recurrent_ppo_acts_with_its_lstm_state(tmp_path):
    pytest.importorskip("sb3_contrib")
    from agents.config import TrainConfig
    from agents.training import train

    cfg = TrainConfig(algo="recurrent_ppo", timesteps=64, env_id=V1, env_kwargs=SHORT,
                      eval_freq=0, checkpoint_freq=0, progress_bar=False, net_arch=[8],
                      algo_kwargs={"n_steps": 32, "batch_size": 16, "n_epochs": 1},
                      policy_kwargs={"lstm_hidden_size": 8})
    train(cfg, tmp_path / "run", command="test")
    agent = evaluate.load_agent(tmp_path / "run")
    res = evaluate.compare({"agent": agent}, episodes=1, seed=10_000_000, env_id=V1,
                           env_kwargs={"episode_seconds": 20.0})
    assert res["agent"][0].steps == 20
    env = gym.make(V1, episode_seconds=20.0)
    obs, _ = env.reset(seed=1)
    _, state = agent.predict(obs, episode_start=np.ones(1, dtype=bool))
    assert state is not None  # the LSTM's (hidden, cell) states
    env.close()


# ------------------------------------------------------------------ the committed v1 results
ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results" / "v1_evaluation.json"


def _metrics(entry):
    return [evaluate.EpisodeMetrics(**e) for e in entry["episodes"]]


def test_committed_v1_model_loads_and_acts():
    """The committed v1 model (its digests in the repository: no warning) acts in v1."""
    import warnings

    assert evaluate.DEFAULT_MODEL_V1.is_file()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # a legacy id made on purpose: gymnasium's "out of date" warning is expected
        warnings.filterwarnings("ignore", r".*StationKeeping-v1 is out of date",
                                DeprecationWarning)
        agent = evaluate.load_agent(evaluate.DEFAULT_MODEL_V1)
    # a residual on the LQG through the low-pass it was trained with (its sidecar's config)
    config = json.loads(evaluate.DEFAULT_MODEL_V1.with_suffix(".json").read_text())["config"]
    assert isinstance(agent, residual.ResidualPolicy) and config["residual"] == "lqg"
    assert agent.filter.tau == config["residual_filter"] > 0.0
    env = gym.make(V1, episode_seconds=30.0)
    obs, _ = env.reset(seed=3)
    state, start = None, np.ones(1, dtype=bool)
    if hasattr(agent, "reset"):
        agent.reset(env.unwrapped)
    for _ in range(30):
        a, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(1, dtype=bool)
        assert a.shape == (1,) and -1.0 <= a[0] <= 1.0
        obs, _, terminated, _, _ = env.step(a)
        assert not terminated


def test_v1_docs_tables_are_those_of_the_committed_results():
    """docs/agents.md's v1 tables are format_table() of docs/results/v1_evaluation.json."""
    doc = (ROOT / "docs" / "agents.md").read_text()
    data = json.loads(RESULTS.read_text())
    results = {name: _metrics(entry) for name, entry in data.items()}
    seed = results["passive"][0].seed
    table = evaluate.format_table(results, seed=seed, not_deployable=("oracle",))
    assert table in doc, "docs/agents.md: paste the v1 tables of the committed results"


@pytest.mark.slow
def test_v1_evaluation_is_reproduced_by_its_command(tmp_path, capsys):
    """The command in docs/agents.md reproduces the committed results: its first two sea
    states are run again (every policy, the oracle and the agent) and each episode's
    metrics equal the committed ones within the rounding of other library versions and CPUs
    (the same build gives them bit for bit): ``REPRODUCE_RTOL`` for passive and the
    classical controllers; 1e-6 for the agent, whose float32 network rounds a 1e-12 change
    of its observation to a float32 step (seen: 1.05e-8 relative in the agent's travel
    between numpy 2.4 / scipy 1.17 and the versions the results were made with)."""
    doc = (ROOT / "docs" / "agents.md").read_text()
    cmd = re.search(r"<!-- v1-evaluation-command -->\n```\ntlp (evaluate .+)\n```", doc)
    assert cmd
    argv = cmd[1].split()
    argv[argv.index("--episodes") + 1] = "2"
    argv[argv.index("--json") + 1] = str(tmp_path / "v1.json")
    argv += ["--plots", str(tmp_path)]
    assert main(argv) == 0
    capsys.readouterr()
    new = json.loads((tmp_path / "v1.json").read_text())["policies"]
    old = json.loads(RESULTS.read_text())
    assert list(new) == list(old)
    for name in old:
        for a, b in zip(new[name]["episodes"], old[name]["episodes"][:2], strict=False):
            for key, value in b.items():
                if isinstance(value, float):
                    rtol = 1e-6 if name == "agent" else REPRODUCE_RTOL
                    assert a[key] == pytest.approx(value, rel=rtol, abs=1e-9), (name, key)
                else:
                    assert a[key] == value, (name, key)
