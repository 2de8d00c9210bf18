"""v2 the default of every agents command: its reference policies read v2's observation, a
model carries its env id, and the commands run on v2 without --env."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import tlp_env  # noqa: E402, F401 - registers the ids
from agents import evaluate  # noqa: E402
from agents.baselines import ScheduledController  # noqa: E402
from agents.controllers import V2_SCHEDULED_GAINS, BaselineV1, DampingController  # noqa: E402
from agents.env_ids import ACTIVE_IDS, DEFAULT_ENV_ID, check_env_id, passive_id  # noqa: E402
from agents.observations import batch, layout  # noqa: E402
from agents.policy_sets import policy_set  # noqa: E402
from tlp_env import SeaState  # noqa: E402
from tlp_env.cli import main  # noqa: E402

V2 = "tlp_env/StationKeeping-v2"
#: A test episode with a storm inside an eddy (docs/agents.md, v2 headroom table: passive
#: -1981.1, the best constant stroke in hindsight, +1 throughout, -1437.9).
STORM_EDDY_SEED = 10_000_019


def _one_line_error(capsys, argv, *words):
    capsys.readouterr()
    assert main([str(a) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tlp: error:") and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)
    return err


# ---------------------------------------------------------------------------- ids
def test_v2_is_the_default_and_its_passive_twin_is_passive_v2():
    assert DEFAULT_ENV_ID == V2 and ACTIVE_IDS[0] == V2
    assert passive_id(V2) == "tlp_env/Passive-v2"
    with pytest.raises(ValueError, match=r"locks the tensioner.*StationKeeping-v2"):
        check_env_id("tlp_env/Passive-v2")
    from agents.config import TrainConfig

    assert TrainConfig().env_id == V2


# ---------------------------------------------------------------------------- layout
def test_the_v2_layout_reads_the_env_in_si_units():
    """obs[index] x unit is the physical reading: compared with the env's own SI ``info``
    and its model's mid-draft current (ideal sensors, ``sensor_noise=0``, where the ADCP
    entry is the exact current). float32 observations: 6e-8 relative rounding, so 1e-6 is
    ample, and a wrong index or scale is off by far more (the wind entry sits next to the
    current)."""
    lay = layout("v2")
    env = gym.make(V2, sensor_noise=0.0, episode_seconds=20.0)
    sea = SeaState(hs=1.0, tp=7.0, current_tidal=0.8, seed=3)
    obs, info = env.reset(seed=1, options={"sea_state": sea})
    for _ in range(5):
        obs, _, _, _, info = env.step(np.array([1.0], np.float32))  # the stroke moves
    arr, single = batch(obs, lay)
    assert single and lay.size == 13 == obs.shape[0]
    assert lay.si(arr, "surge")[0] == pytest.approx(info["surge"], rel=1e-6)
    assert lay.si(arr, "stroke")[0] == pytest.approx(info["stroke"], rel=1e-6)
    assert abs(info["stroke"]) > 0.1
    assert lay.si(arr, "current")[0] == pytest.approx(env.unwrapped.model.current_hull,
                                                      rel=1e-6)
    # the noise the LQG's filter is built for: the instruments of docs/env.md's v2 table
    assert lay.sigma == {"surge": 0.10, "surge_velocity": 0.02, "stroke": 0.001,
                         "current": 0.01}
    # a v1 controller refuses v2's 13 entries instead of reading the wrong ones
    with pytest.raises(ValueError, match="v1 observations have 14 entries, got 13"):
        BaselineV1().predict(obs)


def test_the_v2_schedule_follows_the_adcp_current():
    """The v2 baseline's action for a synthetic observation is the closed-form ramp
    ``clip((|u| - u_0) / (u_1 - u_0), 0, 1)`` of the ADCP entry (u in m/s, scale 2 m/s)."""
    lay = layout("v2")
    # the derived gains (the default is the tuned record's: tests/test_tuning_v2.py)
    ctrl = BaselineV1(V2_SCHEDULED_GAINS, layout="v2")
    g = V2_SCHEDULED_GAINS
    for u, expected in ((0.1, 0.0), (0.4, (0.4 - g.current_start) /
                                      (g.current_full - g.current_start)), (-0.9, 1.0)):
        obs = np.zeros(lay.size, np.float32)
        obs[lay.index["current"]] = u / 2.0
        obs[11] = obs[12] = 0.9  # the anemometer (what a v0 index 11 would read)
        a, _ = ctrl.predict(obs)
        assert a[0] == pytest.approx(expected, abs=1e-6), u
    # the v0 controller is not fooled either: it is told its layout
    assert ScheduledController(layout="v2").layout.index["current"] == 10


# ---------------------------------------------------------------------------- behaviour
def test_v2_policies_beat_passive_in_a_storm_inside_an_eddy():
    """Every deployable v2 reference scores above passive on a storm-plus-eddy test episode
    and holds the hull closer. The measured gains with the tuned parameters are 27.4 %
    (baseline, lqg) and 27.1 % (damping) of passive's return (the derived ones: 27 %, 26 %);
    10 % leaves room for other machines' rounding and still fails a controller that does
    nothing (0 %) or pays out (negative)."""
    pytest.importorskip("control")
    policies = policy_set(V2, oracle=False)  # the deployable ones (static: its own test)
    assert list(policies) == ["passive", "baseline", "damping", "lqg"]
    res = evaluate.compare(policies, episodes=1, seed=STORM_EDDY_SEED)
    passive = res["passive"][0]
    assert passive.regime["storm"] and passive.regime["eddy"] == "inside"
    for name in ("baseline", "damping", "lqg"):
        m = res[name][0]
        assert m.steps == passive.steps == 3600 and not m.failure, name
        assert m.reward > passive.reward + 0.10 * abs(passive.reward), (name, m.reward)
        assert m.offset_abs_sum < passive.offset_abs_sum, name
    # damping moves the stroke with the surge mode, the schedule holds it: measured 15.9 m
    # against 3.5 m of travel (4.5x) with the tuned k_d = 0.38 (the derived k_d = 2: over
    # 5x); 3x fails a damping term of zero, whose saturated bias holds the stroke as the
    # schedule does (about 1x)
    assert res["damping"][0].travel > 3 * res["baseline"][0].travel


def test_damping_reads_v2_surge_in_metres():
    lay = layout("v2")
    ctrl = DampingController(layout="v2")
    obs = np.zeros(lay.size, np.float32)
    obs[lay.index["surge"]] = 2.25 / lay.unit["surge"]  # 2.25 m: 10 % of R, bias full
    a, state = ctrl.predict(obs)
    assert state[0, 0] == pytest.approx(2.25, rel=1e-6) and a[0] == pytest.approx(1.0)


# ---------------------------------------------------------------------------- commands
def test_tlp_evaluate_runs_on_v2_by_default(capsys):
    pytest.importorskip("control")
    code = main(["evaluate", "baseline", "--episodes", "1", "--seed", "10000000",
                 "--env-kwargs", json.dumps({"episode_seconds": 60.0}), "--no-progress"])
    assert code == 0
    out = capsys.readouterr().out
    assert f"of {V2}" in out
    rows = re.findall(r"^\| (\w+) +\|", out, re.M)
    assert rows[:5] == ["policy", "passive", "baseline", "damping", "lqg"], rows


def test_committed_v2_model_loads_and_acts():
    """The committed v2 model (digests in the repository: no warning) is the residual its
    record names, deciding once a minute, and acts in v2 within the action bounds."""
    import warnings

    pytest.importorskip("stable_baselines3")
    from agents.residual import ResidualPolicy

    path = evaluate.DEFAULT_MODELS[V2]
    assert path == evaluate.DEFAULT_MODEL_V2 and path.is_file()
    config = json.loads(path.with_suffix(".json").read_text())["config"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        agent = evaluate.load_agent(path)
    assert isinstance(agent, ResidualPolicy) and config["env_id"] == V2
    assert agent.hold == round(config["residual_hold"]) == 60
    assert evaluate.model_env_id(path) == V2
    env = gym.make(V2, episode_seconds=120.0)
    obs, _ = env.reset(seed=10_000_000)
    agent.reset(env.unwrapped)
    state, start = None, np.ones(1, dtype=bool)
    for _ in range(120):
        a, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(1, dtype=bool)
        assert a.shape == (1,) and -1.0 <= a[0] <= 1.0
        obs, _, terminated, _, _ = env.step(a)
        assert not terminated


def test_a_model_carries_its_env_id(capsys, tmp_path):
    """Without --env a model runs in the env it was trained on (its sidecar's
    ``config.env_id``); with another --env the command stops with one line naming both."""
    pytest.importorskip("stable_baselines3")
    v1_model = evaluate.DEFAULT_MODEL_V1
    assert evaluate.model_env_id(v1_model) == "tlp_env/StationKeeping-v1"
    assert evaluate.env_of_model(v1_model) == "tlp_env/StationKeeping-v1"
    assert evaluate.env_of_model(None) == V2
    both = ("trained on tlp_env/StationKeeping-v1", f"not --env {V2}")
    _one_line_error(capsys, ["evaluate", v1_model, "--env", V2], *both)
    _one_line_error(capsys, ["run", "--agent", v1_model, "--env", V2, "--duration", "5",
                             "--no-rrd", "--out", tmp_path], "--agent", *both)
    assert not list(tmp_path.iterdir())
    # the v0 model, without --env, runs in v0 (the name says so: no version suffix)
    pytest.importorskip("mcap")
    v0_model = evaluate.DEFAULT_MODEL
    assert main(["run", "--agent", str(v0_model), "--duration", "5", "--no-rrd",
                 "--out", str(tmp_path)]) == 0
    assert "tlp run: tlp_env/StationKeeping-v0," in capsys.readouterr().out
    assert (tmp_path / "stationkeeping-station_keeping_td3-hs9-u1-seed1-5s.mcap").is_file()


def test_tlp_run_runs_a_v2_controller_by_name(capsys, tmp_path):
    pytest.importorskip("mcap")
    pytest.importorskip("control")
    from logging_tools import read_recording

    assert main(["run", "--agent", "lqg", "--current", "1.2", "--duration", "30",
                 "--no-rrd", "--out", str(tmp_path), "--name", "lqg"]) == 0
    assert f"tlp run: {V2}," in capsys.readouterr().out
    rec = read_recording(tmp_path / "lqg.mcap")
    assert rec.metadata["env_id"] == V2
    assert rec.telemetry["stroke"][-1] > 0.5  # a strong current: it pulls in
    _one_line_error(capsys, ["run", "--agent", "nope", "--out", tmp_path], "--agent",
                    "baseline, damping, lqg", "nope")
    _one_line_error(capsys, ["run", "--agent", "damping", "--env", "tlp_env/StationKeeping-v0",
                             "--out", tmp_path], "--agent", "damping", "v0")
