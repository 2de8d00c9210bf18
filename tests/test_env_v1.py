"""The v1 benchmark: the site climate, the v1 reward and cost, the anemometer, sensor noise
and delay, the checkers, vector envs and re-simulation of v1 recordings.

References: the quasi-static offset under an eddy onset is compared with the static
equilibrium of the physics core under the final current (an independent solve: Newton on
the static residual, not the time integration); reward and cost terms with their closed
forms; regime frequencies with the binomial spread.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import tlp_env  # noqa: E402
from tlp_env import SeaState  # noqa: E402
from tlp_env.env import (  # noqa: E402
    ENV_ID_PASSIVE_V1,
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    OBSERVATION_INDEX_V1,
    OBSERVATION_V1,
    TLPEnv,
    v1_platform,
)
from tlp_env.env.reward import constraint_cost_v1, reward_terms_v1  # noqa: E402
from tlp_env.model.build import build_model  # noqa: E402
from tlp_env.sea.climate import EDDY_STATES, SiteClimate  # noqa: E402

W1 = (1.0, 1.0, 1.0, 1.0, 0.1, 50.0)
CALM_ONSET = SeaState(current_tidal=0.2, current_ramp_to=1.4, current_ramp_start=60.0,
                      current_ramp_duration=400.0)


def _short(env_id: str = ENV_ID_STATION_KEEPING_V1, seconds: float = 60.0, **kw):
    return gym.make(env_id, episode_seconds=seconds, **kw)


# ------------------------------------------------------------------ references first
def test_eddy_onset_moves_the_offset_to_the_static_equilibrium_of_the_final_current():
    """Calm sea, no wind, the current ramps 0.2 -> 1.4 m/s over 400 s (3.4 surge periods:
    quasi-static). The offset before the ramp and 3 surge periods after it equal the static
    equilibria of the initial and final currents, within 2 % (the residual free surge
    oscillation started by the ramp, about 1 % of the offset change, and the slow decay
    of the current-induced damping)."""
    env = _short(ENV_ID_PASSIVE_V1, 900.0)
    env.reset(seed=0, options={"sea_state": CALM_ONSET})
    surge = []
    for _ in range(900):
        _, _, term, _, info = env.step(np.zeros(1, np.float32))
        assert not term
        surge.append(info["surge"])
    surge = np.asarray(surge)
    cfg = env.unwrapped.config

    def static(u: float) -> float:
        return float(build_model(cfg, SeaState(current_tidal=u)).new_state("static")
                     .quantities()[tlp_env.physics.quantities.INDEX["surge"]])

    y0, y1 = static(0.2), static(1.4)
    assert y1 > 3.0 * y0 > 0.0
    assert surge[:55].mean() == pytest.approx(y0, rel=0.02)
    tail = surge[-351:]  # 3 surge periods after the ramp ended at 460 s
    assert tail.mean() == pytest.approx(y1, rel=0.02)


def test_v1_reward_and_cost_terms_have_their_closed_forms():
    r = 22.5
    t0 = 34.6e6
    # inside half the circle: no offset penalty
    assert reward_terms_v1(W1, 0.4 * r, r, t0, t0, 0.0, 0.2, False)[1] == 0.0
    # at 3/4 of the circle: ((0.75 - 0.5) / 0.5)^2 = 0.25
    assert reward_terms_v1(W1, -0.75 * r, r, t0, t0, 0.0, 0.2, False)[1] == pytest.approx(-0.25)
    # outside: (0.7 / 0.5)^2 + 1 (the step outside)
    assert reward_terms_v1(W1, 1.2 * r, r, t0, t0, 0.0, 0.2, False)[1] == pytest.approx(-2.96)
    # tension, effort, failure: v0's
    terms = reward_terms_v1(W1, 0.0, r, 1.1 * t0, t0, 0.1, 0.2, True)
    assert terms == pytest.approx((1.0, 0.0, -0.01, -0.025, -50.0))
    # cost: 1 per step outside, plus the tension band (in units of T0)
    assert constraint_cost_v1(1.01 * r, r, t0, t0, 0.1 * t0, 2 * t0, t0) == 1.0
    assert constraint_cost_v1(0.99 * r, r, t0, t0, 0.1 * t0, 2 * t0, t0) == 0.0
    assert constraint_cost_v1(0.0, r, 0.0, 2.5 * t0, 0.1 * t0, 2 * t0, t0) == \
        pytest.approx(0.1 + 0.5)
    assert constraint_cost_v1(math.nan, r, t0, t0, 0.1 * t0, 2 * t0, t0) == 1.0


def test_the_env_counts_steps_outside_the_watch_circle_in_cost_and_reward():
    """A 1.4 m/s current holds the hull about 9 m off; with a 5 m watch circle every step
    is outside (cost 1 each, reward_offset -((e - 0.5)/0.5)^2 - 1), with a 50 m one none."""
    sea = SeaState(current_tidal=1.4)
    for circle, outside in ((5.0, True), (50.0, False)):
        env = _short(ENV_ID_PASSIVE_V1, 20.0, watch_circle=circle)
        env.reset(seed=0, options={"sea_state": sea})
        for _ in range(20):
            _, reward, _, _, info = env.step(np.zeros(1, np.float32))
            e = abs(info["surge"]) / circle
            assert info["cost"] == (1.0 if outside else 0.0)
            expected = -max(0.0, e - 0.5) ** 2 / 0.25 - (1.0 if outside else 0.0)
            assert info["reward_offset"] == pytest.approx(expected, rel=1e-12)
            assert reward == pytest.approx(sum(info[k] for k in (
                "reward_alive", "reward_offset", "reward_tension", "reward_effort",
                "reward_failure")), rel=1e-12)
    # a tension band tighter than the waves' tension range costs, in units of T0
    env = _short(ENV_ID_STATION_KEEPING_V1, 30.0, tension_limits=(0.999, 1.001))
    env.reset(seed=0, options={"sea_state": SeaState(hs=4.0, seed=1)})
    costs = [env.step(np.ones(1, np.float32))[4]["cost"] for _ in range(30)]
    assert max(costs) > 0.01


def test_site_climate_regime_frequencies_follow_their_probabilities():
    """2000 draws: each regime's share within 4 binomial standard deviations."""
    climate = SiteClimate()
    rng = np.random.default_rng(12)
    draws = [climate.draw(rng) for _ in range(2000)]
    n = len(draws)
    storms = sum(r["storm"] for _, r in draws)
    p = climate.storm_probability
    assert abs(storms - n * p) < 4 * math.sqrt(n * p * (1 - p))
    for name, p in zip(EDDY_STATES, climate.eddy_probabilities, strict=True):
        k = sum(r["eddy"] == name for _, r in draws)
        assert abs(k - n * p) < 4 * math.sqrt(n * p * (1 - p)), name
    for sea, regime in draws[:300]:
        assert sea.wind_spectrum == "npd"
        if regime["storm"]:
            assert 3.5 <= sea.hs <= 6.0 and 15.0 <= sea.wind_speed <= 22.0
            steep = 2 * math.pi * sea.hs / (9.81 * sea.tp**2)
            assert 1 / 25 - 1e-12 <= steep <= 1 / 17 + 1e-12
        if regime["eddy"] == "onset":
            assert abs(sea.current_ramp_to) >= 0.8 > abs(sea.current_tidal)
        if regime["eddy"] == "decay":
            assert abs(sea.current_tidal) >= 0.8 > abs(sea.current_ramp_to)
        if regime["eddy"] == "none":
            assert abs(sea.current_tidal) <= 0.4 and sea.current_ramp_to is None


def test_reset_seed_names_the_site_climate_draw():
    env = _short()
    obs, info = env.reset(seed=31)
    sea, regime = SiteClimate().draw(np.random.default_rng(31))
    assert info["sea_state"] == sea.to_dict() and info["regime"] == regime
    assert obs.shape == (len(OBSERVATION_V1),)


def test_site_climate_validates_and_round_trips():
    c = SiteClimate()
    assert SiteClimate.from_dict(json.loads(json.dumps(c.to_dict()))) == c
    with pytest.raises(ValueError, match="storm_probability"):
        SiteClimate(storm_probability=1.5)
    with pytest.raises(ValueError, match="eddy_probabilities"):
        SiteClimate(eddy_probabilities=(0.5, 0.5, 0.5, 0.0))
    with pytest.raises(ValueError, match="eddy_speed"):
        SiteClimate(eddy_speed=(1.0, 9.0))
    with pytest.raises(ValueError, match="no field"):
        SiteClimate.from_dict({"kind": "site_climate", "bogus": 1})


# ------------------------------------------------------------------ behaviour
def test_anemometer_reads_the_wind_and_its_running_mean():
    sea = SeaState(wind_speed=18.0, wind_spectrum="npd", seed=4)
    env = _short(ENV_ID_PASSIVE_V1, 120.0)
    obs, _ = env.reset(seed=0, options={"sea_state": sea})
    i, m = OBSERVATION_INDEX_V1["wind_speed"], OBSERVATION_INDEX_V1["wind_mean"]
    readings = [obs[i] * 20.0]
    for _ in range(120):
        obs, *_ = env.step(np.zeros(1, np.float32))
        readings.append(obs[i] * 20.0)
        # the mean of the readings so far (float32 rounding of each reading)
        assert obs[m] * 20.0 == pytest.approx(np.mean(readings), rel=1e-5)
    assert np.std(readings) > 0.5  # gusts
    assert 10.0 < np.mean(readings) < 26.0


def test_sensor_delay_shifts_the_observation_by_whole_steps():
    sea = SeaState(hs=3.0, seed=2, current_tidal=0.5)
    plain = _short(seconds=30.0)
    late = _short(seconds=30.0, sensor_delay=3.0)
    a, _ = plain.reset(seed=1, options={"sea_state": sea})
    b, _ = late.reset(seed=1, options={"sea_state": sea})
    seq_a, seq_b = [a], [b]
    rng = np.random.default_rng(0)
    for _ in range(20):
        act = rng.uniform(-1, 1, 1).astype(np.float32)
        seq_a.append(plain.step(act)[0])
        seq_b.append(late.step(act)[0])
    seq_a, seq_b = np.array(seq_a), np.array(seq_b)
    np.testing.assert_array_equal(seq_b[3:], seq_a[:-3])
    np.testing.assert_array_equal(seq_b[:3], np.repeat(seq_a[:1], 3, axis=0))
    with pytest.raises(ValueError, match="sensor_delay"):
        gym.make(ENV_ID_STATION_KEEPING_V1, sensor_delay=1.5)


def test_sensor_noise_has_the_stated_spread_and_is_seeded():
    sea = SeaState(current_tidal=0.5)
    noisy = _short(seconds=400.0, sensor_noise=1.0)
    clean = _short(seconds=400.0)
    noisy.reset(seed=5, options={"sea_state": sea})
    clean.reset(seed=5, options={"sea_state": sea})
    diffs = []
    for _ in range(400):
        act = np.zeros(1, np.float32)
        diffs.append(noisy.step(act)[0] - clean.step(act)[0])
    std = np.std(np.array(diffs, dtype=np.float64), axis=0)
    stated = np.array([e.noise for e in OBSERVATION_V1])
    # 400 samples: the standard deviation's estimate is within 4 / sqrt(2 * 400) = 14 %
    # (float32 rounding adds < 1e-7 absolute)
    assert std == pytest.approx(stated, rel=0.14, abs=1e-6)
    again = _short(seconds=400.0, sensor_noise=1.0)
    o1, _ = noisy.reset(seed=9, options={"sea_state": sea})
    o2, _ = again.reset(seed=9, options={"sea_state": sea})
    np.testing.assert_array_equal(o1, o2)


def test_v0_is_unchanged_by_the_v1_options():
    env = gym.make(ENV_ID_STATION_KEEPING)
    assert "task" not in env.unwrapped.env_kwargs()
    assert env.observation_space.shape == (12,)
    v1 = gym.make(ENV_ID_STATION_KEEPING_V1)
    assert v1.spec.max_episode_steps == 3600 or v1.unwrapped.max_episode_steps == 3600
    assert v1.unwrapped.config == v1_platform().replace(**{"numerics.ramp_duration": 30.0})
    assert v1.unwrapped.config.hydro.wave_drift
    assert v1.unwrapped.env_kwargs()["task"] == "v1"


# ------------------------------------------------------------------ interfaces
@pytest.mark.parametrize("env_id", [ENV_ID_STATION_KEEPING_V1, ENV_ID_PASSIVE_V1])
def test_v1_passes_gymnasium_and_sb3_checkers(env_id):
    from gymnasium.utils.env_checker import check_env

    env = _short(env_id, 30.0, disable_env_checker=True)
    check_env(env.unwrapped, skip_render_check=True)
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3.check_env(_short(env_id, 30.0, disable_env_checker=True), warn=True)


def test_v1_vector_env_steps():
    venv = gym.vector.SyncVectorEnv([lambda: _short(seconds=5.0) for _ in range(2)])
    obs, _ = venv.reset(seed=[1, 2])
    assert obs.shape == (2, len(OBSERVATION_V1))
    for _ in range(6):
        obs, reward, _term, _trunc, _info = venv.step(np.zeros((2, 1), np.float32))
        assert np.all(np.isfinite(obs)) and reward.shape == (2,)
    venv.close()


def test_v1_env_kwargs_rebuild_the_env():
    env = _short(seconds=30.0, sensor_noise=0.5, sensor_delay=2.0).unwrapped
    env.reset(seed=3)
    meta = json.loads(json.dumps(env.episode_metadata()))
    again = TLPEnv.from_episode_metadata(meta)
    assert again.settings == env.settings


@pytest.mark.parametrize("noise", [0.0, 1.0])
def test_v1_recording_resimulates_identically(tmp_path, noise):
    pytest.importorskip("mcap")
    from logging_tools import McapRecorder
    from logging_tools.resimulation import resimulate

    env = McapRecorder(gym.make(ENV_ID_STATION_KEEPING_V1, episode_seconds=120.0,
                                sensor_noise=noise), tmp_path, name="v1")
    env.reset(seed=17)
    rng = np.random.default_rng(0)
    while True:
        *_, term, trunc, _ = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        if term or trunc:
            break
    env.close()
    (path,) = sorted(tmp_path.glob("*.mcap"))
    report = resimulate(path)
    assert report.identical, report.summary()
    assert report.steps == 120


def test_noise_does_not_change_which_sea_state_a_seed_names():
    plain = _short(seconds=10.0)
    noisy = _short(seconds=10.0, sensor_noise=1.0)
    assert plain.reset(seed=44)[1]["sea_state"] == noisy.reset(seed=44)[1]["sea_state"]


def test_tlp_run_names_v1_recordings_with_the_version():
    from tlp_env.cli.run import default_name

    sea = SeaState(hs=9.0, current_tidal=1.0, seed=1)
    assert default_name("tlp_env/Passive-v0", "zero", sea, 600.0) == \
        "passive-zero-hs9-u1-seed1-600s"
    assert default_name("tlp_env/Passive-v1", "zero", sea, 600.0) == \
        "passive_v1-zero-hs9-u1-seed1-600s"
