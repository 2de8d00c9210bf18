"""tlp_env/StationKeeping-v2 and tlp_env/Passive-v2: the checkers, the bound on failures
(the slack exploit of v1), reward and cost apart, fatigue against an independent rainflow +
Miner sum, the drawn hull coefficients, sensing, registration and climate weights."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import tlp_env  # noqa: F401  (registers the ids)
from tests.reference.miner import cycles_to_failure, miner_damage
from tlp_env import SeaState
from tlp_env.env import (
    ENV_ID_PASSIVE,
    ENV_ID_PASSIVE_V1,
    ENV_ID_PASSIVE_V2,
    ENV_ID_STATION_KEEPING,
    ENV_ID_STATION_KEEPING_V1,
    ENV_ID_STATION_KEEPING_V2,
    TLPEnvV2,
)
from tlp_env.env.fatigue import RainflowDamage, TendonFatigue
from tlp_env.env.sensors import INDEX_V2, SENSORS_V2
from tlp_env.env.v2 import FATIGUE_CAP, MAX_STROKE, regime_weight, worst_step_reward
from tlp_env.sea.climate import EDDY_STATES, SiteClimate

#: A winter storm inside a Loop Current eddy, with NPD gusts (the hard regime of v1's audit).
STORM_EDDY = SeaState(hs=5.5, tp=9.0, spectrum="jonswap", gamma=2.0, current_tidal=1.5,
                      current_wind=0.4, wind_speed=20.0, wind_spectrum="npd", seed=11)


def _env(seconds: float, **kwargs) -> gym.Env:
    return gym.make(ENV_ID_STATION_KEEPING_V2, episode_seconds=seconds,
                    disable_env_checker=True, **kwargs)


def _run(env, actions, sea=STORM_EDDY, seed=0):
    """Step ``env`` through ``actions`` (a callable of the step index or a constant) from a
    reset on ``sea``; the reset info, the step infos and the return."""
    _, info0 = env.reset(seed=seed, options={"sea_state": sea})
    infos, ret = [], 0.0
    k = 0
    while True:
        a = actions(k) if callable(actions) else actions
        _, r, term, trunc, info = env.step(np.array([a], dtype=np.float32))
        infos.append(info)
        ret += r
        k += 1
        if term or trunc:
            return info0, infos, ret


# ------------------------------------------------------------------ interfaces
@pytest.mark.parametrize("env_id", [ENV_ID_STATION_KEEPING_V2, ENV_ID_PASSIVE_V2])
def test_v2_passes_gymnasium_and_sb3_checkers_with_defaults(env_id):
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make(env_id, disable_env_checker=True).unwrapped, skip_render_check=True)
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3.check_env(gym.make(env_id, disable_env_checker=True), warn=True)


def test_every_id_registers_its_horizon_and_the_kwargs_still_set_it():
    for env_id, steps in ((ENV_ID_STATION_KEEPING, 600), (ENV_ID_PASSIVE, 600),
                          (ENV_ID_STATION_KEEPING_V1, 3600), (ENV_ID_PASSIVE_V1, 3600),
                          (ENV_ID_STATION_KEEPING_V2, 3600), (ENV_ID_PASSIVE_V2, 3600)):
        assert gym.spec(env_id).max_episode_steps == steps
    env = _env(12.0)
    _, infos, _ = _run(env, 0.0)
    assert len(infos) == 12  # the kwargs' horizon truncates first
    assert env.unwrapped.episode_metadata()["max_episode_steps"] == 12


def test_v2_validates_its_arguments():
    with pytest.raises(ValueError, match="tensioner"):
        TLPEnvV2(tensioner={"stroke_min": -MAX_STROKE - 1, "stroke_max": 3.0,
                            "rate_max": 0.2, "time_constant": 2.0})
    with pytest.raises(ValueError, match="model_coefficients"):
        TLPEnvV2(model_coefficients={"cd": 1.0})
    with pytest.raises(ValueError, match=r"model_uncertainty\.cd_hull"):
        TLPEnvV2(model_uncertainty={"cd_hull": (2.0, 0.5)})
    with pytest.raises(ValueError, match="cost_weight"):
        TLPEnvV2(cost_weight=-1.0)
    with pytest.raises(ValueError, match="reward_weights"):
        TLPEnvV2(reward_weights={"alive": 1.0})


# ------------------------------------------------------------------ no failure pays
def test_deliberate_slack_with_the_widest_stroke_scores_below_station_keeping():
    wide = {"stroke_min": -MAX_STROKE, "stroke_max": MAX_STROKE, "rate_max": 0.2,
            "time_constant": 2.0}
    env = _env(300.0, tensioner=wide, model_coefficients={"cd_hull": 1.0, "cm_hull": 2.0})
    _, slack, r_slack = _run(env, -1.0)
    _, hold, r_hold = _run(env, 0.0)
    assert slack[-1]["failure"] == "slack" and len(slack) < 300  # the exploit terminates
    assert hold[-1]["failure"] == "" and len(hold) == 300
    assert r_slack < r_hold
    # the general property: the failing step alone scores the worst of every remaining step
    worst = worst_step_reward(env.unwrapped.reward_weights)
    assert slack[-1]["reward_failure"] == pytest.approx(-worst * (300 - len(slack) + 1))
    assert r_slack <= -worst * (300 - len(slack) + 1)
    # and costs both constraints for the rest of the episode [s]
    assert slack[-1]["cost"] == pytest.approx(2.0 * (300 - len(slack) + 1))


# ------------------------------------------------------------------ reward and cost apart
def test_outside_the_watch_circle_lowers_only_the_cost_side():
    sea = SeaState(hs=2.0, tp=7.0, current_tidal=1.0, seed=4)
    fixed = {"cd_hull": 1.0, "cm_hull": 2.0}
    action = lambda k: 0.5 * math.sin(2 * math.pi * k / 117.0)  # noqa: E731
    runs = {}
    for radius in (4.0, 400.0):
        env = _env(120.0, watch_circle=radius, model_coefficients=fixed)
        runs[radius] = _run(env, action, sea=sea)[1]
    tight, wide = runs[4.0], runs[400.0]
    surge = np.array([i["surge"] for i in tight])
    assert np.all(np.abs(surge) > 4.0) and np.all(np.abs(surge) < 3 * 4.0)  # outside, uncapped
    assert sum(i["cost_watch_circle"] for i in tight) == pytest.approx(120.0)
    assert sum(i["cost"] for i in wide) == 0.0
    for a, b in zip(tight, wide, strict=True):
        assert a["surge"] == b["surge"]  # the same physics
        # the only reward term that sees the radius is the continuous offset (y / R)^2:
        # no indicator of the circle (ratio exact to rounding)
        assert a["reward_offset"] == pytest.approx(b["reward_offset"] * (400.0 / 4.0) ** 2,
                                                   rel=1e-12)
        for key in ("reward_fatigue", "reward_energy", "reward_failure"):
            assert a[key] == b[key]


def test_cost_weight_is_the_stated_scalarisation():
    sea = SeaState(hs=2.0, tp=7.0, current_tidal=1.0, seed=4)
    fixed = {"cd_hull": 1.0, "cm_hull": 2.0}
    plain = _run(_env(20.0, watch_circle=4.0, model_coefficients=fixed), 0.2, sea=sea)
    lagr = _run(_env(20.0, watch_circle=4.0, model_coefficients=fixed, cost_weight=1.0), 0.2,
                sea=sea)
    cost = sum(i["cost"] for i in plain[1])
    assert cost > 0
    assert lagr[2] == pytest.approx(plain[2] - 1.0 * cost, rel=1e-12)


# ------------------------------------------------------------------ fatigue
def test_rainflow_of_a_sine_is_its_cycles_on_the_sn_curve():
    # closed form: n full cycles of range 2 A, counted window by window, plus the residue
    fat = TendonFatigue(area=0.5, thickness=0.02, scf=1.0)  # 2 MPa per MN, no thickness
    counter = RainflowDamage(fat, window=7)
    t = np.arange(0, 40 * 12 + 1)  # 40 periods of 12 samples
    tension = 30e6 + 10e6 * np.sin(2 * np.pi * t / 12.0 + 0.3)
    counter.reset(tension[0])
    for v in tension[1:]:
        counter.add(v)
    counter.close()
    s = 20e6 / 0.5 / 1e6  # the stress range of every cycle [MPa] (40 MPa)
    # 39 closed cycles and the residue's half cycles (about one more); the sampled peaks
    # are within cos(pi/12) of the amplitude: bracket the count
    n = counter.total * cycles_to_failure(s)
    assert 39 * math.cos(math.pi / 12) ** 5 < n <= 41


def test_episode_fatigue_damage_equals_an_independent_rainflow_miner_sum():
    env = _env(600.0, scf=1.2, model_coefficients={"cd_hull": 1.2, "cm_hull": 1.5})
    rng = np.random.default_rng(5)
    commands = rng.uniform(-1, 1, 600)  # a busy tensioner: cycles at many ranges
    info0, infos, _ = _run(env, lambda k: commands[k // 20])
    assert infos[-1]["failure"] == "" and len(infos) == 600
    tension = [info0["tension_top"]] + [i["tension_top"] for i in infos]
    tendon = env.unwrapped.config.tendon
    area = math.pi * (tendon.outer_diameter ** 2 - tendon.inner_diameter ** 2) / 4.0
    thickness = (tendon.outer_diameter - tendon.inner_diameter) / 2.0
    reference = miner_damage(tension, area, thickness, scf=1.2)
    total = infos[-1]["fatigue_damage_episode"]
    assert reference > 0
    # 1 %: the tolerance; the two counts (ASTM three-point, four-point with the
    # residue as half cycles) differ only in how the open cycles are closed
    assert total == pytest.approx(reference, rel=0.01)
    # the reward carries the same damage, step by step, in design-rate steps (capped)
    design = env.unwrapped.design_damage_step
    assert sum(i["fatigue_damage"] for i in infos) == pytest.approx(total, rel=1e-9)
    for i in infos:
        assert -i["reward_fatigue"] == pytest.approx(
            min(i["fatigue_damage"] / design, FATIGUE_CAP), rel=1e-12)
    assert sum(-i["reward_fatigue"] for i in infos) * design == pytest.approx(total, rel=1e-9)


def test_tensioner_energy_is_positive_work_and_locked_costs_nothing():
    env = _env(60.0, model_coefficients={"cd_hull": 1.0, "cm_hull": 2.0})
    _, infos, _ = _run(env, 1.0)
    pulled = sum(i["tensioner_energy"] for i in infos)
    stroke = infos[-1]["stroke"]
    mean_t = np.mean([i["tension_top"] for i in infos])
    # pulling in `stroke` metres against about the mean tension (10 %: tension rises along)
    assert pulled == pytest.approx(mean_t * stroke, rel=0.1)
    passive = gym.make(ENV_ID_PASSIVE_V2, episode_seconds=30.0, disable_env_checker=True)
    _, infos, _ = _run(passive, 1.0)
    assert all(i["reward_energy"] == 0.0 and i["tensioner_energy"] == 0.0 for i in infos)


# ------------------------------------------------------------------ model uncertainty
def test_drawn_coefficients_change_the_response_and_fixed_ones_do_not():
    env = _env(60.0)
    a0, a, _ = _run(env, 0.0, seed=1)
    b0, b, _ = _run(env, 0.0, seed=2)  # the same sea state, other coefficients
    for info0, infos in ((a0, a), (b0, b)):
        c = info0["model_coefficients"]
        assert 0.6 <= c["cd_hull"] <= 2.0 and 0.6 <= c["cm_hull"] <= 2.0
        assert infos[-1]["cd_hull"] == c["cd_hull"] and infos[-1]["cm_hull"] == c["cm_hull"]
    assert a0["model_coefficients"]["cd_hull"] != b0["model_coefficients"]["cd_hull"]
    assert [i["surge"] for i in a] != [i["surge"] for i in b]
    fixed = _env(60.0, model_coefficients={"cd_hull": 1.3, "cm_hull": 0.8})
    c0, c, _ = _run(fixed, 0.0, seed=1)
    d0, d, _ = _run(fixed, 0.0, seed=2)
    assert c0["model_coefficients"] == d0["model_coefficients"]
    assert c0["model_coefficients"]["cm_hull"] == 0.8
    assert [i["surge"] for i in c] == [i["surge"] for i in d]
    meta = fixed.unwrapped.episode_metadata()
    assert meta["model_coefficients"]["cd_hull"] == 1.3
    assert "cd_hull" not in INDEX_V2 and "cm_hull" not in INDEX_V2  # hidden


def test_metadata_replays_the_drawn_episode():
    env = _env(30.0)
    _, infos, _ = _run(env, 0.3, seed=9)
    meta = env.unwrapped.episode_metadata()
    again = TLPEnvV2.from_episode_metadata(meta)
    again.reset(seed=9, options={"sea_state": meta["sea_state"]})
    replay = [again.step(np.array([0.3], np.float32))[4]["surge"] for _ in infos]
    assert replay == [i["surge"] for i in infos]


# ------------------------------------------------------------------ sensing
def test_realistic_sensors_by_default_ideal_with_zero_noise():
    sea = SeaState(hs=3.0, tp=8.0, current_tidal=1.0, seed=2)
    fixed = {"cd_hull": 1.0, "cm_hull": 2.0}
    noisy = _env(30.0, model_coefficients=fixed)
    ideal = _env(30.0, model_coefficients=fixed, sensor_noise=0.0)
    noisy.reset(seed=0, options={"sea_state": sea})
    obs_i, info = ideal.reset(seed=0, options={"sea_state": sea})
    k = INDEX_V2["surge"]
    assert obs_i[k] == pytest.approx(info["surge"] / 22.5, rel=1e-6)
    diffs = []
    for _ in range(30):
        a = np.zeros(1, np.float32)
        on, _, _, _, _ = noisy.step(a)
        oi, _, _, _, info = ideal.step(a)
        diffs.append(on - oi)
    diffs = np.array(diffs)
    sigma = {s.entry.label: s.sigma / abs(noisy.unwrapped._observer.scale[j])
             for j, s in enumerate(SENSORS_V2)}
    # GNSS surge: the noise of the table (30 samples: the std within a factor 2)
    assert 0.5 * sigma["surge"] < diffs[:, k].std() < 2 * sigma["surge"]
    assert np.all(diffs[:, INDEX_V2["stroke_command"]] == 0.0)
    # the ideal current is the exact current at mid-draft, the ADCP a 2-minute mean
    j = INDEX_V2["adcp_current"]
    assert ideal.unwrapped._observer.entries[j].name == "current_hull"
    assert noisy.unwrapped._observer.entries[j].average == 120.0


# ------------------------------------------------------------------ climate weights
def test_regime_weights_average_to_one_over_the_training_mix():
    mix = SiteClimate()
    total = 0.0
    for storm in (False, True):
        for k, eddy in enumerate(EDDY_STATES):
            p = (mix.storm_probability if storm else 1 - mix.storm_probability) \
                * mix.eddy_probabilities[k]
            total += p * regime_weight(mix, {"storm": storm, "eddy": eddy})
    assert total == pytest.approx(1.0, rel=1e-12)  # E_mix[w] = 1: an importance weight
    env = gym.make(ENV_ID_STATION_KEEPING_V2, disable_env_checker=True)
    _, info = env.reset(seed=3)
    assert info["regime"]["weight"] == pytest.approx(regime_weight(mix, info["regime"]))
